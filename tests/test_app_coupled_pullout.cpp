// The coupled_pullout app end to end on the reduced box of tests/data/tiny_pullout.prm
// (the CI's variant of the paper's test): bad input is refused before anything is
// written; a run writes every result; the pull-out force balances the particles' force
// on the grid; a run stopped part-way through the pull and resumed ends where an
// uninterrupted run ends; and from the same prepared sample, a halved DEM time step
// leaves the short pull-out curve within the stated tolerance (the grid's mass scaling
// is measured, not asserted: see the last test).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "app_runner.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kApp = std::string(BG_BINARY_DIR) + "/apps/coupled_pullout";
const std::string kTiny = std::string(BG_SOURCE_DIR) + "/tests/data/tiny_pullout.prm";
const std::string kProduct = std::string(BG_SOURCE_DIR) + "/meshes/SSLA30.prm";

using Result = bg::testing::AppResult;
Result run(const std::string& args) { return bg::testing::run_app(kApp, args); }

std::string prm_text(const std::string& outdir, const std::string& extra) {
  std::ifstream in(kTiny);
  std::stringstream s;
  s << in.rdbuf() << "subsection Output\n  set directory = " << outdir << "\nend\n"
    << "subsection Grid\n  set product file = " << kProduct << "\nend\n" << extra;
  return s.str();
}
std::string prm_with(const std::string& dir, const std::string& outdir, const std::string& extra,
                     const std::string& name = "case.prm") {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << prm_text(outdir, extra);
  return path;
}

std::vector<std::map<std::string, double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) head.push_back(h);
  std::vector<std::map<std::string, double>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, double> r;
    std::size_t k = 0;
    for (std::string v; std::getline(ls, v, ',') && k < head.size(); ++k) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      r[head[k]] = end != v.c_str() && *end == '\0' ? x : std::nan("");  // a text column (a phase's name)
    }
    rows.push_back(r);
  }
  return rows;
}

double json_value(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  const std::string t = s.str();
  const auto p = t.find("\"" + key + "\":");
  if (p == std::string::npos) return NAN;
  return std::stod(t.substr(p + key.size() + 3));
}

/// RMS difference of two force curves sampled at the same displacements, over the
/// larger curve's peak.
double rms_over_peak(const std::vector<std::map<std::string, double>>& a,
                     const std::vector<std::map<std::string, double>>& b) {
  double s = 0, peak = 0;
  const std::size_t n = std::min(a.size(), b.size());
  for (std::size_t k = 0; k < n; ++k) {
    const double d = a[k].at("force_kN") - b[k].at("force_kN");
    s += d * d;
    peak = std::max({peak, std::abs(a[k].at("force_kN")), std::abs(b[k].at("force_kN"))});
  }
  return std::sqrt(s / n) / peak;
}

// One full run shared by the tests below (it is the expensive part): CTest runs each
// test in its own process, so the run is kept on disk and reused by a later process if
// it finished and was made by this very binary from this very parameter file (the
// app's size and modification time and the text it ran, in a stamp written after the
// run). The end-to-end test makes it afresh in every suite run (fresh = true), the
// others reuse it. A lock file: held exclusively while the run is checked or made,
// then shared for the life of the process, so a fresh run waits for the readers.
struct FullRun {
  std::string dir, out;
  Result r;
  explicit FullRun(bool fresh) {
    dir = (fs::path(::testing::TempDir()) / "bg_pullout_full").string();
    out = dir + "/out";
    std::error_code ec;
    const std::string key = "app " + std::to_string(fs::file_size(kApp, ec)) + " " +
                            std::to_string(fs::last_write_time(kApp, ec).time_since_epoch().count()) + "\n" +
                            prm_text(out, "");
    const std::string stamp = dir + ".stamp";
    const int lock = ::open((dir + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
    if (lock >= 0) ::flock(lock, LOCK_EX);
    std::ifstream in(stamp);
    std::stringstream had;
    had << in.rdbuf();
    if (!fresh && had.str() == key && fs::exists(out + "/summary.json")) {
      r = {0, "(the full run of an earlier test process, reused)"};
    } else {
      fs::remove(stamp, ec);
      bg::testing::scratch_dir("pullout_full");
      r = run(prm_with(dir, out, ""));
      if (r.status == 0) std::ofstream(stamp) << key;
    }
    if (lock >= 0) ::flock(lock, LOCK_SH);  // kept (the descriptor stays open) until the process ends
  }
};
const FullRun& full_run(bool fresh = false) {
  static FullRun f(fresh);
  return f;
}

}  // namespace

TEST(CoupledPulloutInput, BadInputIsRefusedBeforeAnythingIsWritten) {
  const std::string dir = bg::testing::scratch_dir("pullout_bad");
  struct Case {
    std::string extra;
    std::vector<std::string> words;
  };
  const std::vector<Case> cases = {
      {"subsection Pull-out\n  set pul rate = 1\nend\n", {"pul rate"}},
      {"subsection Pull-out\n  set pull distance = 0.5\nend\n", {"pull distance", "0.5", "into the box"}},
      {"subsection Pull-out\n  set surcharge = -5\nend\n", {"surcharge", "-5"}},
      {"subsection Pull-out\n  set slot height = 0.05\nend\n", {"slot height", "0.05", "diameter"}},
      {"subsection Pull-out\n  set surcharge restraint = -1e5\nend\n", {"surcharge restraint", "-100000", ">= 0"}},
      {"subsection Pull-out\n  set surcharge = 0\n  set surcharge restraint = 1e5\nend\n",
       {"surcharge restraint", "1e5", "without a surcharge block"}},
      {"subsection Pull-out\n  set local damping = 1.2\nend\n", {"Pull-out/local damping", "1.2", "[0, 1)"}},
      {"subsection Pull-out\n  set contact damping ratio = -0.5\nend\n", {"contact damping ratio", "-0.5", "-1"}},
      {"subsection Pull-out\n  set more measurement spheres = 0.1, 0.18, 0.08\nend\n",
       {"more measurement spheres", "0.1, 0.18, 0.08", "x, y, z, R"}},
      {"subsection Pull-out\n  set more measurement spheres = 0.1, 0.18, 0.08, 0.05; 0.1, 0.9, 0.08, 0.05\nend\n",
       {"more measurement spheres", "0.1, 0.9, 0.08, 0.05", "inside the box"}},
      {"subsection Grid\n  set product file = /nonexistent/XX.prm\nend\n", {"product file", "XX.prm"}},
      {"subsection Grid\n  set density scale = 0.5\nend\n", {"density scale", "0.5", ">= 1"}},
      {"subsection Grid\n  set local damping while settling = 1\nend\n", {"local damping while settling", "1", "[0, 1)"}},
      {"subsection Box\n  set size x = 0.05\nend\n", {"product file", "does not fit"}},
      {"subsection Sample\n  set sample file = /nonexistent/sample.h5\nend\n", {"sample file", "not found"}},
      {"subsection Sample\n  set sample grid = conform\nend\n", {"sample grid", "conform", "sample file", "bonded"}},
      {"subsection Solver\n  set time step = 1e-3\nend\n", {"time step"}},
  };
  int k = 0;
  for (const Case& c : cases) {
    const std::string out = dir + "/out" + std::to_string(k);
    const std::string prm = prm_with(dir, out, c.extra, "bad" + std::to_string(k++) + ".prm");
    bg::testing::expect_one_line_error(run(prm), c.words, out);
  }
}

// The main job's default parameter file (the README's first command) is read without
// an error and its run starts: ten steps of the preparation, then a clean stop that
// offers --resume (its grid product given by absolute path, its output in a scratch
// folder; everything else as the file says).
TEST(CoupledPulloutInput, DefaultParameterFileIsValid) {
  const std::string dir = bg::testing::scratch_dir("pullout_default_prm");
  std::ifstream in(std::string(BG_SOURCE_DIR) + "/apps/coupled_pullout/coupled_pullout.prm");
  std::stringstream text;
  text << in.rdbuf() << "subsection Grid\n  set product file = " << kProduct << "\nend\n"
       << "subsection Output\n  set directory = " << dir << "/out\nend\n";
  ASSERT_GT(text.str().size(), 1000u);
  std::ofstream(dir + "/default.prm") << text.str();
  const Result r = run("--stop-after 10 " + dir + "/default.prm");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("--resume"), std::string::npos) << r.output;
}

