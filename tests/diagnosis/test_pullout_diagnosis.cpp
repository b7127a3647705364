// The pull-out diagnosis on the reduced box (tests/data/tiny_pullout.prm, 230 clumps,
// 5 mm pull): a synthetic recording made by the full model with a clamp compliance
// concealed in it (the generator's draw from its seed), force and porosity with 1 % noise
// (and a model scatter of 3 %, or the DEM's measured roughness where larger: the
// baseline rerun with a negligible perturbation);
// the diagnosis (every run a coupled_pullout process on the same prepared sample, cached)
// must name the clamp compliance with confidence and recover its stiffness within the
// 95 % interval. The box is too small for more (its force is a few tens of N, its curve
// 50 points): the full pull-out set is a validation target. Also: the remapping of a
// curve by a series spring, x + F / k, against a closed form, and the run cache (a
// regenerated sample is not the cached runs' one).
#include <gtest/gtest.h>

#include <tuple>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "diagnosis/diagnosis.hpp"
#include "diagnosis/pullout_scenario.hpp"
#include "diagnosis/report.hpp"
#include "diagnosis/synthetic/concealed_effect_set.hpp"
#include "diagnosis/synthetic/synthetic_recording.hpp"
#include "fem/grid_generator.hpp"
#include "fem/product_file.hpp"

using namespace bg::diagnosis;
namespace fs = std::filesystem;

namespace {
const std::string kApp = std::string(BG_BINARY_DIR) + "/apps/coupled_pullout";

// the reduced box with a finer record interval, and its prepared sample (made once)
std::string tiny_base(const std::string& dir) {
  std::ifstream in(std::string(BG_SOURCE_DIR) + "/tests/data/tiny_pullout.prm");
  std::stringstream s;
  s << in.rdbuf() << "subsection Grid\n  set product file = " << BG_SOURCE_DIR
    << "/meshes/SSLA30.prm\nend\nsubsection Pull-out\n  set record interval = 0.0001\nend\n";
  // BG_DIAG_REALISATION=k (a realisation study, not set in the CI): the model's
  // ballast-grid friction 0.6 changed by 10 k parts in a million, another round-off
  // realisation of the same physics (outside the diagnosis's own 1-8 ppm of its
  // roughness control and replicates); with TEST_TMPDIR set apart for each k
  if (const char* k = std::getenv("BG_DIAG_REALISATION")) {
    char f[64];
    std::snprintf(f, sizeof f, "%.9f", 0.6 * (1.0 + 1e-5 * std::atoi(k)));
    s << "subsection Grid\n  set friction = " << f << "\nend\n";
  }
  const std::string p = dir + "/base.prm";
  std::ofstream(p) << s.str();
  return p;
}
std::string tiny_sample(const std::string& dir, const std::string& base) {
  const std::string out = dir + "/prep";
  if (!fs::exists(out + "/sample.h5")) {
    std::ofstream(dir + "/prep.prm") << "subsection Output\n  set directory = " << out
                                     << "\nend\nsubsection Pull-out\n  set pull distance = 0.0005\nend\n";
    std::ifstream b(base);
    std::stringstream t;
    t << b.rdbuf();
    std::ifstream extra(dir + "/prep.prm");
    std::stringstream e;
    e << extra.rdbuf();
    std::ofstream(dir + "/prep_full.prm") << t.str() << e.str();
    const std::string cmd = kApp + " " + dir + "/prep_full.prm > " + dir + "/prep.log 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0);
  }
  return out + "/sample.h5";
}
// The reduced box's scenario: its sample (made once), runs in dir/work; model scatter
// 3 %, below the measured roughness that the diagnosis then takes: the DEM curve is
// chaotic in its parameters (another contact network for another rolling friction),
// which the recording's noise alone does not cover.
PulloutScenarioSettings tiny_settings(const std::string& dir, const std::string& work) {
  fs::create_directories(dir);
  PulloutScenarioSettings s;
  s.app = kApp;
  s.base_prm = tiny_base(dir);
  s.sample_file = tiny_sample(dir, s.base_prm);
  EXPECT_TRUE(fs::exists(s.sample_file));
  s.work_dir = dir + "/" + work;
  s.threads = 1;
  s.refit_friction = false;
  s.model_scatter = 0.03;
  return s;
}

// A stand-in coupled_pullout in `dir`: a script writing a known curve F = 100 x / (1 mm) N
// (porosity 0.4) and keeping the parameter file it was given as out/given.prm; the
// scenario's settings for it on the base model `base_text`.
PulloutScenarioSettings fake_settings(const std::string& dir, const std::string& base_text) {
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string app = dir + "/fake_pullout.sh";
  std::ofstream(app) << "#!/bin/sh\nout=$(grep -A1 'subsection Output' \"$1\" | tail -1 | sed 's/.*= *//')\n"
                        "mkdir -p \"$out\"\ncp \"$1\" \"$out/given.prm\"\n"
                        "printf 'time_s,displacement_mm,force_kN,porosity\\n' > \"$out/pullout.csv\"\n"
                        "awk 'BEGIN { for (i = 0; i <= 10; i++) printf \"0,%d,%g,0.4\\n\", i, 0.1 * i }' "
                        ">> \"$out/pullout.csv\"\n"
                        "echo '{}' > \"$out/summary.json\"\necho x > \"$out/sample.h5\"\n";
  fs::permissions(app, fs::perms::owner_all);
  std::ofstream(dir + "/base.prm") << base_text;
  std::ofstream(dir + "/sample.h5") << "x";
  PulloutScenarioSettings s;
  s.app = app;
  s.base_prm = dir + "/base.prm";
  s.sample_file = dir + "/sample.h5";
  s.work_dir = dir + "/runs";
  s.threads = 1;
  s.refit_friction = false;
  s.model_scatter = 0.0;
  return s;
}
// the parameter text of every run made in the work folder, concatenated
std::string given_parameters(const std::string& work) {
  std::string all;
  for (const auto& d : fs::directory_iterator(work)) {
    std::ifstream in(d.path() / "out" / "given.prm");
    std::stringstream t;
    t << in.rdbuf();
    all += t.str();
  }
  return all;
}
bool refit_left_ranges(const Diagnosis& d) {
  for (const auto& [channel, ranges] : d.refit.located)
    if (!ranges.empty()) return true;
  return false;
}
int candidate_index(const PulloutScenario& sc, const std::string& key) {
  const auto c = sc.candidates();
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c[i].key == key) return static_cast<int>(i);
  return -1;
}
// A yielding candidate (`key`, asked for by `ask`) is offered for the FE grid of the
// plain product `rel`, not for the bonded grid, nor for the product `yielding`, which
// yields already.
void expect_offered_for_a_plain_fe_product(const std::string& dir, const std::string& rel, const std::string& yielding,
                                           const std::function<void(PulloutScenarioSettings&)>& ask,
                                           const std::string& key) {
  auto offered = [&](const std::string& grid) {
    PulloutScenarioSettings t = fake_settings(dir, "subsection Grid\n" + grid + "end\n");
    ask(t);
    return candidate_index(PulloutScenario(t), key) >= 0;
  };
  EXPECT_TRUE(offered("  set product file = " + rel + "\n")) << key;
  EXPECT_FALSE(offered("  set product file = " + rel + "\n  set model = bonded\n")) << key;
  EXPECT_FALSE(offered("  set product file = " + yielding + "\n")) << key;
}
}  // namespace

