// The diagnosis pipeline on an analytic scenario (no FE, no DEM): baseline y = a x with
// its slope a uncertain, candidates "offset" y = a x + b and "curvature" y = a x + c x^2.
// A recording 2 x + 0.3 x^2 + noise (sigma 0.01, x in 0..1) must be explained by the
// curvature with c within its 95 % interval of 0.3 (least squares of a linear model:
// the interval is exact); a third candidate acting only beyond the recorded range is
// screened out (no gain, full_fits = 1) and still written to diagnosis.json, a fourth
// whose simulation throws counts as a miss and is noted, not the end of the diagnosis; a recording 2 x + noise must give "no significant mismatch"; one
// with a sine wiggle outside the library must not be explained with confidence.
#include <atomic>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <tuple>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>
#include <stdexcept>

#include "diagnosis/diagnosis.hpp"
#include "diagnosis/report.hpp"

using namespace bg::diagnosis;

namespace {
// What the analytic toys below share: the whole recording compared, no parameter file.
class Toy : public Scenario {
 public:
  std::pair<double, double> compared_range(const Recording&) const override { return {0.0, 1e300}; }
  std::vector<std::string> write_parameter_file(int, const std::vector<double>&, const Recording&,
                                                const std::string&) const override {
    return {};
  }
};

class Analytic final : public Toy {
 public:
  std::string test_name() const override { return "analytic"; }
  RecordingSchema schema() const override { return {"strain", {"force"}, "", 1.0}; }
  std::vector<ParameterSpec> baseline_parameters() const override {
    return {{"slope", "N", 0.5, 5.0, 1.5, true, 1.0, "N"}};
  }
  std::vector<CandidateSpec> candidates() const override {
    return {{"offset", "an offset", "a constant added", {{"b", "N", -1.0, 1.0, 0.0, false, 1.0, "N"}}, {{0.2}, {-0.2}}},
            {"curvature", "a curvature", "a quadratic term", {{"c", "N", -1.0, 1.0, 0.0, false, 1.0, "N"}},
             {{0.2}, {-0.2}}},
            {"beyond", "a change beyond the recorded range", "acts at x > 5 only",
             {{"e", "N", 0.0, 1.0, 0.5, false, 1.0, "N"}}, {{0.5}}},
            {"fragile", "a model that fails", "its simulation throws", {{"f", "N", 0.0, 1.0, 0.5, false, 1.0, "N"}},
             {{0.5}}}};
  }
  Simulated simulate(int cand, const std::vector<double>& v, double x_max) const override {
    if (cand == 3) throw std::runtime_error("diverged");
    Simulated s;
    auto& y = s.y["force"];
    for (int i = 0; i <= 400; ++i) {
      const double x = x_max * 1.01 * i / 400.0;
      s.x.push_back(x);
      y.push_back(v[0] * x + (cand == 0 ? v[1] : 0.0) + (cand == 1 ? v[1] * x * x : 0.0) +
                  (cand == 2 && x > 5 ? v[1] : 0.0));
    }
    return s;
  }
};

// y(x) at x = 0.01 .. 1 (100 points) plus Gaussian noise of `noise` (Box-Muller, seeded)
Recording noisy_recording(const std::string& control, const std::string& channel,
                          const std::function<double(double)>& y, double noise, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  auto normal = [&] {
    const double u1 = 1.0 - static_cast<double>(g() >> 11) / 9007199254740992.0;
    const double u2 = static_cast<double>(g() >> 11) / 9007199254740992.0;
    return std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  };
  Recording r;
  r.file = "analytic";
  r.control = control;
  r.channels = {channel};
  Repeat rep;
  for (int i = 1; i <= 100; ++i) {
    const double x = 0.01 * i;
    rep.x.push_back(x);
    rep.y[channel].push_back(y(x) + noise * normal());
  }
  r.repeats.push_back(rep);
  return r;
}
Recording make(double c, double wiggle, std::uint64_t seed) {
  return noisy_recording(
      "strain", "force", [&](double x) { return 2 * x + c * x * x + wiggle * std::sin(12 * x); }, 0.01, seed);
}
}  // namespace

