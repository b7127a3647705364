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
  b.fs = to_tangent_plane(b.fs, n);
  b.mb = to_tangent_plane(b.mb, n);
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
