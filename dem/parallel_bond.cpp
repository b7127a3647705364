#include "parallel_bond.hpp"

#include <algorithm>
#include <cmath>

namespace bg::dem {

namespace {
constexpr double kPi = 3.14159265358979323846;

// Turns a stored tangential vector into the plane normal to n, keeping its magnitude.
Vec3 to_tangent_plane(const Vec3& v, const Vec3& n) {
  const double v2 = v.squaredNorm();
  if (v2 == 0.0) return v;
  const Vec3 p = v - v.dot(n) * n;
  const double p2 = p.squaredNorm();
  return p2 > 0 ? Vec3(p * std::sqrt(v2 / p2)) : Vec3(Vec3::Zero());
}

// sqrt(1 + delta) for delta >= 0: by its series where delta is small (the first term
// left out, 5 delta^4 / 128, is below 4e-18 for delta < 1e-4: round-off), else exactly.
inline double root_one_plus(double delta) {
  return delta < 1e-4 ? 1.0 + delta * (0.5 + delta * (-0.125 + delta * 0.0625)) : std::sqrt(1.0 + delta);
}

// Both stored tangential vectors of a bond (its shear force a and bending moment b)
// turned into the plane normal to n, each keeping its magnitude: p = v - (v . n) n
// scaled by |v| / |p| = sqrt(1 + delta), delta = (v . n)^2 / |p|^2. n turns by ~|w| dt
// a step, so delta is ~1e-10 and the root is its series; the two deltas share one
// division. The same as to_tangent_plane on each to round-off, without its square
// roots and with one division instead of two (the bond loop of a bonded grid spent 12 %
// of a pull's time in them).
inline void to_tangent_plane(Vec3& a, Vec3& b, const Vec3& n) {
  const double ca = a.dot(n), cb = b.dot(n);
  const Vec3 pa = a - ca * n, pb = b - cb * n;
  const double pa2 = pa.squaredNorm(), pb2 = pb.squaredNorm();
  const double den = pa2 * pb2;
  // Either vector zero or along n, or the product too small or large for its inverse
  // (1 / a subnormal is infinite): each on its own.
  if (!(den > 1e-290) || !(den < 1e290)) {
    a = to_tangent_plane(a, n);
    b = to_tangent_plane(b, n);
    return;
  }
  const double inv = 1.0 / den;
  a = pa * root_one_plus(ca * ca * pb2 * inv);
  b = pb * root_one_plus(cb * cb * pa2 * inv);
}
}  // namespace

BondGeometry bond_geometry(double r) {
  const double r2 = r * r;
  return {kPi * r2, 0.25 * kPi * r2 * r2, 0.5 * kPi * r2 * r2};
}

double bond_radius(const ParallelBondParameters& p, double ri, double rj) {
  return p.radius > 0 ? p.radius : p.radius_multiplier * std::min(ri, rj);
}

void bond_stresses(const BondState& b, double& sigma_max, double& tau_max) {
  const BondGeometry g = bond_geometry(b.radius);
  sigma_max = b.fn / g.area + b.mb.norm() * b.radius / g.inertia;
  tau_max = b.fs.norm() / g.area + std::abs(b.mt) * b.radius / g.polar;
}

void load_bond_by_motion(const ParallelBondParameters& p, BondState& b, const Vec3& x0i, const Vec3& x0j, double ri,
                         double rj, const Vec3& xi, const Vec3& xj, const Mat3& Ri, const Mat3& Rj) {
  if (b.broken) return;
  const BondGeometry g = bond_geometry(b.radius);
  const Vec3 d0 = x0j - x0i, d = xj - xi;
  const double L0 = d0.norm(), L = d.norm();
  const Vec3 n0 = d0 / L0, n = d / L;
  const Vec3 c0 = x0i + (ri - 0.5 * (ri + rj - L0)) * n0;
  const Vec3 u = (xj + Rj * (c0 - x0j)) - (xi + Ri * (c0 - x0i));
  // the relative rotation vector in the world frame, turned back by half of i's rotation:
  // for steady spins wi, wj (R = exp(t w)) it is t (wj - wi), the increments' sum, to second
  // order (log(Rj Ri^T) alone is off by t^2 (wj x wi) / 2)
  const Eigen::AngleAxisd rel(Rj * Ri.transpose());
  const Eigen::Quaterniond half = Eigen::Quaterniond::Identity().slerp(0.5, Eigen::Quaterniond(Ri));
  const Vec3 theta = half.conjugate() * Vec3(rel.angle() * rel.axis());
  b.fn = p.kn * g.area * (L - L0);
  b.fs = p.ks * g.area * (u - u.dot(n) * n);
  b.mt = p.ks * g.polar * theta.dot(n);
  b.mb = p.kn * g.inertia * (theta - theta.dot(n) * n);
  b.length = L;
}

void bond_damping(const ParallelBondParameters& p, const BondState& b, const Vec3& n, const Vec3& dv, const Vec3& dw,
                  Vec3& force, Vec3& moment) {
  force.setZero();
  moment.setZero();
  if (b.broken || !(p.damping > 0)) return;
  const BondGeometry g = bond_geometry(b.radius);
  const double vn = dv.dot(n), wn = dw.dot(n);
  force = p.damping * (p.kn * g.area * vn * n + p.ks * g.area * (dv - vn * n));
  moment = p.damping * (p.ks * g.polar * wn * n + p.kn * g.inertia * (dw - wn * n));
}

bool update_bond(const ParallelBondParameters& p, BondState& b, const Vec3& n, double length, const Vec3& dv,
                 const Vec3& dw, double dt, bool can_break) {
  if (b.broken) return false;
  const BondGeometry g = bond_geometry(b.radius);
  to_tangent_plane(b.fs, b.mb, n);
  const double dun = b.length > 0 ? length - b.length : dv.dot(n) * dt;
  b.length = length;
  const Vec3 dus = (dv - dv.dot(n) * n) * dt;
  const double dtn = dw.dot(n) * dt;
  const Vec3 dts = (dw - dw.dot(n) * n) * dt;
  b.fn += p.kn * g.area * dun;
  b.fs += p.ks * g.area * dus;
  b.mt += p.ks * g.polar * dtn;
  b.mb += p.kn * g.inertia * dts;
  if (!can_break) return false;
  double sigma, tau;
  bond_stresses(b, sigma, tau);
  if (sigma >= p.tensile_strength || tau >= p.shear_strength) {
    b.broken = true;
    b.fn = b.mt = 0.0;
    b.fs.setZero();
    b.mb.setZero();
    return true;
  }
  return false;
}

}  // namespace bg::dem