TEST(DiagnosisPipeline, NamesTheCurvatureAndWritesAScreenedOutCandidate) {
  const Analytic sc;
  DiagnosisSettings ds;
  ds.full_fits = 1;
  const Diagnosis d = diagnose(make(0.3, 0.0, 1), sc, ds);
  ASSERT_GE(d.best, 0) << d.statement;
  EXPECT_EQ(d.verdict, Verdict::explained) << d.statement;
  const ModelFit& b = d.candidates[d.best];
  EXPECT_EQ(b.key, "curvature");
  EXPECT_NEAR(b.values[1].value, 0.3, 1.96 * b.values[1].sigma);
  EXPECT_NEAR(b.values[0].value, 2.0, 1.96 * b.values[0].sigma);
  // the model is linear in its parameters: the profile likelihood's interval is the
  // curvature's, value -+ 1.96 sigma (to the root finding's 2 % of the half-width)
  EXPECT_NEAR(b.values[1].high95 - b.values[1].value, 1.96 * b.values[1].sigma, 0.03 * 1.96 * b.values[1].sigma);
  EXPECT_NEAR(b.values[1].value - b.values[1].low95, 1.96 * b.values[1].sigma, 0.03 * 1.96 * b.values[1].sigma);
  EXPECT_GE(d.improvement, 0.5);
  bool screened_out = false;
  for (const auto& c : d.candidates) screened_out = screened_out || (c.key == "beyond" && !c.fitted);
  EXPECT_TRUE(screened_out) << "a candidate without effect in the range has a negative screening gain";
  ASSERT_FALSE(d.notes.empty());
  EXPECT_NE(d.notes[0].find("diverged"), std::string::npos) << d.notes[0];
  const std::string json = ::testing::TempDir() + "/bg_pipeline.json";
  write_json(d, {}, 0.0, json);
  std::ifstream in(json);
  std::stringstream t;
  t << in.rdbuf();
  EXPECT_NE(t.str().find("\"named\": \"curvature\""), std::string::npos);
  EXPECT_NE(t.str().find("\"key\": \"beyond\""), std::string::npos);
}

TEST(DiagnosisPipeline, NullAndOutOfLibrary) {
  const Analytic sc;
  const Diagnosis n = diagnose(make(0.0, 0.0, 2), sc, DiagnosisSettings{});
  EXPECT_EQ(n.verdict, Verdict::no_mismatch) << n.statement;
  // a wiggle of 0.05 (5 sigma) that neither an offset nor a curvature can follow
  const Diagnosis w = diagnose(make(0.0, 0.05, 3), sc, DiagnosisSettings{});
  EXPECT_NE(w.verdict, Verdict::explained) << w.statement;
  EXPECT_NE(w.verdict, Verdict::no_mismatch) << w.statement;
}

