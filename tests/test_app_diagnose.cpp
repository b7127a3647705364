// The diagnose and make_recording apps end to end: a synthetic single-rib recording with
// a concealed grip slack is made, diagnose names the slack with confidence and writes
// its report, JSON, curves, figure and improved product file (no temporary left); bad
// input (an unknown column, a pull-out without a prepared sample, a missing recording, an unknown entry, an
// effect the test cannot have, a recording that does not overlap the test) gives one error line, exit 2 and no output.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "app_runner.hpp"

namespace {
const std::string kDiagnose = std::string(BG_BINARY_DIR) + "/apps/diagnose";
const std::string kMake = std::string(BG_BINARY_DIR) + "/apps/make_recording";
const std::string kProduct = std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm";

std::string read(const std::string& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
std::string diagnose_prm(const std::string& dir, const std::string& recording, const std::string& test = "single rib",
                         const std::string& extra = "") {
  const std::string p = dir + "/d.prm";
  std::ofstream(p) << "subsection Diagnosis\n  set test = " << test << "\n  set model parameter file = " << kProduct
                   << "\n  set recording = " << recording << "\n  set output directory = " << dir << "/out\n" << extra
                   << "end\n";
  return p;
}
}  // namespace

TEST(DiagnoseApp, FindsAConcealedGripSlack) {
  const std::string dir = bg::testing::scratch_dir("diagnose_app");
  std::ofstream(dir + "/m.prm") << "set test = single rib\nset product file = " << kProduct
                                << "\nset effect = grip slack\nset seed = 31\nset recording = " << dir
                                << "/rec.csv\nset truth = " << dir << "/truth.json\n";
  const auto m = bg::testing::run_app(kMake, dir + "/m.prm");
  ASSERT_EQ(m.status, 0) << m.output;
  EXPECT_NE(read(dir + "/truth.json").find("grip slack"), std::string::npos);
  EXPECT_EQ(read(dir + "/rec.csv").find("slack"), std::string::npos) << "the recording must not name the effect";
  const auto r = bg::testing::run_app(kDiagnose, diagnose_prm(dir, dir + "/rec.csv"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("verdict: explained"), std::string::npos) << r.output;
  for (const char* f : {"report.md", "diagnosis.json", "curves.csv", "improved_SSLA20.prm"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/out/" + f)) << f;
  const std::string json = read(dir + "/out/diagnosis.json");
  EXPECT_NE(json.find("\"named\": \"grip_slack\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"confident\": true"), std::string::npos);
  EXPECT_NE(read(dir + "/out/report.md").find("grip slack"), std::string::npos);
  for (const auto& e : std::filesystem::directory_iterator(dir + "/out"))
    EXPECT_EQ(e.path().string().find(".part"), std::string::npos) << e.path();
}

TEST(DiagnoseApp, BadInput) {
  const std::string dir = bg::testing::scratch_dir("diagnose_bad");
  std::ofstream(dir + "/cols.csv") << "strain [-],torque [N m]\n0,0\n0.01,1\n0.02,2\n0.03,3\n0.04,4\n";
  bg::testing::expect_one_line_error(bg::testing::run_app(kDiagnose, diagnose_prm(dir, dir + "/cols.csv")),
                                     {"unknown column 'torque'", "force"}, dir + "/out");
  std::ofstream(dir + "/neg.csv") << "strain [%],force [N]\n-5,0\n-4,1\n-3,2\n-2,3\n-1,4\n";
  bg::testing::expect_one_line_error(bg::testing::run_app(kDiagnose, diagnose_prm(dir, dir + "/neg.csv")),
                                     {"neg.csv", "does not overlap"}, dir + "/out");
  bg::testing::expect_one_line_error(bg::testing::run_app(kDiagnose, diagnose_prm(dir, dir + "/cols.csv", "pullout")),
                                     {"Pull-out/sample file", "prepared sample"}, dir + "/out");
  bg::testing::expect_one_line_error(bg::testing::run_app(kDiagnose, diagnose_prm(dir, dir + "/none.csv")),
                                     {"Diagnosis/recording", "none.csv"}, dir + "/out");
  bg::testing::expect_one_line_error(
      bg::testing::run_app(kDiagnose, diagnose_prm(dir, dir + "/cols.csv", "single rib", "  set colour = red\n")),
      {"colour"}, dir + "/out");
  std::ofstream(dir + "/m.prm") << "set test = in-plane rotation\nset product file = " << kProduct
                                << "\nset effect = rib plasticity\nset recording = " << dir << "/o/rec.csv\n";
  bg::testing::expect_one_line_error(bg::testing::run_app(kMake, dir + "/m.prm"), {"rib plasticity", "tension"},
                                     dir + "/o");
}
