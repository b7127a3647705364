// coupled_pullout: the geogrid pull-out test of Chen, McDowell & Thom (2013), sec. 3.3,
// with the FE geogrid coupled to the DEM ballast.
//   coupled_pullout [--resume] [--stop-after N] params.prm
//   coupled_pullout --print-default-prm
// Stages (each checkpointed; --resume continues a killed run from checkpoint.h5):
//   1. the lower half of the sample (prepare_sample's procedure, layer 1) -> lower_half.h5
//   2. the grid laid on it (at the lowest height that touches no particle), the front
//      wall opened at the grid into a frictionless slot, the upper half prepared on top
//      (layer 2) with the grid coupled -> sample.h5 (ballast and grid)
//   3. the surcharge block placed and settled, the clamp pulled -> results.
// A later run starts from lower_half.h5 (another product, the same ballast) or sample.h5
// (another surcharge) through the Sample section.
// Outputs: pullout.csv (+ pullout.png, porosity.png, strains.png), snapshots/*.vtu with
// pullout.pvd, grid.pvd, contacts.pvd, contact_network.csv/.png (side view, line width
// by force, like the paper's Fig. 14), grid_deformation.csv/.png (plan and side view,
// Fig. 17), summary.json.

#include <deal.II/base/multithread_info.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "apps/common/plot.hpp"
#include "apps/common/preparation_history.hpp"
#include "apps/common/busy_machine.hpp"
#include "apps/common/progress.hpp"
#include "apps/common/prm_input.hpp"
#include "dem/atomic_file.hpp"
#include "coupling/fe_grid_shape.hpp"
#include "dem/checkpoint.hpp"
#include "dem/vtk_output.hpp"
#include "pullout_parameters.hpp"

using namespace bg;
using dem::Vec3;

namespace {

constexpr int kBallastLaw = 0;        // ballast - ballast (add_preparation_models' final particle law)
constexpr int kBoxWallLaw = 1;        // ballast - box wall (its final wall law)
constexpr int kFrictionlessWall = 4;  // model index of the slot walls (front wall friction, default 0)
constexpr int kBallastGrid = 5;       // ballast - bonded grid ball
constexpr int kGridGrid = 6;          // bonded grid ball - grid ball
constexpr int kGridWall = 7;          // bonded grid ball - wall (frictionless)
const coupling::BondedPulloutGrid::Laws kBondedLaws{kBallastGrid, kGridGrid, kGridWall};

constexpr double kDegreesPerRadian = 180.0 / 3.14159265358979323846;  // [deg/rad]

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

struct Run {
  const apps::PulloutConfig& cfg;
  std::string out;
  dem::System sys;
  std::unique_ptr<coupling::PulloutGrid> grid;
  int stage = 0;  // 0 lower half, 1 grid + upper half, 2 pull-out, 3 done
  dem::CheckpointExtras state;  // stage-independent extras (stage, timings, snapshots)
  std::vector<double> snapshot_disp;
  apps::ProgressBar bar;

  Run(const apps::PulloutConfig& c, std::string o) : cfg(c), out(std::move(o)), sys(c.preparation.solver) {
    apps::add_preparation_models(sys, cfg.preparation);
    dem::LinearContactParameters smooth = cfg.preparation.wall_contact;
    smooth.friction = cfg.front_wall_friction;  // 0: the paper's frictionless walls at the slot
    sys.add_contact_model(std::make_unique<dem::LinearContact>(smooth));  // kFrictionlessWall
    // both grid models' runs register the bonded grid's laws: their samples and
    // lower halves load in either
    sys.add_contact_model(std::make_unique<dem::LinearContact>(cfg.bonded_ballast_contact));  // kBallastGrid
    sys.add_contact_model(std::make_unique<dem::LinearContact>(cfg.bonded_grid_contact));     // kGridGrid
    dem::LinearContactParameters wall = cfg.bonded_ballast_contact;
    wall.friction = 0.0;
    sys.add_contact_model(std::make_unique<dem::LinearContact>(wall));  // kGridWall
  }
  bool bonded() const { return cfg.grid_model == "bonded"; }

