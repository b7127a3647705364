// PFC linear contact model with optional dashpots and EPSD rolling resistance.
//
// Normal (Itasca PFC3D "linear", Cundall & Strack 1979):
//   Fn = kn * delta + cn * vn,   vn = v_rel . n (closing speed),  Fn >= 0 (no tension),
//   cn = 2 * beta_n * sqrt(m_eff * kn)           (critical-damping ratio beta_n).
// Shear, incremental: the stored shear force is first rotated into the current tangent
// plane (magnitude kept), then  dFs = -ks * vt * dt;  a shear dashpot  -cs * vt,
// cs = 2 * beta_s * sqrt(m_eff * ks),  is added, and the total is capped,
// |Fs + Fd| <= mu * kn * delta;  at the cap the contact slides: the dashpot is off and
// the spring holds the friction force (PFC and Yade switch the shear dashpot off in
// slip; capping the total keeps the force continuous across the switch).
// Rolling resistance, EPSD / type C (Ai, Chen, Rotter & Ooi 2011, Powder Technol. 206):
//   kr = 2.25 * kn * mu_r^2 * R*^2,  dMr = -kr * dtheta_r (tangential relative rotation),
//   |Mr| <= mu_r * R* * Fn,  dashpot Md = -2 * eta_r * sqrt(I_r kr) * w_rel,t (not at cap).
#pragma once
#include <algorithm>
#include <cmath>

#include "contact_model.hpp"

namespace bg::dem {

struct LinearContactParameters {
  double kn = 1e8;        ///< normal stiffness [N/m]
  double ks = 1e8;        ///< shear stiffness [N/m]
  double friction = 0.6;  ///< Coulomb friction coefficient mu [-]
  double damping_normal = 0.0;  ///< critical-damping ratio beta_n [-]
  double damping_shear = 0.0;   ///< critical-damping ratio beta_s [-]
  double rolling_friction = 0.0;  ///< mu_r [-]; 0 switches rolling resistance off
  double rolling_damping = 0.0;   ///< eta_r [-]
};

class LinearContact final : public ContactModel {
 public:
  explicit LinearContact(const LinearContactParameters& p);
  void compute(const ContactKinematics& k, ContactHistory& h,
               ContactResult& out) const override;
  double max_stiffness() const override;
  double max_rolling_stiffness_per_r2() const override;
  void linear_stiffness(double& kn, double& ks) const override { kn = p_.kn; ks = p_.ks; }
  double max_damping_ratio() const override {
    return std::max(p_.damping_normal, p_.damping_shear);
  }
  double elastic_energy(double overlap, const ContactHistory& h) const override;
  std::string name() const override { return "linear"; }
  const LinearContactParameters& parameters() const { return p_; }
  /// The law itself, inline: the engine's pair loop calls it directly (no virtual
  /// call) when the particle model is a LinearContact.
  inline void compute_one(const ContactKinematics& k, ContactHistory& h,
                          ContactResult& out) const;

 private:
  LinearContactParameters p_;
  double cn_ = 0, cs_ = 0;  ///< 2 beta sqrt(k): times sqrt(m_eff) gives the dashpot
};

inline void LinearContact::compute_one(const ContactKinematics& k, ContactHistory& h,
                                       ContactResult& out) const {
  const Vec3& n = k.n;
  const double vn = k.v_rel.dot(n);  // > 0 when closing
  const double fn_spring = p_.kn * k.overlap;
  const double sqrt_m = (cn_ > 0 || cs_ > 0) ? (k.sqrt_m_eff >= 0 ? k.sqrt_m_eff : std::sqrt(k.m_eff)) : 0.0;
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
  // Coulomb: the total shear force (spring + dashpot) is capped at mu kn delta. While
  // sliding the dashpot is off and the spring carries the friction force (PFC, Yade),
  // so the force is continuous across the stick-slip switch (capping the spring alone
  // and dropping the dashpot makes a contact at the limit chatter between the two).
  const double fs_max = p_.friction * fn_spring;
  Vec3 fs_total = fs;
  if (cs_ > 0) fs_total -= (cs_ * sqrt_m) * vt;
  const double ft2 = fs_total.squaredNorm();
  if (ft2 > fs_max * fs_max) {
    fs_total *= fs_max / std::sqrt(ft2);
    fs = fs_total;
  }
  h.fs = fs;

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