namespace {
// A chaotic analytic model, like a DEM on one sample: y = a x (+ c x^2 for "curvature")
// plus a realisation term A sum_j sin(j pi x + phi_j) / j whose phases are a hash of
// every input, so that any change of any parameter (and a replicate) gives another
// realisation of the same size. "luck" has a parameter that changes nothing but the
// realisation: a fit of it picks the luckiest of the realisations it tries.
class Chaotic final : public Toy {
 public:
  std::string test_name() const override { return "chaotic"; }
  RecordingSchema schema() const override { return {"strain", {"force"}, "", 1.0}; }
  std::vector<ParameterSpec> baseline_parameters() const override {
    return {{"slope", "N", 0.5, 5.0, 2.0, true, 1.0, "N"}};
  }
  std::vector<CandidateSpec> candidates() const override {
    return {{"luck", "a parameter without effect", "changes the realisation only",
             {{"p", "-", 0.0, 1.0, 0.5, false, 1.0, "-"}}, {{0.25}, {0.75}}},
            {"curvature", "a curvature", "a quadratic term", {{"c", "N", -1.0, 1.0, 0.0, false, 1.0, "N"}},
             {{0.2}, {-0.2}}}};
  }
  static Simulated curve(int cand, const std::vector<double>& v, double x_max, std::uint64_t salt) {
    std::uint64_t h = 1469598103934665603ull ^ salt;
    auto mix = [&](std::uint64_t x) {
      h ^= x;
      h *= 1099511628211ull;
    };
    mix(static_cast<std::uint64_t>(cand + 7));
    for (double x : v) {
      std::uint64_t b;
      std::memcpy(&b, &x, sizeof b);
      mix(b);
    }
    std::mt19937_64 g(h);
    double phi[4];
    for (double& p : phi) p = 6.283185307179586 * static_cast<double>(g() >> 11) / 9007199254740992.0;
    Simulated s;
    auto& y = s.y["force"];
    for (int i = 0; i <= 200; ++i) {
      const double x = x_max * 1.01 * i / 200.0;
      double r = 0;
      for (int j = 0; j < 4; ++j) r += std::sin((j + 1) * 3.141592653589793 * x + phi[j]) / (j + 1);
      s.x.push_back(x);
      y.push_back(v[0] * x + (cand == 1 ? v[1] * x * x : 0.0) + kAmplitude * r);
    }
    return s;
  }
  Simulated simulate(int cand, const std::vector<double>& v, double x_max) const override {
    return curve(cand, v, x_max, 0);
  }
  Simulated perturbed_baseline(const std::vector<double>& nominal, double x_max, int probe) const override {
    return curve(-1, nominal, x_max, probe == 0 ? 1 : 50000 + static_cast<std::uint64_t>(probe));
  }
  std::string perturbation() const override { return "another realisation"; }
  Simulated replicate(int cand, const std::vector<double>& v, int k, double x_max) const override {
    ++replicate_runs;
    return curve(cand, v, x_max, 100 + static_cast<std::uint64_t>(k));
  }
  bool replicable() const override { return true; }
  mutable std::atomic<int> replicate_runs{0};  ///< replicate() calls so far
  double model_scatter_correlation() const override { return 0.25; }
  double finite_difference_step() const override { return 0.1; }
  bool rough_response() const override { return true; }
  static constexpr double kAmplitude = 0.05;
};

// the recording: the model's physics with its own realisation, and 0.01 noise
Recording chaotic_recording(double c, std::uint64_t seed) {
  Recording r = make(c, 0.0, seed);
  const Simulated s = Chaotic::curve(-1, {0.0}, 1.0, 1000 + seed);  // the realisation term alone
  for (std::size_t i = 0; i < r.repeats[0].x.size(); ++i)
    r.repeats[0].y["force"][i] += interpolate(s.x, s.y.at("force"), r.repeats[0].x[i]);
  return r;
}
}  // namespace

// On a chaotic model, a fit of a parameter without effect finds a lucky realisation, and
// on some recordings (3 of these 20) gains more than the strong evidence; rerun at its
// fitted value on six fresh replicates, beside the refitted baseline, the gain of its
// mean curve over the baseline's is not the strong evidence plus twice its jackknife
// standard error (-41 to 19, +- 15 to 24: a realisation's chi^2 moves by tens, four
// modes), and the candidate is set aside. A real curvature (c = 0.8: 0.07
// RMS off the best straight line, against the realisation term's 0.04) holds its gain on
// the replicates (94 +- 23) and is named.
TEST(DiagnosisPipeline, ReplicatesSetAsideAChaoticModelsLuckyFit) {
  const Chaotic sc;
  DiagnosisSettings without;
  without.replicates = 0;
  DiagnosisSettings with;
  with.replicates = 6;
  int lucky = 0, lucky_with = 0, checked = 0, null_verdicts = 0, unchecked = 0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Recording r = chaotic_recording(0.0, seed);
    const Diagnosis a = diagnose(r, sc, without);
    EXPECT_EQ(sc.replicate_runs.load(), 0);
    const Diagnosis b = diagnose(r, sc, with);
    // the refitted baseline's replicates only once a candidate reaches the check, and
    // then six for it and six for each candidate checked
    int checked_here = 0;
    for (const auto& m : b.candidates) checked_here += m.replicated > 0;
    EXPECT_EQ(sc.replicate_runs.exchange(0), checked_here ? 6 * (1 + checked_here) : 0) << "seed " << seed;
    unchecked += checked_here == 0;
    const bool named_a = a.best >= 0 && a.verdict == Verdict::explained && a.candidates[a.best].key == "luck";
    const bool named_b = b.best >= 0 && b.verdict == Verdict::explained && b.candidates[b.best].key == "luck";
    lucky += named_a;
    lucky_with += named_b;
    null_verdicts += b.verdict == Verdict::no_mismatch;
    for (const auto& m : b.candidates)
      if (m.key == "luck" && m.replicated > 0) {
        ++checked;
        EXPECT_GT(m.replicated_error, 0.0);
        EXPECT_FALSE(m.held) << "seed " << seed << ": " << m.replicated_gain << " +- " << m.replicated_error;
      }
  }
  EXPECT_GE(lucky, 2) << "the hazard the replicates guard against does not arise in this toy";
  EXPECT_EQ(lucky_with, 0);
  EXPECT_GE(checked, lucky);
  EXPECT_GE(null_verdicts, 10);
  std::printf("[ info ] chaotic toy, 20 null recordings: %d reached the replicate check, %d did not (no replicate runs)\n",
              20 - unchecked, unchecked);
  EXPECT_GE(unchecked, 10);
  const Diagnosis d = diagnose(chaotic_recording(0.8, 11), sc, with);
  ASSERT_GE(d.best, 0) << d.statement;
  EXPECT_EQ(d.candidates[d.best].key, "curvature") << d.statement;
  EXPECT_TRUE(d.candidates[d.best].held) << d.candidates[d.best].replicated_gain;
  EXPECT_EQ(d.verdict, Verdict::explained) << d.statement;
}

