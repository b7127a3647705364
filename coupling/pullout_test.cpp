#include "pullout_test.hpp"

#include "pullout_box.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace bg::coupling {

PulloutTest::PulloutTest(dem::System& sys, PulloutGrid& grid, const PulloutSettings& s)
    : sys_(sys), grid_(grid), s_(s) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("pull-out test: " + what);
  };
  require(s.pull_rate > 0, "pull rate must be > 0");
  require(s.ramp_time >= 0, "ramp time must be >= 0");
  require(s.pull_distance > 0, "pull distance must be > 0");
  require(s.record_interval > 0, "record interval must be > 0");
  if (s.pull_distance >= grid.length_inside()) {
    char b[200];
    std::snprintf(b, sizeof b,
                  "pull distance = %.4g m is beyond the grid: only %.4g m of it is inside the box "
                  "(allowed: less than that)",
                  s.pull_distance, grid.length_inside());
    throw std::invalid_argument(b);
  }
}

double PulloutTest::prescribed_displacement(double t) const {
  if (stage_ < 1) return 0.0;
  const double tau = std::max(0.0, t - stage_t0_), T = s_.ramp_time, v = s_.pull_rate;
  if (T <= 0) return v * tau;
  return tau < T ? 0.5 * v * tau * tau / T : 0.5 * v * T + v * (tau - T);
}

double PulloutTest::vertical_stress() const {
  const double g = std::abs(sys_.gravity().magnitude(sys_.time()));
  double m = 0.0;
  const double z = grid_.height();
  for (std::size_t b = 0; b < sys_.n_bodies(); ++b)
    if (sys_.body_group()[b] == 0 && sys_.body_position()[b].z() > z) m += sys_.body_mass()[b];  // not grid balls
  return m * g / s_.box_area;
}

double PulloutTest::inertial_number_at(double rate) const {
  const double p = vertical_stress();
  if (!(p > 0)) return INFINITY;
  double rho = 0.0;
  for (const auto& t : sys_.templates())
    if (t.density > rho && t.local.size() < 10) rho = t.density;  // the ballast, not the block
  return rate * std::sqrt(rho / p);
}

void PulloutTest::resume(const dem::CheckpointExtras& e) {
  stage_ = static_cast<int>(e.values.at("pull_stage"));
  stage_t0_ = e.values.at("pull_stage_t0");
  local_step_ = static_cast<long>(e.values.at("pull_local_step"));
  next_record_ = e.values.at("pull_next_record");
  next_snapshot_ = e.values.at("pull_next_snapshot");
  start_fibre_strain_ = e.values.count("pull_start_fibre_strain") ? e.values.at("pull_start_fibre_strain") : 0.0;
  block_z0_ = e.values.count("pull_block_z0") ? e.values.at("pull_block_z0") : 0.0;
  started_ = true;
  rows_.clear();
  const auto it = e.arrays.find("pull_rows");
  if (it == e.arrays.end()) return;
  const auto& a = it->second;
  const auto wi = e.values.find("pull_row_width");  // 14 before the wall force was recorded
  const std::size_t w = wi == e.values.end() ? 14 : static_cast<std::size_t>(wi->second);
  for (std::size_t k = 0; k + w <= a.size(); k += w) {
    PulloutRow r;
    r.time = a[k];
    r.displacement = a[k + 1];
    r.force = a[k + 2];
    r.porosity = a[k + 3];
    for (int i = 0; i < 4; ++i) r.strain[i] = a[k + 4 + i];
    r.kinetic = a[k + 8];
    r.unbalanced = a[k + 9];
    r.block_z = a[k + 10];
    r.broken = static_cast<int>(a[k + 11]);
    r.grid_contacts = static_cast<int>(a[k + 12]);
    r.contact_force_y = a[k + 13];
    r.wall_force_y = w >= 15 ? a[k + 14] : 0.0;
    r.front_wall_shear = w >= 17 ? a[k + 15] : 0.0;
    r.front_wall_normal = w >= 17 ? a[k + 16] : 0.0;
    r.junction_rotation_max = w >= 19 ? a[k + 17] : NAN;
    r.junction_rotation_rms = w >= 19 ? a[k + 18] : NAN;
    r.more_porosity.assign(s_.more_measurements.size(), NAN);
    for (std::size_t m = 0; m < r.more_porosity.size() && 19 + m < w; ++m) r.more_porosity[m] = a[k + 19 + m];
    rows_.push_back(r);
  }
}

