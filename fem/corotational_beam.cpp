#include "corotational_beam.hpp"

#include <cmath>
#include <stdexcept>

namespace bg::fem {

Vec3 rotation_log_large(const Mat3& R) {
  Eigen::Quaterniond q(R);
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  const Vec3 u = q.vec();
  const double s = u.norm();
  if (s < 1e-12) return 2.0 * u;  // angle ~ 2 s, to third order
  return (2.0 * std::atan2(s, q.w()) / s) * u;
}

double log_map_coefficient_large(double a2) {
  const double a = std::sqrt(a2);
  return 1.0 / a2 - (1.0 + std::cos(a)) / (2.0 * a * std::sin(a));
}

Mat3 rotation_exp(const Vec3& t) {
  // Rodrigues: exp([t]x) = I + sin(a)/a [t]x + (1 - cos(a))/a^2 [t]x^2, a = |t|
  const double a2 = t.squaredNorm();
  double s, c;
  if (a2 < 1e-8) {  // series, to round-off
    s = 1.0 - a2 / 6.0;
    c = 0.5 - a2 / 24.0;
  } else {
    const double a = std::sqrt(a2);
    s = std::sin(a) / a;
    c = (1.0 - std::cos(a)) / a2;
  }
  Mat3 R;
  const double x = t.x(), y = t.y(), z = t.z();
  R << 1.0 - c * (y * y + z * z), c * x * y - s * z, c * x * z + s * y,
       c * x * y + s * z, 1.0 - c * (x * x + z * z), c * y * z - s * x,
       c * x * z - s * y, c * y * z + s * x, 1.0 - c * (x * x + y * y);
  return R;
}

LocalStiffness::LocalStiffness(const BeamStiffness& s, double L0) : axial(s.EA / L0), torsion(s.GJ / L0) {
  // bending: local y rotations are components 2 (node 1) and 5 (node 2), z: 3 and 6
  auto bend = [&](double EI, double kGA, double& aa, double& ab) {
    const double phi = kGA > 0 ? 12.0 * EI / (kGA * L0 * L0) : 0.0;
    const double c = EI / (L0 * (1.0 + phi));
    aa = c * (4.0 + phi);
    ab = c * (2.0 - phi);
  };
  bend(s.EIy, s.kGAz, bend_y_aa, bend_y_ab);  // rotation about y: deflection along z, shear along z
  bend(s.EIz, s.kGAy, bend_z_aa, bend_z_ab);  // rotation about z: deflection along y, shear along y
}

Mat7 LocalStiffness::matrix() const {
  Mat7 K = Mat7::Zero();
  K(0, 0) = axial;
  K(1, 1) = K(4, 4) = torsion;
  K(1, 4) = K(4, 1) = -torsion;
  K(2, 2) = K(5, 5) = bend_y_aa;
  K(2, 5) = K(5, 2) = bend_y_ab;
  K(3, 3) = K(6, 6) = bend_z_aa;
  K(3, 6) = K(6, 3) = bend_z_ab;
  return K;
}

Mat7 local_stiffness(const BeamStiffness& s, double L0) { return LocalStiffness(s, L0).matrix(); }

CorotationalBeam::CorotationalBeam(const Vec3& X1, const Vec3& X2, const Vec3& across)
    : X1_(X1), X2_(X2) {
  const Vec3 d = X2 - X1;
  L0_ = d.norm();
  if (!(L0_ > 0)) throw std::invalid_argument("beam element: the two nodes coincide");
  const Vec3 e1 = d / L0_;
  Vec3 e2 = across - across.dot(e1) * e1;
  if (e2.norm() < 1e-9 * across.norm() || !(across.norm() > 0))
    throw std::invalid_argument("beam element: the 'across' direction is parallel to the rib");
  e2.normalize();
  E0_.col(0) = e1;
  E0_.col(1) = e2;
  E0_.col(2) = e1.cross(e2);
}

Mat3 CorotationalBeam::element_frame(const BeamElementState& s) const {
  const Vec3 d = s.x2 - s.x1;
  const Vec3 r1 = d / d.norm();
  const Vec3 q = 0.5 * (s.R1 * E0_.col(1) + s.R2 * E0_.col(1));
  Vec3 r3 = r1.cross(q);
  r3.normalize();
  Mat3 Rr;
  Rr.col(0) = r1;
  Rr.col(1) = r3.cross(r1);
  Rr.col(2) = r3;
  return Rr;
}

Vec7 CorotationalBeam::local_deformation(const BeamElementState& s) const {
  const Mat3 Rr = element_frame(s);
  Vec7 d;
  d[0] = (s.x2 - s.x1).norm() - L0_;
  d.segment<3>(1) = rotation_log(Rr.transpose() * s.R1 * E0_);
  d.segment<3>(4) = rotation_log(Rr.transpose() * s.R2 * E0_);
  return d;
}

BeamElementState CorotationalBeam::perturbed(const BeamElementState& s, const Vec12& q) {
  BeamElementState p = s;
  p.x1 += q.segment<3>(0);
  p.R1 = rotation_exp(q.segment<3>(3)) * s.R1;
  p.x2 += q.segment<3>(6);
  p.R2 = rotation_exp(q.segment<3>(9)) * s.R2;
  return p;
}

namespace {
Mat3 skew(const Vec3& v) {
  Mat3 m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}
// J_l^-1(t) v without the matrix, c = log_map_coefficient(t . t); J_l^-T(t) = J_l^-1(-t)
// (the skew part changes sign, t x (t x .) is symmetric): its transpose is the same with -t.
inline Vec3 inverse_left_jacobian_times(const Vec3& t, double c, const Vec3& v) {
  const Vec3 tv = t.cross(v);
  return v - 0.5 * tv + c * t.cross(tv);
}
Mat3 inverse_left_jacobian(const Vec3& t) {
  const Mat3 S = skew(t);
  return Mat3::Identity() - 0.5 * S + log_map_coefficient(t.squaredNorm()) * S * S;
}
// The element frame's axes, the chord length and the nodes' rotated e2 directions q_a, q_b
// with the components q1, q2 of their mean in the frame: what B (and its products) use.
struct FrameTerms {
  Vec3 r1, r2, r3, qa, qb;
  double l, q1, q2;
  FrameTerms(const BeamElementState& s, const Mat3& Rr, const Mat3& E0)
      : r1(Rr.col(0)), r2(Rr.col(1)), r3(Rr.col(2)), qa(s.R1 * E0.col(1)), qb(s.R2 * E0.col(1)),
        l((s.x2 - s.x1).norm()) {
    const Vec3 q = 0.5 * (qa + qb);
    q1 = q.dot(r1);
    q2 = q.dot(r2);
  }
};
}  // namespace

Mat7x12 CorotationalBeam::b_matrix(const BeamElementState& s) const {
  const Mat3 Rr = element_frame(s);
  return b_matrix(s, Rr, rotation_log(Rr.transpose() * s.R1 * E0_), rotation_log(Rr.transpose() * s.R2 * E0_));
}

CorotationalBeam::Kinematics CorotationalBeam::kinematics(const BeamElementState& s) const {
  // The per-step path: each nodal triad T_i = R_i E0 formed once (its e2 column is q_i of
  // the frame), the chord's length once; the same quantities as element_frame(),
  // local_deformation() and FrameTerms, in fewer operations.
  Kinematics k;
  const Mat3 T1 = s.R1 * E0_, T2 = s.R2 * E0_;
  k.qa = T1.col(1);
  k.qb = T2.col(1);
  const Vec3 chord = s.x2 - s.x1;
  k.l = chord.norm();
  const Vec3 r1 = chord / k.l;
  const Vec3 q = 0.5 * (k.qa + k.qb);
  const Vec3 r3 = r1.cross(q).normalized();
  const Vec3 r2 = r3.cross(r1);
  k.Rr.col(0) = r1;
  k.Rr.col(1) = r2;
  k.Rr.col(2) = r3;
  k.q1 = q.dot(r1);
  k.q2 = q.dot(r2);
  k.d[0] = k.l - L0_;
  k.d.segment<3>(1) = rotation_log(k.Rr.transpose() * T1);
  k.d.segment<3>(4) = rotation_log(k.Rr.transpose() * T2);
  k.c1 = log_map_coefficient(k.d.segment<3>(1).squaredNorm());
  k.c2 = log_map_coefficient(k.d.segment<3>(4).squaredNorm());
  return k;
}

Vec12 CorotationalBeam::internal_force(const Kinematics& k, const Vec7& f) const {
  // B^T f without forming B (b_matrix below has the derivation): with h_i = A_i^T f_i =
  // Rr J_l^-T(theta_i) f_i (f_i the local moments of node i) and the frame's spin
  // dphi_r = G dq,  B^T f = f_0 row_0 + [0, h_1, 0, h_2] - G^T (h_1 + h_2), where G^T h
  // needs only h . r1, h . r2, h . r3. J_l^-T v = v + 1/2 t x v + c t x (t x v).
  const Mat3& Rr = k.Rr;
  const Vec3 r1 = Rr.col(0), r2 = Rr.col(1), r3 = Rr.col(2);
  const Vec3 &qa = k.qa, &qb = k.qb;
  const double l = k.l, q1 = k.q1, q2 = k.q2;
  const Vec3 h1 = Rr * inverse_left_jacobian_times(-k.d.segment<3>(1), k.c1, f.segment<3>(1));
  const Vec3 h2 = Rr * inverse_left_jacobian_times(-k.d.segment<3>(4), k.c2, f.segment<3>(4));
  const Vec3 hs = h1 + h2;
  const double a = r1.dot(hs), b = r2.dot(hs), c = r3.dot(hs);
  const Vec3 T = ((a * q1 / q2 + b) * r3 - c * r2) / l;
  Vec12 out;
  out.segment<3>(0) = -f[0] * r1 - T;
  out.segment<3>(6) = f[0] * r1 + T;
  out.segment<3>(3) = h1 - (0.5 * a / q2) * qa.cross(r3);
  out.segment<3>(9) = h2 - (0.5 * a / q2) * qb.cross(r3);
  return out;
}

Vec7 CorotationalBeam::deformation_rate(const Kinematics& k, const Vec12& qd) const {
  // the rows of b_matrix below applied to q' (dv = v2 - v1)
  const Mat3& Rr = k.Rr;
  const Vec3 r1 = Rr.col(0), r2 = Rr.col(1), r3 = Rr.col(2);
  const Vec3 &qa = k.qa, &qb = k.qb;
  const double l = k.l, q1 = k.q1, q2 = k.q2;
  const Vec3 dv = qd.segment<3>(6) - qd.segment<3>(0);
  const Vec3 w1 = qd.segment<3>(3), w2 = qd.segment<3>(9);
  const double twist = (-q1 * r3.dot(dv) / l + 0.5 * (qa.cross(r3).dot(w1) + qb.cross(r3).dot(w2))) / q2;
  const Vec3 spin_r = twist * r1 - (r3.dot(dv) / l) * r2 + (r2.dot(dv) / l) * r3;
  Vec7 out;
  out[0] = r1.dot(dv);
  out.segment<3>(1) = inverse_left_jacobian_times(k.d.segment<3>(1), k.c1, Rr.transpose() * (w1 - spin_r));
  out.segment<3>(4) = inverse_left_jacobian_times(k.d.segment<3>(4), k.c2, Rr.transpose() * (w2 - spin_r));
  return out;
}

Mat7x12 CorotationalBeam::b_matrix(const BeamElementState& s, const Mat3& Rr, const Vec3& theta1,
                                   const Vec3& theta2) const {
  // d = (u, theta1, theta2). With spins dphi_i of the nodal rotations and dphi_r of the
  // element frame: du = r1 . (dx2 - dx1);  dtheta_i = J_l^-1(theta_i) Rr^T (dphi_i - dphi_r).
  // The frame follows the chord and q = (q1 + q2)/2, q_i = R_i E0 e2; in the frame,
  // q = q_1 r1 + q_2 r2 (r3 is normal to q), and
  //   dphi_r . r2 = -r3 . (dx2 - dx1) / l,   dphi_r . r3 = r2 . (dx2 - dx1) / l,
  //   dphi_r . r1 = [ 1/2 sum_i (q_i x r3) . dphi_i - q_1 r3 . (dx2 - dx1) / l ] / q_2.
  const FrameTerms t(s, Rr, E0_);
  const Vec3 &r1 = t.r1, &r2 = t.r2, &r3 = t.r3, &qa = t.qa, &qb = t.qb;
  const double l = t.l, q1 = t.q1, q2 = t.q2;
  // G: dphi_r = G dq, rows as world components
  Eigen::Matrix<double, 3, 12> G = Eigen::Matrix<double, 3, 12>::Zero();
  Eigen::Matrix<double, 1, 12> twist = Eigen::Matrix<double, 1, 12>::Zero();  // dphi_r . r1
  Eigen::Matrix<double, 1, 12> about2 = Eigen::Matrix<double, 1, 12>::Zero(), about3 = about2;
  // dx enters as (dx2 - dx1): columns 0-2 (node 1) negative, 6-8 (node 2) positive
  for (int c = 0; c < 3; ++c) {
    about2(0, c) = r3[c] / l;
    about2(0, 6 + c) = -r3[c] / l;
    about3(0, c) = -r2[c] / l;
    about3(0, 6 + c) = r2[c] / l;
    twist(0, c) = q1 * r3[c] / (l * q2);
    twist(0, 6 + c) = -q1 * r3[c] / (l * q2);
  }
  const Vec3 ta = 0.5 * qa.cross(r3) / q2, tb = 0.5 * qb.cross(r3) / q2;
  for (int c = 0; c < 3; ++c) {
    twist(0, 3 + c) += ta[c];
    twist(0, 9 + c) += tb[c];
  }
  G = r1 * twist + r2 * about2 + r3 * about3;
  Mat7x12 B = Mat7x12::Zero();
  for (int c = 0; c < 3; ++c) {
    B(0, c) = -r1[c];
    B(0, 6 + c) = r1[c];
  }
  for (int node = 0; node < 2; ++node) {
    const Vec3& theta = node == 0 ? theta1 : theta2;
    const Mat3 A = inverse_left_jacobian(theta) * Rr.transpose();
    Eigen::Matrix<double, 3, 12> dphi = -G;  // dphi_i - dphi_r
    dphi.block<3, 3>(0, 3 + 6 * node) += Mat3::Identity();
    B.block<3, 12>(1 + 3 * node, 0) = A * dphi;
  }
  return B;
}

Mat7x12 CorotationalBeam::b_matrix_fd(const BeamElementState& s) const {
  Mat7x12 B;
  for (int m = 0; m < 12; ++m) {
    const bool rot = (m % 6) >= 3;
    const double h = rot ? 1e-5 : 1e-5 * L0_;
    Vec12 q = Vec12::Zero();
    q[m] = h;
    const Vec7 dp = local_deformation(perturbed(s, q));
    q[m] = -h;
    const Vec7 dm = local_deformation(perturbed(s, q));
    B.col(m) = (dp - dm) / (2.0 * h);
  }
  return B;
}

Vec12 CorotationalBeam::internal_force(const BeamElementState& s, const Vec7& f_local) const {
  return b_matrix(s).transpose() * f_local;
}

Mat12 CorotationalBeam::tangent(const BeamElementState& s, const Vec7& f_local,
                                const Mat7& k_local) const {
  const Kinematics k0 = kinematics(s);
  const Mat7x12 B = b_matrix(s, k0.Rr, k0.d.segment<3>(1), k0.d.segment<3>(4));
  Mat12 K = B.transpose() * k_local * B;
  // Geometric part: derivative of B^T f_l at fixed f_l. A perturbation of a rotation
  // is a spin, so the columns are the derivative along the spin, as in the residual.
  // B^T f_l through internal_force(kinematics), which does not form B.
  Mat12 G;
  for (int m = 0; m < 12; ++m) {
    const bool rot = (m % 6) >= 3;
    const double h = rot ? 1e-6 : 1e-6 * L0_;
    Vec12 q = Vec12::Zero();
    q[m] = h;
    const Vec12 fp = internal_force(kinematics(perturbed(s, q)), f_local);
    q[m] = -h;
    const Vec12 fm = internal_force(kinematics(perturbed(s, q)), f_local);
    G.col(m) = (fp - fm) / (2.0 * h);
  }
  // Not symmetrised: with spins as rotation increments the consistent tangent is
  // non-symmetric away from equilibrium (Newton keeps its quadratic rate with it).
  K += G;
  return K;
}

}  // namespace bg::fem
