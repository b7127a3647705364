#include "linear_contact.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bg::dem {

LinearContact::LinearContact(const LinearContactParameters& p) : p_(p) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(what);
  };
  require(p.kn > 0, "linear contact: normal stiffness kn must be > 0");
  require(p.ks >= 0, "linear contact: shear stiffness ks must be >= 0");
  require(p.friction >= 0, "linear contact: friction must be >= 0");
  require(p.damping_normal >= 0 && p.damping_shear >= 0 && p.rolling_damping >= 0,
          "linear contact: damping ratios must be >= 0");
  require(p.rolling_friction >= 0, "linear contact: rolling friction must be >= 0");
  cn_ = 2.0 * p.damping_normal * std::sqrt(p.kn);
  cs_ = 2.0 * p.damping_shear * std::sqrt(p.ks);
}

double LinearContact::max_stiffness() const { return std::max(p_.kn, p_.ks); }

double LinearContact::max_rolling_stiffness_per_r2() const {
  return 2.25 * p_.kn * p_.rolling_friction * p_.rolling_friction;
}

double LinearContact::elastic_energy(double overlap, const ContactHistory& h) const {
  double e = 0.5 * p_.kn * overlap * overlap;
  if (p_.ks > 0) e += 0.5 * h.fs.squaredNorm() / p_.ks;
  return e;
}

void LinearContact::compute(const ContactKinematics& k, ContactHistory& h,
                            ContactResult& out) const {
  compute_one(k, h, out);
}

void LinearContact::compute_batch(const ContactKinematics* k, ContactHistory* const* h,
                                  ContactResult* out, int n) const {
  for (int c = 0; c < n; ++c) compute_one(k[c], *h[c], out[c]);
}

inline void LinearContact::compute_one(const ContactKinematics& k, ContactHistory& h,
                                       ContactResult& out) const {
  const Vec3& n = k.n;
  const double vn = k.v_rel.dot(n);  // > 0 when closing
  const double fn_spring = p_.kn * k.overlap;
  const double sqrt_m = (cn_ > 0 || cs_ > 0) ? std::sqrt(k.m_eff) : 0.0;
  const double fn = std::max(fn_spring + cn_ * sqrt_m * vn, 0.0);

  // Shear: rotate the stored force into the current tangent plane, keep its magnitude.
  const Vec3 vt = k.v_rel - vn * n;
  Vec3 fs = h.fs;
  const double fs2 = fs.squaredNorm();
  if (fs2 > 0) {
    const Vec3 fp = fs - fs.dot(n) * n;
    const double fp2 = fp.squaredNorm();
    fs = fp2 > 0 ? Vec3(fp * std::sqrt(fs2 / fp2)) : Vec3(Vec3::Zero());
  }
  fs -= (p_.ks * k.dt) * vt;
  const double fs_max = p_.friction * fn_spring;
  const double fs_mag2 = fs.squaredNorm();
  const bool slipping = fs_mag2 > fs_max * fs_max;
  if (slipping) fs *= fs_max / std::sqrt(fs_mag2);
  h.fs = fs;
  Vec3 fs_total = fs;
  if (cs_ > 0 && !slipping) fs_total -= (cs_ * sqrt_m) * vt;

  out.force = -fn * n + fs_total;
  out.normal_force = fn;

  if (p_.rolling_friction > 0) {
    const double kr = 2.25 * p_.kn * p_.rolling_friction * p_.rolling_friction *
                      k.r_eff * k.r_eff;
    const Vec3 wt = k.w_rel - k.w_rel.dot(n) * n;
    Vec3 mr = h.mr - h.mr.dot(n) * n;  // keep the spring moment tangential
    mr -= kr * k.dt * wt;
    const double mr_max = p_.rolling_friction * k.r_eff * fn;
    const double mr_mag = mr.norm();
    const bool at_cap = mr_mag > mr_max;
    if (at_cap) mr *= mr_max / mr_mag;
    h.mr = mr;
    Vec3 m_total = mr;
    if (p_.rolling_damping > 0 && !at_cap)
      m_total -= 2.0 * p_.rolling_damping * std::sqrt(k.i_eff * kr) * wt;
    out.moment = m_total;
  } else {
    out.moment.setZero();
  }
}

}  // namespace bg::dem
