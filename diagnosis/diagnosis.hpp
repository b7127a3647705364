// The mismatch diagnosis (plain C++): locate where a recording and the simulation of the
// same test differ, refit the baseline's own parameters, screen and fit the candidate
// missing physics of the scenario, rank them, and give a verdict.
//
//  1. Observe: each recorded channel on its control points within the scenario's
//     compared range, with its noise (residual_analysis.hpp) and the model's scatter;
//     for a chaotic model (Scenario::perturbed_baseline) its roughness, measured from a
//     rerun of the baseline with a negligible perturbation, is a floor under that
//     scatter.
//  2. Baseline: simulate with the parameter file's values, locate; refit the baseline's
//     uncertain parameters (least_squares_fit.hpp), locate again: those ranges are the
//     mismatch the candidates must explain.
//  3. Screen: for each candidate, the change of the curves at its screening points,
//     Delta_j, against the refitted residual r: the chi^2 the linear model
//     r ~ J_b db + a Delta_j (a >= 0, J_b the baseline parameters' sensitivity) would
//     remove. Cheap (one run per point); the `full_fits` best and any whose predicted
//     BIC gain is positive are fitted with real simulations, and every control
//     (CandidateSpec::control: a chaotic model's negligible perturbation with a
//     parameter, which measures what a fit wins by chance).
//  4. Fit and rank: each promoted candidate's parameters and the baseline's jointly,
//     from the best of a grid over the candidate's parameters, each grid point also with
//     the baseline's moved along their valley (one Gauss-Newton step with the
//     screening's sensitivity: a candidate and a baseline parameter that trade off form
//     a diagonal valley a grid at the refitted baseline sees only the wall of); a rough
//     model's interval: every evaluated point, of the fit and of its starting grid across
//     a one-parameter candidate's range (each grid point also moved along the valley: a
//     profile, not a slice; optionally a separate profile scan), within Delta chi^2 of
//     the best and on to where the profile, linear between the evaluated values, crosses
//     that threshold, the allowance for the chi^2's chaos measured on the replicates
//     when there are any;
//     BIC = chi^2 + k ln n (Gaussian errors with the estimated noise; Schwarz 1978),
//     gain = BIC(refitted baseline) - BIC(candidate). Kass & Raftery (1995): a gain
//     above 10 is very strong evidence, 6-10 strong.
//  5. Verdict (a physical candidate's gain counted over the control's, if any; a
//     control is never named):
//     A chaotic model's best candidate must also hold its gain on `replicates` fresh
//     realisations (Scenario::replicate: it and the refitted baseline rerun at their
//     fitted values: the BIC gain of the candidate's mean replicate curve over the
//     baseline's, with its jackknife standard error): the control bounds what a fit
//     wins by chance on average, the replicates test the one candidate about to be
//     named; one whose replicated gain is not `strong` plus twice its standard error
//     counts as not gaining `strong`, and the next is checked in its place. A checked
//     one-parameter candidate's 95 % interval is widened by the realisation's spread of
//     its value: the linearised refit on each replicate (diagnosis.cpp,
//     widen_for_realisations), x sqrt(2) for the recording's own realisation.
//     - no candidate gains `strong` and the refitted baseline leaves no located range:
//       "no significant mismatch";
//     - no candidate gains `strong` but ranges remain: "mismatch not explained";
//     - the best gains `strong` but leaves a located range, chi^2/dof above
//       `explained_chi2` or removes less than `explained_improvement` of the refitted
//       baseline's RMS misfit over its located ranges: "partly explained" (named, not
//       with confidence);
//     - the runner-up is within `ambiguity` of the best: "ambiguous" (both named);
//     - otherwise "explained" by the best, with its parameters and their 95 % intervals.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "least_squares_fit.hpp"
#include "residual_analysis.hpp"
#include "scenario.hpp"