dem::CheckpointExtras PulloutTest::extras() const {
  dem::CheckpointExtras e;
  e.values["pull_stage"] = stage_;
  e.values["pull_stage_t0"] = stage_t0_;
  e.values["pull_local_step"] = static_cast<double>(local_step_);
  e.values["pull_next_record"] = next_record_;
  e.values["pull_next_snapshot"] = next_snapshot_;
  e.values["pull_start_fibre_strain"] = start_fibre_strain_;
  e.values["pull_block_z0"] = block_z0_;
  std::vector<double> a;
  for (const PulloutRow& r : rows_) {
    const double row[] = {r.time, r.displacement, r.force, r.porosity, r.strain[0], r.strain[1],
                          r.strain[2], r.strain[3], r.kinetic, r.unbalanced, r.block_z,
                          double(r.broken), double(r.grid_contacts), r.contact_force_y, r.wall_force_y,
                          r.front_wall_shear, r.front_wall_normal, r.junction_rotation_max,
                          r.junction_rotation_rms};
    a.insert(a.end(), row, row + 19);
    for (std::size_t m = 0; m < s_.more_measurements.size(); ++m)
      a.push_back(m < r.more_porosity.size() ? r.more_porosity[m] : NAN);
  }
  e.arrays["pull_rows"] = a;
  e.values["pull_row_width"] = static_cast<double>(19 + s_.more_measurements.size());
  grid_.save(e);
  return e;
}

void PulloutTest::restrain_block() {
  if (!(s_.block_restraint > 0) || s_.block_body_id < 0) return;
  const int b = sys_.index_of_body(s_.block_body_id);
  if (b < 0) return;
  const double W = sys_.body_mass()[b] * sys_.gravity().magnitude(sys_.time());
  const double up = std::min(W, s_.block_restraint * (block_z0_ - sys_.body_position()[b].z()));
  sys_.set_applied_force(s_.block_body_id, dem::Vec3(0.0, 0.0, up));
}

void PulloutTest::record() {
  PulloutRow r;
  r.time = sys_.time();
  r.displacement = grid_.clamp_displacement();
  r.force = grid_.pull_force();
  r.porosity = dem::porosity_in_sphere(s_.measurement, sys_.sphere_position(), sys_.sphere_radius(),
                                       sys_.sphere_body(), &sys_.body_group());
  for (const auto& m : s_.more_measurements)
    r.more_porosity.push_back(
        dem::porosity_in_sphere(m, sys_.sphere_position(), sys_.sphere_radius(), sys_.sphere_body(), &sys_.body_group()));
  r.strain = observation_strains(grid_);
  r.kinetic = sys_.kinetic_energy();
  r.unbalanced = sys_.mean_unbalanced_force_ratio(0);
  r.block_z = NAN;
  if (s_.block_body_id >= 0)
    for (std::size_t b = 0; b < sys_.n_bodies(); ++b)
      if (sys_.body_id()[b] == s_.block_body_id) r.block_z = sys_.body_position()[b].z();
  r.broken = grid_.broken();
  r.grid_contacts = grid_.contacts();
  r.contact_force_y = grid_.contact_force().y();
  r.wall_force_y = grid_.wall_force().y();
  const std::array<double, 2> jr = grid_.junction_rotation();
  r.junction_rotation_max = jr[0];
  r.junction_rotation_rms = jr[1];
  r.front_wall_shear = r.front_wall_normal = 0.0;  // Wall::force: the particles' force on the wall
  for (const auto& w : sys_.walls())
    if (is_slot_wall(w)) {
      r.front_wall_shear += w.force.z();
      r.front_wall_normal += w.force.y();
    }
  rows_.push_back(r);
  check_state();
}

