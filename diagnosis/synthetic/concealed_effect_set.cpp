#include "concealed_effect_set.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>

#include "diagnosis/calibration_scenario.hpp"
#include "diagnosis/pullout_scenario.hpp"
#include "diagnosis/report.hpp"
#include "fem/product_file.hpp"
#include "synthetic_recording.hpp"

namespace bg::diagnosis {

std::string expected_candidate(const std::string& effect) {
  if (effect == "rib plasticity") return "rib_plasticity";
  if (effect == "grip slack") return "grip_slack";
  if (effect == "junction rotation yield") return "junction_rotation_yield";
  if (effect == "clamp compliance") return "clamp_compliance";
  if (effect == "clamp slack") return "clamp_slack";
  if (effect == "rolling resistance") return "rolling_resistance";
  if (effect == "surcharge restraint") return "surcharge_restraint";
  if (effect == "front wall friction") return "front_wall_friction";
  if (effect == "ballast shape") return "ballast_shape";
  return "";
}

std::vector<std::string> effects_for(const std::string& test) {
  if (test == "in-plane rotation") return {"none", "grip slack", "junction rotation yield"};
  if (test == "pull-out") return synthetic_pullout_effects();
  return {"none", "rib plasticity", "grip slack", "strain stiffening"};
}

namespace {
// The outcome of a diagnosis against the truth it never saw (see the header).
CaseOutcome score(const ConcealedCase& c, const SyntheticTruth& truth, const Diagnosis& d) {
  CaseOutcome o;
  o.c = c;
  o.truth = truth.values;
  o.verdict = verdict_name(d.verdict);
  o.confident = d.verdict == Verdict::explained;
  o.named = d.best >= 0 ? d.candidates[d.best].key : "";
  o.improvement = d.improvement;
  if (!d.refit.values.empty()) o.refit_change = d.refit.values[0].value / d.refit.values[0].nominal - 1.0;
  const std::string want = expected_candidate(c.effect);
  for (const ModelFit& m : d.candidates)  // by gain, the fitted first
    if (m.fitted && !m.control) {
      o.best_at_fit = m.key;
      for (std::size_t j = d.refit.values.size(); j < m.values.size(); ++j)
        o.best_at_fit_values.push_back({m.values[j].name, m.values[j].value});
      o.replicated = m.replicated > 0;
      o.replicated_gain = m.replicated_gain;
      o.replicated_error = m.replicated_error;
      break;
    }
  if (c.effect == "none") o.correct = d.verdict == Verdict::no_mismatch;
  else if (want.empty()) o.correct = !o.confident;
  else o.correct = o.confident && o.named == want;
  if (d.best >= 0) {
    const ModelFit& b = d.candidates[d.best];
    for (std::size_t j = d.refit.values.size(); j < b.values.size(); ++j) {
      o.fitted.push_back({b.values[j].name, b.values[j].value});
      o.sigma.push_back({b.values[j].name, b.values[j].sigma});
      o.interval.push_back({b.values[j].low95, b.values[j].high95});
    }
  }
  if (o.correct && !want.empty()) {
    o.magnitude_ok = o.fitted.size() == truth.values.size();
    for (std::size_t j = 0; j < truth.values.size() && o.magnitude_ok; ++j)
      o.magnitude_ok = truth.values[j].second >= o.interval[j].first && truth.values[j].second <= o.interval[j].second;
    o.improved = d.improvement >= 0.5;
  }
  return o;
}
}  // namespace

CaseOutcome run_concealed_case(const ConcealedCase& c, const std::string& product_file,
                               const fem::CalibrationSettings& cs, const DiagnosisSettings& ds,
                               const std::string& dir) {
  const auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(dir);
  const fem::CalibrationTest t = calibration_test_from(c.test);
  SyntheticSettings g;
  g.effect = c.effect;
  g.seed = c.seed;
  g.repeats = c.repeats;
  g.noise = c.noise;
  g.modulus_variation = c.modulus_variation;
  SyntheticTruth truth;
  const Recording made = make_calibration_recording(t, fem::read_product(product_file), cs, g, truth);
  const std::string file = dir + "/recording.csv";
  write_recording(file, made);
  write_truth(dir + "/truth.json", truth);
  // the diagnosis sees the file only
  const CalibrationScenario sc(t, product_file, cs);
  const Recording rec = read_recording(file, sc.schema());
  const Diagnosis d = diagnose(rec, sc, ds);
  write_json(d, {}, 0.0, dir + "/diagnosis.json");
  CaseOutcome o = score(c, truth, d);
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

CaseOutcome run_pullout_case(const ConcealedCase& c, const PulloutScenario& recording_model,
                             const PulloutScenario& model, double pull_distance, const DiagnosisSettings& ds,
                             const std::string& dir) {
  const auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(dir);
  SyntheticSettings g;
  g.effect = c.effect;
  g.seed = c.seed;
  g.noise = c.noise;
  g.strains = c.strains;
  SyntheticTruth truth;
  const Recording made = make_pullout_recording(recording_model, pull_distance, g, truth);
  const std::string file = dir + "/recording.csv";
  write_recording(file, made);
  write_truth(dir + "/truth.json", truth);
  const Recording rec = read_recording(file, model.schema());  // the diagnosis sees the file only
  const Diagnosis d = diagnose(rec, model, ds);
  write_json(d, {}, 0.0, dir + "/diagnosis.json");
  CaseOutcome o = score(c, truth, d);
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

}  // namespace bg::diagnosis