namespace bg::diagnosis {

struct DiagnosisSettings {
  double locate_threshold = 4.0;  ///< sigma, for a window's mean residual
  double strong = 10.0;           ///< BIC gain for "very strong" evidence
  double ambiguity = 6.0;         ///< best and runner-up closer than this: ambiguous
  double explained_chi2 = 2.0;    ///< chi^2 / dof above this after the fit: not explained
  /// An explanation removes at least this fraction of the refitted baseline's RMS misfit
  /// over its located ranges (issue 6: "improve the fit in the located range by at least
  /// half"); less: partly explained
  double explained_improvement = 0.5;
  int full_fits = 2;              ///< candidates fitted in full at least
  int jobs = 2;                   ///< threads (candidates and evaluations side by side)
  /// Rough models (DEM): a fitted one-parameter candidate is also evaluated at this many
  /// points spread over its range (the other parameters at their fit, and again moved
  /// along their valley), so that its 95 % interval spans a flat or saturating stretch
  /// the fit's own steps never reached; 0 (the default since session 29): no separate
  /// scan, the fit's starting grid (`fit.grid_points` across the range, with the
  /// baseline at its refit and again moved along its valley) is the profile, the
  /// interval interpolated between its points (profile_intervals): the scan sampled the
  /// same stretch a second time, 2 x 6 runs per fitted candidate
  int profile_scan = 0;
  /// Chaotic models (Scenario::replicate): the replicates of the contact network on which
  /// the best candidate and the refitted baseline are rerun at their fitted values before
  /// the candidate is named (the BIC gain of its mean replicate curve over the
  /// baseline's, less twice its jackknife standard error, must reach `strong` too); 0: no
  /// check, else at least 2
  int replicates = 6;
  /// Chaotic models (Scenario::perturbed_baseline): the roughness from this many probes,
  /// each a rerun of the baseline with another negligible perturbation: twice the mean
  /// over the recorded points of the sample variance between the baseline and its
  /// probes (for one probe the squared difference of the two curves), so that the
  /// estimate of a realisation pair's RMS difference averages over more pairs than one
  int roughness_probes = 1;
  /// Smooth models: the 95 % intervals of the named candidate's own parameters from its
  /// profile likelihood (each parameter stepped out from the fit, the others refitted at
  /// every step, to where chi^2 has risen by 3.84 s^2, s^2 = max(1, chi^2 / dof)) in place
  /// of the curvature's value -+ 1.96 sigma, which a kinked response (a yield angle) makes
  /// too narrow or wrongly centred; false: the curvature's
  bool profile_likelihood = true;
  FitSettings fit;
};

struct FittedValue {
  std::string name, unit, display_unit;
  double value = 0.0, sigma = 0.0, display_scale = 1.0;
  double nominal = 0.0;
  /// The 95 % interval: value -+ 1.96 sigma; for the named candidate of a smooth model
  /// its profile likelihood's (DiagnosisSettings::profile_likelihood); for a rough
  /// model the span of the evaluated points within Delta chi^2 (asymmetric, inside the
  /// parameter's range), widened by the realisation's spread on a replicate-checked
  /// candidate
  double low95 = 0.0, high95 = 0.0;
};

struct ModelFit {
  std::string key, title, physics;  ///< key "baseline" for the baselines
  std::vector<FittedValue> values;  ///< baseline parameters, then the candidate's
  std::vector<double> raw;          ///< all values, as simulate() takes them
  Eigen::MatrixXd covariance;       ///< of `raw`, the Jacobian's (a fitted candidate)
  double chi2 = 0.0, bic = 0.0, gain = 0.0;  ///< gain: BIC(refit baseline) - BIC
  int parameters = 0, evaluations = 0;
  double screen_gain = 0.0;         ///< the screening's predicted BIC gain
  bool fitted = false;
  bool control = false;             ///< a roughness control, not physics (CandidateSpec)
  std::map<std::string, std::vector<double>> model;  ///< at the observed points
  std::map<std::string, std::vector<LocatedRange>> located;
  double rms_located = 0.0;         ///< RMS difference over the mismatch's ranges
  /// Its BIC gain over the refitted baseline's on fresh replicates of a chaotic model,
  /// both at their fitted values: the recording against the mean curve of `replicated`
  /// replicates (the model's expected response, whose chaos shrinks as 1/sqrt(R)), the
  /// candidate's against the baseline's; replicated 0: not checked
  double replicated_gain = 0.0;
  double replicated_error = 0.0;  ///< its jackknife standard error
  int replicated = 0;
  bool held = false;  ///< replicated_gain - 2 replicated_error reached `strong`
};

enum class Verdict { no_mismatch, unexplained, partly_explained, ambiguous, explained };
const char* verdict_name(Verdict v);

struct Diagnosis {
  std::string test, recording;
  std::vector<ObservedChannel> channels;
  double x0 = 0.0, x1 = 0.0;  ///< compared range
  int points = 0;
  ModelFit nominal, refit;
  std::vector<ModelFit> candidates;  ///< by gain, best first (fitted ones first)
  Verdict verdict = Verdict::no_mismatch;
  std::string statement;             ///< the verdict in words
  int best = -1;                     ///< index into candidates, or -1
  double improvement = 0.0;          ///< 1 - RMS_best / RMS_refit over the located ranges
  std::vector<std::string> notes;
  double control_scale = 1.0;
  std::string control_unit;
  /// A chaotic model's measured roughness per channel (Scenario::roughness_scale applied)
  std::map<std::string, double> roughness;
};

using Progress = std::function<void(const std::string&)>;

Diagnosis diagnose(const Recording& r, const Scenario& s, const DiagnosisSettings& settings,
                   const Progress& progress = {});

}  // namespace bg::diagnosis
