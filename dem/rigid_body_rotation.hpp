// Orientation update of a rigid body from its angular momentum (Euler's equations in
// the body frame, integrated in the form dq/dt = 1/2 w q with w = R I^-1 R^T L).
// Implicit midpoint: w_half is evaluated at q_half = exp(dt/2 w_half) q_n by two
// fixed-point passes, then q_{n+1} = exp(dt w_half) q_n (cf. Johnson, Williams & Cleary
// 2008, Int. J. Numer. Meth. Eng. 74, "quaternion-based rigid body rotation integration
// algorithms for use in particle methods"). Returns the world angular velocity at
// q_{n+1} for the same L. Bodies with isotropic inertia take the exact w = L / I path;
// axisymmetric bodies (principal moments I_a, I_p, I_p, e.g. two-ball clumps) the exact
// torque-free solution over the step (regular precession, e.g. Landau & Lifshitz §33):
//   q_{n+1} = exp(dt L / I_p) q_n exp_body(dt (1/I_a - 1/I_p) L_a e_a),
// with L_a the (conserved) component of L along the body symmetry axis e_a.
#pragma once
#include <cmath>

#include "types.hpp"

namespace bg::dem {

/// exp of a rotation vector as a unit quaternion. Per-step angles are tiny (|w| dt of
/// order 1e-4 rad), where the Taylor series to h^6 is exact to round-off (the first
/// omitted term is below 1e-19 for h < 1e-2) and much cheaper than sin/cos.
inline Quat rotation_quaternion(const Vec3& rotvec) {
  const double a2 = rotvec.squaredNorm();
  const double h2 = 0.25 * a2;  // (angle/2)^2
  double c, s_over_a;
  if (h2 < 1e-4) {
    constexpr double k2 = 1.0 / 2, k12 = 1.0 / 12, k30 = 1.0 / 30;
    constexpr double k6 = 1.0 / 6, k20 = 1.0 / 20, k42 = 1.0 / 42;
    c = 1 - h2 * k2 * (1 - h2 * k12 * (1 - h2 * k30));
    s_over_a = 0.5 * (1 - h2 * k6 * (1 - h2 * k20 * (1 - h2 * k42)));
  } else {
    const double ang = std::sqrt(a2);
    c = std::cos(0.5 * ang);
    s_over_a = std::sin(0.5 * ang) / ang;
  }
  const Vec3 v = s_over_a * rotvec;
  return Quat(c, v.x(), v.y(), v.z());
}

/// Column k of the rotation matrix of unit quaternion q (the body axis k in the world).
inline Vec3 rotation_column(const Quat& q, int k) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  switch (k) {
    case 0: return Vec3(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w));
    case 1: return Vec3(2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w));
    default: return Vec3(2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y));
  }
}

/// Rotation matrix of a unit quaternion (scalar form; cheaper than the generic path).
inline Mat3 rotation_matrix(const Quat& q) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  const double xx = x * x, yy = y * y, zz = z * z, xy = x * y, xz = x * z, yz = y * z;
  const double wx = w * x, wy = w * y, wz = w * z;
  Mat3 R;
  R << 1 - 2 * (yy + zz), 2 * (xy - wz), 2 * (xz + wy),
       2 * (xy + wz), 1 - 2 * (xx + zz), 2 * (yz - wx),
       2 * (xz - wy), 2 * (yz + wx), 1 - 2 * (xx + yy);
  return R;
}

/// q * (c, s e_k): q followed (in the body frame) by a rotation about body axis k.
inline Quat multiply_by_axis_rotation(const Quat& q, int k, double c, double s) {
  const double w = q.w(), x = q.x(), y = q.y(), z = q.z();
  switch (k) {
    case 0: return Quat(c * w - s * x, c * x + s * w, c * y + s * z, c * z - s * y);
    case 1: return Quat(c * w - s * y, c * x - s * z, c * y + s * w, c * z + s * x);
    default: return Quat(c * w - s * z, c * x + s * y, c * y - s * x, c * z + s * w);
  }
}

/// World angular velocity w = R I^-1 R^T L for rotation matrix R (inverse inertia given).
inline Vec3 world_omega(const Mat3& R, const Vec3& L, const Vec3& inertia_inv) {
  return R * (R.transpose() * L).cwiseProduct(inertia_inv);
}
inline Vec3 world_omega(const Quat& q, const Vec3& L, const Vec3& inertia_inv) {
  return world_omega(q.toRotationMatrix(), L, inertia_inv);
}

