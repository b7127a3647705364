// 3D co-rotational Timoshenko beam element (2 nodes, 6 DOF each: displacement and
// rotation), after Battini & Pacoste (2002, Comput. Methods Appl. Mech. Eng. 191,
// "Co-rotational beam elements with warping effects in instability problems") and
// Crisfield (1990).
//
// Kinematics. Node i has position x_i and total rotation R_i (the nodal triad is
// T_i = R_i E0, E0 the initial element frame: e1 along the rib, e2 across it in the grid
// plane, e3 = e1 x e2). The element frame follows the chord: r1 = (x2 - x1)/l,
// r3 = r1 x q / |r1 x q|, r2 = r3 x r1, q = (T1 e2 + T2 e2)/2 (Battini & Pacoste eq. 9).
// Local deformations d = (u, theta_1, theta_2): u = l - L0 and theta_i = log(Rr^T T_i),
// the nodal rotations seen from the element frame (rigid-body motions give d = 0 exactly).
// Local law (in d, moderate local rotations): axial N = EA u / L0; torsion
// Mx = GJ (theta2x - theta1x) / L0; bending about each local axis by the exact 2-node
// Timoshenko stiffness with zero end deflection (shear-locking free),
//   [M1; M2] = EI / (L0 (1 + Phi)) [[4 + Phi, 2 - Phi], [2 - Phi, 4 + Phi]] [th1; th2],
//   Phi = 12 EI / (kappa G A L0^2)   (Przemieniecki, Theory of Matrix Structural Analysis).
// Global: f = B^T f_l with B = dd/dq (7 x 12), q = (dx1, dtheta1, dx2, dtheta2), dtheta the
// spatial spin R <- exp(dtheta) R. B is analytic (the variation of the frame and of the
// log map, see b_matrix; tested against central differences of the exact map q -> d);
// the tangent K = B^T K_l B + d(B^T)/dq f_l takes the second part from central
// differences of B^T f_l (internal_force, which does not form B; consistency checked in
// the tests).
#pragma once
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace bg::fem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec7 = Eigen::Matrix<double, 7, 1>;
using Mat7 = Eigen::Matrix<double, 7, 7>;
using Vec12 = Eigen::Matrix<double, 12, 1>;
using Mat12 = Eigen::Matrix<double, 12, 12>;
using Mat7x12 = Eigen::Matrix<double, 7, 12>;