// The roughness probes: the chaotic toy's realisations are its 4-term random-phase sum,
// amplitude 0.05 times sum_j sin(j pi x + phi_j) / j over x in 0..1, so two realisations
// differ by 0.05 sqrt(sum_j 1 / j^2) = 0.0597 RMS in expectation (each term's difference
// has mean square 2 x 1/2 / j^2; the cross terms average out over the phases). One probe
// is one draw of that difference: over random phases its RMS has a relative standard
// deviation of 32 % (95 %: -64 to +57 %; 400 draws of the same sum in Python); sixteen,
// with the baseline seventeen realisations, 4.8 % (95 %: -10 to +8 %): the estimate must
// lie within 15 % (three standard deviations) of 0.0597; the one-probe estimate (0.019 on
// this toy, a third of it) is printed beside it.
TEST(DiagnosisPipeline, RoughnessProbesAverageTheEstimate) {
  const Chaotic sc;
  const double expected = Chaotic::kAmplitude * std::sqrt(1.0 + 1.0 / 4 + 1.0 / 9 + 1.0 / 16);
  DiagnosisSettings st;
  st.replicates = 0;
  st.full_fits = 1;
  const Recording r = chaotic_recording(0.0, 3);
  st.roughness_probes = 1;
  const Diagnosis one = diagnose(r, sc, st);
  st.roughness_probes = 16;
  const Diagnosis many = diagnose(r, sc, st);
  ASSERT_TRUE(one.roughness.count("force") && many.roughness.count("force"));
  std::printf("[ info ] chaotic toy's roughness: one probe %.4f, sixteen %.4f, expected %.4f\n",
              one.roughness.at("force"), many.roughness.at("force"), expected);
  EXPECT_NEAR(many.roughness.at("force"), expected, 0.15 * expected);
  bool said = false;
  for (const auto& n : many.notes) said = said || n.rfind("model roughness in force", 0) == 0;
  EXPECT_TRUE(said);
}

