// The compare_runs app against closed forms: a recording F(d) = 1 - exp(-d / 10) kN and
// a run 10 % stronger differ by 0.1 F, whose RMS over 0-20 mm is
// 0.1 sqrt((20 - 20 (1 - e^-2) + 5 (1 - e^-4)) / 20) = 0.06170 kN and over 20-60 mm
// 0.1 sqrt((40 - 20 (e^-2 - e^-6) + 5 (e^-4 - e^-12)) / 40) = 0.09674 kN; porosities
// 0.4 + 1e-3 d f differ by 1e-4 d, RMS over 0-60 mm 1e-4 sqrt(60^2 / 3). Sampled every
// 0.2 mm the trapezoidal RMS is within 1e-4 of these. A run directory is read through
// its pullout.csv and labelled from its summary.json; bad input gives one error line.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "app_runner.hpp"

namespace {
const std::string kApp = std::string(BG_BINARY_DIR) + "/apps/compare_runs";

void write_curve(const std::string& path, double f, bool as_run, int last = 300, double last_excess = 0.0) {
  std::ofstream o(path);
  o.precision(15);
  o << (as_run ? "time_s,displacement_mm,force_kN,porosity\n" : "displacement_mm,force_kN,porosity\n");
  for (int k = 0; k <= last; ++k) {
    const double d = 0.2 * k + (k == last ? last_excess : 0.0);
    if (as_run) o << 0.01 * k << ',';
    o << d << ',' << f * (1 - std::exp(-d / 10)) << ',' << 0.4 + 1e-3 * d * f << '\n';
  }
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double field(const std::string& json, const std::string& label, const std::string& key) {
  const auto p = json.find("\"label\": \"" + label + "\"");
  const auto q = json.find("\"" + key + "\": ", p);
  return std::stod(json.substr(q + key.size() + 4));
}
}  // namespace

TEST(CompareRunsApp, MetricsMatchTheClosedForms) {
  const std::string dir = bg::testing::scratch_dir("compare_runs");
  write_curve(dir + "/lab.csv", 1.0, false);
  std::filesystem::create_directories(dir + "/run");
  write_curve(dir + "/run/pullout.csv", 1.1, true);
  std::ofstream(dir + "/run/summary.json") << "{\n  \"grid_model\": \"fem\",\n  \"product\": \"SSLA30\",\n"
                                              "  \"surcharge_kN\": 0.5,\n}\n";
  const auto r = bg::testing::run_app(kApp, "--out " + dir + "/out lab=" + dir + "/lab.csv " + dir + "/run");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string js = read_text(dir + "/out/comparison.json");
  const std::string run = "SSLA30 fem 0.5 kN";  // the label from summary.json
  const double lo = 0.1 * std::sqrt((20 - 20 * (1 - std::exp(-2.0)) + 5 * (1 - std::exp(-4.0))) / 20);
  const double hi = 0.1 * std::sqrt((40 - 20 * (std::exp(-2.0) - std::exp(-6.0)) + 5 * (std::exp(-4.0) - std::exp(-12.0))) / 40);
  EXPECT_NEAR(field(js, run, "rms_0_split_kN"), lo, 1e-4);
  EXPECT_NEAR(field(js, run, "rms_split_end_kN"), hi, 1e-4);
  EXPECT_NEAR(field(js, run, "rms_porosity"), 1e-4 * std::sqrt(3600.0 / 3), 1e-6);
  EXPECT_NEAR(field(js, run, "peak_force_kN"), 1.1 * (1 - std::exp(-6.0)), 1e-7);  // written with 8 digits
  EXPECT_NEAR(field(js, run, "displacement_at_peak_mm"), 60.0, 1e-6);
  EXPECT_NEAR(field(js, "lab", "rms_0_split_kN"), 0.0, 1e-12);
  for (const char* f : {"comparison.csv", "compare_force.png", "compare_porosity.png"})
    EXPECT_TRUE(std::filesystem::exists(dir + "/out/" + f)) << f;
}

// A run stopped at the split (20 mm) against a full recording: the 0-20 mm RMS as in
// the closed form above, the range beyond reported as null, exit 0; also when the
// run's last row is 20 mm plus round-off, as coupled_pullout records it (20.00000006 mm:
// a 6e-8 mm "range" beyond the split once gave an RMS of the end values).
TEST(CompareRunsApp, RunEndingAtTheSplit) {
  const std::string dir = bg::testing::scratch_dir("compare_runs_short");
  write_curve(dir + "/lab.csv", 1.0, false);
  write_curve(dir + "/short.csv", 1.1, false, 100);  // 0 .. 20 mm
  const auto r = bg::testing::run_app(kApp, "--out " + dir + "/out lab=" + dir + "/lab.csv short=" + dir + "/short.csv");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string js = read_text(dir + "/out/comparison.json");
  const double lo = 0.1 * std::sqrt((20 - 20 * (1 - std::exp(-2.0)) + 5 * (1 - std::exp(-4.0))) / 20);
  EXPECT_NEAR(field(js, "short", "rms_0_split_kN"), lo, 1e-4);
  EXPECT_NE(js.find("\"rms_split_end_kN\": null"), std::string::npos) << js;
  EXPECT_NE(r.output.find("no common range beyond"), std::string::npos) << r.output;

  write_curve(dir + "/over.csv", 1.1, false, 100, 6e-8);  // 0 .. 20.00000006 mm
  const auto o = bg::testing::run_app(kApp, "--out " + dir + "/out2 lab=" + dir + "/lab.csv over=" + dir + "/over.csv");
  ASSERT_EQ(o.status, 0) << o.output;
  const std::string jo = read_text(dir + "/out2/comparison.json");
  EXPECT_NEAR(field(jo, "over", "rms_0_split_kN"), lo, 1e-4);
  EXPECT_NE(jo.find("\"rms_split_end_kN\": null"), std::string::npos) << jo;
}

// The mean of runs as the reference: runs F = 0.9 and 1.3 (1 - e^-d/10) kN, the second
// as a run directory, sampled every 0.2 mm, have the mean 1.1 F; a recording of 1.1 F lies
// on it (RMS 0 to the CSV's digits), and the member of 1.0 F differs by 0.1 F: the
// closed form above. The mean is written beside the comparison; a mean of one run is refused
// and nothing is written.
TEST(CompareRunsApp, MeanOfRunsIsTheReference) {
  const std::string dir = bg::testing::scratch_dir("compare_runs_mean");
  write_curve(dir + "/a.csv", 0.9, false);
  std::filesystem::create_directories(dir + "/b");
  write_curve(dir + "/b/pullout.csv", 1.3, true);
  write_curve(dir + "/c.csv", 1.1, false);
  write_curve(dir + "/d.csv", 1.0, false);
  const auto r = bg::testing::run_app(kApp, "--out " + dir + "/out fe=mean:" + dir + "/a.csv," + dir + "/b c=" + dir +
                                                "/c.csv d=" + dir + "/d.csv");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string js = read_text(dir + "/out/comparison.json");
  EXPECT_LT(field(js, "c", "rms_0_split_kN"), 1e-8);
  EXPECT_LT(field(js, "c", "rms_split_end_kN"), 1e-8);
  const double lo = 0.1 * std::sqrt((20 - 20 * (1 - std::exp(-2.0)) + 5 * (1 - std::exp(-4.0))) / 20);
  const double hi = 0.1 * std::sqrt((40 - 20 * (std::exp(-2.0) - std::exp(-6.0)) + 5 * (std::exp(-4.0) - std::exp(-12.0))) / 40);
  EXPECT_NEAR(field(js, "d", "rms_0_split_kN"), lo, 1e-4);
  EXPECT_NEAR(field(js, "d", "rms_split_end_kN"), hi, 1e-4);
  EXPECT_NEAR(field(js, "fe", "peak_force_kN"), 1.1 * (1 - std::exp(-6.0)), 1e-6);  // (the JSON's 8 digits)
  EXPECT_TRUE(std::filesystem::exists(dir + "/out/mean_fe.csv"));
  bg::testing::expect_one_line_error(
      bg::testing::run_app(kApp, "--out " + dir + "/o1 m=mean:" + dir + "/a.csv " + dir + "/c.csv"), {"at least two runs"},
      dir + "/o1");
  bg::testing::expect_one_line_error(
      bg::testing::run_app(kApp, "--out " + dir + "/o2 m=mean:" + dir + "/a.csv," + dir + "/c.csv " + dir + "/missing"),
      {"missing", "not found"}, dir + "/o2");
}

TEST(CompareRunsApp, BadInput) {
  const std::string dir = bg::testing::scratch_dir("compare_runs_bad");
  std::ofstream(dir + "/nocol.csv") << "displacement_mm,load\n0,1\n1,2\n";
  write_curve(dir + "/ok.csv", 1.0, false);
  bg::testing::expect_one_line_error(bg::testing::run_app(kApp, "--out " + dir + "/o1 " + dir + "/ok.csv"),
                                     {"at least two"}, dir + "/o1");
  bg::testing::expect_one_line_error(
      bg::testing::run_app(kApp, "--out " + dir + "/o2 " + dir + "/ok.csv " + dir + "/missing"), {"missing", "not found"},
      dir + "/o2");
  bg::testing::expect_one_line_error(
      bg::testing::run_app(kApp, "--out " + dir + "/o3 " + dir + "/ok.csv " + dir + "/nocol.csv"), {"force_kN"},
      dir + "/o3");
}
