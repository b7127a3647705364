// PFC linear contact model with optional dashpots and EPSD rolling resistance.
//
// Normal (Itasca PFC3D "linear", Cundall & Strack 1979):
//   Fn = kn * delta + cn * vn,   vn = v_rel . n (closing speed),  Fn >= 0 (no tension),
//   cn = 2 * beta_n * sqrt(m_eff * kn)           (critical-damping ratio beta_n).
// Shear, incremental: the stored shear force is first rotated into the current tangent
// plane (magnitude kept), then  dFs = -ks * vt * dt,  capped  |Fs| <= mu * kn * delta;
// a shear dashpot  -cs * vt,  cs = 2 * beta_s * sqrt(m_eff * ks),  is added while the
// contact sticks (PFC switches it off during slip).
// Rolling resistance, EPSD / type C (Ai, Chen, Rotter & Ooi 2011, Powder Technol. 206):
//   kr = 2.25 * kn * mu_r^2 * R*^2,  dMr = -kr * dtheta_r (tangential relative rotation),
//   |Mr| <= mu_r * R* * Fn,  dashpot Md = -2 * eta_r * sqrt(I_r kr) * w_rel,t (not at cap).
#pragma once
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
  void compute_batch(const ContactKinematics* k, ContactHistory* const* h, ContactResult* out,
                     int n) const override;
  double max_stiffness() const override;
  double max_rolling_stiffness_per_r2() const override;
  double elastic_energy(double overlap, const ContactHistory& h) const override;
  std::string name() const override { return "linear"; }
  const LinearContactParameters& parameters() const { return p_; }

 private:
  void compute_one(const ContactKinematics& k, ContactHistory& h, ContactResult& out) const;
  LinearContactParameters p_;
  double cn_ = 0, cs_ = 0;  ///< 2 beta sqrt(k): times sqrt(m_eff) gives the dashpot
};

}  // namespace bg::dem