// The chaos in a fitted value. On the chaotic toy the chi^2 of a fit moves by ~100
// between realisations (any change of a parameter draws another), against the
// sqrt(2 dof) ~ 14 of the profile interval's allowance, and the curvature c fitted to
// recordings made at c = 0.8, each with its own realisation, errs by 0.33 RMS (over the
// 20 seeds, of those replicate-checked): the fit is a lottery among realisations, while
// its interval without the replicates claims ~+-0.08 and holds the truth for only 8 of
// 19. With the replicates, the chi^2's measured movement (the refitted baseline's over
// them) sets the interval's allowance, and the linearised refit on each replicate adds
// the realisation's spread: the truth must then lie inside for at least 80 % of the
// seeds (at a true 95 % coverage, fewer than 80 % of 19 has a chance of 1.3 %), and the
// reported standard error must be at least half the RMS error (calibrated, not merely
// wider). Every replicate-checked curvature gets its note; the fitted value itself must
// not change (the replicates run after the fit).
TEST(DiagnosisPipeline, RealisationSpreadWidensAChaoticFitsInterval) {
  const Chaotic sc;
  DiagnosisSettings with;
  with.replicates = 6;
  DiagnosisSettings without = with;
  without.replicates = 0;
  int n = 0, covered = 0, covered_before = 0, noted = 0;
  double err2 = 0.0, sd2 = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Recording r = chaotic_recording(0.8, seed);
    const Diagnosis a = diagnose(r, sc, without);
    const Diagnosis b = diagnose(r, sc, with);
    const ModelFit* fa = nullptr;
    const ModelFit* fb = nullptr;
    for (const auto& m : a.candidates)
      if (m.key == "curvature" && m.fitted) fa = &m;
    for (const auto& m : b.candidates)
      if (m.key == "curvature" && m.fitted) fb = &m;
    ASSERT_TRUE(fa && fb) << "seed " << seed;
    if (fb->replicated == 0) continue;
    ++n;
    const FittedValue& va = fa->values.back();
    const FittedValue& vb = fb->values.back();
    EXPECT_DOUBLE_EQ(va.value, vb.value) << "seed " << seed;
    EXPECT_LE(vb.low95, va.low95);
    EXPECT_GE(vb.high95, va.high95);
    covered_before += va.low95 <= 0.8 && 0.8 <= va.high95;
    covered += vb.low95 <= 0.8 && 0.8 <= vb.high95;
    for (const auto& l : b.notes) noted += l.rfind("a curvature: its c would move between the model's realisations", 0) == 0;
    err2 += (vb.value - 0.8) * (vb.value - 0.8);
    sd2 += vb.sigma * vb.sigma;
  }
  ASSERT_GE(n, 15);
  const double rms_err = std::sqrt(err2 / n), rms_sigma = std::sqrt(sd2 / n);
  std::printf("[ info ] chaotic toy, %d replicate-checked fits of c = 0.8: 95 %% intervals hold it %d times without "
              "the replicates, %d with; RMS error %.3f, RMS reported sigma %.3f\n",
              n, covered_before, covered, rms_err, rms_sigma);
  EXPECT_GE(covered, 0.8 * n);
  EXPECT_GE(rms_sigma, 0.5 * rms_err);
  EXPECT_EQ(noted, n);
}

namespace {
// A bilinear response, like a junction's moment-angle curve: the baseline y = k x, the
// candidate "yield" y = k (min(x, x_y) + r max(0, x - x_y)) with its kink x_y and its
// post-yield ratio r. The simulation has the kink among its points, so that the
// diagnosis's linear interpolation to the recorded points is exact.
class Bilinear final : public Toy {
 public:
  std::string test_name() const override { return "bilinear"; }
  RecordingSchema schema() const override { return {"angle", {"moment"}, "", 1.0}; }
  std::vector<ParameterSpec> baseline_parameters() const override {
    return {{"stiffness", "N", 0.5, 5.0, 1.5, true, 1.0, "N"}};
  }
  std::vector<CandidateSpec> candidates() const override {
    return {{"yield",
             "a yield",
             "the curve bends over at x_y",
             {{"yield point", "-", 0.1, 0.9, 0.5, false, 1.0, "-"}, {"post-yield ratio", "-", 0.1, 0.9, 0.5, false, 1.0, "-"}},
             {{0.3, 0.5}, {0.7, 0.5}}}};
  }
  Simulated simulate(int cand, const std::vector<double>& v, double x_max) const override {
    std::vector<double> xs;
    for (int i = 0; i <= 200; ++i) xs.push_back(x_max * 1.01 * i / 200.0);
    if (cand == 0) xs.push_back(v[1]);
    std::sort(xs.begin(), xs.end());
    Simulated s;
    for (double x : xs) {
      s.x.push_back(x);
      s.y["moment"].push_back(cand == 0 ? v[0] * (std::min(x, v[1]) + v[2] * std::max(0.0, x - v[1])) : v[0] * x);
    }
    return s;
  }
};

Recording bilinear_recording(double k, double xy, double r, double noise, std::uint64_t seed) {
  return noisy_recording(
      "angle", "moment", [&](double x) { return k * (std::min(x, xy) + r * std::max(0.0, x - xy)); }, noise, seed);
}

// chi^2 of the weighted least-squares fit y ~ a f + b g (b = 0 and g unused if !two)
double weighted_lsq(const ObservedChannel& c, const std::vector<double>& f, const std::vector<double>& g, bool two) {
  double ff = 0, fg = 0, gg = 0, fy = 0, gy = 0, yy = 0;
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    const double w = 1.0 / (c.sigma[i] * c.sigma[i]);
    ff += w * f[i] * f[i];
    fy += w * f[i] * c.y[i];
    yy += w * c.y[i] * c.y[i];
    if (two) {
      fg += w * f[i] * g[i];
      gg += w * g[i] * g[i];
      gy += w * g[i] * c.y[i];
    }
  }
  if (!two) return yy - fy * fy / ff;
  const double det = ff * gg - fg * fg;
  const double a = (gg * fy - fg * gy) / det, b = (ff * gy - fg * fy) / det;
  return yy - a * fy - b * gy;
}
}  // namespace

