// The concealed-effect test set of the mismatch diagnosis (plain C++): each case makes a
// synthetic recording (synthetic_recording.hpp) with one effect at a magnitude drawn from
// its seed, writes it to a file, runs the diagnosis on that file only (the truth stays
// here), and scores the outcome:
//  - identified: an in-library effect named with confidence (verdict "explained") and
//    the right one;
//  - magnitude recovered: every true parameter inside the fitted 95 % interval
//    (value +- 1.96 sigma; a rough model's asymmetric span, diagnosis.hpp);
//  - improved: the fit in the located range at least half better (RMS halved);
//  - null recordings: right if "no significant mismatch";
//  - out-of-library (strain stiffening): right if nothing is named with confidence.
// The pull-out cases (run_pullout_case) score the same way; their recording may come from
// another prepared sample than the diagnosis's model (another contact network: the
// scatter between samples a laboratory series has too).
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "diagnosis/diagnosis.hpp"
#include "fem/calibration_tests.hpp"

namespace bg::diagnosis {

struct ConcealedCase {
  std::string test;    ///< "single rib", "single junction", "in-plane rotation"
  std::string effect;  ///< synthetic_effects()
  std::uint64_t seed = 1;
  int repeats = 1;
  double noise = 0.01;
  double modulus_variation = 0.03;  ///< specimen scatter of E (or the junction spring)
  bool strains = false;             ///< pull-out: the rib strains A-B .. D-E recorded too
};

struct CaseOutcome {
  ConcealedCase c;
  std::string verdict, named;  ///< named: candidate key or "" (none)
  bool confident = false;
  bool correct = false;        ///< see above
  bool magnitude_ok = false;   ///< (identified cases)
  bool improved = false;       ///< (identified cases)
  double improvement = 0.0;
  /// The physical candidate with the largest BIC gain at its fit (before a chaotic
  /// model's replicate check; "" if none was fitted), its fitted values, whether it was
  /// replicate-checked and its replicated gain
  std::string best_at_fit;
  std::vector<std::pair<std::string, double>> best_at_fit_values;
  bool replicated = false;
  double replicated_gain = 0.0, replicated_error = 0.0;
  double refit_change = 0.0;   ///< the refitted baseline parameter / the file's - 1
  std::vector<std::pair<std::string, double>> truth;
  std::vector<std::pair<std::string, double>> fitted, sigma;
  std::vector<std::pair<double, double>> interval;  ///< the fitted 95 % intervals
  double seconds = 0.0;
};

/// The candidate key the diagnosis should name for an effect ("" for none and for
/// effects outside the library).
std::string expected_candidate(const std::string& effect);

/// Runs one case; `dir` holds its recording and the diagnosis's outputs.
CaseOutcome run_concealed_case(const ConcealedCase& c, const std::string& product_file,
                               const fem::CalibrationSettings& cs, const DiagnosisSettings& ds,
                               const std::string& dir);

/// The effects the generator can conceal in test `test` ("pull-out" included).
std::vector<std::string> effects_for(const std::string& test);

class PulloutScenario;
/// One pull-out case: the recording made by `recording_model` (the full model with the
/// effect, to `pull_distance`, noise c.noise), diagnosed with `model` (which may start
/// from another sample); `dir` holds the recording, its truth and the diagnosis.
CaseOutcome run_pullout_case(const ConcealedCase& c, const PulloutScenario& recording_model,
                             const PulloutScenario& model, double pull_distance, const DiagnosisSettings& ds,
                             const std::string& dir);

}  // namespace bg::diagnosis