// The shipped bond set of the bonded SSLA30 with the FE grid's stiffness
// (bonded_grid_SSLA30_as_fe.prm), included at the end of the default file with the
// bonded grid: the run starts; and its bonds are what the run reads: with the default
// density scale of 100 after the include, its stiffer bonds are refused for the time
// step (they shorten the grid balls' critical step to 3.24e-6 s; Table 2's pass).
TEST(CoupledPulloutInput, BondedGridAsTheFeGridIncludes) {
  const std::string dir = bg::testing::scratch_dir("pullout_bonded_as_fe");
  std::ifstream in(std::string(BG_SOURCE_DIR) + "/apps/coupled_pullout/coupled_pullout.prm");
  std::stringstream base;
  base << in.rdbuf() << "subsection Grid\n  set model = bonded\n  set product file = " << kProduct << "\nend\n";
  const std::string include =
      "include " + std::string(BG_SOURCE_DIR) + "/apps/coupled_pullout/bonded_grid_SSLA30_as_fe.prm\n";
  std::ofstream(dir + "/as_fe.prm") << base.str() << "subsection Output\n  set directory = " << dir
                                    << "/out\nend\n" << include;
  const Result r = run("--stop-after 10 " + dir + "/as_fe.prm");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("--resume"), std::string::npos) << r.output;
  std::ofstream(dir + "/light.prm") << base.str() << "subsection Output\n  set directory = " << dir
                                    << "/light\nend\n" << include
                                    << "subsection Bonded grid\n  set density scale = 100\nend\n";
  bg::testing::expect_one_line_error(run(dir + "/light.prm"), {"Bonded grid/density scale", "100", "at least"},
                                     dir + "/light");
  // the grid with the FE sections too (one rib layer, three junction layers, the ballast
  // contact at 1e7 N/m): it starts; at density scale 400, which the file above allows,
  // its stiffer junction bonds (kn A 1.06e7 N/m, twice the two-layer set's: the section
  // has half the chains) and ballast contact are refused for the time step (minimum ~480)
  const std::string sections =
      "include " + std::string(BG_SOURCE_DIR) + "/apps/coupled_pullout/bonded_grid_SSLA30_as_fe_sections.prm\n";
  std::ofstream(dir + "/sections.prm") << base.str() << "subsection Output\n  set directory = " << dir
                                       << "/sections\nend\n" << sections;
  const Result rs = run("--stop-after 10 " + dir + "/sections.prm");
  EXPECT_EQ(rs.status, 0) << rs.output;
  std::ofstream(dir + "/sections_light.prm") << base.str() << "subsection Output\n  set directory = " << dir
                                             << "/sections_light\nend\n" << sections
                                             << "subsection Bonded grid\n  set density scale = 400\nend\n";
  bg::testing::expect_one_line_error(run(dir + "/sections_light.prm"),
                                     {"Bonded grid/density scale", "400", "at least"}, dir + "/sections_light");
}