TEST(PulloutDiagnosis, ClampComplianceRemapsTheCurve) {
  const std::string dir = ::testing::TempDir() + "/bg_pullout_diag_remap";
  const PulloutScenario sc(fake_settings(dir, "subsection Grid\n  set friction = 0.6\nend\n"));
  // F = 100 N per mm of grid displacement; with k = 50 kN/m the recorded x = xg + F / k
  const Simulated a = sc.simulate(0, {5e4}, 0.01);
  ASSERT_EQ(a.x.size(), 11u);
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    const double xg = 1e-3 * static_cast<double>(i), F = 1e5 * xg;
    EXPECT_NEAR(a.x[i], xg + F / 5e4, 1e-12);
    EXPECT_NEAR(a.y.at("force")[i], F, 1e-9);
  }
  EXPECT_EQ(sc.runs_made(), 1);
  sc.simulate(-1, {}, 0.01);  // the same run: from the cache
  EXPECT_EQ(sc.runs_made(), 1);
  // a sample regenerated in place is another sample: the run is made again
  std::ofstream(dir + "/sample.h5") << "another sample";
  sc.simulate(-1, {}, 0.01);
  EXPECT_EQ(sc.runs_made(), 2);
}

// Clamp slack s: the recorded curve is the grid's shifted by s, with the grid at rest (the
// run's first row) before it, at the run's own spacing; a remapping of the run, which is not
// made again. The stand-in's curve F = 100 N per mm at x = 0, 1, ... 10 mm with s = 2.5 mm:
// rows at 0, 1, 2 mm at rest, then at 2.5, 3.5, ... 12.5 mm; F(x) = max(0, 100 (x - 2.5)) N;
// the improved parameter file says how to compare.
TEST(PulloutDiagnosis, ClampSlackShiftsTheCurve) {
  const std::string dir = ::testing::TempDir() + "/bg_pullout_diag_slack";
  const PulloutScenario sc(fake_settings(dir, "subsection Grid\n  set friction = 0.6\nend\n"));
  const int c = candidate_index(sc, "clamp_slack");
  ASSERT_GE(c, 0);
  const auto spec = sc.candidates()[c];
  EXPECT_EQ(spec.parameters[0].unit, "m");
  EXPECT_GT(spec.free_scan, 0);  // its profile costs no run
  const Simulated a = sc.simulate(c, {2.5e-3}, 0.01);
  ASSERT_EQ(a.x.size(), 14u);  // three rows at rest and the run's 11
  for (std::size_t i = 0; i < 3; ++i) EXPECT_NEAR(a.x[i], 1e-3 * static_cast<double>(i), 1e-15);
  for (std::size_t i = 3; i < a.x.size(); ++i) EXPECT_NEAR(a.x[i], 2.5e-3 + 1e-3 * static_cast<double>(i - 3), 1e-15);
  for (const double xq : {0.0, 1e-3, 2.5e-3, 3e-3, 7.25e-3, 12.5e-3}) {
    const double F = interpolate(a.x, a.y.at("force"), xq);
    EXPECT_NEAR(F, std::max(0.0, 1e5 * (xq - 2.5e-3)), 1e-9) << xq;
    EXPECT_NEAR(interpolate(a.x, a.y.at("porosity"), xq), 0.4, 1e-15);
  }
  EXPECT_EQ(sc.runs_made(), 1);
  sc.simulate(c, {5e-3}, 0.01);  // another slack: the same run, from the cache
  sc.simulate(-1, {}, 0.01);
  EXPECT_EQ(sc.runs_made(), 1);
  Recording r;
  r.file = "lab.csv";
  const auto lines = sc.write_parameter_file(c, {2.5e-3}, r, dir + "/improved.prm");
  bool said = false;
  for (const auto& l : lines) said = said || l.find("clamp slack (2.5 mm)") != std::string::npos;
  EXPECT_TRUE(said);
  // the generator conceals it within its range
  SyntheticSettings g;
  g.effect = "clamp slack";
  g.magnitude = 1.0;
  g.noise = 0.0;
  SyntheticTruth truth;
  const Recording made = make_pullout_recording(sc, 0.01, g, truth);
  ASSERT_EQ(truth.values.size(), 1u);
  EXPECT_NEAR(truth.values[0].second, 3e-3, 1e-15);
  EXPECT_NEAR(interpolate(made.repeats[0].x, made.repeats[0].y.at("force"), 5e-3), 200.0, 1e-6);
  EXPECT_EQ(expected_candidate("clamp slack"), "clamp_slack");
}