  dem::LinearContactParameters grid_law() const {
    dem::LinearContactParameters p = cfg.preparation.particle_contact;
    p.friction = cfg.grid_friction;
    if (cfg.grid_contact_stiffness > 0) p.kn = p.ks = cfg.grid_contact_stiffness;
    return p;
  }
  void make_grid(double z) {
    if (bonded()) {
      grid = std::make_unique<coupling::BondedPulloutGrid>(sys, cfg.product, cfg.box, cfg.bonded_grid, z, kBondedLaws);
      check_bonded_time_step();
    } else {
      grid = std::make_unique<coupling::FePulloutGrid>(sys, cfg.product, cfg.box, cfg.fe_grid, z, grid_law());
    }
  }
  /// The grid of a loaded sample or checkpoint.
  void restore_grid(const dem::CheckpointExtras& e) {
    if (bonded()) {
      grid = std::make_unique<coupling::BondedPulloutGrid>(sys, cfg.bonded_grid, kBondedLaws, e);
      check_bonded_time_step();
    } else {
      make_grid(e.values.at("grid_height"));
      grid->load(e);
    }
  }
  /// A bonded grid in the place and shape of the FE grid a sample was prepared with
  /// (Sample/sample grid = conform; coupling/fe_grid_shape.hpp).
  void conform_grid_to_fe(const dem::CheckpointExtras& e) {
    const double z = e.values.at("grid_height");
    std::unique_ptr<coupling::FeGridShape> shape;
    {
      coupling::FePulloutGrid fe(sys, cfg.product, cfg.box, cfg.fe_grid, z, grid_law());
      try {
        fe.load(e);
      } catch (const std::exception& ex) {
        throw apps::InputError("parameter 'Sample/sample file' = '" + cfg.sample_file.string() +
                               "': its FE grid does not load with this file's Grid entries (elements per rib "
                               "as the sample run's?): " + ex.what());
      }
      shape = std::make_unique<coupling::FeGridShape>(fe.description(), fe.beam_model(), fe.labels().junction_nodes,
                                                      cfg.product.junction_size);
    }  // the FE grid leaves the System here
    auto bonded = std::make_unique<coupling::BondedPulloutGrid>(sys, cfg.product, cfg.box, cfg.bonded_grid, z, kBondedLaws);
    bonded->conform([&](const Vec3& X) { return shape->map(X); }, [&](const Vec3& X) { return shape->rotation(X); });
    // Where its balls stand out of the FE sections (the FE-sections grid's transverse
    // balls are as thick as its longitudinal ones, 1.6-2 mm, the FE's transverse ribs
    // 1.3-1.5 mm), they cut into the ballast that rested on the FE ribs: the grid is
    // held while the ballast is pushed off (as the grid was held while the sample was
    // made), until the deepest overlap stops shrinking (the stones above hold a stone
    // on a ball down: a few hundredths of a radius remain, the weight it carries), at
    // most 0.1 s. A ball whose centre lies inside a stone (Table 2's two-layer grid,
    // twice as thick as the FE ribs) is not the FE grid's shape with another model, and
    // is refused. (The FE-sections grid cuts up to 0.3 of a radius into the paper-size
    // sample C and 0.66 into the CI's reduced box, at a junction block's corner ball.)
    coupling::BondedPulloutGrid::Overlap o = bonded->deepest_ballast_overlap();
    const double first = o.radius > 0 ? o.depth / o.radius : 0.0;
    if (first > 1.0)
      throw apps::InputError("parameter 'Sample/sample grid' = 'conform': the bonded grid in the shape of the sample's "
                             "FE grid cuts " + json_number(o.depth) + " m into the ballast, " + json_number(first) +
                             " of its ball's radius (the ball at " + json_number(o.where.x()) + ", " +
                             json_number(o.where.y()) + ", " + json_number(o.where.z()) +
                             " m): its ribs are thicker than the FE grid's; allowed: at most a radius (a "
                             "bonded grid with the FE sections, such as apps/coupled_pullout/"
                             "bonded_grid_SSLA30_as_fe_sections.prm)");
    bonded->hold(true);
    long steps = 0;
    const long most = std::max(1L, std::lround(0.1 / sys.settings().dt));
    for (double before = 2 * o.depth; o.depth > 0.01 * o.radius && o.depth < 0.98 * before && steps < most;
         steps += 500) {
      before = o.depth;
      sys.run(500);
      o = bonded->deepest_ballast_overlap();
    }
    bonded->hold(false);
    std::fprintf(stderr,
                 "the bonded grid in the FE grid's shape: deepest overlap with the ballast %.3g of a ball's radius, "
                 "%.3g after %ld steps with the grid held\n",
                 first, o.radius > 0 ? o.depth / o.radius : 0.0, steps);
    grid = std::move(bonded);
    check_bonded_time_step();
  }
  /// The grid balls are DEM bodies: their (scaled) masses bound the DEM step.
  void check_bonded_time_step() const {
    const double dtc = sys.critical_time_step(), dt = sys.settings().dt;
    if (dt <= dtc || sys.settings().allow_dt_above_critical) return;
    const double need = cfg.bonded_grid.density_scale * (dt / dtc) * (dt / dtc);
    throw apps::InputError("parameter 'Bonded grid/density scale' = " + json_number(cfg.bonded_grid.density_scale) +
                           " is not allowed with 'time step' = " + json_number(dt) +
                           " s: the grid balls' critical step is " + json_number(dtc) +
                           " s; allowed: a density scale of at least " + json_number(std::ceil(need)) +
                           " or a time step of at most " + json_number(dtc) + " s");
  }
  std::vector<coupling::FlatRib> footprint() const {
    if (bonded()) return coupling::BondedPulloutGrid::footprint(cfg.product, cfg.box, cfg.bonded_grid);
    fem::SpecimenLabels lab;
    return coupling::FePulloutGrid::footprint(coupling::FePulloutGrid::lay(cfg.product, cfg.box, cfg.fe_grid, 0.0, lab));
  }
  void save(const std::string& path, dem::CheckpointExtras e) {
    e.values["stage"] = stage;
    for (const auto& [k, v] : state.values) e.values[k] = v;
    e.strings["product"] = cfg.product.name;
    e.strings["grid_model_config"] = cfg.grid_model;
    e.arrays["snapshot_displacements"] = snapshot_disp;
    if (grid) grid->save(e);
    dem::Checkpoint::save(sys, path, e);
  }
  void checkpoint(const dem::CheckpointExtras& e) { save(out + "/checkpoint.h5", e); }
};

/// A bonded grid's bond sets as summary.json entries (the ones it was pulled with); "" for the FE grid.
std::string bond_set_json(const coupling::PulloutGrid* grid) {
  const auto* bonded = dynamic_cast<const coupling::BondedPulloutGrid*>(grid);
  if (!bonded) return "";
  const auto set = bonded->bond_set();
  std::string s = "  \"bond_set\": {";
  for (int k = 0; k < 4; ++k)
    s += std::string(k ? ", " : "") + "\"" + coupling::kBondSets[k] + "\": {\"kn_Pa_m\": " + json_number(set[k].kn) +
         ", \"ks_Pa_m\": " + json_number(set[k].ks) + ", \"sigma_c_Pa\": " + json_number(set[k].tensile_strength) +
         ", \"tau_c_Pa\": " + json_number(set[k].shear_strength) + ", \"radius_m\": " + json_number(set[k].radius) + "}";
  return s + "},\n";
}

void check_grid_matches(const dem::CheckpointExtras& e, const apps::PulloutConfig& cfg, const std::string& what) {
  auto get = [&](const char* k) {
    auto it = e.strings.find(k);
    return it == e.strings.end() ? std::string("?") : it->second;
  };
  if (get("product") != cfg.product.name || get("grid_model_config") != cfg.grid_model)
    throw apps::InputError(what + " holds a " + get("grid_model_config") + " grid of product " + get("product") +
                           ", but this run has a " + cfg.grid_model + " grid of " + cfg.product.name);
}

/// Loads a state; a sample from another run (`own_settings` false) keeps this run's
/// solver settings (time step, skin, damping), a checkpoint of this run its own.
dem::CheckpointExtras load_state(dem::System& sys, const std::string& path, const std::string& what,
                                 bool own_settings = false) {
  dem::CheckpointExtras e;
  const dem::SystemSettings mine = sys.settings();
  try {
    dem::Checkpoint::load(sys, path, &e);
  } catch (const std::exception& ex) {
    throw apps::InputError(what + " '" + path + "' cannot be read: " + ex.what());
  }
  if (!own_settings) {
    sys.settings() = mine;
    sys.invalidate_neighbor_list();
  }
  return e;
}

int run(const std::string& prm_file, bool resume, long stop_after) {
  const apps::PulloutConfig cfg = apps::read_pullout_config(prm_file);
  apps::check_preparation_time_step(cfg.preparation);
  const std::string out = cfg.preparation.output_directory;
  const std::string ckpt = out + "/checkpoint.h5";
  Run r(cfg, out);
  dem::System& sys = r.sys;
  const long ckpt_every = cfg.preparation.checkpoint_interval;
  const auto t_start = std::chrono::steady_clock::now();
  long steps_before = 0;
  dem::CheckpointExtras e;  // what the current stage resumes from
  bool resuming_stage = false;
  if (resume) {
    if (!std::filesystem::exists(ckpt)) throw apps::InputError("--resume: checkpoint file '" + ckpt + "' not found");
    e = load_state(sys, ckpt, "checkpoint", true);
    check_grid_matches(e, cfg, "checkpoint '" + ckpt + "'");
    r.stage = static_cast<int>(e.values.at("stage"));
    for (const char* k : {"wall_s", "block_id"})
      if (e.values.count(k)) r.state.values[k] = e.values[k];
    r.snapshot_disp = e.arrays["snapshot_displacements"];
    if (e.values.count("grid_height")) r.restore_grid(e);
    resuming_stage = true;
    std::cerr << "resumed from " << ckpt << " at t = " << sys.time() << " s (stage " << r.stage + 1 << ")\n";
  } else if (!cfg.sample_file.empty()) {
    e = load_state(sys, cfg.sample_file.string(), "parameter 'Sample/sample file' =");
    if (e.strings["content"] != "pull-out sample with grid")
      throw apps::InputError("parameter 'Sample/sample file' = '" + cfg.sample_file.string() +
                             "' is not a sample.h5 of coupled_pullout");
    if (cfg.conform_sample_grid) {
      if (e.strings["grid_model_config"] != "fem" || e.strings["product"] != cfg.product.name)
        throw apps::InputError("parameter 'Sample/sample grid' = 'conform': the sample file '" +
                               cfg.sample_file.string() + "' holds a " + e.strings["grid_model_config"] +
                               " grid of product " + e.strings["product"] + "; allowed: a sample prepared with the "
                               "FE grid of this run's product, " + cfg.product.name);
      r.conform_grid_to_fe(e);
      std::fprintf(stderr, "the sample's FE grid replaced by the bonded grid in its shape (%s)\n",
                   r.grid->summary_line().c_str());
    } else {
      check_grid_matches(e, cfg, "parameter 'Sample/sample file' = '" + cfg.sample_file.string() + "'");
      r.restore_grid(e);
    }
    if (auto* bonded = dynamic_cast<coupling::BondedPulloutGrid*>(r.grid.get())) {
      // the sample's grid takes this file's bond set, as a loaded FE grid takes its material
      const std::string changed = bonded->apply_bond_set(cfg.bonded_grid.options);
      if (!changed.empty()) std::fprintf(stderr, "the sample's bonded grid takes this file's bond set:\n%s", changed.c_str());
      r.check_bonded_time_step();  // stiffer bonds shorten the grid's critical step
    }
    r.stage = 2;
  } else if (!cfg.lower_half_file.empty()) {
    e = load_state(sys, cfg.lower_half_file.string(), "parameter 'Sample/lower half file' =");
    if (e.strings["content"] != "pull-out sample, lower half")
      throw apps::InputError("parameter 'Sample/lower half file' = '" + cfg.lower_half_file.string() +
                             "' is not a lower_half.h5 of coupled_pullout");
    r.stage = 1;
  }
  // made once the input has passed: a refused sample or grid leaves no output folder
  std::filesystem::create_directories(out + "/snapshots");
  steps_before = sys.step_count();
  auto stop = [&] { return stop_after > 0 && sys.step_count() - steps_before >= stop_after; };
  auto stopped = [&] {
    r.bar.finish();
    std::printf("stopped after %ld steps at t = %.6f s; continue with --resume (checkpoint %s)\n",
                sys.step_count() - steps_before, sys.time(), ckpt.c_str());
    return 0;
  };
  double wall_before = r.state.values.count("wall_s") ? r.state.values["wall_s"] : 0.0;
  auto wall_now = [&] {
    return wall_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  };
  auto prep_report = [&](const std::string& stage_name) {
    return [&, stage_name](const dem::PhaseProgress& p) {
      char extra[128];
      if (p.unbalanced_ratio > 0)
        std::snprintf(extra, sizeof extra, "t=%.3f s N=%zu ratio=%.2g", sys.time(), sys.n_bodies(), p.unbalanced_ratio);
      else
        std::snprintf(extra, sizeof extra, "t=%.3f s N=%zu", sys.time(), sys.n_bodies());
      r.bar.update(stage_name + " [" + std::to_string(p.index + 1) + "/" + std::to_string(p.count) + "] " + p.phase,
                   p.fraction, extra);
    };
  };

  // the input read and checked: the time stepping starts
  if (const std::string w = apps::busy_machine_warning(cfg.preparation.solver.threads); !w.empty())
    std::cerr << w << "\n";
  // ---- 1. lower half ------------------------------------------------------------------
  if (r.stage == 0) {
    dem::PreparationParameters p = apps::with_preparation_models(cfg.preparation.prep);
    p.layers = {cfg.preparation.prep.layers.front()};
    p.switch_to_final_models = false;
    dem::SamplePreparation prep(sys, p);
    if (resuming_stage) prep.resume(e);
    else prep.initialise();
    const bool done = prep.run(prep_report("lower half"),
                               [&](const dem::CheckpointExtras& x) {
                                 r.state.values["wall_s"] = wall_now();
                                 r.checkpoint(x);
                               },
                               ckpt_every, stop);
    if (!done) return stopped();
    apps::write_preparation_history(prep, out + "/preparation_lower.csv",
                                    cfg.plots ? out + "/preparation_lower.png" : "", "Lower half");
    r.stage = 1;
    dem::CheckpointExtras lower;
    lower.strings["content"] = "pull-out sample, lower half";
    r.state.values["wall_s"] = wall_now();
    r.save(out + "/lower_half.h5", lower);
    r.checkpoint({});
    resuming_stage = false;
  }

  // ---- 2. grid laid, upper half -----------------------------------------------------
  if (r.stage == 1) {
    if (!r.grid) {
      const double z = coupling::installation_height(sys, r.footprint(), cfg.installation_clearance, cfg.box.lo.z());
      r.make_grid(z);
      try {
        coupling::open_slot(sys, cfg.box, z, kFrictionlessWall);
      } catch (const std::invalid_argument& ex) {
        throw apps::InputError(std::string("the grid laid at z = ") + std::to_string(z) + " m: " + ex.what() +
                               " (parameter 'slot height' or the lower layer's 'trim height')");
      }
      r.grid->hold(true);  // until the upper half's compaction (PulloutGrid::hold)
      std::fprintf(stderr, "%s grid %s laid at z = %.4f m (%s)\n", cfg.grid_model.c_str(), cfg.product.name.c_str(), z,
                   r.grid->summary_line().c_str());
    }
    r.grid->set_settling(true);  // the upper half's phases are equilibrium phases
    const double half_depth = r.grid->half_thickness();
    dem::PreparationParameters p = apps::with_preparation_models(cfg.preparation.prep);
    p.layers = {cfg.preparation.prep.layers.back()};
    p.seed += 1;  // not the lower half's random sequence again
    p.floor_height = r.grid->height() + half_depth + cfg.installation_clearance;
    dem::SamplePreparation prep(sys, p);
    if (resuming_stage && e.values.count("prep_phase")) prep.resume(e);
    else prep.initialise_on_existing();
    const auto phase_names = prep.phase_names();
    const bool done = prep.run(prep_report("upper half"),
                               [&](const dem::CheckpointExtras& x) {
                                 // the grid is held while the upper half is generated and
                                 // settled at 10 g, released for its compaction
                                 const int next = static_cast<int>(x.values.at("prep_phase"));
                                 if (x.values.at("prep_local_step") == 0 && next < static_cast<int>(phase_names.size()) &&
                                     phase_names[next].find("compact") != std::string::npos && r.grid->held())
                                   r.grid->hold(false);
                                 r.state.values["wall_s"] = wall_now();
                                 r.checkpoint(x);
                               },
                               ckpt_every, stop);
    if (!done) return stopped();
    apps::write_preparation_history(prep, out + "/preparation_upper.csv",
                                    cfg.plots ? out + "/preparation_upper.png" : "", "Upper half, grid laid");
    r.stage = 2;
    dem::CheckpointExtras sample;
    sample.strings["content"] = "pull-out sample with grid";
    r.state.values["wall_s"] = wall_now();
    r.save(out + "/sample.h5", sample);
    dem::write_particles_vtu(sys, out + "/sample_particles.vtu");
    r.grid->write_vtu(out + "/sample_grid.vtu");
    r.checkpoint({});
    resuming_stage = false;
  }

  // ---- 3. surcharge and pull ------------------------------------------------------------
  // The walls around the slot take the front wall's law (frictionless unless `front wall
  // friction`): the upper half's preparation sets every wall to the box walls' law, and
  // samples saved before session 10 carry that (their front wall was as rough as the box)
  for (auto& w : r.sys.walls())
    if (coupling::is_slot_wall(w)) w.model = kFrictionlessWall;
  // The ballast's damping for the test (Pull-out/local damping, contact damping ratio),
  // from the block's placement on; set from the parameters on every start of this stage,
  // a resumed one too (the checkpoint holds the state, the laws come from the .prm)
  if (cfg.pull_local_damping >= 0) sys.settings().local_damping = cfg.pull_local_damping;
  if (cfg.pull_contact_damping >= 0)
    for (int m : {kBallastLaw, kBoxWallLaw, kFrictionlessWall}) {
      dem::LinearContactParameters p = dynamic_cast<const dem::LinearContact&>(sys.contact_model(m)).parameters();
      p.damping_normal = p.damping_shear = cfg.pull_contact_damping;
      sys.replace_contact_model(m, std::make_unique<dem::LinearContact>(p));
    }
  coupling::PulloutSettings ps = cfg.pull;
  if (r.stage == 2 && !r.state.values.count("block_id")) {
    int id = -1;
    if (cfg.block.force > 0) {
      try {
        const int b = coupling::add_surcharge_block(sys, cfg.block, cfg.box,
                                                    sys.gravity().magnitude(sys.time()));
        id = sys.body_id()[b];
      } catch (const std::invalid_argument& ex) {
        throw apps::InputError(std::string("parameter 'Pull-out/surcharge': ") + ex.what());
      }
    }
    r.state.values["block_id"] = id;
  }
  ps.block_body_id = r.state.values.count("block_id") ? static_cast<int>(r.state.values["block_id"]) : -1;
  coupling::PulloutTest test(sys, *r.grid, ps);
  if (r.stage == 2 && resuming_stage && e.values.count("pull_stage")) test.resume(e);
  dem::PvdCollection pvd_particles(out + "/pullout.pvd"), pvd_grid(out + "/grid.pvd"),
      pvd_contacts(out + "/contacts.pvd");
  auto snap_name = [](const char* kind, std::size_t k) {
    return std::string("snapshots/") + kind + "_" + std::to_string(k) + ".vtu";
  };
  for (std::size_t k = 0; k < r.snapshot_disp.size(); ++k) {
    pvd_particles.add(r.snapshot_disp[k] * 1e3, snap_name("particles", k));
    pvd_grid.add(r.snapshot_disp[k] * 1e3, snap_name("grid", k));
    pvd_contacts.add(r.snapshot_disp[k] * 1e3, snap_name("contacts", k));
  }
  if (r.stage == 2) {
    const bool done = test.run(
        [&](const coupling::PulloutTest::Progress& p) {
          char extra[128];
          const double F = test.rows().empty() ? 0.0 : test.rows().back().force;
          std::snprintf(extra, sizeof extra, "d=%.1f mm F=%.3f kN", 1e3 * test.prescribed_displacement(sys.time()),
                        1e-3 * F);
          r.bar.update("pull-out: " + p.phase, p.fraction, extra);
        },
        [&](const dem::CheckpointExtras& x) {
          r.state.values["wall_s"] = wall_now();
          r.checkpoint(x);
        },
        ckpt_every, stop,
        [&](double d) {
          const std::size_t k = r.snapshot_disp.size();
          dem::write_particles_vtu(sys, out + "/" + snap_name("particles", k));
          dem::write_contacts_vtu(sys, out + "/" + snap_name("contacts", k));
          r.grid->write_vtu(out + "/" + snap_name("grid", k));
          r.snapshot_disp.push_back(d);
          pvd_particles.add(d * 1e3, snap_name("particles", k));
          pvd_grid.add(d * 1e3, snap_name("grid", k));
          pvd_contacts.add(d * 1e3, snap_name("contacts", k));
        },
        cfg.snapshot_interval);
    if (!done) return stopped();
    r.stage = 3;
  }
  r.bar.finish();
  const double wall_seconds = wall_now();

  // ---- results ----------------------------------------------------------------------------
  const auto& rows = test.rows();
  {
    dem::AtomicOfstream csv(out + "/pullout.csv");
    csv << "time_s,displacement_mm,force_kN,porosity,strain_AB,strain_BC,strain_CD,strain_DE,"
           "kinetic_energy_J,unbalanced_ratio,block_z_m,broken_elements,grid_contacts,contact_force_y_kN,"
           "wall_force_y_kN,front_wall_shear_kN,front_wall_normal_kN,junction_rotation_max_deg,"
           "junction_rotation_rms_deg";
    const std::size_t more = cfg.pull.more_measurements.size();
    for (std::size_t m = 0; m < more; ++m) csv << ",porosity_" << m + 2;
    csv << '\n';
    for (const auto& w : rows) {
      csv << w.time << ',' << 1e3 * w.displacement << ',' << 1e-3 * w.force << ',' << w.porosity << ','
          << w.strain[0] << ',' << w.strain[1] << ',' << w.strain[2] << ',' << w.strain[3] << ',' << w.kinetic
          << ',' << w.unbalanced << ',' << w.block_z << ',' << w.broken << ',' << w.grid_contacts << ','
          << 1e-3 * w.contact_force_y << ',' << 1e-3 * w.wall_force_y << ',' << 1e-3 * w.front_wall_shear << ','
          << 1e-3 * w.front_wall_normal << ',' << w.junction_rotation_max * kDegreesPerRadian << ','
          << w.junction_rotation_rms * kDegreesPerRadian;
      for (std::size_t m = 0; m < more; ++m) csv << ',' << (m < w.more_porosity.size() ? w.more_porosity[m] : NAN);
      csv << '\n';
    }
    csv.commit();
  }
  double peak = -1e300, peak_d = 0.0, nmin = 1e300, nmax = -1e300, nmin_d = 0, nmax_d = 0;
  double jr_max = NAN, jr_max_d = NAN;  // the junctions' largest in-plane rotation (NaN: bonded)
  for (const auto& w : rows) {
    if (std::isfinite(w.junction_rotation_max) && !(w.junction_rotation_max <= jr_max)) {
      jr_max = w.junction_rotation_max;
      jr_max_d = w.displacement;
    }
    if (w.force > peak) { peak = w.force; peak_d = w.displacement; }
    if (w.porosity < nmin) { nmin = w.porosity; nmin_d = w.displacement; }
    if (w.porosity > nmax) { nmax = w.porosity; nmax_d = w.displacement; }
  }
  const std::string title = cfg.product.name + ", " + cfg.grid_model + " grid, surcharge " +
                            json_number(cfg.block.force * 1e-3) + " kN";
  const std::string csvp = out + "/pullout.csv";
  // the PNG figures, unless Output/plots = false (a scripted study)
  auto draw = [&](const std::string& body, const std::string& png, int width = 1000, int height = 700) {
    if (cfg.plots) apps::gnuplot_png(body, png, width, height);
  };
  draw("set datafile separator ','\nset title '" + title + "'\nset xlabel 'displacement [mm]'\n"
       "set ylabel 'pull-out force [kN]'\nset grid\nset key top left\n"
       "plot '" + csvp + "' every ::1 using 2:3 with lines lw 2 title 'simulation'",
       out + "/pullout.png");
  draw("set datafile separator ','\nset title '" + title + "'\nset xlabel 'displacement [mm]'\n"
       "set ylabel 'porosity in the measurement sphere [-]'\nset grid\n"
       "plot '" + csvp + "' every ::1 using 2:4 with lines lw 2 " + [&] {
         std::string more = cfg.pull.more_measurements.empty() ? "notitle" : "title 'sphere 1'";
         for (std::size_t m = 0; m < cfg.pull.more_measurements.size(); ++m)
           more += ", '' every ::1 using 2:" + std::to_string(20 + m) + " with lines lw 2 title 'sphere " +
                   std::to_string(m + 2) + "'";
         return more;
       }(),
       out + "/porosity.png");
  draw("set datafile separator ','\nset title '" + title + "'\nset xlabel 'displacement [mm]'\n"
       "set ylabel 'axial strain [%]'\nset grid\nset key top left\n"
       "plot '" + csvp + "' every ::1 using 2:($5*100) with lines lw 2 title 'A-B', "
       "'' every ::1 using 2:($6*100) with lines lw 2 title 'B-C', "
       "'' every ::1 using 2:($7*100) with lines lw 2 title 'C-D', "
       "'' every ::1 using 2:($8*100) with lines lw 2 title 'D-E'",
       out + "/strains.png");
  // contact network, side view (y-z), like the paper's Fig. 14
  double fmax = 0.0;
  {
    const auto contacts = sys.contacts();
    for (const auto& c : contacts) fmax = std::max(fmax, c.force.norm());
    dem::AtomicOfstream csv(out + "/contact_network.csv");
    csv << "y1_m,z1_m,y2_m,z2_m,x_mid_m,force_N\n";
    const auto& x = sys.sphere_position();
    for (const auto& c : contacts)
      csv << x[c.i].y() << ',' << x[c.i].z() << ',' << x[c.j].y() << ',' << x[c.j].z() << ','
          << 0.5 * (x[c.i].x() + x[c.j].x()) << ',' << c.force.norm() << '\n';
    csv.commit();
  }
  {
    const std::string f = json_number(fmax);
    std::string plot = "set datafile separator ','\nset title 'contact forces at the end of the pull (side view; width ~ force, max " +
                       json_number(fmax) + " N)'\nset xlabel 'y [m]'\nset ylabel 'z [m]'\nset size ratio -1\n"
                       "set arrow from " + json_number(cfg.box.lo.y()) + "," + json_number(r.grid->height()) + " to " +
                       json_number(cfg.box.hi.y()) + "," + json_number(r.grid->height()) +
                       " nohead lc rgb 'red' lw 2 front\nplot ";
    const char* cls[] = {"0.1", "0.25", "0.5", "1.01"};
    const char* lw[] = {"0.3", "1", "2.5", "4.5"};
    double lo = 0.0;
    for (int k = 0; k < 4; ++k) {
      const std::string a = json_number(lo), b = cls[k];
      plot += std::string(k ? ", " : "") + "'" + out + "/contact_network.csv' every ::1 using 1:2:(($6>" + a + "*" + f +
              " && $6<=" + b + "*" + f + ")?$3-$1:1/0):($4-$2) with vectors nohead lw " + lw[k] +
              " lc rgb 'black' notitle";
      lo = std::atof(cls[k]);
    }
    draw(plot, out + "/contact_network.png", 1200, 900);
  }
  // grid deformation, plan and side view, like the paper's Fig. 17
  {
    dem::AtomicOfstream csv(out + "/grid_deformation.csv");
    csv << "x1_m,y1_m,z1_m,x2_m,y2_m,z2_m\n";
    for (const auto& s : r.grid->segments())
      csv << s[0].x() << ',' << s[0].y() << ',' << s[0].z() << ',' << s[1].x() << ',' << s[1].y() << ','
          << s[1].z() << '\n';
    csv.commit();
    const std::string g = out + "/grid_deformation.csv";
    draw("set datafile separator ','\nset multiplot layout 2,1 title 'grid at the end of the pull: "
         + title + "'\nset xlabel 'y [m] (pull ->)'\nset ylabel 'x [m]'\nset size ratio -1\n"
         "plot '" + g + "' every ::1 using 2:1:($5-$2):($4-$1) with vectors nohead lw 1.5 notitle\n"
         "set size noratio\nset ylabel 'z [mm]'\n"
         "plot '" + g + "' every ::1 using 2:($3*1e3):($5-$2):(($6-$3)*1e3) with vectors nohead lw 1.5 notitle\n"
         "unset multiplot",
         out + "/grid_deformation.png", 1000, 1000);
  }
  const double I = test.inertial_number(), I_paper = test.inertial_number_at(0.005);
  {
    dem::AtomicOfstream js(out + "/summary.json");
    js << "{\n"
       << "  \"grid_model\": \"" << cfg.grid_model << "\",\n"
       << "  \"product\": \"" << cfg.product.name << "\",\n"
       << "  \"surcharge_kN\": " << json_number(cfg.block.force * 1e-3) << ",\n"
       << "  \"surcharge_restraint_kN_m\": " << json_number(ps.block_restraint * 1e-3) << ",\n"
       << "  \"front_wall_friction\": " << json_number(cfg.front_wall_friction) << ",\n"
       << "  \"ballast_grid_contact_stiffness_N_m\": "
       << json_number(r.bonded() ? cfg.bonded_ballast_contact.kn : r.grid_law().kn) << ",\n"
       << "  \"ballast_local_damping\": " << json_number(sys.settings().local_damping) << ",\n"
       << "  \"ballast_contact_damping_ratio\": "
       << json_number(dynamic_cast<const dem::LinearContact&>(sys.contact_model(kBallastLaw)).parameters().damping_normal)
       << ",\n"
       << "  \"peak_force_kN\": " << json_number(peak * 1e-3) << ",\n"
       << "  \"displacement_at_peak_mm\": " << json_number(peak_d * 1e3) << ",\n"
       << "  \"force_at_end_kN\": " << json_number(rows.empty() ? NAN : rows.back().force * 1e-3) << ",\n"
       << "  \"porosity_min\": " << json_number(nmin) << ",\n"
       << "  \"porosity_min_at_mm\": " << json_number(nmin_d * 1e3) << ",\n"
       << "  \"porosity_max\": " << json_number(nmax) << ",\n"
       << "  \"porosity_max_at_mm\": " << json_number(nmax_d * 1e3) << ",\n"
       << "  \"porosity_start\": " << json_number(rows.empty() ? NAN : rows.front().porosity) << ",\n"
       << "  \"more_measurement_spheres\": [" << [&] {
            // each: centre, radius, the porosity's least and largest and where
            std::string j;
            for (std::size_t m = 0; m < ps.more_measurements.size(); ++m) {
              double lo = 1e300, hi = -1e300, lo_d = NAN, hi_d = NAN;
              for (const auto& w : rows) {
                const double n = m < w.more_porosity.size() ? w.more_porosity[m] : NAN;
                if (n < lo) { lo = n; lo_d = w.displacement; }
                if (n > hi) { hi = n; hi_d = w.displacement; }
              }
              const auto& s = ps.more_measurements[m];
              j += std::string(m ? ", " : "") + "{\"centre_m\": [" + json_number(s.center.x()) + ", " +
                   json_number(s.center.y()) + ", " + json_number(s.center.z()) + "], \"radius_m\": " +
                   json_number(s.radius) + ", \"porosity_min\": " + json_number(lo < 1e300 ? lo : NAN) +
                   ", \"porosity_min_at_mm\": " + json_number(lo_d * 1e3) + ", \"porosity_max\": " +
                   json_number(hi > -1e300 ? hi : NAN) + ", \"porosity_max_at_mm\": " + json_number(hi_d * 1e3) + "}";
            }
            return j;
          }() << "],\n"
       << (r.bonded() ? "  \"max_bond_stress_ratio_at_pull_start\": " : "  \"max_fibre_strain_at_pull_start\": ")
       << json_number(test.start_fibre_strain()) << ",\n"
       << "  \"broken_elements\": " << (rows.empty() ? 0 : rows.back().broken) << ",\n"
       << "  \"junction_rotation_max_at_pull_start_deg\": "
       << json_number(rows.empty() ? NAN : rows.front().junction_rotation_max * kDegreesPerRadian) << ",\n"
       << "  \"junction_rotation_max_deg\": " << json_number(jr_max * kDegreesPerRadian) << ",\n"
       << "  \"junction_rotation_max_at_mm\": " << json_number(jr_max_d * 1e3) << ",\n"
       << "  \"junction_rotation_rms_at_end_deg\": "
       << json_number(rows.empty() ? NAN : rows.back().junction_rotation_rms * kDegreesPerRadian) << ",\n"
       << "  \"grid_mass_kg\": " << json_number(r.grid->mass()) << ",\n"
       << "  \"grid_height_m\": " << json_number(r.grid->height()) << ",\n"
       << "  \"clumps\": " << std::count(sys.body_group().begin(), sys.body_group().end(), 0) - (ps.block_body_id >= 0 ? 1 : 0)
       << ",\n"
       << "  \"vertical_stress_at_grid_Pa\": " << json_number(test.vertical_stress()) << ",\n"
       << "  \"pull_rate_m_s\": " << json_number(ps.pull_rate) << ",\n"
       << "  \"inertial_number\": " << json_number(I) << ",\n"
       << "  \"inertial_number_at_paper_rate\": " << json_number(I_paper) << ",\n"
       << "  \"time_step_s\": " << json_number(sys.settings().dt) << ",\n"
       << "  \"grid_substeps_per_step\": " << r.grid->substeps() << ",\n"
       << "  \"grid\": \"" << r.grid->summary_line() << "\",\n"
       << bond_set_json(r.grid.get())
       << "  \"simulated_time_s\": " << json_number(sys.time()) << ",\n"
       << "  \"steps\": " << sys.step_count() << ",\n"
       << "  \"wall_time_s\": " << json_number(wall_seconds) << "\n"
       << "}\n";
    js.commit();
  }
  std::printf("product                %s, %s grid, surcharge %.3g kN\n", cfg.product.name.c_str(),
              cfg.grid_model.c_str(), cfg.block.force * 1e-3);
  std::printf("peak pull-out force    %.3f kN at %.1f mm\n", peak * 1e-3, peak_d * 1e3);
  std::printf("porosity               %.4f (start) .. min %.4f at %.1f mm .. max %.4f at %.1f mm\n",
              rows.empty() ? NAN : rows.front().porosity, nmin, nmin_d * 1e3, nmax, nmax_d * 1e3);
  if (std::isfinite(jr_max))
    std::printf("junction rotation      largest %.3f deg (at %.1f mm; %.3f deg at the pull's start), rms %.3f deg at the end\n",
                jr_max * kDegreesPerRadian, jr_max_d * 1e3, rows.front().junction_rotation_max * kDegreesPerRadian,
                rows.back().junction_rotation_rms * kDegreesPerRadian);
  std::printf("inertial number        %.2e at %.3g mm/s (%.2e at the paper's 5 mm/s)\n", I, ps.pull_rate * 1e3, I_paper);
  std::printf("simulated %.3f s in %ld steps, %.1f s wall clock\n", sys.time(), sys.step_count(), wall_seconds);
  std::printf("results in %s/\n", out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  // deal.II's own task threads are off: the app's threads come from the DEM's settings
  dealii::MultithreadInfo::set_thread_limit(1);
  bool resume = false;
  long stop_after = 0;
  std::string file;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--resume") resume = true;
    else if (a == "--stop-after") {
      char* end = nullptr;
      stop_after = k + 1 < argc ? std::strtol(argv[k + 1], &end, 10) : 0;
      if (k + 1 >= argc || *end != '\0' || stop_after <= 0) {
        std::fprintf(stderr, "error: --stop-after needs a positive step count\n");
        return 2;
      }
      ++k;
    } else if (a == "--print-default-prm") {
      apps::write_default_pullout_prm("/dev/stdout");
      return 0;
    } else if (a == "-h" || a == "--help") {
      std::puts("usage: coupled_pullout [--resume] [--stop-after N] params.prm | --print-default-prm");
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "error: unknown option '%s' (allowed: --resume, --stop-after N, --print-default-prm)\n",
                   a.c_str());
      return 2;
    } else file = a;
  }
  if (file.empty()) {
    std::fprintf(stderr, "usage: coupled_pullout [--resume] [--stop-after N] params.prm\n");
    return 2;
  }
  return apps::run_guarded([&] { return run(file, resume, stop_after); });
}