// The profile-likelihood interval of a kinked response (the junction's yield angle in
// miniature): y = 2 (min(x, 0.5) + 0.4 max(0, x - 0.5)) with noise 0.03 (the kink's
// bend 0.6 of the slope). The named candidate's 95 % intervals must be the profile's,
// computed here independently of the diagnosis's fits: for a fixed yield point the model
// is linear in (k, k r), a two-column weighted least squares in closed form; for a fixed
// ratio it is linear in k, minimised over a dense grid of yield points; each on a grid of
// 1e-4 of the range, with the diagnosis's own weights and chi^2 threshold
// (chi2_min + 3.84 max(1, chi2_min / dof)). Tolerance: 5 % of each half-width (the root
// finding stops within 2 % of z = 1.96, the grids are finer).
TEST(DiagnosisPipeline, ProfileLikelihoodIntervalsOfAKinkedResponse) {
  const Bilinear sc;
  const Diagnosis d = diagnose(bilinear_recording(2.0, 0.5, 0.4, 0.03, 7), sc, DiagnosisSettings{});
  ASSERT_GE(d.best, 0) << d.statement;
  const ModelFit& b = d.candidates[d.best];
  ASSERT_EQ(b.key, "yield");
  ASSERT_EQ(b.values.size(), 3u);
  bool noted = false;
  for (const auto& n : d.notes) noted = noted || n.find("from its profile likelihood") != std::string::npos;
  EXPECT_TRUE(noted);
  const ObservedChannel& c = d.channels.at(0);
  const std::size_t n = c.x.size();
  const double dof = static_cast<double>(n) - 3.0;
  // the yield point's profile
  std::vector<std::pair<double, double>> py, pr;  // (value, profile chi^2)
  for (int q = 0; q <= 8000; ++q) {
    const double xy = 0.1 + 1e-4 * q;
    std::vector<double> f(n), g(n);
    for (std::size_t i = 0; i < n; ++i) {
      f[i] = std::min(c.x[i], xy);
      g[i] = std::max(0.0, c.x[i] - xy);
    }
    py.push_back({xy, weighted_lsq(c, f, g, true)});
  }
  // the ratio's: minimised over yield points 2e-4 apart
  for (int q = 0; q <= 800; ++q) {
    const double r = 0.1 + 1e-3 * q;
    double best = 1e300;
    for (int s = 0; s <= 4000; ++s) {
      const double xy = 0.1 + 2e-4 * s;
      std::vector<double> f(n);
      for (std::size_t i = 0; i < n; ++i) f[i] = std::min(c.x[i], xy) + r * std::max(0.0, c.x[i] - xy);
      best = std::min(best, weighted_lsq(c, f, f, false));
    }
    pr.push_back({r, best});
  }
  auto interval = [&](const std::vector<std::pair<double, double>>& p) {
    double chi_min = 1e300;
    std::size_t at = 0;
    for (std::size_t q = 0; q < p.size(); ++q)
      if (p[q].second < chi_min) chi_min = p[q].second, at = q;
    const double threshold = chi_min + 3.84 * std::max(1.0, chi_min / dof);
    std::size_t lo = at, hi = at;
    while (lo > 0 && p[lo - 1].second <= threshold) --lo;
    while (hi + 1 < p.size() && p[hi + 1].second <= threshold) ++hi;
    return std::make_tuple(p[lo].first, p[at].first, p[hi].first);
  };
  const auto [ylo, ybest, yhi] = interval(py);
  const auto [rlo, rbest, rhi] = interval(pr);
  const FittedValue &vy = b.values[1], &vr = b.values[2];
  std::printf("[ info ] bilinear: yield point %.4f (95 %%: %.4f-%.4f; the closed-form profile's %.4f, %.4f-%.4f; the "
              "curvature's %.4f-%.4f), ratio %.4f (%.4f-%.4f; profile %.4f, %.4f-%.4f; curvature %.4f-%.4f)\n",
              vy.value, vy.low95, vy.high95, ybest, ylo, yhi, vy.value - 1.96 * vy.sigma, vy.value + 1.96 * vy.sigma,
              vr.value, vr.low95, vr.high95, rbest, rlo, rhi, vr.value - 1.96 * vr.sigma, vr.value + 1.96 * vr.sigma);
  EXPECT_NEAR(vy.value, ybest, 2e-3);
  EXPECT_NEAR(vr.value, rbest, 2e-3);
  EXPECT_NEAR(vy.low95, ylo, 0.05 * (ybest - ylo));
  EXPECT_NEAR(vy.high95, yhi, 0.05 * (yhi - ybest));
  EXPECT_NEAR(vr.low95, rlo, 0.05 * (rbest - rlo));
  EXPECT_NEAR(vr.high95, rhi, 0.05 * (rhi - rbest));
}