// The roughness probes: probe k reruns the baseline with the ballast-grid friction times
// 1 + (1 + frac(0.618034 k)) 1e-6, the control's perturbation at frac(0.618034 k): 1 ppm
// for the first (as before the probes), then 1.618 and 1.236 ppm, away from the control's
// starting grid and screening points; each a run of its own.
TEST(PulloutDiagnosis, RoughnessProbesPerturbTheFrictionApart) {
  const std::string dir = ::testing::TempDir() + "/bg_pullout_diag_probes";
  const PulloutScenario sc(fake_settings(dir, "subsection Grid\n  set friction = 0.6\nend\n"));
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(sc.perturbed_baseline({}, 0.01, k).x.empty());
  EXPECT_EQ(sc.runs_made(), 3);
  const std::string given = given_parameters(dir + "/runs");
  for (const char* f : {"0.6000006", "0.600000971", "0.600000742"})
    EXPECT_NE(given.find(std::string("set friction = ") + f + "\n"), std::string::npos) << f << " in " << given;
}

// Realisations: every simulation the mean of n runs whose ballast-grid friction differs by
// 10 k ppm. A stand-in whose force is 0.1 i kN + (f - 0.6) 1e5 kN at x = i mm (f its
// Grid/friction) gives for n = 3 the offsets 0, 0.6 and 1.2 kN (f = 0.6, 0.600006,
// 0.600012): a mean offset of 0.6 kN; one of them stopping at 8 mm ends the mean there.
TEST(PulloutDiagnosis, RealisationsAverageTheRuns) {
  const std::string dir = ::testing::TempDir() + "/bg_pullout_diag_realisations";
  PulloutScenarioSettings s = fake_settings(dir, "subsection Grid\n  set friction = 0.6\nend\n");
  std::ofstream(s.app) << "#!/bin/sh\nout=$(grep -A1 'subsection Output' \"$1\" | tail -1 | sed 's/.*= *//')\n"
                          "f=$(awk '/^subsection Grid/ { g = 1 } /^end/ { g = 0 } g && /set friction/ { v = $NF } "
                          "END { print v }' \"$1\")\n"
                          "n=10; [ \"$f\" = 0.600012 ] && n=8\n"
                          "mkdir -p \"$out\"\ncp \"$1\" \"$out/given.prm\"\n"
                          "printf 'time_s,displacement_mm,force_kN,porosity\\n' > \"$out/pullout.csv\"\n"
                          "awk -v f=$f -v n=$n 'BEGIN { for (i = 0; i <= n; i++) printf \"0,%d,%.9g,0.4\\n\", i, 0.1 * i + "
                          "(f - 0.6) * 1e5 }' >> \"$out/pullout.csv\"\n"
                          "echo '{}' > \"$out/summary.json\"\n";
  s.realisations = 3;
  const PulloutScenario sc(s);
  const Simulated a = sc.simulate(-1, {}, 0.01);
  EXPECT_EQ(sc.runs_made(), 3);
  ASSERT_EQ(a.x.size(), 9u);  // to 8 mm, where one run stops
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    EXPECT_NEAR(a.x[i], 1e-3 * static_cast<double>(i), 1e-15);
    EXPECT_NEAR(a.y.at("force")[i], 1e3 * (0.1 * static_cast<double>(i) + 0.6), 1e-6);
    EXPECT_NEAR(a.y.at("porosity")[i], 0.4, 1e-15);
  }
  const std::string given = given_parameters(dir + "/runs");
  for (const char* f : {"0.600006", "0.600012"})
    EXPECT_NE(given.find(std::string("subsection Grid\n  set friction = ") + f + "\nend"), std::string::npos) << f;
  s.realisations = 0;
  EXPECT_THROW(PulloutScenario{s}, std::invalid_argument);
}