/// Rotation vector of a rotation matrix (angle < pi), and its inverse. Below 0.1 rad (the
/// local rotations of a deformed element, every element twice a step) inline: the axial
/// vector of the skew part is sin(t) n, and t / sin(t) = asin(s) / s is its series in s^2
/// (terms to s^14: error below 1e-17), evaluated by Estrin's scheme (three dependent
/// multiply-adds instead of Horner's seven: the step's longest latency chain per call);
/// larger angles out of line, through the quaternion.
Vec3 rotation_log_large(const Mat3& R);
inline Vec3 rotation_log(const Mat3& R) {
  const Vec3 v = 0.5 * Vec3(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double x = v.squaredNorm();
  if (x < 1e-2 && R.trace() > 1.0) {
    const double x2 = x * x, x4 = x2 * x2;
    const double p01 = 1.0 + x * (1.0 / 6), p23 = 3.0 / 40 + x * (5.0 / 112);
    const double p45 = 35.0 / 1152 + x * (63.0 / 2816), p67 = 231.0 / 13312 + x * (143.0 / 10240);
    return ((p01 + x2 * p23) + x4 * (p45 + x2 * p67)) * v;
  }
  return rotation_log_large(R);
}
Mat3 rotation_exp(const Vec3& theta);
/// Inverse of the left Jacobian of the rotation exponential: for R = exp(theta), a
/// spatial spin dw (dR = [dw]x R) changes theta by J_l^-1(theta) dw = dw - 1/2 theta x dw
/// + c theta x (theta x dw), c = 1/t^2 - (1 + cos t) / (2 t sin t), t = |theta|: c from
/// t^2 (its series below 0.5 rad, inline, by Estrin's scheme as rotation_log's).
double log_map_coefficient_large(double t2);
inline double log_map_coefficient(double a2) {
  // 1/a^2 - cot(a/2) / (2 a) = sum_n>=1 (-1)^(n+1) B_2n a^(2n-2) / (2n)!  (B the Bernoulli
  // numbers; radius of convergence 2 pi): below 0.5 rad the terms to a^14 (the next,
  // 43867/5109094217170944000 a^16, is below 2e-18 of the sum), free of the closed form's
  // cancellation (at 1e-3 rad it loses seven digits, at 0.3 rad two) and of its sine and
  // cosine
  if (a2 < 0.25) {
    const double x2 = a2 * a2, x4 = x2 * x2;
    const double p01 = 1.0 / 12 + a2 * (1.0 / 720), p23 = 1.0 / 30240 + a2 * (1.0 / 1209600);
    const double p45 = 1.0 / 47900160 + a2 * (691.0 / 1307674368000),
                 p67 = 1.0 / 74724249600 + a2 * (3617.0 / 10670622842880000);
    return (p01 + x2 * p23) + x4 * (p45 + x2 * p67);
  }
  return log_map_coefficient_large(a2);
}

/// Stiffness resultants of the section and material, per element.
struct BeamStiffness {
  double EA = 0, GJ = 0;
  double EIy = 0, EIz = 0;     ///< bending about local y (vertical) and z (in plane)
  double kGAy = 0, kGAz = 0;   ///< shear stiffness for shear along y and along z
};

/// Local linear law: f_l = K_l d.
Mat7 local_stiffness(const BeamStiffness& s, double L0);

/// The same K_l by its nonzero terms (axial, torsion, a 2 x 2 bending block per local
/// axis), applied in 12 products instead of the dense matrix's 49.
struct LocalStiffness {
  double axial = 0, torsion = 0;
  double bend_y_aa = 0, bend_y_ab = 0, bend_z_aa = 0, bend_z_ab = 0;
  LocalStiffness() = default;
  LocalStiffness(const BeamStiffness& s, double L0);
  Vec7 operator*(const Vec7& d) const {
    Vec7 f;
    f[0] = axial * d[0];
    f[1] = torsion * (d[1] - d[4]);
    f[4] = -f[1];
    f[2] = bend_y_aa * d[2] + bend_y_ab * d[5];
    f[5] = bend_y_ab * d[2] + bend_y_aa * d[5];
    f[3] = bend_z_aa * d[3] + bend_z_ab * d[6];
    f[6] = bend_z_ab * d[3] + bend_z_aa * d[6];
    return f;
  }
  Mat7 matrix() const;
};

struct BeamElementState {
  Vec3 x1, x2;   ///< current nodal positions
  Mat3 R1, R2;   ///< total nodal rotations since the initial configuration
};

class CorotationalBeam {
 public:
  /// Initial nodes X1, X2 and the in-plane direction across the rib (projected normal
  /// to the chord to build E0).
  CorotationalBeam(const Vec3& X1, const Vec3& X2, const Vec3& across);
  double initial_length() const { return L0_; }
  const Mat3& initial_frame() const { return E0_; }

  /// Element frame Rr of the current state.
  Mat3 element_frame(const BeamElementState& s) const;
  /// Local deformations d = (u, theta1, theta2).
  Vec7 local_deformation(const BeamElementState& s) const;
  /// B = dd/dq, analytic (see the .cpp).
  Mat7x12 b_matrix(const BeamElementState& s) const;
  /// B by central differences of the exact map q -> d (for testing b_matrix).
  Mat7x12 b_matrix_fd(const BeamElementState& s) const;
  /// Global internal force f = B^T f_l (order: node 1 force, moment, node 2 force, moment).
  Vec12 internal_force(const BeamElementState& s, const Vec7& f_local) const;
  /// The frame and local deformations of a state, computed once for both d and B (the
  /// explicit dynamics' per-step path: internal_force(k, f_l) then needs no frame or
  /// rotation log again).
  struct Kinematics {
    Mat3 Rr;
    Vec7 d;
    double c1 = 0, c2 = 0;  ///< the log map's [theta_i]x^2 coefficient (see the .cpp), per node
    // what internal_force and deformation_rate both use, found once: the nodes' rotated
    // e2 directions, the chord length, the mean e2's components along r1 and r2
    Vec3 qa, qb;
    double l = 0, q1 = 0, q2 = 0;
  };
  Kinematics kinematics(const BeamElementState& s) const;
  Vec12 internal_force(const Kinematics& k, const Vec7& f_local) const;
  /// Rate of the local deformations, d' = B q' for the nodal velocities and spatial
  /// angular velocities q' = (v1, w1, v2, w2), without forming B (rigid-body motions of
  /// any speed give d' = 0: the stiffness-proportional damping's rate).
  Vec7 deformation_rate(const Kinematics& k, const Vec12& q_dot) const;
  /// Tangent stiffness for local forces f_l and local tangent K_l.
  Mat12 tangent(const BeamElementState& s, const Vec7& f_local, const Mat7& k_local) const;

  /// The state after applying global increments q (spins to the rotations).
  static BeamElementState perturbed(const BeamElementState& s, const Vec12& q);

 private:
  Mat7x12 b_matrix(const BeamElementState& s, const Mat3& Rr, const Vec3& theta1, const Vec3& theta2) const;
  Vec3 X1_, X2_;
  Mat3 E0_;
  double L0_ = 0;
};

}  // namespace bg::fem
