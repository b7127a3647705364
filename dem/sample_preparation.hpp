// Preparation of a ballast sample by the procedure of Chen, McDowell & Thom (2013),
// sec. 3.3, for a box with walls and one or more layers:
//   per layer: generate non-overlapping spheres in a fill region at a reduced radius,
//   expand them to full size (cycling without gravity), replace each sphere by an
//   equal-volume clump with a random (uniform) orientation, settle under gravity ramped
//   from g_start to g_end, delete the clumps whose centre lies above the layer's trim
//   height, compact by cyclic loading of a servo-controlled horizontal plate, and
//   cycle to equilibrium (mean unbalanced-force ratio below a tolerance). Optionally
//   all this runs with preparation contact models (e.g. lower friction) and a last
//   phase restores the final models and cycles to equilibrium again.
// The run is a sequence of phases; each phase's progress is a function of its local
// step count and the system state, both checkpointed, so a run resumes exactly.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "checkpoint.hpp"
#include "grading.hpp"
#include "measurement_sphere.hpp"
#include "system.hpp"

namespace bg::dem {

struct LayerSpec {
  int count = 0;              ///< spheres (= clumps) generated for this layer
  double fill_bottom = 0.0;   ///< fill region bottom above the current bed top [m]
  double fill_height = 0.0;   ///< fill region height [m]
  double trim_height = 0.0;   ///< delete clumps whose centre is above this z [m]
  int compaction_cycles = 0;  ///< load/unload cycles of the plate after trimming
  bool compact_before_trim = false;  ///< also compact once before trimming
};

/// Contact-model indices (in the System) for particle-particle and particle-wall.
struct ModelChoice {
  int particle = 0, wall = 0;
};

struct PreparationParameters {
  /// Models used while preparing (e.g. with a lower friction to reach the laboratory
  /// density) and for the finished sample; when they differ, a last phase switches to
  /// the final models and cycles to equilibrium.
  ModelChoice preparation_models, final_models;
  Vec3 box_lo = Vec3::Zero();
  Vec3 box_hi = Vec3(0.4, 0.6, 0.4);  ///< the sample box [m]
  double wall_height = 1.2;   ///< side walls reach this z while filling [m]
  double equivalent_radius = 0.02;  ///< radius of the sphere each clump replaces [m]
  ClumpTemplate clump;        ///< clump shape (body frame), same volume as the sphere
  /// More shapes (body frame, each the volume of the equivalent sphere, e.g.
  /// angular_clump.hpp's): each clump is `clump` or one of these, equally likely.
  std::vector<ClumpTemplate> more_clumps;
  /// Sizes from a grading (grading.hpp): each sphere's diameter drawn from it by number,
  /// its clump scaled to it (sizes binned at 1 %, one template per shape and bin);
  /// `equivalent_radius` is then the nominal size (e.g. d50 / 2) that sets the bed's
  /// columns. Empty: every particle of `equivalent_radius`.
  Grading grading;
  double density = 2600.0;    ///< particle density [kg/m^3]
  double generation_radius_factor = 0.6;  ///< spheres generated at this fraction of size
  int expansion_stages = 10;
  long steps_per_expansion_stage = 200;
  double gravity_start = 98.1, gravity_end = 9.81;  ///< [m/s^2]
  double gravity_ramp_time = 0.2;    ///< [s]
  double settle_max_time = 1.0;      ///< [s]
  double equilibrium_ratio = 1e-2;   ///< mean unbalanced-force ratio to stop [-]
  double compaction_stress = 20e3;   ///< plate stress during loading [Pa]
  double compaction_load_time = 0.05;    ///< [s]
  double compaction_unload_time = 0.05;  ///< [s]
  double plate_max_speed = 0.5;      ///< servo speed cap [m/s]
  std::vector<LayerSpec> layers;
  unsigned long long seed = 12345;
  /// Nothing new is placed below this z: fill regions start above it and a clump that
  /// replaces a sphere is lifted until its lowest point clears it (e.g. the top of a
  /// geogrid laid on the bed, which a clump longer than its sphere would overlap) [m].
  double floor_height = -1e300;
  /// Add the last phase that switches to the final models (see final_models); a run
  /// that prepares only the lower half, to be continued, leaves it out.
  bool switch_to_final_models = true;
};

/// Progress information passed to the reporter.
struct PhaseProgress {
  std::string phase;
  int index = 0, count = 0;
  double fraction = 0.0;   ///< of this phase, 0..1 (an estimate for open-ended phases)
  double unbalanced_ratio = 0.0;
};

class SamplePreparation {
 public:
  using Reporter = std::function<void(const PhaseProgress&)>;
  /// Called every `checkpoint_interval` steps and at each phase end with the extras
  /// that must go into the checkpoint.
  using CheckpointHook = std::function<void(const CheckpointExtras&)>;

  SamplePreparation(System& sys, PreparationParameters p);
  /// Sets up the box walls and the template; the models must already be in `sys`.
  void initialise();
  /// Continues on a system that already holds the box walls and clumps of this
  /// template (e.g. the lower half, with a geogrid laid on it): adds layers on top.
  void initialise_on_existing();
  /// Restores the phase position from a checkpoint's extras.
  void resume(const CheckpointExtras& e);
  /// Runs the remaining phases. If `stop` returns true after a step, the state is
  /// checkpointed through `hook` and run() returns false (resume later); true when done.
  bool run(const Reporter& report, const CheckpointHook& hook, long checkpoint_interval,
           const std::function<bool()>& stop = {});

  /// Names of all phases, in order.
  std::vector<std::string> phase_names() const;
  /// Height of the bed: the mean of the highest sphere tops in a grid of columns.
  double bed_height() const;
  /// Time-series rows appended during run() (time, phase index, values).
  struct Row { double time; int phase; double kinetic, ratio, bed, plate_stress; long contacts; };
  const std::vector<Row>& history() const { return history_; }

 private:
  struct Phase {
    std::string name;
    std::function<void()> begin;
    std::function<bool(long)> advance;  ///< one step; true when the phase is done
    std::function<double(long)> fraction;
  };
  void build_phases();
  int plate_wall();
  void record();

  System& sys_;
  PreparationParameters p_;
  std::vector<Phase> phases_;
  int phase_ = 0;
  long local_step_ = 0;
  double phase_t0_ = 0.0;
  int template_id_ = -1;
  std::vector<int> shape_templates_;  ///< clump, then more_clumps, at equivalent_radius
  std::vector<std::pair<long long, int>> scaled_;  ///< (shape * 1e6 + size bin, template)
  /// The shapes' templates at the equivalent radius (clump, then more_clumps).
  void register_shapes();
  /// The template of shape k at sphere radius r and its scale from the shape's size
  /// (graded or several shapes).
  std::pair<int, double> shape_template(int k, double r);
  bool uniform() const { return p_.more_clumps.empty() && p_.grading.empty(); }
  std::vector<Row> history_;
};

}  // namespace bg::dem