// The candidates follow the model: the surcharge restraint only with a block, the
// front-wall friction only with a frictionless front wall; each sets its own .prm entry,
// and the generator's out-of-library ballast friction sets the ballast's; the baseline's
// refitted frictions start from the model's values and set theirs; the junction yield
// writes a copy of the model's product file (a product the model names relatively is
// named absolutely in every run, whose .prm is written in the work folder).
TEST(PulloutDiagnosis, CandidatesFollowTheModel) {
  const std::string dir = ::testing::TempDir() + "/bg_pullout_diag_candidates";
  {
    const PulloutScenario sc(fake_settings(dir, "subsection Pull-out\n  set surcharge = 500\nend\n"));
    const int fw = candidate_index(sc, "front_wall_friction");
    ASSERT_GE(fw, 0);
    EXPECT_GE(candidate_index(sc, "surcharge_restraint"), 0);
    sc.simulate(fw, {0.45}, 0.01);
    EXPECT_NE(given_parameters(dir + "/runs").find("subsection Pull-out\n  set front wall friction = 0.45\nend"),
              std::string::npos);
    SyntheticSettings g;
    g.effect = "ballast friction";
    g.magnitude = 0.5;  // the middle of the generator's 0.8-1.0
    SyntheticTruth truth;
    make_pullout_recording(sc, 0.01, g, truth);
    ASSERT_EQ(truth.values.size(), 1u);
    EXPECT_DOUBLE_EQ(truth.values[0].second, 0.9);
    EXPECT_NE(given_parameters(dir + "/runs").find("subsection Contact\n  set friction = 0.9000\nend"),
              std::string::npos);
    g.effect = "front wall friction";  // 0.2-0.7
    make_pullout_recording(sc, 0.01, g, truth);
    EXPECT_DOUBLE_EQ(truth.values[0].second, 0.45);  // the run above, from the cache
    EXPECT_EQ(sc.runs_made(), 2);
  }
  {
    const PulloutScenario sc(fake_settings(
        dir, "subsection Pull-out\n  set surcharge = 0\n  set front wall friction = 0.5\nend\n"));
    EXPECT_LT(candidate_index(sc, "front_wall_friction"), 0);
    EXPECT_LT(candidate_index(sc, "surcharge_restraint"), 0);
    std::vector<std::string> keys;
    for (const auto& c : sc.candidates()) keys.push_back(c.key + (c.control ? " (control)" : ""));
    EXPECT_EQ(keys, (std::vector<std::string>{"clamp_compliance", "clamp_slack", "rolling_resistance",
                                              "roughness_control (control)"}));
    SyntheticSettings g;
    g.effect = "front wall friction";
    SyntheticTruth truth;
    EXPECT_THROW(make_pullout_recording(sc, 0.01, g, truth), std::invalid_argument);
  }
  {  // ballast shape and grading, only when asked: each aspect ratio a sample of its own
    // (one preparation, from scratch, with the angular graded ballast), on which the
    // candidate's runs start; the improved parameter file names the ballast and it
    auto settings = fake_settings(dir, "subsection Pull-out\n  set surcharge = 500\nend\n");
    EXPECT_LT(candidate_index(PulloutScenario(settings), "ballast_shape"), 0);
    settings.ballast_shape = true;
    settings.shape_seed = 77;
    const PulloutScenario sc(settings);
    const int bs = candidate_index(sc, "ballast_shape");
    ASSERT_GE(bs, 0);
    EXPECT_TRUE(sc.candidates()[bs].grid_only);
    sc.simulate(bs, {0.7}, 0.01);
    EXPECT_EQ(sc.runs_made(), 2);  // the preparation and the run
    sc.replicate(bs, {0.7}, 0, 0.01);
    EXPECT_EQ(sc.runs_made(), 3);  // another run on the same sample
    sc.simulate(bs, {0.9}, 0.01);
    EXPECT_EQ(sc.runs_made(), 5);
    const std::string given = given_parameters(dir + "/runs");
    for (const char* e : {"subsection Ballast\n  set clump shape = angular\nend",
                          "subsection Ballast\n  set elongation = 0.7\nend", "subsection Ballast\n  set flatness = 0.9\nend",
                          "subsection Ballast\n  set grading = 31.5:0, 40:40, 50:85, 63:100\nend",
                          "subsection Preparation\n  set seed = 77\nend", "subsection Sample\n  set sample file = \nend",
                          "subsection Pull-out\n  set pull distance = 0.0005\nend"})
      EXPECT_NE(given.find(e), std::string::npos) << e;
    std::size_t samples = 0;
    for (const auto& d : fs::directory_iterator(dir + "/runs"))
      if (d.path().filename().string().rfind("sample_", 0) == 0) {
        ++samples;
        EXPECT_NE(given.find("subsection Sample\n  set sample file = " + (d.path() / "out" / "sample.h5").string() + "\nend"),
                  std::string::npos);
      }
    EXPECT_EQ(samples, 2u);
    Recording r;
    r.file = "lab.csv";
    sc.write_parameter_file(bs, {0.7}, r, dir + "/improved.prm");
    std::ifstream in(dir + "/improved.prm");
    std::stringstream t;
    t << in.rdbuf();
    EXPECT_NE(t.str().find("subsection Ballast\n  set elongation = 0.7\nend"), std::string::npos);
    EXPECT_NE(t.str().find("/out/sample.h5\nend"), std::string::npos);
    EXPECT_EQ(sc.runs_made(), 5);  // the sample from the cache
    // the generator's concealed ballast shape: aspect ratio 0.72-0.98, on a sample of its own
    SyntheticSettings g;
    g.effect = "ballast shape";
    g.magnitude = 0.5;
    SyntheticTruth truth;
    make_pullout_recording(sc, 0.01, g, truth);
    ASSERT_EQ(truth.values.size(), 1u);
    EXPECT_EQ(truth.values[0].first, "clump aspect ratio");
    EXPECT_DOUBLE_EQ(truth.values[0].second, 0.85);
    EXPECT_NE(given_parameters(dir + "/runs").find("subsection Ballast\n  set elongation = 0.85\nend"), std::string::npos);
    EXPECT_EQ(sc.runs_made(), 7);
    EXPECT_THROW(make_pullout_recording(PulloutScenario(fake_settings(dir, "")), 0.01, g, truth), std::invalid_argument);
  }
  {  // with two samples per value (shape samples = 2): the seeds 77 and 1077, the curve
    // their mean, their spread its own scatter. This fake's preparation writes its seed
    // into sample.h5 and its run scales the force by 1 + seed / 1e4 (a sample of its own):
    // at x mm the two give 100 x (1.0077, 1.1077) N, the mean 105.77 x N, the variance
    // between them (10 x)^2 / 2 N^2, whose mean over x = 0 .. 10 mm is 1750 N^2, and the
    // recording's one sample against a mean of two: x 1.5, so 51.2 N
    auto settings = fake_settings(dir, "subsection Pull-out\n  set surcharge = 500\nend\n");
    std::ofstream(settings.app)
        << "#!/bin/sh\nout=$(grep -A1 'subsection Output' \"$1\" | tail -1 | sed 's/.*= *//')\n"
           "mkdir -p \"$out\"\ncp \"$1\" \"$out/given.prm\"\n"
           "seed=$(grep -A1 'subsection Preparation' \"$1\" | grep 'set seed' | tail -1 | sed 's/.*= *//')\n"
           "smp=$(grep -A1 'subsection Sample' \"$1\" | grep 'set sample file' | tail -1 | sed 's/.*= *//')\n"
           "a=0; if [ -n \"$smp\" ] && [ -f \"$smp\" ]; then a=$(cat \"$smp\"); fi\n"
           "printf 'time_s,displacement_mm,force_kN,porosity\\n' > \"$out/pullout.csv\"\n"
           "awk -v a=\"$a\" 'BEGIN { for (i = 0; i <= 10; i++) printf \"0,%d,%.10g,0.4\\n\", i, 0.1 * i * (1 + a / 1e4) }' "
           ">> \"$out/pullout.csv\"\n"
           "echo '{}' > \"$out/summary.json\"\necho \"${seed:-0}\" > \"$out/sample.h5\"\n";
    settings.ballast_shape = true;
    settings.shape_seed = 77;
    settings.shape_samples = 2;
    const PulloutScenario sc(settings);
    const int bs = candidate_index(sc, "ballast_shape");
    ASSERT_GE(bs, 0);
    EXPECT_TRUE(sc.own_scatter(bs).empty());  // nothing run yet
    const Simulated m = sc.simulate(bs, {0.7}, 0.01);
    EXPECT_EQ(sc.runs_made(), 4);  // two preparations, two runs
    ASSERT_EQ(m.x.size(), 11u);
    EXPECT_NEAR(m.y.at("force").back(), 1057.7, 1e-6);
    const auto own = sc.own_scatter(bs);
    EXPECT_NEAR(own.at("force"), std::sqrt(1750.0 * 1.5), 1e-6);
    EXPECT_NEAR(own.at("porosity"), 0.0, 1e-12);
    const std::string given = given_parameters(dir + "/runs");
    for (const char* e : {"subsection Preparation\n  set seed = 77\nend", "subsection Preparation\n  set seed = 1077\nend"})
      EXPECT_NE(given.find(e), std::string::npos) << e;
    EXPECT_TRUE(sc.own_scatter(candidate_index(sc, "surcharge_restraint")).empty());
    settings.shape_samples = 0;
    EXPECT_THROW(PulloutScenario{settings}, std::invalid_argument);
  }
  {  // junction yield in rotation: in a copy of the model's product file, for an FE grid
    // whose product does not yield already; the product named relative to the model's
    // .prm reaches every run (written elsewhere) absolutely
    const fs::path product = fs::path(BG_SOURCE_DIR) / "meshes" / "SSLA30.prm";
    const std::string rel = fs::relative(product, dir).string();
    PulloutScenarioSettings s = fake_settings(dir, "subsection Grid\n  set product file = " + rel + "\nend\n");
    s.junction_yield = true;  // (off by default)
    const PulloutScenario sc(s);
    const int jy = candidate_index(sc, "junction_rotation_yield");
    ASSERT_GE(jy, 0);
    const auto spec = sc.candidates()[jy].parameters;  // (a copy: candidates() returns by value)
    ASSERT_EQ(spec.size(), 2u);
    EXPECT_EQ(spec[0].unit, "degree");
    sc.simulate(-1, {}, 0.01);
    EXPECT_NE(given_parameters(dir + "/runs").find("set product file = " + fs::absolute(product).lexically_normal().string()),
              std::string::npos);
    SyntheticSettings g;
    g.effect = "junction rotation yield";
    g.magnitude = 0.5;  // the middle of the generator's 0.5-2.2 degree and 0.15-0.6
    SyntheticTruth truth;
    make_pullout_recording(sc, 0.01, g, truth);
    ASSERT_EQ(truth.values.size(), 2u);
    EXPECT_DOUBLE_EQ(truth.values[0].second, 1.35);
    EXPECT_DOUBLE_EQ(truth.values[1].second, 0.375);
    int copies = 0;
    for (const auto& f : fs::directory_iterator(dir + "/runs/products")) {
      const bg::fem::Product p = bg::fem::read_product(f.path().string());
      EXPECT_NEAR(p.junction_rotation_yield.yield_angle, 1.35 * M_PI / 180, 1e-12);
      EXPECT_DOUBLE_EQ(p.junction_rotation_yield.post_yield_ratio, 0.375);
      EXPECT_DOUBLE_EQ(p.junction_rotation_stiffness, bg::fem::read_product(product.string()).junction_rotation_stiffness);
      EXPECT_NE(given_parameters(dir + "/runs").find("set product file = " + f.path().string()), std::string::npos);
      ++copies;
    }
    EXPECT_EQ(copies, 1);
    // the improved parameter file names its own copy, beside it
    Recording r;
    r.file = "recorded.csv";
    sc.write_parameter_file(jy, {0.9, 0.25}, r, dir + "/improved.prm");
    const bg::fem::Product q = bg::fem::read_product(dir + "/improved_product.prm");
    EXPECT_NEAR(q.junction_rotation_yield.yield_angle, 0.9 * M_PI / 180, 1e-12);
    EXPECT_DOUBLE_EQ(q.junction_rotation_yield.post_yield_ratio, 0.25);
    std::ifstream in(dir + "/improved.prm");
    std::stringstream t;
    t << in.rdbuf();
    EXPECT_NE(t.str().rfind("set product file = improved_product.prm"), std::string::npos);
    // not when not asked, for the bonded grid, or for a product yielding already
    s.junction_yield = false;
    EXPECT_LT(candidate_index(PulloutScenario(s), "junction_rotation_yield"), 0);
    const std::string yielding = dir + "_yielding_product.prm";
    fs::copy_file(dir + "/improved_product.prm", yielding, fs::copy_options::overwrite_existing);
    expect_offered_for_a_plain_fe_product(dir, rel, yielding, [](PulloutScenarioSettings& t) { t.junction_yield = true; },
                                          "junction_rotation_yield");
  }
  {  // rib plasticity: the same way, in a copy of the product file whose ribs (not its
    // junctions) become elasto-plastic; the generator's effect within its ranges
    const fs::path product = fs::path(BG_SOURCE_DIR) / "meshes" / "SSLA30.prm";
    const std::string rel = fs::relative(product, dir).string();
    PulloutScenarioSettings s = fake_settings(dir, "subsection Grid\n  set product file = " + rel + "\nend\n");
    s.rib_plasticity = true;  // (off by default)
    const PulloutScenario sc(s);
    const int rp = candidate_index(sc, "rib_plasticity");
    ASSERT_GE(rp, 0);
    EXPECT_LT(candidate_index(sc, "junction_rotation_yield"), 0);  // (not asked)
    const auto spec = sc.candidates()[rp].parameters;
    ASSERT_EQ(spec.size(), 2u);
    EXPECT_EQ(spec[0].name, "yield strain");
    EXPECT_TRUE(spec[0].lower < 0.004 && spec[0].upper > 0.012);  // spans the generator's range
    SyntheticSettings g;
    g.effect = "rib plasticity";
    g.magnitude = 0.5;  // the middle: sqrt(0.004 * 0.012) and 0.3
    SyntheticTruth truth;
    make_pullout_recording(sc, 0.01, g, truth);
    ASSERT_EQ(truth.values.size(), 2u);
    EXPECT_NEAR(truth.values[0].second, std::sqrt(0.004 * 0.012), 1e-12);
    EXPECT_DOUBLE_EQ(truth.values[1].second, 0.3);
    const bg::fem::Product base = bg::fem::read_product(product.string());
    int copies = 0;
    for (const auto& f : fs::directory_iterator(dir + "/runs/products")) {
      const bg::fem::Product p = bg::fem::read_product(f.path().string());
      EXPECT_NEAR(p.rib_yield.yield_strain, std::sqrt(0.004 * 0.012), 1e-9);
      EXPECT_DOUBLE_EQ(p.rib_yield.post_yield_ratio, 0.3);
      EXPECT_FALSE(p.junction_yield.yields());  // the junctions' material untouched
      EXPECT_DOUBLE_EQ(p.rib_material.youngs_modulus, base.rib_material.youngs_modulus);
      EXPECT_NE(given_parameters(dir + "/runs").find("set product file = " + f.path().string()), std::string::npos);
      ++copies;
    }
    EXPECT_EQ(copies, 1);
    Recording r;
    r.file = "recorded.csv";
    sc.write_parameter_file(rp, {0.012, 0.4}, r, dir + "/improved.prm");
    const bg::fem::Product q = bg::fem::read_product(dir + "/improved_product.prm");
    EXPECT_DOUBLE_EQ(q.rib_yield.yield_strain, 0.012);
    EXPECT_DOUBLE_EQ(q.rib_yield.post_yield_ratio, 0.4);
    std::ifstream in(dir + "/improved.prm");
    std::stringstream t;
    t << in.rdbuf();
    EXPECT_NE(t.str().rfind("set product file = improved_product.prm"), std::string::npos);
    // not when not asked, for the bonded grid, or for a product whose ribs yield already
    s.rib_plasticity = false;
    EXPECT_LT(candidate_index(PulloutScenario(s), "rib_plasticity"), 0);
    const std::string yielding = dir + "_yielding_ribs.prm";
    fs::copy_file(dir + "/improved_product.prm", yielding, fs::copy_options::overwrite_existing);
    expect_offered_for_a_plain_fe_product(dir, rel, yielding, [](PulloutScenarioSettings& t) { t.rib_plasticity = true; },
                                          "rib_plasticity");
  }
  {  // both frictions refitted as the baseline's own parameters, from the model's values
    PulloutScenarioSettings s = fake_settings(
        dir, "subsection Grid\n  set friction = 0.5\nend\nsubsection Contact\n  set friction = 0.7\nend\n");
    s.refit_friction = s.refit_ballast_friction = true;
    const PulloutScenario sc(s);
    const auto b = sc.baseline_parameters();
    ASSERT_EQ(b.size(), 2u);
    EXPECT_EQ(b[0].name, "ballast-grid friction");
    EXPECT_DOUBLE_EQ(b[0].nominal, 0.5);
    EXPECT_EQ(b[1].name, "ballast friction");
    EXPECT_DOUBLE_EQ(b[1].nominal, 0.7);
    sc.simulate(-1, {0.55, 0.85}, 0.01);
    const std::string given = given_parameters(dir + "/runs");
    EXPECT_NE(given.find("subsection Grid\n  set friction = 0.55\nend"), std::string::npos);
    EXPECT_NE(given.find("subsection Contact\n  set friction = 0.85\nend"), std::string::npos);
  }
}

