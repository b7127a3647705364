// The prepare_sample app end to end: bad input gives one clear error naming the
// parameter and value, a non-zero exit and no output; a small run writes its results;
// a run stopped part-way and resumed from its checkpoint ends bitwise where an
// uninterrupted run ends.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "app_runner.hpp"
#include "dem/checkpoint.hpp"
#include "dem/linear_contact.hpp"
#include "dem/system.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kApp = std::string(BG_BINARY_DIR) + "/apps/prepare_sample";
const std::string kTiny = std::string(BG_SOURCE_DIR) + "/tests/data/tiny_prepare.prm";

using Result = bg::testing::AppResult;
Result run(const std::string& args) { return bg::testing::run_app(kApp, args); }
std::string scratch(const std::string& name) { return bg::testing::scratch_dir("app_" + name); }

/// A parameter file: the tiny case plus `extra` lines, writing into `outdir`.
std::string prm_with(const std::string& dir, const std::string& outdir, const std::string& extra) {
  std::ifstream in(kTiny);
  std::stringstream s;
  s << in.rdbuf() << "subsection Output\n  set directory = " << outdir << "\nend\n" << extra;
  const std::string path = dir + "/case.prm";
  std::ofstream(path) << s.str();
  return path;
}

void expect_clear_error(const std::string& name, const std::string& extra,
                        const std::vector<std::string>& must_contain) {
  const std::string dir = scratch(name);
  const std::string out = dir + "/out";
  bg::testing::expect_one_line_error(run(prm_with(dir, out, extra)), must_contain, out);
}

}  // namespace

TEST(PrepareSampleInput, UnknownEntry) {
  expect_clear_error("unknown", "subsection Ballast\n  set equivalent diamter = 0.04\nend\n",
                     {"equivalent diamter", "No entry"});
}

TEST(PrepareSampleInput, MalformedLine) {
  expect_clear_error("malformed", "subsection Ballast\n  set density 2600\nend\n",
                     {"Invalid format", "Line <"});
}

TEST(PrepareSampleInput, NegativeSizeAndDensity) {
  expect_clear_error("negdiam", "subsection Ballast\n  set equivalent diameter = -0.04\nend\n",
                     {"'equivalent diameter'", "-0.04", "must be > 0"});
  expect_clear_error("negdens", "subsection Ballast\n  set density = -2600\nend\n",
                     {"'density'", "-2600", "must be > 0"});
  expect_clear_error("notnumber", "subsection Ballast\n  set density = heavy\nend\n",
                     {"heavy", "density"});
}

TEST(PrepareSampleInput, MalformedGradingAndShape) {
  expect_clear_error("grading_order", "subsection Ballast\n  set grading = 40:0, 31.5:100\nend\n",
                     {"'grading'", "40:0, 31.5:100", "sieve sizes must increase"});
  expect_clear_error("grading_pair", "subsection Ballast\n  set grading = 31.5-0, 50-100\nend\n",
                     {"'grading'", "31.5-0", "size:passing"});
  expect_clear_error("grading_end", "subsection Ballast\n  set grading = 31.5:0, 50:90\nend\n",
                     {"'grading'", "100 %"});
  expect_clear_error("elongation", "subsection Ballast\n  set clump shape = angular\n  set elongation = 1.3\nend\n",
                     {"'elongation'", "1.3", "(0, 1]"});
}

TEST(PrepareSampleInput, TimeStepAboveCritical) {
  expect_clear_error("dt", "subsection Solver\n  set time step = 1e-4\nend\n",
                     {"'time step'", "0.0001", "critical"});
}

TEST(PrepareSampleInput, MissingFile) {
  const Result r = run("/nonexistent/params.prm");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("'/nonexistent/params.prm'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("cannot be opened"), std::string::npos) << r.output;
}

TEST(PrepareSampleInput, ResumeWithoutCheckpoint) {
  const std::string dir = scratch("noresume");
  const Result r = run("--resume " + prm_with(dir, dir + "/out", ""));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("checkpoint"), std::string::npos) << r.output;
}

namespace {
bg::dem::System load_sample(const std::string& file) {
  bg::dem::System sys;
  bg::dem::LinearContactParameters p;
  for (int k = 0; k < 4; ++k)  // the app's four models (final and preparation friction)
    sys.add_contact_model(std::make_unique<bg::dem::LinearContact>(p));
  bg::dem::Checkpoint::load(sys, file);
  return sys;
}
}  // namespace

