// Explicit dynamics of the FE grid with lumped masses, for the coupling to DEM at the
// DEM time step (central differences, the same leapfrog as dem/system.cpp):
//   v(n+1/2) = v(n-1/2) + dt (f_ext - f_int - c m v(n-1/2)) / m,   x(n+1) = x(n) + dt v(n+1/2)
//   w(n+1/2) = w(n-1/2) + dt (m_ext - m_int - c J w(n-1/2)) / J,  R(n+1) = exp(dt w) R(n)
// with the lumped masses m and isotropic rotary inertias J of BeamModel::lumped_masses
// (isotropic J: no gyroscopic term), c an optional mass-proportional damping rate [1/s].
// Stable for dt below BeamModel::element_stable_time_step() (undamped; c dt << 1).
// Prescribed velocity components (a clamp moving at the pull rate, a fixed support) are
// imposed each step; ruptures are checked after each step.
#pragma once
#include <vector>

#include "beam_model.hpp"

namespace bg::fem {

class ExplicitBeamDynamics {
 public:
  explicit ExplicitBeamDynamics(BeamModel& model, double damping_rate = 0.0);

  /// Component c (0-2 velocity, 3-5 angular velocity, world axes) of `node` is held at
  /// `value` [m/s or rad/s].
  void prescribe_velocity(int node, int component, double value);
  /// External nodal forces and moments for the next step (e.g. from the DEM contacts).
  void set_external(const std::vector<Vec3>& force, const std::vector<Vec3>& moment);
  void step(double dt);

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
};

}  // namespace bg::fem