TEST(PulloutDiagnosis, ConcealedClampComplianceOnTheReducedBox) {
  const std::string dir = ::testing::TempDir() + "/bg_pullout_diag";
  fs::remove_all(dir + "/runs");  // the sample may stay, the runs must be made
  const PulloutScenario sc(tiny_settings(dir, "runs"));
  SyntheticSettings g;
  g.effect = "clamp compliance";
  g.seed = 41;
  g.noise = 0.01;
  // 50 kN/m, the generator's softest (its range 50-500 kN/m): the largest shift, F / k
  // ~ 1 mm. Stiffer clamps are at this box's chaos over 5 mm (the set, session 12:
  // 152 kN/m held on the replicates, 277 and 351 kN/m did not; session 22's realisation
  // study, README "Tests": 100 kN/m named on four of five realisations, on the fifth its
  // replicated gain 27.7 +- 9.6 against 10 + 2 standard errors; 50 kN/m named on all
  // four tried, fitted at 50 kN/m on each, the replicated gain 48.8 +- 18.6 on the
  // CI's own realisation and 48-76 +- 4-8 on the others; session 29, the clamp's stretch
  // counted from the force at the start, (F - F0) / k: on the CI's realisation 29.9 +- 9.2,
  // 95 % 30-84 kN/m, where a replicate's 1 N at the start had made it 20-2000)
  g.magnitude = 0.0;
  SyntheticTruth truth;
  const Recording made = make_pullout_recording(sc, 0.005, g, truth);
  write_recording(dir + "/recording.csv", made);
  const Recording rec = read_recording(dir + "/recording.csv", sc.schema());
  DiagnosisSettings ds;
  ds.full_fits = 1;
  const Diagnosis d = diagnose(rec, sc, ds);
  write_json(d, {}, 0.0, dir + "/diagnosis.json");
  ASSERT_GE(d.best, 0) << d.statement;
  EXPECT_EQ(d.verdict, Verdict::explained) << d.statement;
  const ModelFit& b = d.candidates[d.best];
  EXPECT_EQ(b.key, "clamp_compliance") << d.statement;
  ASSERT_EQ(b.values.size(), 1u);
  EXPECT_NEAR(b.values[0].value, truth.values[0].second, 1.96 * b.values[0].sigma) << d.statement;
  // and its 95 % interval holds the truth and says something: the profile's (session 41:
  // 35-72 kN/m; before, 20-2000 kN/m, the whole range, from the curvature at the fit's
  // own optimum, a starting-grid point where the Jacobian vanished, not at the value the
  // profile found)
  EXPECT_LE(b.values[0].low95, truth.values[0].second);
  EXPECT_GE(b.values[0].high95, truth.values[0].second);
  EXPECT_LT(b.values[0].high95 / b.values[0].low95, 20.0);
  // The misfit removed: where the refitted baseline leaves located ranges, "explained"
  // itself asks for half of their misfit removed (DiagnosisSettings::explained_improvement).
  // Where it leaves none, the improvement is over the whole curve, noise included, and
  // measures the recording's signal to noise rather than the explanation: the tool lets
  // the BIC and the replicate check decide, and so does the test, asking only that the
  // named fit is better (the realisation study: 0.79-0.96 at 50 kN/m; at 100 kN/m before
  // the clamp's free profile, 0.25-0.80).
  if (refit_left_ranges(d)) {
    EXPECT_GE(d.improvement, ds.explained_improvement);
  }
  EXPECT_GT(d.improvement, 0.0);
  std::printf("[ info ] reduced box: %d coupled_pullout runs, clamp stiffness %.0f +- %.0f kN/m (truth %.0f), "
              "misfit reduced by %.0f %%\n",
              sc.runs_made(), 1e-3 * b.values[0].value, 1.96e-3 * b.values[0].sigma, 1e-3 * truth.values[0].second,
              100 * d.improvement);
}

