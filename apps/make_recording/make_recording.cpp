// make_recording: a synthetic recording of a calibration test with a concealed effect
// (diagnosis/synthetic/synthetic_recording.hpp), for proving the diagnosis.
//   make_recording params.prm
// Writes the recording (CSV, what a laboratory would have) and, separately, the truth
// (JSON: the effect and its magnitude), which `diagnose` never reads.
#include <deal.II/base/multithread_info.h>
#include <deal.II/base/parameter_handler.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "apps/common/prm_input.hpp"
#include "diagnosis/pullout_scenario.hpp"
#include "diagnosis/synthetic/synthetic_recording.hpp"
#include "fem/product_file.hpp"

namespace fs = std::filesystem;
using bg::apps::InputError;
using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

int main(int argc, char** argv) {
  dealii::MultithreadInfo::set_thread_limit(1);  // deal.II's own task threads off (ours are explicit)
  return bg::apps::run_guarded([&]() -> int {
    if (argc != 2) throw InputError("usage: make_recording params.prm");
    ParameterHandler prm;
    prm.declare_entry("test", "single rib", Patterns::Selection("single rib|single junction|in-plane rotation|pullout"),
                      "The test recorded: a calibration test, or pullout (then the pull-out entries) [-]");
    prm.declare_entry("pull-out parameter file", "", Patterns::Anything(),
                      "Pull-out: the coupled_pullout .prm of the full model; relative to this .prm's folder [-]");
    prm.declare_entry("sample file", "", Patterns::Anything(),
                      "Pull-out: the prepared sample.h5 the run starts from; relative to this .prm's folder [-]");
    prm.declare_entry("coupled_pullout", "", Patterns::Anything(),
                      "Pull-out: the coupled_pullout binary; empty: the one beside make_recording [-]");
    prm.declare_entry("pull-out curve", "", Patterns::Anything(),
                      "Pull-out: a run already made (its pullout.csv, e.g. a high-fidelity model's hour-long "
                      "run) recorded as it is, with the noise, instead of running the model (the parameter "
                      "and sample files are then not read; effect must be none); relative to this .prm's "
                      "folder [-]");
    prm.declare_entry("pull distance", "0.06", Patterns::Double(), "Pull-out: recorded to this clamp displacement [m]");
    prm.declare_entry("product file", "../../meshes/SSLA20.prm", Patterns::Anything(),
                      "The product; relative to this .prm's folder [-]");
    prm.declare_entry("effect", "none", Patterns::Selection("none|rib plasticity|grip slack|strain stiffening|junction rotation yield|clamp compliance|clamp slack|rolling "
                                          "resistance|surcharge restraint|front wall friction|ballast shape|ballast friction"),
                      "The concealed effect: calibration tests none, rib plasticity, grip slack, strain stiffening (not "
                      "in the diagnosis's library), junction rotation yield (in-plane rotation test); pull-out none, clamp compliance, clamp slack (0.3-3 mm), rolling resistance, surcharge "
                      "restraint, front wall friction, junction rotation yield and rib plasticity (an FE grid; yield strain "
                      "0.4-1.2 %, post-yield ratio 0.1-0.5), ballast shape (angular graded clumps of aspect "
                      "ratio 0.72-0.98, a sample of their own), ballast friction (the ballast's own friction 0.8-1.0: not in "
                      "the library) [-]");
    prm.declare_entry("record strains", "false", Patterns::Bool(),
                      "Pull-out: record the rib strains between the observation points A-E too (strain AB .. strain "
                      "DE, as strain gauges would), each with the noise times its range [-]");
    prm.declare_entry("shape seed", "0", Patterns::Integer(0),
                      "Pull-out, ballast shape: the preparation seed of the recording's angular sample; 0: the pull-out "
                      "parameter file's (Preparation/seed) [-]");
    prm.declare_entry("magnitude", "-1", Patterns::Double(),
                      "Where the effect lies in the generator's range, in [0, 1]; < 0: random from the seed [-]");
    prm.declare_entry("seed", "1", Patterns::Integer(0), "Random seed [-]");
    prm.declare_entry("repeats", "1", Patterns::Integer(1, 100), "Specimens tested [-]");
    prm.declare_entry("points", "60", Patterns::Integer(5, 100000), "Points per repeat on the loading branch [-]");
    prm.declare_entry("noise", "0.01", Patterns::Double(), "Load-cell noise / peak [-]");
    prm.declare_entry("modulus variation", "0.03", Patterns::Double(),
                      "Specimen-to-specimen coefficient of variation of E (rotation: the junction spring) [-]");
    prm.declare_entry("rupture variation", "0.03", Patterns::Double(),
                      "Specimen-to-specimen coefficient of variation of the rupture strain [-]");
    prm.declare_entry("elements per rib", "6", Patterns::Integer(1, 100), "Beam elements per rib [-]");
    prm.declare_entry("rotation grip fraction", "0.2", Patterns::Double(),
                      "Rotation test: ribs gripped at this fraction of the pitch [-]");
    prm.declare_entry("recording", "recording.csv", Patterns::Anything(), "Output CSV [-]");
    prm.declare_entry("truth", "truth.json", Patterns::Anything(), "Output: the effect and its magnitude [-]");
    bg::apps::parse_prm(prm, argv[1]);
    fs::path product = prm.get("product file");
    if (product.is_relative()) product = fs::absolute(argv[1]).parent_path() / product;
    const bool pullout = prm.get("test") == "pullout";
    if (!pullout && !fs::exists(product))
      throw InputError("parameter 'product file' = " + product.string() + ": no such file");
    bg::diagnosis::SyntheticSettings g;
    g.effect = prm.get("effect");
    g.magnitude = prm.get_double("magnitude");
    g.seed = static_cast<std::uint64_t>(prm.get_integer("seed"));
    g.repeats = prm.get_integer("repeats");
    g.points = prm.get_integer("points");
    g.noise = bg::apps::get_nonnegative(prm, "noise");
    g.modulus_variation = bg::apps::get_nonnegative(prm, "modulus variation");
    g.rupture_variation = bg::apps::get_nonnegative(prm, "rupture variation");
    g.strains = prm.get_bool("record strains");
    bg::fem::CalibrationSettings cs;
    cs.elements_per_rib = prm.get_integer("elements per rib");
    cs.rotation_grip_fraction = bg::apps::get_positive(prm, "rotation grip fraction");
    bg::fem::Product p;
    try {
      if (!pullout) p = bg::fem::read_product(product.string());
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    const std::string test = prm.get("test");
    bg::diagnosis::SyntheticTruth truth;
    bg::diagnosis::Recording r;
    try {
      if (test == "pullout") {
        auto beside = [&](const std::string& q) {
          fs::path f(q);
          return (f.is_relative() ? fs::absolute(argv[1]).parent_path() / f : f).string();
        };
        const double d = bg::apps::get_positive(prm, "pull distance");
        if (!prm.get("pull-out curve").empty()) {
          r = bg::diagnosis::record_pullout_curve(beside(prm.get("pull-out curve")), d, g, truth);
        } else {
          bg::diagnosis::PulloutScenarioSettings ps;
          ps.base_prm = beside(prm.get("pull-out parameter file"));
          ps.sample_file = beside(prm.get("sample file"));
          ps.app = prm.get("coupled_pullout").empty()
                       ? (fs::absolute(fs::path(argv[0])).parent_path() / "coupled_pullout").string()
                       : beside(prm.get("coupled_pullout"));
          ps.work_dir = (fs::path(prm.get("recording")).parent_path() / "runs").string();
          ps.refit_friction = false;
          ps.junction_yield = g.effect == "junction rotation yield";  // (the diagnosis's default: off)
          ps.rib_plasticity = g.effect == "rib plasticity";           // (likewise)
          ps.ballast_shape = g.effect == "ballast shape";             // (likewise)
          ps.shape_seed = prm.get_integer("shape seed");
          const bg::diagnosis::PulloutScenario sc(ps);
          r = bg::diagnosis::make_pullout_recording(sc, d, g, truth);
        }
      } else {
        const auto t = test == "single rib" ? bg::fem::CalibrationTest::single_rib
                       : test == "single junction" ? bg::fem::CalibrationTest::single_junction
                                                   : bg::fem::CalibrationTest::in_plane_rotation;
        r = bg::diagnosis::make_calibration_recording(t, p, cs, g, truth);
      }
    } catch (const std::invalid_argument& e) {
      throw InputError(e.what());
    }
    const std::string rec = prm.get("recording"), tr = prm.get("truth");
    if (fs::path(rec).has_parent_path()) fs::create_directories(fs::path(rec).parent_path());
    if (fs::path(tr).has_parent_path()) fs::create_directories(fs::path(tr).parent_path());
    bg::diagnosis::write_recording(rec, r);
    bg::diagnosis::write_truth(tr, truth);
    std::printf("make_recording: %s, %d repeat(s), written %s (truth in %s)\n", test.c_str(), g.repeats, rec.c_str(),
                tr.c_str());
    return 0;
  });
}
