// The interface every particle contact law implements (LIGGGHTS-style: one model per
// file, interchangeable). The engine computes the contact kinematics; a model turns
// them into a force and a moment and updates its per-contact history.
#pragma once
#include <string>

#include "types.hpp"

namespace bg::dem {

/// Geometry and relative motion of one contact between body-sphere i and partner j
/// (another sphere, or a wall with infinite mass).
struct ContactKinematics {
  Vec3 n;            ///< unit normal pointing from i towards j
  double overlap;    ///< delta = r_i + r_j - |x_j - x_i| (> 0 in contact) [m]
  Vec3 v_rel;        ///< velocity of i relative to j at the contact point [m/s]
  Vec3 w_rel;        ///< omega_i - omega_j [rad/s]
  double m_eff;      ///< reduced translational mass m_i m_j / (m_i + m_j) [kg]
  double i_eff;      ///< reduced rolling inertia (Ai et al. 2011, eq. 15) [kg m^2]
  double r_eff;      ///< effective rolling radius R* = r_i r_j / (r_i + r_j) [m]
  double dt;         ///< time step [s]
  /// sqrt(m_eff) when the caller has it at hand (the engine's pair loop), < 0: the law
  /// takes the root itself [sqrt(kg)]
  double sqrt_m_eff = -1.0;
};

/// State carried by a contact from step to step (kept across neighbour-list rebuilds
/// and restarts). Zeroed when the contact opens.
struct ContactHistory {
  Vec3 fs = Vec3::Zero();  ///< elastic shear force on i [N]
  Vec3 mr = Vec3::Zero();  ///< elastic rolling-resistance moment on i [N m]
};

struct ContactResult {
  Vec3 force = Vec3::Zero();   ///< total force on i (j receives minus it) [N]
  Vec3 moment = Vec3::Zero();  ///< pure moment on i, e.g. rolling resistance [N m]
  double normal_force = 0.0;   ///< magnitude of the normal force [N]
};

class ContactModel {
 public:
  virtual ~ContactModel() = default;
  /// Force and moment of one touching contact (overlap > 0); updates `h`.
  virtual void compute(const ContactKinematics& k, ContactHistory& h,
                       ContactResult& out) const = 0;
  /// Largest translational stiffness the model can present [N/m] (time-step bound).
  virtual double max_stiffness() const = 0;
  /// Tangent normal and shear stiffness [N/m] for the stability analysis of the contact
  /// network (System::stable_time_step); the largest the law can present.
  virtual void linear_stiffness(double& kn, double& ks) const { kn = ks = max_stiffness(); }
  /// Largest viscous damping ratio of the law's dashpots [-] (0: none).
  virtual double max_damping_ratio() const { return 0.0; }
  /// Largest rotational stiffness per unit R*^2 [N/m]; 0 without rolling resistance.
  virtual double max_rolling_stiffness_per_r2() const { return 0.0; }
  /// Energy stored in the normal and shear springs [J] (for energy balances).
  virtual double elastic_energy(double overlap, const ContactHistory& h) const = 0;
  virtual std::string name() const = 0;
};

}  // namespace bg::dem