void PulloutTest::check_state() const {
  if (const int b = sys_.first_non_finite_body(); b >= 0) {
    char m[200];
    std::snprintf(m, sizeof m,
                  "instability at step %ld (t = %.6g s): body %d (id %d) has a non-finite position; "
                  "likely cause: a time step above the stable one (lower 'time step')",
                  sys_.step_count(), sys_.time(), b, sys_.body_id()[b]);
    throw std::runtime_error(m);
  }
  if (!rows_.empty() && !std::isfinite(rows_.back().force)) {
    char m[200];
    std::snprintf(m, sizeof m,
                  "instability at step %ld (t = %.6g s): the grid's pull force is not finite; likely "
                  "cause: the FE sub-step above the grid's stable step (lower 'grid safety factor')",
                  sys_.step_count(), sys_.time());
    throw std::runtime_error(m);
  }
  // overlaps beyond half a radius: the contact stiffness is too low for the load, or the
  // step too large
  const double worst = sys_.max_overlap_ratio();
  if (worst > 0.5) {
    char m[240];
    std::snprintf(m, sizeof m,
                  "instability at step %ld (t = %.6g s): a particle overlap reached %.2f of the "
                  "smaller radius (allowed 0.5); likely cause: a time step too large or a contact "
                  "stiffness too low for the load",
                  sys_.step_count(), sys_.time(), worst);
    throw std::runtime_error(m);
  }
}

bool PulloutTest::run(const std::function<void(const Progress&)>& report,
                      const std::function<void(const dem::CheckpointExtras&)>& hook, long checkpoint_interval,
                      const std::function<bool()>& stop, const std::function<void(double)>& snapshot,
                      double snapshot_interval) {
  if (!started_) {
    started_ = true;
    stage_ = 0;
    stage_t0_ = sys_.time();
    local_step_ = 0;
  }
  const double g_end = sys_.gravity().magnitude(sys_.time());
  sys_.gravity() = dem::GravitySchedule::constant(g_end);
  // released for the settling under the block (1 g, the lab's conditions): it deforms
  // with the ballast from here on and can rupture
  grid_.hold(false);
  grid_.set_rupture(true);
  // the settling under the block is an equilibrium phase (the grid's settling damping),
  // the pull is not
  grid_.set_settling(stage_ == 0);
  while (stage_ < 2) {
    if (stage_ == 0) {
      grid_.set_clamp_velocity(0.0);
      sys_.step();
      ++local_step_;
      const double tau = sys_.time() - stage_t0_;
      bool done = tau >= s_.settle_max_time;
      if (!done && local_step_ % 100 == 0) done = sys_.mean_unbalanced_force_ratio(0) < s_.equilibrium_ratio;
      if (report && (done || local_step_ % 200 == 0))
        report({"settle under the surcharge", std::min(1.0, tau / s_.settle_max_time)});
      if (done) {
        stage_ = 1;
        stage_t0_ = sys_.time();
        local_step_ = 0;
        grid_.set_settling(false);
        next_record_ = 0.0;
        next_snapshot_ = 0.0;
        start_fibre_strain_ = grid_.max_fibre_strain();
        const int block = s_.block_body_id >= 0 ? sys_.index_of_body(s_.block_body_id) : -1;
        if (block >= 0) block_z0_ = sys_.body_position()[block].z();
        record();  // the state before the pull
        if (snapshot) snapshot(0.0);
        next_record_ = s_.record_interval;
        next_snapshot_ = snapshot_interval;
        if (hook) hook(extras());
        continue;
      }
    } else {
      // the clamp velocity over this step: the mean of the ramp over it (the prescribed
      // displacement is then exact at the step ends)
      const double dt = sys_.settings().dt;
      const double d0 = prescribed_displacement(sys_.time()), d1 = prescribed_displacement(sys_.time() + dt);
      grid_.set_clamp_velocity((d1 - d0) / dt);
      restrain_block();
      sys_.step();
      ++local_step_;
      const double d = prescribed_displacement(sys_.time());
      if (d >= next_record_ - 1e-12) {
        record();
        next_record_ += s_.record_interval;
      }
      if (snapshot && snapshot_interval > 0 && d >= next_snapshot_ - 1e-12) {
        snapshot(d);
        next_snapshot_ += snapshot_interval;
      }
      if (report && local_step_ % 200 == 0) report({"pull", std::min(1.0, d / s_.pull_distance)});
      if (d >= s_.pull_distance - 1e-12) {
        if (rows_.empty() || rows_.back().time != sys_.time()) record();
        stage_ = 2;
        if (report) report({"pull", 1.0});
        if (hook) hook(extras());
        break;
      }
    }
    if (stop && stop()) {
      if (hook) hook(extras());
      return false;
    }
    if (hook && checkpoint_interval > 0 && local_step_ % checkpoint_interval == 0) hook(extras());
  }
  return true;
}

}  // namespace bg::coupling
