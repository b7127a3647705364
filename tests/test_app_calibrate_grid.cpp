// The calibrate_grid app end to end: the default parameter file calibrates SSLA20 in both
// grid models and their three tests meet the paper's targets (rib 1.37 kN at 10.5 %,
// junction 1.26 kN at 9.2 %, rotation 0.79 N m/degree) and agree with each other; bad
// input gives one clear error, exit 2 and no output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "app_runner.hpp"

namespace fs = std::filesystem;

namespace {
const std::string kApp = std::string(BG_BINARY_DIR) + "/apps/calibrate_grid";
const std::string kPrm = std::string(BG_SOURCE_DIR) + "/apps/calibrate_grid/calibrate_grid.prm";

using Result = bg::testing::AppResult;
Result run(const std::string& args) { return bg::testing::run_app(kApp, args); }
std::string scratch(const std::string& name) { return bg::testing::scratch_dir("cal_" + name); }
// The default file (or `base`) with its product path made absolute, the output moved,
// plus `extra`.
std::string prm_with(const std::string& dir, const std::string& out, const std::string& extra,
                     const std::string& base = kPrm) {
  std::ifstream in(base);
  std::stringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  text = std::regex_replace(text, std::regex("\\.\\./\\.\\./meshes/"), std::string(BG_SOURCE_DIR) + "/meshes/");
  text = std::regex_replace(text, std::regex("output/calibrate_grid[A-Za-z0-9_]*"), out);
  const std::string path = dir + "/case.prm";
  std::ofstream(path) << text << extra;
  return path;
}
double json_value(const std::string& json, const std::string& test, const std::string& key) {
  const auto at = json.find("\"test\": \"" + test + "\"");
  const auto k = json.find("\"" + key + "\": ", at);
  return std::stod(json.substr(k + key.size() + 4));
}
}  // namespace

// The default file with grid model = both: the FE fit and the bonded recalibration
// each meet the three targets (FE: 1 %, the increments land on the target strains, and
// 2 % on the rotation, fitted at 0.5 degree and measured over 0-5 degrees; bonded: 2 %,
// the recalibration's 1 % tolerance plus the curve's sampling, against the 5 %);
// the published Table 2 results are recorded beside them (rib and junction at
// 4 sigma_c A within 2 %, the bond series); the FE and bonded curves of each test agree
// within 10 % of the peak up to the first failure; the calibrated product file and the
// recalibrated bond file read back and reproduce the targets.
TEST(CalibrateGridApp, DefaultFileInBothGridModels) {
  const std::string dir = scratch("default"), out = dir + "/out";
  const Result r = run(prm_with(dir, out, "subsection Grid\n  set grid model = both\nend\n"));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"single_rib.csv", "single_junction.csv", "in_plane_rotation.csv", "single_rib.pvd",
                        "single_rib_0000.vtu", "single_rib_reactions.csv", "summary.json", "calibrated_SSLA20.prm",
                        "single_rib_bonded.csv", "in_plane_rotation_bonded.csv", "recalibrated_bonds.prm",
                        "single_rib_compare.csv", "single_junction_compare.csv", "in_plane_rotation_compare.csv"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  std::ifstream js(out + "/summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  const std::string j = ss.str();
  EXPECT_NEAR(json_value(j, "single_rib", "peak_force_N"), 1370.0, 13.7);
  EXPECT_NEAR(json_value(j, "single_rib", "strain_at_peak"), 0.105, 1e-3);
  EXPECT_NEAR(json_value(j, "single_junction", "peak_force_N"), 1260.0, 12.6);
  EXPECT_NEAR(json_value(j, "single_junction", "strain_at_peak"), 0.092, 1e-3);
  EXPECT_NEAR(json_value(j, "in_plane_rotation", "slope_Nm_per_degree"), 0.79, 0.0158);
  EXPECT_NE(j.find("\"failed_part\": \"rib\""), std::string::npos);
  EXPECT_NE(j.find("\"failed_part\": \"junction\""), std::string::npos);
  // bonded balls, recalibrated
  const std::string bj = j.substr(j.find("\"bonded_tests\""));
  EXPECT_NEAR(json_value(bj, "single_rib", "peak_force_N"), 1370.0, 0.02 * 1370.0);
  EXPECT_NEAR(json_value(bj, "single_rib", "strain_at_peak"), 0.105, 0.02 * 0.105);
  EXPECT_NEAR(json_value(bj, "single_junction", "peak_force_N"), 1260.0, 0.02 * 1260.0);
  EXPECT_NEAR(json_value(bj, "single_junction", "strain_at_peak"), 0.092, 0.02 * 0.092);
  EXPECT_NEAR(json_value(bj, "in_plane_rotation", "slope_Nm_per_degree"), 0.79, 0.02 * 0.79);
  EXPECT_NE(j.find("\"targets_reached\": true"), std::string::npos);
  // the published set, recorded: rib and junction fail when the 4 parallel LD bonds of a
  // section reach sigma_c
  const double strength = 4 * 1.53e8 * 3.14159265358979e-6;
  const auto published = [&](const std::string& key) {
    const auto k = j.find("\"" + key + "\": ", j.find("\"published_set\""));
    return std::stod(j.substr(k + key.size() + 4));
  };
  EXPECT_NEAR(published("single_rib_peak_N"), strength, 0.02 * strength);
  EXPECT_NEAR(published("single_junction_peak_N"), strength, 0.02 * strength);
  EXPECT_GT(published("rotation_Nm_per_degree"), 0.0);
  EXPECT_LT(published("rotation_Nm_per_degree"), 0.2 * 0.79);  // Table 2's ks: far too soft
  // FE vs bonded
  const std::string cj = j.substr(j.find("\"comparison\""));
  for (const char* t : {"single_rib", "single_junction", "in_plane_rotation"}) {
    EXPECT_LT(json_value(cj, t, "max_difference_relative"), 0.10) << t;
    EXPECT_GT(json_value(cj, t, "compared_up_to"), 0.0) << t;
  }
  // The calibrated product file reads back (the fitted file is a valid product file).
  const Result again = run(prm_with(dir, out + "2", "subsection Grid\n  set product file = " + out +
                                    "/calibrated_SSLA20.prm\nend\nsubsection Calibration\n  set calibrate = false\nend\n"));
  ASSERT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("single_rib         peak 1.37 kN at 10.50 %"), std::string::npos) << again.output;
  // ... and so does the recalibrated bond file: appended, it reproduces the targets
  std::ifstream rb(out + "/recalibrated_bonds.prm");
  std::stringstream rbs;
  rbs << rb.rdbuf();
  const Result bonded = run(prm_with(dir, out + "3", "subsection Grid\n  set grid model = bonded\nend\n" + rbs.str() +
                                     "subsection Calibration\n  set calibrate = false\nend\n"));
  ASSERT_EQ(bonded.status, 0) << bonded.output;
  std::ifstream js3(out + "3/summary.json");
  std::stringstream ss3;
  ss3 << js3.rdbuf();
  const std::string j3 = ss3.str();
  EXPECT_NEAR(json_value(j3, "single_rib", "peak_force_N"), 1370.0, 0.02 * 1370.0);
  EXPECT_NEAR(json_value(j3, "single_junction", "peak_force_N"), 1260.0, 0.02 * 1260.0);
  EXPECT_NEAR(json_value(j3, "in_plane_rotation", "slope_Nm_per_degree"), 0.79, 0.02 * 0.79);
}

