// Explicit dynamics of the FE grid with lumped masses, for the coupling to DEM at the
// DEM time step (central differences, the same leapfrog as dem/system.cpp):
//   v(n+1/2) = v(n-1/2) + dt (f_ext - f_int - c m v(n-1/2)) / m,   x(n+1) = x(n) + dt v(n+1/2)
//   w(n+1/2) = w(n-1/2) + dt (m_ext - m_int - c J w(n-1/2)) / J,  R(n+1) = exp(dt w) R(n)
// with the lumped masses m and isotropic rotary inertias J of BeamModel::lumped_masses
// (isotropic J: no gyroscopic term), c an optional mass-proportional damping rate [1/s].
// Stiffness-proportional (Rayleigh) damping, optional: f_int + beta K d', the elements'
// local tangents on the rates of their local deformations (BeamModel::RateDamping) at the
// half-step velocities, so rigid-body motion (a grid pulled steadily) is not dragged; a
// mode of angular frequency omega gets the damping ratio zeta = beta omega / 2 (Clough &
// Penzien, Dynamics of Structures, sec. 12-5). Material damping of a polymer is closer
// to a constant loss factor; beta is set for the band that matters (see the .prm).
// Stable for dt below BeamModel::element_stable_time_step() = 2 / omega_max undamped (c dt
// << 1); with beta, dt < (2 / omega_max) (sqrt(1 + zeta^2) - zeta), zeta = beta omega_max / 2
// (Belytschko, Liu & Moran, Nonlinear Finite Elements, eq. 6.2.33).
// Prescribed velocity components (a clamp moving at the pull rate, a fixed support) are
// imposed each step; ruptures are checked at the start of each step (at the state the
// step starts from).
// Rigid connectors (optional): the junction connectors' penalty springs (1e3 times a rib
// element's stiffness) would set the stable step ~30 times below the elements'. Instead
// the two nodes of a connector move as one in the tied dofs: a common translational
// acceleration (F_a + F_b) / (m_a + m_b) and a common angular acceleration about the
// in-plane axes (the tangential part of M_a + M_b over J_a + J_b), while each node keeps
// its own rotation about the junction normal n = R_b n0 (the in-plane rotation spring).
// The penalty forces, equal and opposite on the pair, cancel in these sums; the static
// solution is the same as with infinitely stiff penalties.
#pragma once
#include <vector>

#include "beam_model.hpp"

namespace bg::fem {

class ExplicitBeamDynamics {
 public:
  explicit ExplicitBeamDynamics(BeamModel& model, double damping_rate = 0.0, bool rigid_connectors = false);
  /// Cundall's local non-viscous damping on the grid's nodes (as dem/ does for the
  /// particles): each force and moment component F_i becomes F_i - alpha |F_i| sign(v_i).
  /// It vanishes with the unbalanced force, so unlike mass damping it does not drag a
  /// grid pulled steadily through the ballast. alpha in [0, 1).
  void set_local_damping(double alpha);
  /// Stiffness-proportional damping coefficient beta >= 0 [s] (see the header).
  void set_stiffness_damping(double beta);
  double stiffness_damping() const { return beta_; }
  /// Stable step of this integrator (the elements', the connectors' penalties left out
  /// when they are rigid; lowered by the stiffness damping) [s].
  double stable_time_step() const;
  /// Mass a force on `node` moves (its own, or the pair's for a rigid connector) [kg] and
  /// the same for the rotary inertia [kg m^2].
  double effective_mass(int node) const;
  double effective_rotary_inertia(int node) const;

  /// Component c (0-2 velocity, 3-5 angular velocity, world axes) of `node` is held at
  /// `value` [m/s or rad/s].
  void prescribe_velocity(int node, int component, double value);
  /// External nodal forces and moments for the next step (e.g. from the DEM contacts).
  void set_external(const std::vector<Vec3>& force, const std::vector<Vec3>& moment);
  void step(double dt);
  /// Threads for the element loop (results do not depend on it).
  void set_threads(int threads) { threads_ = threads; }
  /// Rupture checks on (default) or off (e.g. while a sample is prepared around the grid).
  void set_rupture_checks(bool on) { check_ruptures_ = on; }
  bool rupture_checks() const { return check_ruptures_; }

  const std::vector<Vec3>& velocity() const { return v_; }
  const std::vector<Vec3>& angular_velocity() const { return w_; }
  void set_velocity(int node, const Vec3& v, const Vec3& w);
  double kinetic_energy() const;
  double time() const { return time_; }
  /// Restores the clock and the rupture record (checkpoints; velocities: set_velocity).
  void restore(double time, const std::vector<int>& ruptured) {
    time_ = time;
    ruptured_ = ruptured;
  }
  /// Elements that ruptured so far (in order).
  const std::vector<int>& ruptured() const { return ruptured_; }

 private:
  BeamModel& model_;
  double damping_;
  std::vector<double> m_, j_;
  std::vector<Vec3> v_, w_, f_ext_, m_ext_;
  struct Prescribed { int node, component; double value; };
  std::vector<Prescribed> prescribed_;
  std::vector<int> ruptured_;
  double time_ = 0.0;
  bool rigid_ = false;
  int threads_ = 1;
  double alpha_ = 0.0;
  double beta_ = 0.0;
  bool check_ruptures_ = true;
  std::vector<Vec3> fi_, mi_;
  std::vector<int> partner_;  // rigid connectors: the other node of a node's connector (-1)
};

}  // namespace bg::fem