namespace {
// A candidate each of whose values is another sample (CandidateSpec::grid_only): the toy
// y = a x + c x^2 on a rough model (rough_response) with the curvature only at its
// starting grid's values.
class GridOnly final : public Toy {
 public:
  std::string test_name() const override { return "grid only"; }
  RecordingSchema schema() const override { return {"strain", {"force"}, "", 1.0}; }
  std::vector<ParameterSpec> baseline_parameters() const override {
    return {{"slope", "N", 0.5, 5.0, 2.0, true, 1.0, "N"}};
  }
  std::vector<CandidateSpec> candidates() const override {
    CandidateSpec c{"curvature", "a curvature", "a quadratic term", {{"c", "N", -1.0, 1.0, 0.0, false, 1.0, "N"}},
                    {{0.2}, {-0.2}}};
    c.grid_only = true;
    return {c};
  }
  Simulated simulate(int cand, const std::vector<double>& v, double x_max) const override {
    Simulated s;
    for (int i = 0; i <= 200; ++i) {
      const double x = x_max * 1.01 * i / 200.0;
      s.x.push_back(x);
      s.y["force"].push_back(v[0] * x + (cand == 0 ? v[1] * x * x : 0.0));
    }
    return s;
  }
  bool rough_response() const override { return true; }
  std::map<std::string, double> own_scatter(int candidate) const override {
    if (candidate == 0 && own > 0) return {{"force", own}};
    return {};
  }
  double own = 0.0;  ///< the curvature's own scatter (absolute), 0: none
};
}  // namespace