TEST(CoupledPullout, ReducedBoxRunsEndToEndAndTheForcesBalance) {
  const FullRun& f = full_run(true);  // made afresh in every suite run
  ASSERT_EQ(f.r.status, 0) << f.r.output;
  for (const char* file : {"pullout.csv", "pullout.png", "porosity.png", "strains.png", "contact_network.csv",
                           "contact_network.png", "grid_deformation.csv", "grid_deformation.png", "summary.json",
                           "lower_half.h5", "sample.h5", "pullout.pvd", "grid.pvd", "contacts.pvd",
                           "snapshots/grid_0.vtu", "snapshots/particles_2.vtu"})
    EXPECT_TRUE(fs::exists(f.out + "/" + file)) << file;
  auto rows = read_csv(f.out + "/pullout.csv");
  ASSERT_EQ(rows.size(), 11u);  // 0, 0.5, ..., 5 mm
  EXPECT_NEAR(rows.back()["displacement_mm"], 5.0, 1e-6);
  // the grid is pulled out against the ballast: the force grows from its pre-pull value
  EXPECT_GT(rows.back()["force_kN"], rows.front()["force_kN"] + 0.01);
  // quasi-static balance of the grid: the clamp force is the particles' pull on the
  // grid (both sampled at one instant: the light grid's vibration makes single rows
  // differ; over the pull the means agree within 10 % and the damping drag c M v)
  double F = 0, C = 0;
  for (std::size_t k = 2; k < rows.size(); ++k) {
    F += rows[k]["force_kN"];
    C -= rows[k]["contact_force_y_kN"];
  }
  EXPECT_NEAR(F, C, 0.1 * std::abs(F) + (rows.size() - 2) * 0.01);
  // the junctions' in-plane rotations (the angle of the paper's rotation test) are
  // recorded for the FE grid: the root mean square at most the largest, the summary's
  // largest that of the rows
  double largest = 0.0;
  for (auto& w : rows) {
    ASSERT_TRUE(std::isfinite(w["junction_rotation_max_deg"]));
    EXPECT_GE(w["junction_rotation_rms_deg"], 0.0);
    EXPECT_LE(w["junction_rotation_rms_deg"], w["junction_rotation_max_deg"]);
    largest = std::max(largest, w["junction_rotation_max_deg"]);
  }
  EXPECT_GT(largest, 0.0);
  const std::string js = f.out + "/summary.json";
  EXPECT_NEAR(json_value(js, "junction_rotation_max_deg"), largest, 1e-6 * largest);
  EXPECT_NEAR(json_value(js, "surcharge_kN"), 0.1, 1e-12);
  EXPECT_GT(json_value(js, "peak_force_kN"), 0.0);
  EXPECT_EQ(json_value(js, "broken_elements"), 0.0);
  // vertical stress at the grid: the ballast above it (~half the sample) and the block
  const double p = json_value(js, "vertical_stress_at_grid_Pa");
  EXPECT_GT(p, 100.0 / 0.072);
  EXPECT_LT(p, 100.0 / 0.072 + 0.16 * 1700 * 9.81);
  EXPECT_GT(json_value(js, "inertial_number"), 0.0);
  // the preparation's time series of both halves (what ended each settling phase: the
  // unbalanced-force ratio, or the phase's time limit): in time order, the upper half's
  // after the lower half's and its bed higher, the energy finite, the ratio too once the
  // clumps touch
  const auto lower = read_csv(f.out + "/preparation_lower.csv"), upper = read_csv(f.out + "/preparation_upper.csv");
  ASSERT_GT(lower.size(), 10u);
  ASSERT_GT(upper.size(), 10u);
  EXPECT_GE(upper.front().at("time_s"), lower.back().at("time_s"));
  for (const auto* h : {&lower, &upper})
    for (std::size_t k = 0; k < h->size(); ++k) {
      const auto& w = (*h)[k];
      if (k) {
        EXPECT_GE(w.at("time_s"), (*h)[k - 1].at("time_s"));
      }
      EXPECT_GE(w.at("kinetic_energy_J"), 0.0);
      if (std::isfinite(w.at("unbalanced_ratio"))) {
        EXPECT_GE(w.at("unbalanced_ratio"), 0.0);
      } else {  // not defined while the generated clumps touch nothing yet
        EXPECT_EQ(w.at("contacts"), 0.0);
      }
    }
  EXPECT_TRUE(std::isfinite(lower.back().at("unbalanced_ratio")));
  EXPECT_TRUE(std::isfinite(upper.back().at("unbalanced_ratio")));
  EXPECT_GT(upper.back().at("bed_height_m"), lower.back().at("bed_height_m") + 0.02);
  std::ifstream up_text(f.out + "/preparation_upper.csv");
  std::stringstream ut;
  ut << up_text.rdbuf();
  EXPECT_NE(ut.str().find(",cycle to equilibrium"), std::string::npos);
}

