// The diagnose and make_recording apps end to end: a synthetic single-rib recording with
// a concealed grip slack is made, diagnose names the slack with confidence and writes
// its report, JSON, curves, figure and improved product file (no temporary left); bad
// input (an unknown column, a pull-out without a prepared sample, a missing recording, an unknown entry, an
// effect the test cannot have, a recording that does not overlap the test) gives one error line, exit 2 and no output.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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

// make_recording records a pull-out run already made (`pull-out curve`, the paper's case
// at paper size: its high-fidelity run takes an hour): the run's rows up to the pull
// distance in SI units, rows whose displacement does not grow skipped, and the noise of
// 1 % of the recorded peak force; bad curves get one error line.
TEST(DiagnoseApp, RecordsAPulloutRunAlreadyMade) {
  const std::string dir = bg::testing::scratch_dir("diagnose_curve");
  {
    std::ofstream c(dir + "/pullout.csv");  // a coupled_pullout pullout.csv's columns, in its order
    c << "time_s,displacement_mm,force_kN,porosity,strain_AB,block_z_m\n";
    for (int i = 0; i <= 300; ++i) {
      const double x = 0.1 * i;  // mm, to 30 mm
      c << 7 + 0.01 * i << "," << x << "," << 0.1 * x << "," << 0.40 + 0.001 * x << ",0.001,0.41\n";
      if (i == 50) c << "7.5," << x << ",9,9,0,0\n";  // a row that does not advance: skipped
    }
  }
  auto make = [&](const std::string& extra, double noise) {
    std::ofstream(dir + "/m.prm") << "set test = pullout\nset pull-out curve = pullout.csv\nset pull distance = 0.02\n"
                                  << "set noise = " << noise << "\nset seed = 7\nset recording = " << dir
                                  << "/o/rec.csv\nset truth = " << dir << "/o/truth.json\n" << extra;
    return bg::testing::run_app(kMake, dir + "/m.prm");
  };
  auto rows = [&]() {
    std::ifstream in(dir + "/o/rec.csv");
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "displacement [m],force [N],porosity [-]");
    std::vector<std::array<double, 3>> v;
    for (std::array<double, 3> r{}; std::getline(in, line);) {
      std::sscanf(line.c_str(), "%lf,%lf,%lf", &r[0], &r[1], &r[2]);
      v.push_back(r);
    }
    return v;
  };
  auto r = make("", 0.0);
  ASSERT_EQ(r.status, 0) << r.output;
  auto v = rows();
  ASSERT_EQ(v.size(), 201u);  // 0 to 20 mm by 0.1 mm, the repeated row gone
  for (std::size_t i = 0; i < v.size(); ++i) {
    const double x = 0.1 * static_cast<double>(i);
    EXPECT_NEAR(v[i][0], 1e-3 * x, 1e-12);
    EXPECT_NEAR(v[i][1], 100.0 * x, 1e-9);
    EXPECT_NEAR(v[i][2], 0.40 + 0.001 * x, 1e-12);
  }
  EXPECT_NE(read(dir + "/o/truth.json").find("pullout.csv"), std::string::npos);
  // 1 % noise of the recorded peak (2 kN at 20 mm, not the 3 kN of the whole curve): the
  // sample standard deviation of 201 draws is within 20 % of 20 N (its own standard error 5 %)
  r = make("", 0.01);
  ASSERT_EQ(r.status, 0) << r.output;
  v = rows();
  ASSERT_EQ(v.size(), 201u);
  double s2 = 0;
  for (std::size_t i = 0; i < v.size(); ++i) s2 += std::pow(v[i][1] - 10.0 * static_cast<double>(i), 2);
  EXPECT_NEAR(std::sqrt(s2 / static_cast<double>(v.size())), 20.0, 4.0);
  std::filesystem::remove_all(dir + "/o");
  // the rib strains recorded too: a column of the curve's strain_AB (BC..DE not in it),
  // the force's and the porosity's values (their noise draws first) as without it
  r = make("set record strains = true\n", 0.01);
  ASSERT_EQ(r.status, 0) << r.output;
  {
    std::ifstream in(dir + "/o/rec.csv");
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "displacement [m],force [N],porosity [-],strain AB [-]");
    std::size_t i = 0;
    double s2 = 0;
    for (std::array<double, 4> q{}; std::getline(in, line) && i < v.size(); ++i) {
      std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &q[0], &q[1], &q[2], &q[3]);
      EXPECT_DOUBLE_EQ(q[1], v[i][1]);
      EXPECT_DOUBLE_EQ(q[2], v[i][2]);
      s2 += std::pow(q[3] - 0.001, 2);
    }
    EXPECT_EQ(i, v.size());
    EXPECT_NEAR(std::sqrt(s2 / static_cast<double>(i)), 0.0, 1e-12);  // a constant strain: no range, no noise
  }
  std::filesystem::remove_all(dir + "/o");
  bg::testing::expect_one_line_error(make("set effect = rolling resistance\n", 0.01),
                                     {"pullout.csv", "effect must be none", "rolling resistance"}, dir + "/o");
  bg::testing::expect_one_line_error(make("set pull distance = 0.04\n", 0.01), {"pullout.csv", "ends at 30", "40"},
                                     dir + "/o");
  bg::testing::expect_one_line_error(make("set pull-out curve = gone.csv\n", 0.01), {"gone.csv", "cannot be opened"},
                                     dir + "/o");
}
