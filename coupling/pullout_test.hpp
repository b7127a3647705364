// The pull-out test itself (Chen, McDowell & Thom 2013, sec. 3.3), after the sample and
// the grid are in place and the surcharge block is on: the grid is released (see
// PulloutGrid::hold) and the sample settles under the block, then the clamp is pulled along +y at the pull rate, the rate ramped linearly
// from zero over `ramp_time`, to `pull_distance`. Every `record_interval` of clamp
// displacement a row is recorded: pull-out force, porosity in the measurement sphere,
// axial strains between A..E, kinetic energy, unbalanced-force ratio, block height,
// broken grid elements, grid contacts.
// Quasi-static check: the inertial number I = gamma_dot d sqrt(rho / p) (GDR MiDi 2004)
// with the shear rate taken as the pull rate over one particle size next to the grid,
// gamma_dot = v / d (an upper bound: the sheared zone is thicker), so I = v sqrt(rho / p);
// p is the vertical stress at the grid plane (weight above it, block included, over the
// box area). The same grid-model-independent driver runs the FE and the bonded grid.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "dem/checkpoint.hpp"
#include "dem/measurement_sphere.hpp"
#include "dem/system.hpp"
#include "pullout_grid.hpp"

namespace bg::coupling {

struct PulloutSettings {
  double pull_rate = 0.005;        ///< [m/s]
  double ramp_time = 0.2;          ///< linear ramp of the rate from zero [s]
  double pull_distance = 0.06;     ///< [m]
  double record_interval = 2e-4;   ///< clamp displacement between recorded rows [m]
  double settle_max_time = 0.5;    ///< longest settling under the block [s]
  double equilibrium_ratio = 1e-2; ///< settling ends below this mean unbalanced-force ratio [-]
  dem::MeasurementSphere measurement;
  /// More measurement spheres, recorded beside the first (PFC lets one place several:
  /// where in the box the ballast contracts and dilates) [m]
  std::vector<dem::MeasurementSphere> more_measurements;
  double particle_size = 0.04;     ///< d in the inertial number [m]
  double box_area = 0.24;          ///< for the vertical stress at the grid [m^2]
  int block_body_id = -1;          ///< body id of the surcharge block (-1: none)
  /// The block held by a stiff load train from the start of the pull instead of
  /// resting as a dead weight: an upward force k (z0 - z) on it (z0 its height when the
  /// pull starts), at most its weight, so the vertical load on the ballast is
  /// W - k (z0 - z) >= 0 (it falls as the ballast contracts, grows as it dilates).
  /// 0: dead weight (the paper) [N/m]
  double block_restraint = 0.0;
};

struct PulloutRow {
  double time = 0, displacement = 0, force = 0, porosity = 0;
  std::array<double, 4> strain{};
  double kinetic = 0, unbalanced = 0, block_z = 0;
  int broken = 0, grid_contacts = 0;
  double contact_force_y = 0;  ///< particles on the grid along y [N] (-force when quasi-static)
  double wall_force_y = 0;     ///< walls on the grid along y [N]
  double front_wall_shear = 0;   ///< particles on the front wall (the slot walls) along z [N]
  double front_wall_normal = 0;  ///< particles on the front wall along +y (pushing it out) [N]
  /// rib ends turned against their junctions in plane: largest, root mean square [rad]
  /// (PulloutGrid::junction_rotation; NaN for the bonded grid and in rows of a checkpoint
  /// written before they were recorded)
  double junction_rotation_max = NAN, junction_rotation_rms = NAN;
  /// porosity in each of PulloutSettings::more_measurements (NaN in rows of a checkpoint
  /// written with fewer) [-]
  std::vector<double> more_porosity;
};

class PulloutTest {
 public:
  PulloutTest(dem::System& sys, PulloutGrid& grid, const PulloutSettings& s);
  /// Restores the position in the test from a checkpoint's extras ("pull_*").
  void resume(const dem::CheckpointExtras& e);

  struct Progress {
    std::string phase;
    double fraction = 0.0;
  };
  /// Runs the rest of the test (settling, then the pull). `hook` gets the extras to put
  /// in a checkpoint (every `checkpoint_interval` steps and at the end of the settling);
  /// `snapshot` is called with the displacement at each multiple of
  /// `snapshot_interval`; if `stop` returns true the state is checkpointed and run()
  /// returns false. Throws std::runtime_error on an instability (non-finite force or
  /// position, or a particle overlap beyond half its radius) with the step and cause.
  bool run(const std::function<void(const Progress&)>& report,
           const std::function<void(const dem::CheckpointExtras&)>& hook, long checkpoint_interval,
           const std::function<bool()>& stop = {},
           const std::function<void(double)>& snapshot = {}, double snapshot_interval = 0.01);

  const std::vector<PulloutRow>& rows() const { return rows_; }
  /// Vertical stress at the grid plane [Pa] and the inertial number at the pull rate.
  double vertical_stress() const;
  double inertial_number() const { return inertial_number_at(s_.pull_rate); }
  double inertial_number_at(double rate) const;
  /// Prescribed clamp displacement at time t [m].
  double prescribed_displacement(double t) const;
  bool finished() const { return stage_ >= 2; }
  /// Largest fibre strain in the grid when the pull started [-].
  double start_fibre_strain() const { return start_fibre_strain_; }

 private:
  void record();
  dem::CheckpointExtras extras() const;
  void check_state() const;
  dem::System& sys_;
  PulloutGrid& grid_;
  PulloutSettings s_;
  int stage_ = 0;  // 0 settle, 1 pull, 2 done
  double stage_t0_ = 0.0;
  long local_step_ = 0;
  bool started_ = false;
  double next_record_ = 0.0, next_snapshot_ = 0.0, start_fibre_strain_ = 0.0;
  double block_z0_ = 0.0;  // the block's height when the pull started
  void restrain_block();
  std::vector<PulloutRow> rows_;
};

}  // namespace bg::coupling