/// Whether all three principal moments are equal (advance_rotation's exact w = L / I path).
inline bool isotropic(const Vec3& inertia) { return inertia.x() == inertia.y() && inertia.y() == inertia.z(); }

/// The distinct principal axis of an axisymmetric body (moments I_a, I_p, I_p in some
/// order), or -1 for an isotropic or fully asymmetric one: advance_rotation's choice.
inline int symmetry_axis(const Vec3& inertia) {
  if (isotropic(inertia)) return -1;
  if (inertia.y() == inertia.z()) return 0;
  if (inertia.x() == inertia.z()) return 1;
  if (inertia.x() == inertia.y()) return 2;
  return -1;
}

/// The axisymmetric step alone: symmetry axis `axis` (body frame), moments 1 / ia_inv
/// about it and 1 / ip_inv across it. Advances q, sets a1 to the symmetry axis in the
/// world after the step and returns w there. advance_rotation's axisymmetric path; the
/// engine calls it directly for bodies whose spheres all lie on the axis (two-ball
/// clumps), which need only a1, not the whole rotation matrix.
inline Vec3 advance_axisymmetric(Quat& q, const Vec3& L, double ia_inv, double ip_inv, int axis, double dt,
                                 Vec3& a1) {
  // Symmetry axis in the world frame before the step; L . a is conserved torque-free.
  const Vec3 a0 = rotation_column(q, axis);
  const double spin_rate = (ia_inv - ip_inv) * L.dot(a0);
  // exp_body(spin e_axis) is a rotation about one body axis: (cos h, sin h e_axis).
  const double h = 0.5 * dt * spin_rate;
  const double h2 = h * h;
  double cs, sn;
  if (h2 < 1e-4) {
    cs = 1 - h2 * 0.5 * (1 - h2 * (1.0 / 12) * (1 - h2 * (1.0 / 30)));
    sn = h * (1 - h2 * (1.0 / 6) * (1 - h2 * (1.0 / 20) * (1 - h2 * (1.0 / 42))));
  } else {
    cs = std::cos(h);
    sn = std::sin(h);
  }
  q = multiply_by_axis_rotation(rotation_quaternion(dt * ip_inv * L) * q, axis, cs, sn);
  // |q| drifts by round-off only; one Newton step for 1/sqrt keeps it unit to 1e-16.
  const double n2 = q.squaredNorm();
  q.coeffs() *= 1.5 - 0.5 * n2;
  a1 = rotation_column(q, axis);  // = rotation_matrix(q).col(axis), bit for bit
  return ip_inv * L + (ia_inv - ip_inv) * L.dot(a1) * a1;
}

/// Advances q over dt; returns w at the new orientation and sets R to its matrix.
inline Vec3 advance_rotation(Quat& q, const Vec3& L, const Vec3& inertia, double dt, Mat3& R) {
  if (isotropic(inertia)) {
    const Vec3 w = L / inertia.x();
    q = (rotation_quaternion(dt * w) * q).normalized();
    R = rotation_matrix(q);
    return w;
  }
  const Vec3 iinv = inertia.cwiseInverse();
  const int axis = symmetry_axis(inertia);  // the distinct moment of an axisymmetric body
  if (axis >= 0) {
    Vec3 a1;
    const Vec3 w = advance_axisymmetric(q, L, iinv[axis], iinv[(axis + 1) % 3], axis, dt, a1);
    R = rotation_matrix(q);
    return w;
  }
  Vec3 w_half = world_omega(q, L, iinv);
  for (int pass = 0; pass < 2; ++pass)
    w_half = world_omega(rotation_quaternion(0.5 * dt * w_half) * q, L, iinv);
  q = (rotation_quaternion(dt * w_half) * q).normalized();
  R = q.toRotationMatrix();
  return world_omega(R, L, iinv);
}

inline Vec3 advance_rotation(Quat& q, const Vec3& L, const Vec3& inertia, double dt) {
  Mat3 R;
  return advance_rotation(q, L, inertia, dt, R);
}

}  // namespace bg::dem