// Its fit is its grid alone: the five grid values of c (-0.8, -0.4, 0, 0.4, 0.8) with the
// slope at its refit and again moved along the valley, 10 runs, no Levenberg-Marquardt
// step or Jacobian; the recording made at c = 0.8 is fitted at the grid's 0.8, and its
// 95 % interval reaches the neighbouring grid value below (0.4) and the range's end above
// (no grid value beyond): between two values of such a candidate nothing was learnt.
TEST(DiagnosisPipeline, AGridOnlyCandidateIsItsGrid) {
  const GridOnly sc;
  DiagnosisSettings ds;
  const Diagnosis d = diagnose(make(0.8, 0.0, 3), sc, ds);
  const ModelFit* f = nullptr;
  for (const auto& m : d.candidates)
    if (m.key == "curvature") f = &m;
  ASSERT_TRUE(f && f->fitted);
  EXPECT_EQ(f->evaluations, 10);
  ASSERT_EQ(f->values.size(), 2u);
  EXPECT_NEAR(f->values[1].value, 0.8, 1e-12);
  EXPECT_NEAR(f->values[1].low95, 0.4, 1e-12);
  EXPECT_NEAR(f->values[1].high95, 1.0, 1e-12);
  EXPECT_GT(f->gain, 10.0);
  // fitted whatever its screening says (a linearisation between two of its samples): on a
  // recording without the curvature too
  const Diagnosis n = diagnose(make(0.0, 0.0, 3), sc, ds);
  ASSERT_EQ(n.candidates.size(), 1u);
  EXPECT_LE(n.candidates[0].screen_gain, 0.0);
  EXPECT_TRUE(n.candidates[0].fitted);
  EXPECT_EQ(n.verdict, Verdict::no_mismatch) << n.statement;
}

// A candidate with a scatter of its own (Scenario::own_scatter: a ballast of another kind
// scatters between its samples unlike the model's) is judged against it: its chi^2 is the
// Gaussian -2 ln L with covariance sigma_i^2 + S^2 (the model's discrepancy is none here,
// and uncorrelated) relative to the recording's own: its chi^2 (the goodness of fit)
// sum r_i^2 / (sigma_i^2 + S^2), and its BIC that plus 2 ln n (two parameters) plus the
// log-determinant sum ln((sigma_i^2 + S^2) / sigma_i^2), worked here from the recording's
// points and the candidate's curve. A scatter wider than its misfit needs shrinks the misfit (here to
// almost nothing) but costs more in log-determinant: at S = 10 N, against a noise of
// ~0.01 N and a fit whose chi^2 is ~1250 on 100 points, the gain falls below the one
// without it (the vaguer model pays for its vagueness).
TEST(DiagnosisPipeline, ACandidateWithItsOwnScatterPaysItsLogDeterminant) {
  GridOnly sc;
  DiagnosisSettings ds;
  const Recording rec = make(0.8, 0.0, 3);
  const Diagnosis plain = diagnose(rec, sc, ds);
  sc.own = 10.0;
  const Diagnosis d = diagnose(rec, sc, ds);
  const ModelFit *f = nullptr, *f0 = nullptr;
  for (const auto& m : d.candidates)
    if (m.key == "curvature") f = &m;
  for (const auto& m : plain.candidates)
    if (m.key == "curvature") f0 = &m;
  ASSERT_TRUE(f && f->fitted && f0 && f0->fitted);
  ASSERT_EQ(d.channels.size(), 1u);
  const auto& c = d.channels[0];
  const auto& m = f->model.at("force");
  double chi2 = 0.0, logdet = 0.0;
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    const double v = c.sigma[i] * c.sigma[i] + 100.0;
    chi2 += (c.y[i] - m[i]) * (c.y[i] - m[i]) / v;
    logdet += std::log(v / (c.sigma[i] * c.sigma[i]));
  }
  std::printf("[ info ] own scatter 10: chi2 %.2f (worked: %.2f), BIC %.2f (log-determinant worked: %.2f), BIC gain "
              "%.1f against %.1f without it\n",
              f->chi2, chi2, f->bic, logdet, f->gain, f0->gain);
  EXPECT_NEAR(f->chi2, chi2, 1e-9 * chi2 + 1e-9);  // the goodness of fit, under its own covariance
  EXPECT_NEAR(f->bic - f->chi2 - 2.0 * std::log(static_cast<double>(c.x.size())), logdet, 1e-9 * logdet);
  EXPECT_LT(f->gain, f0->gain);
  bool noted = false;
  for (const auto& n : d.notes) noted = noted || n.find("judged against its own scatter") != std::string::npos;
  EXPECT_TRUE(noted);
}
