// The diagnosis pipeline on an analytic scenario (no FE, no DEM): baseline y = a x with
// its slope a uncertain, candidates "offset" y = a x + b and "curvature" y = a x + c x^2.
// A recording 2 x + 0.3 x^2 + noise (sigma 0.01, x in 0..1) must be explained by the
// curvature with c within its 95 % interval of 0.3 (least squares of a linear model:
// the interval is exact); a third candidate acting only beyond the recorded range is
// screened out (no gain, full_fits = 1) and still written to diagnosis.json, a fourth
// whose simulation throws counts as a miss and is noted, not the end of the diagnosis; a recording 2 x + noise must give "no significant mismatch"; one
// with a sine wiggle outside the library must not be explained with confidence.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

#include "diagnosis/diagnosis.hpp"
#include "diagnosis/report.hpp"

using namespace bg::diagnosis;

namespace {
class Analytic final : public Scenario {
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
  std::pair<double, double> compared_range(const Recording&) const override { return {0.0, 1e300}; }
  std::vector<std::string> write_parameter_file(int, const std::vector<double>&, const Recording&,
                                                const std::string&) const override {
    return {};
  }
};

Recording make(double c, double wiggle, std::uint64_t seed) {
  std::mt19937_64 g(seed);
  auto normal = [&] {
    const double u1 = 1.0 - static_cast<double>(g() >> 11) / 9007199254740992.0;
    const double u2 = static_cast<double>(g() >> 11) / 9007199254740992.0;
    return std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  };
  Recording r;
  r.file = "analytic";
  r.control = "strain";
  r.channels = {"force"};
  Repeat rep;
  for (int i = 1; i <= 100; ++i) {
    const double x = 0.01 * i;
    rep.x.push_back(x);
    rep.y["force"].push_back(2 * x + c * x * x + wiggle * std::sin(12 * x) + 0.01 * normal());
  }
  r.repeats.push_back(rep);
  return r;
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