// Calibration/bonded targets = fem grid (the shipped calibrate_grid_SSLA30_fe_targets.prm):
// the bonds are recalibrated to the FE grid's own
// results, here SSLA30's product file as the pull-out box uses it (not fitted: its rib
// fails at ~2 kN, 1.5 times the paper's SSLA20 target). The bonded grid's three results
// must be the FE grid's (2 %, as above), the bond file must say so, and the two curves
// must agree within 10 % of the peak up to the first failure, where Table 2's set (the
// published_set) is far softer in tension (the FE rib's force reached at about twice
// the strain) and in rotation.
TEST(CalibrateGridApp, BondedTargetsFromTheFeGrid) {
  const std::string dir = scratch("fe_targets"), out = dir + "/out";
  const Result r = run(prm_with(dir, out, "",
                                std::string(BG_SOURCE_DIR) + "/apps/calibrate_grid/calibrate_grid_SSLA30_fe_targets.prm"));
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream js(out + "/summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  const std::string j = ss.str();
  const double rib = json_value(j, "single_rib", "peak_force_N"), rib_e = json_value(j, "single_rib", "strain_at_peak");
  const double jun = json_value(j, "single_junction", "peak_force_N");
  const double jun_e = json_value(j, "single_junction", "strain_at_peak");
  const double rot = json_value(j, "in_plane_rotation", "slope_Nm_per_degree");
  EXPECT_GT(rib, 1.3 * 1370.0);  // SSLA30's own grid, not the paper's target
  const std::string bj = j.substr(j.find("\"bonded_tests\""));
  EXPECT_NEAR(json_value(bj, "single_rib", "peak_force_N"), rib, 0.02 * rib);
  EXPECT_NEAR(json_value(bj, "single_rib", "strain_at_peak"), rib_e, 0.02 * rib_e);
  EXPECT_NEAR(json_value(bj, "single_junction", "peak_force_N"), jun, 0.02 * jun);
  EXPECT_NEAR(json_value(bj, "single_junction", "strain_at_peak"), jun_e, 0.02 * jun_e);
  EXPECT_NEAR(json_value(bj, "in_plane_rotation", "slope_Nm_per_degree"), rot, 0.02 * rot);
  // the transverse rib (single transverse rib = true): the TD bonds recalibrated to the FE
  // transverse rib, which fails below the longitudinal one (its section is smaller)
  const double td = json_value(j, "single_transverse_rib", "peak_force_N");
  const double td_e = json_value(j, "single_transverse_rib", "strain_at_peak");
  EXPECT_LT(td, 0.9 * rib);
  EXPECT_NEAR(json_value(bj, "single_transverse_rib", "peak_force_N"), td, 0.02 * td);
  EXPECT_NEAR(json_value(bj, "single_transverse_rib", "strain_at_peak"), td_e, 0.02 * td_e);
  EXPECT_NE(j.find("\"transverse_rib_force_N\": " ), std::string::npos);
  EXPECT_NE(j.find("\"source\": \"fem grid\""), std::string::npos);
  // all targets met, or only the junction's missed because its specimen fails in the
  // rib (the stiff TD set moves it below the FE junction's 2.056 kN: 2.025 kN, 1.5 %)
  if (j.find("\"targets_reached\": true") == std::string::npos)
    EXPECT_NE(j.find("junction bonds: the single junction specimen fails in its rib"), std::string::npos) << j;
  const std::string cj = j.substr(j.find("\"comparison\""));
  for (const char* t : {"single_rib", "single_junction", "in_plane_rotation", "single_transverse_rib"})
    EXPECT_LT(json_value(cj, t, "max_difference_relative"), 0.10) << t;
  const auto published = [&](const std::string& key) {
    const auto k = j.find("\"" + key + "\": ", j.find("\"published_set\""));
    return std::stod(j.substr(k + key.size() + 4));
  };
  EXPECT_GT(published("single_rib_strain_at_peak") * rib / published("single_rib_peak_N"), 1.8 * rib_e);
  EXPECT_LT(published("rotation_Nm_per_degree"), 0.1 * rot);
  EXPECT_LT(published("transverse_rib_peak_N"), 0.02 * td);  // Table 2's TD: ~10 N by ~20 % strain
  std::ifstream rb(out + "/recalibrated_bonds.prm");
  std::stringstream rbs;
  rbs << rb.rdbuf();
  EXPECT_NE(rbs.str().find("the FE grid's own results"), std::string::npos) << rbs.str();
}

TEST(CalibrateGridApp, BadInputGivesOneClearErrorAndNoOutput) {
  struct Case { const char* name; std::string extra; std::vector<std::string> words; };
  const std::vector<Case> cases = {
      {"unknown", "subsection Tests\n  set colour = red\nend\n", {"colour"}},
      {"negative", "subsection Tests\n  set maximum strain = -0.1\nend\n", {"maximum strain", "-0.1"}},
      {"malformed", "subsection Tests\n  set increments = many\nend\n", {"increments", "many"}},
      {"missing", "subsection Grid\n  set product file = /nonexistent/X.prm\nend\n", {"product file", "/nonexistent/X.prm"}},
      {"target", "subsection Targets\n  set single rib force = 0\nend\n", {"single rib force", "0"}},
      {"model", "subsection Grid\n  set grid model = beams\nend\n", {"grid model", "beams"}},
      {"partial", "subsection Grid\n  set grid model = bonded\nend\nsubsection Tests\n  set single rib = false\nend\n",
       {"calibrate", "all three tests"}},
      {"fe_targets", "subsection Calibration\n  set bonded targets = fem grid\nend\n",
       {"bonded targets", "fem grid", "both"}},
      {"bond", "subsection Bonded grid\n  subsection Junction bonds\n    set normal strength = -1\n  end\nend\n",
       {"Junction bonds/normal strength", "-1"}},
  };
  for (const auto& c : cases) {
    const std::string dir = scratch(c.name), out = dir + "/out";
    SCOPED_TRACE(c.name);
    bg::testing::expect_one_line_error(run(prm_with(dir, out, c.extra)), c.words, out);
  }
  EXPECT_EQ(run("/nonexistent.prm").status, 2);
}

// grid model = bonded: the single rib test on the paper's bonded-ball grid (a short rib,
// fast pull, for the test's time) writes its curve and summary; the failure comes where
// the bond series says (the physics is checked in test_bonded_grid.cpp).
TEST(CalibrateGridApp, BondedSingleRib) {
  const std::string dir = scratch("bonded"), out = dir + "/out";
  const Result r = run(prm_with(dir, out,
                                "subsection Grid\n  set grid model = bonded\nend\n"
                                "subsection Bonded grid\n  set rib length = 0.01\n  set strain rate = 2\nend\n"
                                "subsection Tests\n  set maximum strain = 0.25\n  set single junction = false\n  set maximum angle = 1\nend\n"
                                "subsection Calibration\n  set calibrate = false\nend\n"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out + "/single_rib_bonded.csv"));
  EXPECT_TRUE(fs::exists(out + "/in_plane_rotation_bonded.csv"));
  std::ifstream js(out + "/summary.json");
  std::stringstream ss;
  ss << js.rdbuf();
  const std::string j = ss.str();
  EXPECT_NE(j.find("\"grid_model\": \"bonded\""), std::string::npos);
  const double peak = json_value(j, "single_rib", "peak_force_N");
  EXPECT_NEAR(peak, 4 * 1.53e8 * 3.14159265358979e-6, 0.02 * 4 * 1.53e8 * 3.14159265358979e-6);
}