TEST(CoupledPullout, StoppedAndResumedRunEndsWhereTheUninterruptedOneEnds) {
  const FullRun& f = full_run();
  ASSERT_EQ(f.r.status, 0) << f.r.output;
  const std::string dir = bg::testing::scratch_dir("pullout_resume");
  const std::string out = dir + "/out";
  // from the prepared sample: stop in the pull, then resume; two more measurement
  // spheres, the first where the Preparation section's is, the second half its size
  // above it (their columns go through the checkpoint too)
  const std::string from = "subsection Sample\n  set sample file = " + f.out +
                           "/sample.h5\nend\nsubsection Pull-out\n  set more measurement spheres = 0.1, 0.18, "
                           "0.08, 0.06; 0.1, 0.18, 0.11, 0.03\nend\n";
  const std::string prm = prm_with(dir, out, from);
  const std::string ref_dir = bg::testing::scratch_dir("pullout_resume_ref");
  const Result ref = run(prm_with(ref_dir, ref_dir + "/out", from));
  ASSERT_EQ(ref.status, 0) << ref.output;
  const Result a = run("--stop-after 6000 " + prm);
  ASSERT_EQ(a.status, 0) << a.output;
  EXPECT_NE(a.output.find("--resume"), std::string::npos) << a.output;
  const Result b = run("--resume " + prm);
  ASSERT_EQ(b.status, 0) << b.output;
  std::ifstream x(out + "/pullout.csv"), y(ref_dir + "/out/pullout.csv");
  std::stringstream sx, sy;
  sx << x.rdbuf();
  sy << y.rdbuf();
  EXPECT_EQ(sx.str(), sy.str());
  EXPECT_GT(sx.str().size(), 100u);
  // the sphere placed as the first gives its porosity to the digit; the smaller one its
  // own, a porosity
  const auto rows = read_csv(out + "/pullout.csv");
  ASSERT_GT(rows.size(), 5u);
  bool differs = false;
  for (const auto& w : rows) {
    EXPECT_EQ(w.at("porosity_2"), w.at("porosity"));
    EXPECT_GT(w.at("porosity_3"), 0.0);
    EXPECT_LT(w.at("porosity_3"), 1.0);
    differs = differs || std::abs(w.at("porosity_3") - w.at("porosity")) > 1e-3;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(json_value(out + "/summary.json", "porosity_min"),
              json_value(out + "/summary.json", "more_measurement_spheres\": [{\"centre_m\": [0.1, 0.18, 0.08], "
                                                "\"radius_m\": 0.06, \"porosity_min"),
              1e-12);
  // scripts/porosity_ensemble.py over the two runs: the sphere placed as the first turns
  // where the first does, in each run and in their mean
  const Result e = bg::testing::run_app(
      "python3", std::string(BG_SOURCE_DIR) + "/scripts/porosity_ensemble.py " + out + " " + ref_dir + "/out");
  ASSERT_EQ(e.status, 0) << e.output;
  auto block = [&](const std::string& head) {  // the sphere's lines after the header line
    const auto p = e.output.find(head + "\n");
    EXPECT_NE(p, std::string::npos) << e.output;
    if (p == std::string::npos) return std::string();
    const auto q = e.output.find("\n\n", p);
    return e.output.substr(p + head.size(), q == std::string::npos ? std::string::npos : q - p - head.size());
  };
  const std::string first = block("the first sphere (Preparation/measurement sphere)");
  EXPECT_NE(first.find("mean of the 2"), std::string::npos) << e.output;
  EXPECT_EQ(block("sphere 2: centre 0.1, 0.18, 0.08 m, R 0.06 m"), first);
  EXPECT_NE(block("sphere 3: centre 0.1, 0.18, 0.11 m, R 0.03 m"), first);
}

// The time step: from the same sample, the DEM step halved changes the mean pull-out
// force over 1-5 mm by less than 25 %. A granular assembly is chaotic: any change of the
// step changes the contact sequence, so the curves are compared as curves, not bitwise;
// in this 190-clump box with ~10 grid contacts and ~40 N of pull, single rows differ by
// 10-20 N, hence the tolerance on the mean.
// The grid's mass scaling is measured here too (density scale 25 instead of 100) but NOT
// asserted: at this box's 50 mm/s it moved the mean force by ~-28 % (issue 5 note), so
// whether the scale of 100 is converged is an open question, printed for the record.
TEST(CoupledPullout, HalvedStepLeavesTheCurveAndMassScalingIsMeasured) {
  const FullRun& f = full_run();
  ASSERT_EQ(f.r.status, 0) << f.r.output;
  const auto base = read_csv(f.out + "/pullout.csv");
  const std::string sample = "subsection Sample\n  set sample file = " + f.out + "/sample.h5\nend\n";
  const std::string d1 = bg::testing::scratch_dir("pullout_heavy");
  const Result heavy = run(prm_with(d1, d1 + "/out", sample + "subsection Grid\n  set density scale = 25\nend\n"));
  ASSERT_EQ(heavy.status, 0) << heavy.output;
  const std::string d2 = bg::testing::scratch_dir("pullout_halfdt");
  const Result half = run(prm_with(d2, d2 + "/out", sample + "subsection Solver\n  set time step = 2.5e-6\nend\n"));
  ASSERT_EQ(half.status, 0) << half.output;
  const double e_heavy = rms_over_peak(base, read_csv(d1 + "/out/pullout.csv"));
  const double e_half = rms_over_peak(base, read_csv(d2 + "/out/pullout.csv"));
  auto mean_force = [](const std::vector<std::map<std::string, double>>& r) {
    double s = 0;
    int n = 0;
    for (const auto& row : r)
      if (row.at("displacement_mm") >= 1.0 - 1e-9) {
        s += row.at("force_kN");
        ++n;
      }
    return s / n;
  };
  const double m0 = mean_force(base), m1 = mean_force(read_csv(d1 + "/out/pullout.csv")),
               m2 = mean_force(read_csv(d2 + "/out/pullout.csv"));
  std::printf("[ info ] 5 mm pull-out curve, RMS difference over the peak: grid x4 lighter %.3f, dt/2 %.3f; "
              "mean force over 1-5 mm %.4f / %.4f / %.4f kN\n",
              e_heavy, e_half, m0, m1, m2);
  EXPECT_NEAR(m2, m0, 0.25 * m0);
  EXPECT_GT(m1, 0.0);  // the lighter grid is still pulled against the ballast
  (void)e_heavy;
  (void)e_half;
}

// The surcharge held by a stiff load train (Pull-out/surcharge restraint = k): on this
// box the ballast contracts under the 0.1 kN block through the 5 mm pull (the block
// sinks ~3 mm), so the spring k (z0 - z) takes up part of the block's weight and the
// block sinks less; at k = 30 kN/m a 1 mm settlement takes up 30 N of the 100 N. The
// run on the same sample must therefore end with the block higher than the dead-weight
// run, the upward force implied by its settlement below the weight until the spring
// carries it all, and summary.json must state the restraint.
namespace {
// A pull on the full run's sample with `pullout_entries` set in Pull-out: its rows, and
// the full run's (its output folder in `dir`).
struct PullOnSample {
  std::vector<std::map<std::string, double>> base, rows;
  std::string dir;
};
PullOnSample pull_on_full_sample(const std::string& name, const std::string& pullout_entries,
                                 const std::string& extra = "") {
  const FullRun& f = full_run();
  EXPECT_EQ(f.r.status, 0) << f.r.output;
  PullOnSample p;
  p.base = read_csv(f.out + "/pullout.csv");
  p.dir = bg::testing::scratch_dir(name);
  const Result r = run(prm_with(p.dir, p.dir + "/out", "subsection Sample\n  set sample file = " + f.out +
                                                           "/sample.h5\nend\nsubsection Pull-out\n" +
                                                           pullout_entries + "end\n" + extra));
  EXPECT_EQ(r.status, 0) << r.output;
  if (r.status == 0) p.rows = read_csv(p.dir + "/out/pullout.csv");
  return p;
}
}  // namespace

TEST(CoupledPullout, SurchargeRestraintCarriesPartOfTheBlock) {
  const PullOnSample p = pull_on_full_sample("pullout_restraint", "  set surcharge restraint = 3e4\n");
  ASSERT_FALSE(p.rows.empty());
  const auto& base = p.base;
  const auto& rows = p.rows;
  const std::string& d = p.dir;
  ASSERT_EQ(rows.size(), base.size());
  const double z0 = base.front().at("block_z_m");
  EXPECT_DOUBLE_EQ(rows.front().at("block_z_m"), z0);  // the same state when the pull starts
  const double sink_free = z0 - base.back().at("block_z_m"), sink_held = z0 - rows.back().at("block_z_m");
  std::printf("[ info ] block settlement over the 5 mm pull: dead weight %.3f mm, held at 30 kN/m %.3f mm "
              "(spring force %.1f N of 100 N); mean force %.4f / %.4f kN\n",
              1e3 * sink_free, 1e3 * sink_held, 3e4 * sink_held,
              [&] { double s = 0; for (const auto& r : base) s += r.at("force_kN"); return s / base.size(); }(),
              [&] { double s = 0; for (const auto& r : rows) s += r.at("force_kN"); return s / rows.size(); }());
  EXPECT_GT(sink_free, 1e-3);  // the premise: the ballast contracts on this box
  EXPECT_LT(sink_held, sink_free);
  std::ifstream js(d + "/out/summary.json");
  const std::string text((std::istreambuf_iterator<char>(js)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"surcharge_restraint_kN_m\": 30"), std::string::npos) << text;
}

// Front-wall friction (Pull-out/front wall friction; the paper's front wall is the two
// frictionless walls around the slot): particles on the front wall then shear it along
// z. Every contact obeys Coulomb, so the total shear is at most mu times the total normal
// force; the frictionless front wall (the full run, the same sample) carries none
// beyond what contacts on the slot's edges give (until session 10 it carried a third of
// its normal force: the upper half's preparation had given the slot walls the box walls'
// friction, which this test found). With mu = 0.6 the ballast, which settles ~3 mm along
// the wall in the 5 mm pull, must mobilise a clear share of it (here about half).
TEST(CoupledPullout, FrontWallFrictionShearsTheFrontWall) {
  // (and without the PNG figures, Output/plots = false: the curves and the summary only)
  const PullOnSample p = pull_on_full_sample("pullout_front_wall", "  set front wall friction = 0.6\n",
                                             "subsection Output\n  set plots = false\nend\n");
  ASSERT_FALSE(p.rows.empty());
  for (const char* png : {"pullout.png", "porosity.png", "strains.png", "contact_network.png", "grid_deformation.png"})
    EXPECT_FALSE(fs::exists(p.dir + "/out/" + png)) << png;
  for (const char* file : {"pullout.csv", "contact_network.csv", "grid_deformation.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(p.dir + "/out/" + file)) << file;
  const auto& base = p.base;
  const auto& rows = p.rows;
  ASSERT_EQ(rows.size(), base.size());
  double mobilised = 0, smooth = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const double N = rows[i].at("front_wall_normal_kN"), T = rows[i].at("front_wall_shear_kN");
    std::printf("[ info ] %.1f mm: front wall normal %.4f kN, shear %.4f kN (frictionless run: %.4f / %.4f)\n",
                rows[i].at("displacement_mm"), N, T, base[i].at("front_wall_normal_kN"),
                base[i].at("front_wall_shear_kN"));
    EXPECT_LE(std::abs(T), 0.6 * N + 1e-6) << i;
    if (N > 0) mobilised = std::max(mobilised, std::abs(T) / (0.6 * N));
    if (base[i].at("front_wall_normal_kN") > 0)
      smooth = std::max(smooth, std::abs(base[i].at("front_wall_shear_kN")) / base[i].at("front_wall_normal_kN"));
  }
  EXPECT_GT(mobilised, 0.3);
  EXPECT_LT(smooth, 0.1);
}

// The ballast's damping for the test (Pull-out/local damping, contact damping ratio):
// from the block's placement on, Cundall's alpha off and contact dashpots at 0.3 instead
// of the preparation's alpha = 0.7 without dashpots (the README's rate study: on the
// paper's box this makes the force independent of the pull rate). The run must use them
// (summary.json gives the laws in use at the end, the full run's give the preparation's),
// and with only the dashpots to dissipate, this small, fast-pulled box keeps more kinetic
// energy through the pull (session 16: 30 times more; asserted: more than twice).
TEST(CoupledPullout, PullOutDampingReplacesThePreparations) {
  const PullOnSample p = pull_on_full_sample("pullout_damping", "  set local damping = 0\n  set contact damping ratio = 0.3\n",
                                             "subsection Output\n  set plots = false\nend\n");
  ASSERT_FALSE(p.rows.empty());
  ASSERT_EQ(p.rows.size(), p.base.size());
  const std::string js = p.dir + "/out/summary.json", base_js = full_run().out + "/summary.json";
  EXPECT_EQ(json_value(js, "ballast_local_damping"), 0.0);
  EXPECT_EQ(json_value(js, "ballast_contact_damping_ratio"), 0.3);
  EXPECT_EQ(json_value(base_js, "ballast_local_damping"), 0.7);
  EXPECT_EQ(json_value(base_js, "ballast_contact_damping_ratio"), 0.0);
  double ke = 0, ke_base = 0;
  for (std::size_t i = 1; i < p.rows.size(); ++i) {
    ke += p.rows[i].at("kinetic_energy_J");
    ke_base += p.base[i].at("kinetic_energy_J");
  }
  std::printf("[ info ] mean kinetic energy in the pull: dashpots %.3g J, local damping %.3g J\n",
              ke / (p.rows.size() - 1), ke_base / (p.rows.size() - 1));
  EXPECT_GT(ke, 2 * ke_base);
}

// The ballast - FE rib contact stiffness (Grid/contact stiffness; 0: the ballast's own,
// Contact/normal stiffness = 1e8 N/m here): at 2e6 N/m, a polypropylene rib's Hertz
// stiffness and the bonded grid's series rule, the run on the same sample must use it
// (summary.json), and its ribs, 50 times softer in contact, must give a curve of its own
// (the run is otherwise the full run's, which it would repeat to the bit).
TEST(CoupledPullout, RibContactStiffnessIsTheGridsOwn) {
  const PullOnSample p = pull_on_full_sample("pullout_rib_stiffness", "",
                                             "subsection Grid\n  set contact stiffness = 2e6\nend\n"
                                             "subsection Output\n  set plots = false\nend\n");
  ASSERT_FALSE(p.rows.empty());
  ASSERT_EQ(p.rows.size(), p.base.size());
  EXPECT_EQ(json_value(p.dir + "/out/summary.json", "ballast_grid_contact_stiffness_N_m"), 2e6);
  EXPECT_EQ(json_value(full_run().out + "/summary.json", "ballast_grid_contact_stiffness_N_m"), 1e8);
  double diff = 0;
  for (std::size_t i = 0; i < p.rows.size(); ++i)
    diff = std::max(diff, std::abs(p.rows[i].at("force_kN") - p.base[i].at("force_kN")));
  std::printf("[ info ] rib contact 2e6 N/m against 1e8 N/m: largest force difference %.4f kN\n", diff);
  EXPECT_GT(diff, 0.0);
}

// The bonded-ball grid (set model = bonded) on the same ballast: from the FE run's
// lower_half.h5 the bonded grid is laid, the upper half made on it, the block put on
// and the clamp pulled. Checked: every output; no bond lost on the way (the DEM
// re-sorts its bodies every few hundred steps: the bonds must follow); the grid's force
// balance - the clamp force against the particles' and the walls' forces on the grid
// (the means over the pull agree within 10 % and the damping drag c M v of the 1.4 kg
// scaled grid, ~1.4 N per row at 50 mm/s); a stop and resume in the pull that ends
// bitwise where the uninterrupted run ends; and compare_runs on the two grids' curves.
// (The two grids' forces are printed, not compared: in this 190-clump box they differ by
// the grids' geometry; the comparison at the paper's size is in the README.)
namespace {
struct BondedRun {
  std::string dir, out;
  Result r;
  BondedRun() {
    const FullRun& f = full_run();
    dir = bg::testing::scratch_dir("pullout_bonded");
    out = dir + "/out";
    r = run(prm_with(dir, out,
                     "subsection Grid\n  set model = bonded\nend\nsubsection Sample\n  set lower half file = " + f.out +
                         "/lower_half.h5\nend\n"));
  }
};
const BondedRun& bonded_run() {
  static BondedRun b;
  return b;
}
}  // namespace

TEST(CoupledPulloutBonded, SameLowerHalfRunsEndToEndForcesBalanceAndResumes) {
  const BondedRun& b = bonded_run();
  ASSERT_EQ(b.r.status, 0) << b.r.output;
  for (const char* file : {"pullout.csv", "pullout.png", "summary.json", "sample.h5", "grid_deformation.png",
                           "contact_network.png", "snapshots/grid_0.vtu", "grid.pvd"})
    EXPECT_TRUE(fs::exists(b.out + "/" + file)) << file;
  const std::string js = b.out + "/summary.json";
  std::ifstream in(js);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("\"grid_model\": \"bonded\""), std::string::npos);
  // bonds at laying (log line) == bonds at the end (summary), none broken
  const auto laid = b.r.output.find("parallel bonds)");
  ASSERT_NE(laid, std::string::npos) << b.r.output;
  const auto comma = b.r.output.rfind(", ", laid);
  const int bonds_laid = std::stoi(b.r.output.substr(comma + 2));
  const auto g = ss.str().find("bonded balls, ");
  ASSERT_NE(g, std::string::npos);
  EXPECT_EQ(std::stoi(ss.str().substr(g + 14)), bonds_laid);
  EXPECT_EQ(json_value(js, "broken_elements"), 0.0);
  auto rows = read_csv(b.out + "/pullout.csv");
  ASSERT_EQ(rows.size(), 11u);
  double F = 0, C = 0;
  for (std::size_t k = 2; k < rows.size(); ++k) {
    F += rows[k]["force_kN"];
    C -= rows[k]["contact_force_y_kN"] + rows[k]["wall_force_y_kN"];
  }
  // The clamp force less the ballast's and the walls' on the grid is the grid's drag and
  // its inertia, F - C = c M v_mean + M dv_mean/dt, summed over the rows from 1 to 5 mm.
  // The drag is at most c M v (20 /s, the scaled mass, the pull rate). The inertia is not
  // zero: the grid is set moving from the clamp back, its mean velocity rising towards v
  // through the window (with the drag off, one thread: F - C 0.7 N a row on the mean, a
  // pull of 2.2 N); averaged over the window's 0.08 s it is at most M v / 0.08 s a row
  // (the mean velocity rising from 0 to v within it), 0.9 N at this mass scaling. The
  // ballast's force left out (C = 0) or its sign turned would exceed the bound by 0.015
  // kN or more.
  const double M = json_value(js, "grid_mass_kg"), v = 0.05, window = 0.004 / v;
  const double drag = 20 * M * v * 1e-3, inertia = M * v / window * 1e-3;  // [kN]
  EXPECT_NEAR(F, C, 0.1 * std::abs(F) + (rows.size() - 2) * (drag + inertia));
  EXPECT_GT(F, 0.0);
  EXPECT_LT(json_value(js, "grid_mass_kg"), 5.0);  // density scale 100 of a ~14 g grid
  const auto fe = read_csv(full_run().out + "/pullout.csv");
  double Ffe = 0;
  for (std::size_t k = 2; k < fe.size(); ++k) Ffe += fe[k].at("force_kN");
  std::printf("[ info ] reduced box, mean pull-out force over 1-5 mm: FE grid %.4f kN, bonded grid %.4f kN\n",
              Ffe / (fe.size() - 2), F / (rows.size() - 2));
  // the comparison command on the two runs
  const std::string cmp = b.dir + "/cmp";
  const Result c = bg::testing::run_app(std::string(BG_BINARY_DIR) + "/apps/compare_runs",
                                        "--out " + cmp + " --split 2.5 fem=" + full_run().out + " bonded=" + b.out);
  ASSERT_EQ(c.status, 0) << c.output;
  EXPECT_TRUE(fs::exists(cmp + "/compare_force.png"));
  EXPECT_TRUE(fs::exists(cmp + "/comparison.csv"));

  // stopped in the pull and resumed: bitwise the uninterrupted run (one test with the
  // above: each CTest process would make the samples again). These runs on the sample
  // give its grid stiffer LD bonds (1.43 times Table 2's kn, their k A still below the
  // ballast contact's, so the grid's critical step is the same): the sample's grid takes the
  // file's bond set (logged, in summary.json), and the curve is no longer the run's that
  // made the sample, which it repeats to the bit with the same set. They also scale the
  // grid's mass by 150 instead of the sample's 100: the grid's (scaled) mass must be 1.5
  // times the sample's.
  const std::string sample = "subsection Grid\n  set model = bonded\nend\nsubsection Sample\n  set sample file = " +
                             b.out + "/sample.h5\nend\n"
                             "subsection Bonded grid\n  set density scale = 150\n"
                             "  subsection LD bonds\n    set normal stiffness = 6e11\n  end\nend\n";
  const std::string dir = bg::testing::scratch_dir("pullout_bonded_resume");
  const std::string prm = prm_with(dir, dir + "/out", sample);
  const std::string ref_dir = bg::testing::scratch_dir("pullout_bonded_resume_ref");
  const Result ref = run(prm_with(ref_dir, ref_dir + "/out", sample));
  ASSERT_EQ(ref.status, 0) << ref.output;
  EXPECT_NE(ref.output.find("takes this file's bond set:\nLD bonds: kn 4.2e+11 -> 6e+11 Pa/m"), std::string::npos)
      << ref.output;
  EXPECT_EQ(ref.output.find("TD bonds: kn"), std::string::npos) << ref.output;  // unchanged sets are not listed
  EXPECT_EQ(json_value(js, "kn_Pa_m"), 4.2e11);                // the first set in bond_set: LD
  EXPECT_EQ(json_value(ref_dir + "/out/summary.json", "kn_Pa_m"), 6e11);
  EXPECT_NEAR(json_value(ref_dir + "/out/summary.json", "grid_mass_kg"), 1.5 * json_value(js, "grid_mass_kg"),
              1e-9 * json_value(js, "grid_mass_kg"));
  const auto stiff = read_csv(ref_dir + "/out/pullout.csv");
  ASSERT_EQ(stiff.size(), rows.size());
  double change = 0;
  for (std::size_t k = 0; k < rows.size(); ++k)
    change = std::max(change, std::abs(stiff[k].at("force_kN") - rows[k].at("force_kN")));
  std::printf("[ info ] bonded grid with 1.43 times the LD bonds' kn and density scale 150 on the same sample: "
              "largest force change %.4f kN\n",
              change);
  EXPECT_GT(change, 0.0);
  const Result a = run("--stop-after 6000 " + prm);
  ASSERT_EQ(a.status, 0) << a.output;
  const Result r = run("--resume " + prm);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream x(dir + "/out/pullout.csv"), y(ref_dir + "/out/pullout.csv");
  std::stringstream sx, sy;
  sx << x.rdbuf();
  sy << y.rdbuf();
  EXPECT_EQ(sx.str(), sy.str());
  EXPECT_GT(sx.str().size(), 100u);
}

TEST(CoupledPulloutInput, BondedGridTooLightForTheTimeStepIsRefused) {
  const std::string dir = bg::testing::scratch_dir("pullout_bonded_bad");
  const std::string out = dir + "/out";
  const std::string prm = prm_with(dir, out, "subsection Grid\n  set model = bonded\nend\n"
                                             "subsection Bonded grid\n  set density scale = 2\nend\n");
  bg::testing::expect_one_line_error(run(prm), {"Bonded grid/density scale", "2", "at least"}, out);
}

// Sample grid = conform: the bonded grid pulled out of the FE run's own sample, the very
// same ballast, laid in the FE grid's shape as the sample was saved (coupling/
// fe_grid_shape.hpp, tested on closed-form shapes in test_bonded_grid.cpp). Its strains
// A..E at the pull's start are then the FE run's: both read after their own settling
// under the block, on the same ballast, from the same shape. The grid is the one with
// the FE sections (one rib layer, three junction layers); Table 2's two-layer grid,
// twice as thick as the FE ribs, would cut more than a ball's radius into the stones
// resting on them, and is refused.
TEST(CoupledPulloutBonded, ConformedToTheFeSampleStartsInItsShape) {
  const FullRun& f = full_run();
  ASSERT_EQ(f.r.status, 0) << f.r.output;
  const std::string dir = bg::testing::scratch_dir("pullout_conform");
  const std::string conform = "subsection Grid\n  set model = bonded\nend\nsubsection Sample\n  set sample file = " +
                              f.out + "/sample.h5\n  set sample grid = conform\nend\n";
  bg::testing::expect_one_line_error(run(prm_with(dir, dir + "/thick", conform, "thick.prm")),
                                     {"sample grid", "conform", "into the ballast", "at most a radius"},
                                     dir + "/thick");
  const Result r = run(prm_with(dir, dir + "/out",
                                conform + "include " + std::string(BG_SOURCE_DIR) +
                                    "/apps/coupled_pullout/bonded_grid_SSLA30_as_fe_sections.prm\n"));
  ASSERT_EQ(r.status, 0) << r.output;
  std::printf("[ info ] %s\n", r.output.substr(r.output.find("the bonded grid in the FE grid's shape"), 160).c_str());
  EXPECT_NE(r.output.find("the sample's FE grid replaced by the bonded grid in its shape"), std::string::npos) << r.output;
  std::ifstream in(dir + "/out/summary.json");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find("\"grid_model\": \"bonded\""), std::string::npos);
  const auto fe = read_csv(f.out + "/pullout.csv"), bonded = read_csv(dir + "/out/pullout.csv");
  ASSERT_EQ(fe.size(), bonded.size());
  // the strains A..E the sample's FE grid started with (-0.03 to -0.09 %), to 0.05 %:
  // the held relaxation and the settling under the block move stones by fractions of a
  // millimetre (measured: within 0.02 %; the bonded grid laid and covered on its own in
  // this box starts at -0.2 to -1.2 %)
  for (const char* s : {"strain_AB", "strain_BC", "strain_CD", "strain_DE"}) {
    std::printf("[ info ] %s at the pull's start: FE grid %.5f, the bonded grid in its shape %.5f\n", s,
                fe.front().at(s), bonded.front().at(s));
    EXPECT_NEAR(bonded.front().at(s), fe.front().at(s), 5e-4) << s;
  }
  double Ffe = 0, Fb = 0;
  for (std::size_t k = 2; k < fe.size(); ++k) Ffe += fe[k].at("force_kN"), Fb += bonded[k].at("force_kN");
  std::printf("[ info ] the same sample, mean pull-out force over 1-5 mm: FE grid %.4f kN, bonded grid in its shape "
              "%.4f kN\n", Ffe / (fe.size() - 2), Fb / (fe.size() - 2));
  // the same ballast and shape: within 30 % (measured 12 %; the bonded grid on its own
  // upper half in this box: a fifth of the FE force)
  EXPECT_NEAR(Fb / Ffe, 1.0, 0.3);
  // scripts/grid_shape.py reads both grids' snapshots: 18 junctions (3 x 6 in this box),
  // and between the pull's start and the second snapshot (5 mm) the front row moved as
  // the clamp did
  for (const std::string& run_dir : {f.out, dir + "/out"}) {
    const Result g = bg::testing::run_app("python3", std::string(BG_SOURCE_DIR) + "/scripts/grid_shape.py " + run_dir +
                                                         "/snapshots/grid_2.vtu --centre-x 0.1 --reference " +
                                                         run_dir + "/snapshots/grid_0.vtu");
    ASSERT_EQ(g.status, 0) << g.output;
    EXPECT_NE(g.output.find(" grid, 18 junctions"), std::string::npos) << g.output;
    const auto p = g.output.find("rear to front");
    ASSERT_NE(p, std::string::npos) << g.output;
    const std::string moves = g.output.substr(p, g.output.find('\n', g.output.find('\n', p) + 1) - p);
    const double front = std::stod(moves.substr(moves.rfind(": ") + 2));
    const auto rows = read_csv(run_dir + "/pullout.csv");
    EXPECT_NEAR(front, rows.back().at("displacement_mm") - rows.front().at("displacement_mm"), 0.01) << g.output;
  }
  // scripts/contact_zone.py reads both runs' snapshots (deal.II's compressed VTU of the FE
  // grid, the bonded grid's balls and bonds): the same transverse ribs (their y within
  // 5 mm: the bonded TD balls' centres against the FE ribs' axes), and on the same ballast
  // about as many ballast contacts at the pull's start (within 25 %; the bonded grid's
  // own ball contacts, more than the ballast's, left out)
  // The load each transverse rib takes, from the FE elements' axial force or the LD
  // bonds' normal force: with no pull (the first snapshot) the ribs carry no tension (each
  // rib's load within 10 % of the largest pull force of the snapshots), and at the last snapshot the
  // tension behind the clamped row (the pull force less that row's load) is a tension, and
  // no more than the pull force by more than the grid's inertia could (20 %)
  std::vector<double> ribs[2];
  int contacts[2] = {0, 0};
  int k = 0;
  for (const std::string& run_dir : {f.out, dir + "/out"}) {
    const Result z = bg::testing::run_app("python3", std::string(BG_SOURCE_DIR) + "/scripts/contact_zone.py " + run_dir);
    ASSERT_EQ(z.status, 0) << z.output;
    {
      const std::string loads_key = "the back two's even share\n";
      const auto l = z.output.find(loads_key);
      ASSERT_NE(l, std::string::npos) << z.output;
      std::vector<std::vector<double>> table;  // d, pull force [kN], then the loads [N]
      std::istringstream lines(z.output.substr(l + loads_key.size()));
      for (std::string line; std::getline(lines, line) && line.find('|') != std::string::npos;) {
        std::vector<double> row;
        std::string cell;
        std::istringstream cells(line);
        for (int c = 0; std::getline(cells, cell, '|') && c < 3; ++c) {
          std::istringstream v(cell);
          for (double x; v >> x;) row.push_back(x);
        }
        table.push_back(row);
      }
      ASSERT_GE(table.size(), 2u) << z.output;
      const double pull = 1e3 * table.back()[1];
      ASSERT_GT(pull, 0.0) << z.output;
      double largest = 0.0;
      for (const auto& row : table) largest = std::max(largest, 1e3 * row[1]);
      for (std::size_t c = 2; c < table.front().size(); ++c)
        EXPECT_LT(std::abs(table.front()[c]), 0.1 * largest) << z.output;
      const double behind_clamp = pull - table.back().back();
      EXPECT_GT(behind_clamp, 0.0) << z.output;
      EXPECT_LT(behind_clamp, 1.2 * pull) << z.output;
    }
    const std::string ribs_key = "transverse ribs at y [mm]: ", start_key = "\n    0.0 | ";
    const auto r = z.output.find(ribs_key);
    ASSERT_NE(r, std::string::npos) << z.output;
    std::istringstream ys(z.output.substr(r + ribs_key.size(), z.output.find('\n', r) - r - ribs_key.size()));
    for (double y; ys >> y;) ribs[k].push_back(y);
    const auto row = z.output.find(start_key, r);
    ASSERT_NE(row, std::string::npos) << z.output;
    contacts[k] = std::stoi(z.output.substr(row + start_key.size()));
    ++k;
  }
  ASSERT_GE(ribs[0].size(), 3u);
  ASSERT_EQ(ribs[0].size(), ribs[1].size());
  for (std::size_t r = 0; r < ribs[0].size(); ++r) EXPECT_NEAR(ribs[0][r], ribs[1][r], 5.0);
  EXPECT_GT(contacts[0], 50);
  EXPECT_NEAR(double(contacts[1]) / contacts[0], 1.0, 0.25);
}