// The rest of the reduced pull-out set (validate_diagnosis --pullout has it all). The
// model's discrepancy is its measured roughness (the baseline rerun with the ballast-grid
// friction changed by 1e-6: 12 % of the force's range on this box), a candidate counts
// by its gain over the roughness control's, and is named only if its gain holds on six
// fresh replicates (the gain of its mean replicate curve over the baseline's, less twice
// its jackknife error, at least 10).
// - A concealed surcharge restraint (seed 2097 of the set, 243 kN/m) is at the chaos's
//   size on this box over 5 mm: of seven round-off realisations of the model (the
//   realisation study, BG_DIAG_REALISATION; README "Tests") one named it (its mean
//   replicate curve gaining 26 +- 2), two found it and did not name it (replicated
//   gains 29 +- 12 and 20 +- 9, where 10 + 2 standard errors are needed) and four saw
//   no mismatch; at 500 kN/m, the generator's stiffest, a realisation fitted it at
//   631 kN/m with a gain of 35 against the roughness control's 32. So the test asks
//   what holds on every realisation: nothing else is named with confidence in its
//   place; and where it is named, it is named well: the fit improved by half, its
//   stiffness inside its 95 % interval, which must be informative, narrower than a
//   factor of 20 where the candidate's range spans 100 (the profile on this box reaches
//   the scan points a factor 10 apart either side of the fit, 32-316 kN/m, the scan's
//   points being a factor 2.15 apart; the realisations' spread of the fitted value
//   widens it to 31-325). Its identification is scored by the validation set.
// - A concealed rolling resistance (seed 2000, mu_r 0.146) fits best of the candidates
//   (mu_r within 0.1 of the truth; on this box the curve is rough in mu_r), gains far
//   more at its fit than the strong evidence and is replicate-checked, but its mean
//   curve mostly gains little over the baseline's (session 12: 8 +- 8; the realisation
//   study: -9 +- 11, 13 +- 20, 18 +- 11, 32 +- 13 not named; 65 +- 12 and 76 +- 9
//   named, at 0.128 and 0.140 for 0.146):
//   over 5 mm of this box its systematic effect is the roughness's size. Nothing else
//   may be named with confidence in its place; where it is named, its value must lie in
//   its interval.
// - A null recording must give "no significant mismatch".
TEST(PulloutDiagnosis, ReducedSetRollingResistanceAndNull) {
  const std::string dir = ::testing::TempDir() + "/bg_pullout_diag";
  const PulloutScenario sc(tiny_settings(dir, "runs_set"));
  DiagnosisSettings ds;
  ds.full_fits = 1;
  // (effect, seed, noise) as in the set
  const std::vector<std::tuple<std::string, std::uint64_t, double>> cases = {
      {"surcharge restraint", 2097, 0.01}, {"rolling resistance", 2000, 0.005}, {"none", 2000, 0.005}};
  for (const auto& [effect, seed, noise] : cases) {
    const ConcealedCase c{"pull-out", effect, seed, 1, noise, 0.0};
    const CaseOutcome o = run_pullout_case(c, sc, sc, 0.005, ds, dir + "/case_" + std::to_string(effect.size()));
    if (effect == "rolling resistance") {
      EXPECT_FALSE(o.confident && !o.correct) << o.verdict << " " << o.named;
      if (o.correct) {
        EXPECT_TRUE(o.magnitude_ok) << o.fitted[0].second << ", 95 % " << o.interval[0].first << "-"
                                    << o.interval[0].second << ", truth " << o.truth[0].second;
      }
      ASSERT_EQ(o.best_at_fit, "rolling_resistance") << o.verdict;
      ASSERT_EQ(o.best_at_fit_values.size(), 1u);
      EXPECT_NEAR(o.best_at_fit_values[0].second, o.truth[0].second, 0.1);
      EXPECT_TRUE(o.replicated);
      std::printf("[ info ] reduced box: rolling friction %.3f at the fit (truth %.3f), its mean replicate curve "
                  "gains %.1f +- %.1f; %s, %.0f s\n",
                  o.best_at_fit_values[0].second, o.truth[0].second, o.replicated_gain, o.replicated_error,
                  o.verdict.c_str(), o.seconds);
      continue;
    }
    if (effect == "none") {
      EXPECT_TRUE(o.correct) << effect << ": " << o.verdict << " " << o.named;
      continue;
    }
    EXPECT_FALSE(o.confident && !o.correct) << effect << ": " << o.verdict << " " << o.named;
    std::printf("[ info ] reduced box: restraint %.0f kN/m: %s%s%s, best at its fit %s, replicated gain %.1f +- %.1f\n",
                1e-3 * o.truth[0].second, o.verdict.c_str(), o.named.empty() ? "" : " ", o.named.c_str(),
                o.best_at_fit.c_str(), o.replicated_gain, o.replicated_error);
    if (o.correct) {
      EXPECT_TRUE(o.replicated);
      EXPECT_TRUE(o.magnitude_ok) << 1e-3 * o.fitted[0].second << " kN/m, 95 % " << 1e-3 * o.interval[0].first
                                  << "-" << 1e-3 * o.interval[0].second << ", truth " << 1e-3 * o.truth[0].second;
      EXPECT_LT(o.interval[0].second / o.interval[0].first, 20.0);
      EXPECT_TRUE(o.improved) << o.improvement;
      std::printf("[ info ] reduced box: restraint stiffness %.0f kN/m (95 %%: %.0f-%.0f; truth %.0f), replicated "
                  "gain %.1f +- %.1f, %.0f s\n",
                  1e-3 * o.fitted[0].second, 1e-3 * o.interval[0].first, 1e-3 * o.interval[0].second,
                  1e-3 * o.truth[0].second, o.replicated_gain, o.replicated_error, o.seconds);
    }
  }
}
