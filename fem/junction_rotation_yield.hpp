// Elasto-plastic in-plane rotation spring of a junction connector: the moment about the
// junction normal follows a bilinear law with linear isotropic hardening (1D return
// mapping, Simo & Hughes 1998, "Computational Inelasticity", sec. 1.4, with the angle in
// place of the strain):
//   M_trial = k (phi_n - phi_p),  f = |M_trial| - (k phi_y + H alpha),
//   f > 0:  d_gamma = f / (k + H),  M = M_trial - k d_gamma sign(M_trial),
//           phi_p += d_gamma sign,  alpha += d_gamma,  tangent k_t = k H / (k + H),
// with k the junction rotation stiffness, phi_y the yield angle and the post-yield ratio
// r = k_t / k (H = k r / (1 - r)). The paper fits its in-plane rotation test by "a simple
// line of best fit" through a measured moment-angle curve; a junction whose polymer
// yields in rotation bends that curve over. This law is the "junction yield in rotation"
// candidate of the mismatch diagnosis. The static solver commits the state after each
// converged increment, the explicit dynamics (pull-out) after every step.
#pragma once

namespace bg::fem {

struct RotationYieldParameters {
  double yield_angle = 1e300;      ///< phi_y [rad] (>= 1e30: no yield, linear spring)
  double post_yield_ratio = 1.0;   ///< r = k_t / k, in (0, 1] [-]
  bool yields() const { return yield_angle < 1e30; }
};

struct RotationYieldState {
  double plastic_angle = 0.0;  ///< phi_p [rad]
  double hardening = 0.0;      ///< alpha, accumulated |d phi_p| [rad]
};

/// Moment about the normal at angle phi_n [rad] from the converged state s, for a spring
/// of stiffness k [N m/rad]; the signed plastic increment of that step into d_plastic
/// (if given). Validates nothing (see check_rotation_yield).
double rotation_yield_moment(double k, const RotationYieldParameters& y, const RotationYieldState& s,
                             double phi_n, double* d_plastic = nullptr);

/// Commits the step that ends at phi_n: the state after it.
void rotation_yield_update(double k, const RotationYieldParameters& y, RotationYieldState& s, double phi_n);

/// Throws std::invalid_argument naming the entry when the parameters are outside their
/// range (yield angle > 0, post-yield ratio in (0, 1]).
void check_rotation_yield(const RotationYieldParameters& y);

}  // namespace bg::fem
