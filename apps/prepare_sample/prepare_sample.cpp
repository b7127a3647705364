// prepare_sample: fills the pull-out box with ballast clumps by the procedure of Chen,
// McDowell & Thom (2013), sec. 3.3, and reports count, porosity and bulk density.
//   prepare_sample [--resume] [--stop-after N] params.prm
//       run (or continue from the checkpoint); --stop-after N checkpoints and stops
//       after N steps (for batch queues with time limits, and the restart test)
//   prepare_sample --print-default-prm        every entry with its default and unit
// Outputs in the output directory: sample.h5 (full state, input of later runs),
// sample_particles.vtu / sample_contacts.vtu / sample_walls.vtu, preparation.pvd
// (a snapshot per phase), preparation.csv (time series), summary.json, checkpoint.h5.

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

#include "apps/common/preparation_history.hpp"
#include "apps/common/busy_machine.hpp"
#include "apps/common/progress.hpp"
#include "apps/common/prm_input.hpp"
#include "dem/atomic_file.hpp"
#include "dem/checkpoint.hpp"
#include "dem/vtk_output.hpp"
#include "preparation_parameters.hpp"

using namespace bg;
using dem::Vec3;

namespace {

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}

int run(const std::string& prm_file, bool resume, long stop_after) {
  const apps::PreparationConfig cfg = apps::read_preparation_config(prm_file);
  apps::check_preparation_time_step(cfg);
  const std::string out = cfg.output_directory;
  std::filesystem::create_directories(out);
  const std::string ckpt = out + "/checkpoint.h5";

  dem::System sys(cfg.solver);
  apps::add_preparation_models(sys, cfg);
  dem::SamplePreparation prep(sys, apps::with_preparation_models(cfg.prep));
  std::vector<double> snapshot_times;
  if (resume) {
    if (!std::filesystem::exists(ckpt))
      throw apps::InputError("--resume: checkpoint file '" + ckpt + "' not found");
    dem::CheckpointExtras e;
    dem::Checkpoint::load(sys, ckpt, &e);
    prep.resume(e);
    snapshot_times = e.arrays["snapshot_times"];
    std::cerr << "resumed from " << ckpt << " at t = " << sys.time() << " s\n";
  } else {
    prep.initialise();
  }

  dem::PvdCollection pvd(out + "/preparation.pvd");
  for (std::size_t k = 0; k < snapshot_times.size(); ++k)
    pvd.add(snapshot_times[k], "snapshots/particles_" + std::to_string(k) + ".vtu");
  std::filesystem::create_directories(out + "/snapshots");

  if (const std::string w = apps::busy_machine_warning(cfg.solver.threads); !w.empty()) std::cerr << w << "\n";
  apps::ProgressBar bar;
  const auto names = prep.phase_names();
  const auto t_start = std::chrono::steady_clock::now();
  long steps_at_start = sys.step_count();
  const bool finished = prep.run(
      [&](const dem::PhaseProgress& p) {
        char extra[96];
        std::snprintf(extra, sizeof extra, "t=%.3f s N=%zu", sys.time(), sys.n_bodies());
        std::string label = "[" + std::to_string(p.index + 1) + "/" + std::to_string(p.count) +
                            "] " + p.phase;
        bar.update(label, p.fraction, extra);
      },
      [&](const dem::CheckpointExtras& e0) {
        dem::CheckpointExtras e = e0;
        if (e.values["prep_local_step"] == 0) {  // a phase just ended: snapshot
          const std::string name = "snapshots/particles_" + std::to_string(snapshot_times.size()) + ".vtu";
          dem::write_particles_vtu(sys, out + "/" + name);
          snapshot_times.push_back(sys.time());
          pvd.add(sys.time(), name);
        }
        e.arrays["snapshot_times"] = snapshot_times;
        dem::Checkpoint::save(sys, ckpt, e);
      },
      cfg.checkpoint_interval,
      [&] { return stop_after > 0 && sys.step_count() - steps_at_start >= stop_after; });
  bar.finish();
  if (!finished) {
    std::printf("stopped after %ld steps at t = %.6f s; continue with --resume (checkpoint %s)\n",
                sys.step_count() - steps_at_start, sys.time(), ckpt.c_str());
    return 0;
  }
  const double wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();

  // ---- results ----------------------------------------------------------------
  const auto& p = cfg.prep;
  double mass = 0.0;
  for (double m : sys.body_mass()) mass += m;
  const double area = (p.box_hi.x() - p.box_lo.x()) * (p.box_hi.y() - p.box_lo.y());
  const double box_volume = area * (p.box_hi.z() - p.box_lo.z());
  const double bed = prep.bed_height() - p.box_lo.z();
  const double solid_volume = sys.n_bodies() * sys.templates().front().volume;
  const double porosity = dem::porosity_in_sphere(cfg.measurement, sys.sphere_position(),
                                                  sys.sphere_radius(), sys.sphere_body());
  const double rho_box = mass / box_volume;
  const double rho_bed = mass / (area * bed);
  // The stable step of the final contact network (the single-contact estimate checked
  // at the start is several times too large for a dense bed, see stable_time_step.cpp).
  const double dt_stable = sys.stable_time_step();
  if (sys.settings().dt > dt_stable)
    std::fprintf(stderr,
                 "warning: time step dt = %g s is above the stable time step of the final "
                 "bed's contact network, %g s: the bed vibrates at the stability limit; "
                 "use dt <= %g s\n",
                 sys.settings().dt, dt_stable, dt_stable);

  dem::CheckpointExtras final_extras;
  final_extras.strings["content"] = "ballast sample prepared by prepare_sample";
  dem::Checkpoint::save(sys, out + "/sample.h5", final_extras);
  dem::write_particles_vtu(sys, out + "/sample_particles.vtu");
  dem::write_contacts_vtu(sys, out + "/sample_contacts.vtu");
  dem::write_walls_vtu(sys, out + "/sample_walls.vtu");
  apps::write_preparation_history(prep, out + "/preparation.csv", out + "/preparation.png", "Sample preparation");
  {
    dem::AtomicOfstream js(out + "/summary.json");
    js << "{\n"
       << "  \"clumps\": " << sys.n_bodies() << ",\n"
       << "  \"spheres\": " << sys.n_spheres() << ",\n"
       << "  \"paper_clumps\": 1605,\n"
       << "  \"mass_kg\": " << json_number(mass) << ",\n"
       << "  \"bed_height_m\": " << json_number(bed) << ",\n"
       << "  \"bulk_density_box_kg_m3\": " << json_number(rho_box) << ",\n"
       << "  \"bulk_density_bed_kg_m3\": " << json_number(rho_bed) << ",\n"
       << "  \"lab_bulk_density_kg_m3\": " << json_number(cfg.lab_bulk_density) << ",\n"
       << "  \"solid_fraction_bed\": " << json_number(solid_volume / (area * bed)) << ",\n"
       << "  \"measurement_sphere\": {\"centre_m\": [" << json_number(cfg.measurement.center.x())
       << ", " << json_number(cfg.measurement.center.y()) << ", "
       << json_number(cfg.measurement.center.z()) << "], \"radius_m\": "
       << json_number(cfg.measurement.radius) << ", \"porosity\": " << json_number(porosity)
       << "},\n"
       << "  \"unbalanced_force_ratio\": " << json_number(sys.mean_unbalanced_force_ratio()) << ",\n"
       << "  \"time_step_s\": " << json_number(sys.settings().dt) << ",\n"
       << "  \"stable_time_step_final_bed_s\": " << json_number(dt_stable) << ",\n"
       << "  \"critical_time_step_single_contact_s\": " << json_number(sys.critical_time_step()) << ",\n"
       << "  \"simulated_time_s\": " << json_number(sys.time()) << ",\n"
       << "  \"steps\": " << sys.step_count() << ",\n"
       << "  \"wall_clock_s_this_run\": " << json_number(wall_seconds) << ",\n"
       << "  \"steps_this_run\": " << (sys.step_count() - steps_at_start) << "\n"
       << "}\n";
    js.commit();
  }
  std::printf("clumps                 %zu (paper: 1605)\n", sys.n_bodies());
  std::printf("mass                   %.2f kg (lab: 140 kg)\n", mass);
  std::printf("bed height             %.4f m\n", bed);
  std::printf("bulk density (box)     %.1f kg/m^3 (lab: %.0f kg/m^3)\n", rho_box, cfg.lab_bulk_density);
  std::printf("bulk density (bed)     %.1f kg/m^3\n", rho_bed);
  std::printf("porosity (sphere R=%.3g m) %.4f\n", cfg.measurement.radius, porosity);
  std::printf("time step              %.3g s (stable step of the final bed %.3g s, single-contact estimate %.3g s)\n",
              sys.settings().dt, dt_stable, sys.critical_time_step());
  std::printf("simulated %.3f s in %ld steps, %.1f s wall clock\n", sys.time(), sys.step_count(), wall_seconds);
  std::printf("results in %s/\n", out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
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
    }
    else if (a == "--print-default-prm") {
      apps::write_default_preparation_prm("/dev/stdout");
      return 0;
    } else if (a == "-h" || a == "--help") {
      std::puts("usage: prepare_sample [--resume] [--stop-after N] params.prm | --print-default-prm");
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "error: unknown option '%s' (allowed: --resume, --stop-after N, --print-default-prm)\n", a.c_str());
      return 2;
    } else file = a;
  }
  if (file.empty()) {
    std::fprintf(stderr, "usage: prepare_sample [--resume] params.prm\n");
    return 2;
  }
  return apps::run_guarded([&] { return run(file, resume, stop_after); });
}