TEST(PrepareSampleRun, WritesResultsAndResumesBitwise) {
  const std::string dir = scratch("run");
  const std::string a = dir + "/a", b = dir + "/b";
  const Result ra = run(prm_with(dir + "", a, ""));
  ASSERT_EQ(ra.status, 0) << ra.output;
  for (const char* f : {"sample.h5", "sample_particles.vtu", "sample_contacts.vtu",
                        "sample_walls.vtu", "preparation.csv", "preparation.pvd", "summary.json"})
    EXPECT_TRUE(fs::exists(a + "/" + f)) << f;
  for (const auto& e : fs::directory_iterator(a))
    EXPECT_EQ(e.path().string().find(".part"), std::string::npos) << "temporary left: " << e.path();
  EXPECT_NE(ra.output.find("clumps"), std::string::npos);

  // Interrupted at an arbitrary step inside a phase, then resumed.
  fs::create_directories(dir + "/bcase");
  const std::string prm_b = prm_with(dir + "/bcase", b, "");
  const Result rb1 = run("--stop-after 1777 " + prm_b);
  ASSERT_EQ(rb1.status, 0) << rb1.output;
  EXPECT_FALSE(fs::exists(b + "/sample.h5"));
  const Result rb2 = run("--resume " + prm_b);
  ASSERT_EQ(rb2.status, 0) << rb2.output;

  const bg::dem::System sa = load_sample(a + "/sample.h5");
  const bg::dem::System sb = load_sample(b + "/sample.h5");
  ASSERT_EQ(sa.n_bodies(), sb.n_bodies());
  ASSERT_GT(sa.n_bodies(), 10u);
  EXPECT_EQ(sa.step_count(), sb.step_count());
  for (std::size_t k = 0; k < sa.n_bodies(); ++k) {
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(sa.body_position()[k][d], sb.body_position()[k][d]) << "body " << k;
      EXPECT_EQ(sa.body_velocity()[k][d], sb.body_velocity()[k][d]) << "body " << k;
      EXPECT_EQ(sa.body_angular_momentum()[k][d], sb.body_angular_momentum()[k][d]) << "body " << k;
    }
    EXPECT_EQ(sa.body_orientation()[k].coeffs(), sb.body_orientation()[k].coeffs()) << "body " << k;
  }
}

// Graded angular ballast through the app: the sizes of the curve, several shapes, and a
// run stopped in the first layer and resumed ends bitwise where the uninterrupted one does
// (the second layer's scaled templates are made again after the resume: the bodies and
// their motion must not notice).
TEST(PrepareSampleRun, GradedAngularBallastResumesBitwise) {
  const std::string dir = scratch("graded");
  const std::string a = dir + "/a", b = dir + "/b";
  const std::string extra =
      "subsection Ballast\n  set clump shape = angular\n  set angular shapes = 4\n"
      "  set grading = 16:0, 20:50, 25:100\nend\n"
      "subsection Solver\n  set time step = 2e-6\nend\n";  // a 16 mm clump's critical step: 2.9e-6 s
  const Result ra = run(prm_with(dir, a, extra));
  ASSERT_EQ(ra.status, 0) << ra.output;
  fs::create_directories(dir + "/bcase");
  const std::string prm_b = prm_with(dir + "/bcase", b, extra);
  ASSERT_EQ(run("--stop-after 1777 " + prm_b).status, 0);
  const Result rb = run("--resume " + prm_b);
  ASSERT_EQ(rb.status, 0) << rb.output;
  const bg::dem::System sa = load_sample(a + "/sample.h5");
  const bg::dem::System sb = load_sample(b + "/sample.h5");
  ASSERT_EQ(sa.n_bodies(), sb.n_bodies());
  ASSERT_GT(sa.n_bodies(), 20u);
  double vmin = 1e300, vmax = 0;
  for (std::size_t k = 0; k < sa.n_bodies(); ++k) {
    const auto& t = sa.templates()[sa.body_template()[k]];
    EXPECT_EQ(t.local.size(), 8u);
    const double d = 2.0 * std::cbrt(t.volume * 3.0 / (4.0 * 3.14159265358979));
    EXPECT_GE(d, 0.016 / 1.015);
    EXPECT_LE(d, 0.025 * 1.015);
    vmin = std::min(vmin, t.volume);
    vmax = std::max(vmax, t.volume);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(sa.body_position()[k][c], sb.body_position()[k][c]) << "body " << k;
    EXPECT_EQ(sa.body_orientation()[k].coeffs(), sb.body_orientation()[k].coeffs()) << "body " << k;
  }
  EXPECT_GT(std::cbrt(vmax / vmin), 1.15);
}
