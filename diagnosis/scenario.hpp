// What the mismatch diagnosis needs of a test it diagnoses (plain C++): the recording's
// schema, the baseline model's uncertain parameters (refitted first, so that a
// mis-calibration is not mistaken for missing physics), the library of candidate
// missing physics (each a real model in the code with one or two parameters and a
// physically justified range), and a simulation of the test with any of them.
// calibration_scenario.hpp implements it for the paper's three calibration tests.
#pragma once
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "recording.hpp"

namespace bg::diagnosis {

struct ParameterSpec {
  std::string name;        ///< e.g. "yield strain"
  std::string unit;        ///< of the value [SI]
  double lower = 0.0, upper = 1.0, nominal = 0.5;
  bool log_scale = false;  ///< spans decades: fitted in log
  double display_scale = 1.0;  ///< value * display_scale in display_unit for reports
  std::string display_unit;
};

struct CandidateSpec {
  std::string key;      ///< e.g. "rib_plasticity"
  std::string title;    ///< e.g. "rib material nonlinearity (elasto-plastic polypropylene)"
  std::string physics;  ///< a sentence an engineer reads: what it is, why it is plausible
  std::vector<ParameterSpec> parameters;
  /// Parameter vectors (of this candidate's parameters) at which the screening looks at
  /// the candidate's effect on the curves: a mild and a strong setting, say.
  std::vector<std::vector<double>> screening_points;
  /// A control, not physics: a chaotic model's negligible perturbation with a parameter,
  /// fitted like the candidates (always in full) so that its gain measures what a fit
  /// wins from the model's roughness alone (the best of many chaotic realisations); a
  /// candidate is then credited only with its gain over the control's. Never named.
  bool control = false;
  /// A candidate whose simulation does not depend on its one parameter (a remapping of
  /// one run, as a series spring's): a rough model's profile then also takes this many
  /// points over the parameter's range, which cost no simulation, so that the fit is not
  /// left at its starting grid's point where the rough curve stops its steps; 0: none
  int free_scan = 0;
  /// A candidate each of whose values is a model of its own with its own realisation (a
  /// ballast of another shape: a sample prepared for each value): between two values
  /// its response changes by the scatter between samples, not by a slope, so its fit is
  /// its starting grid alone (each point also with the baseline moved along its
  /// valley), no Levenberg-Marquardt steps and no Jacobian (each would be another
  /// preparation), its 95 % interval the grid's profile; fitted whatever its screening
  /// (a linearisation between two samples), which had best take grid values
  bool grid_only = false;
};

/// Simulated channels on the simulation's own control points.
struct Simulated {
  std::vector<double> x;
  std::map<std::string, std::vector<double>> y;
};

class Scenario {
 public:
  virtual ~Scenario() = default;
  virtual std::string test_name() const = 0;
  virtual RecordingSchema schema() const = 0;
  /// Control display: value * scale in unit (e.g. strain in %).
  virtual double control_scale() const { return 1.0; }
  virtual std::string control_unit() const { return "-"; }
  virtual std::vector<ParameterSpec> baseline_parameters() const = 0;
  virtual std::vector<CandidateSpec> candidates() const = 0;
  /// candidate -1: the baseline; values: the baseline's parameters, then the candidate's.
  /// The simulation covers control 0..x_max.
  virtual Simulated simulate(int candidate, const std::vector<double>& values, double x_max) const = 0;
  /// The model's own scatter (e.g. a DEM's sample-to-sample variation) in `channel`, as a
  /// fraction of the channel's recorded range: a model discrepancy beside the
  /// recording's noise (residual_analysis.hpp).
  virtual double model_scatter(const std::string& channel) const {
    (void)channel;
    return 0.0;
  }
  /// An absolute part of it in the channel's units (e.g. the porosity, whose level
  /// differs between samples, another packing, more than its range), in quadrature.
  virtual double model_scatter_absolute(const std::string& channel) const {
    (void)channel;
    return 0.0;
  }
  /// Its correlation length along the control, a fraction of the recorded range (0:
  /// independent per point; residual_analysis.hpp, model discrepancy).
  virtual double model_scatter_correlation() const { return 0.0; }
  /// A chaotic model's baseline rerun with a negligible perturbation (a DEM: two runs
  /// part far more than their inputs do, another contact network within a few mm of
  /// pull): the RMS difference between it and the baseline, per channel over the
  /// recorded points, is the model's measured roughness, a floor under its model scatter
  /// (same correlation length). Empty (the default): not measured, a deterministic model.
  /// Probe k = 0, 1, ...: another such rerun each (DiagnosisSettings::roughness_probes),
  /// none of them a run the diagnosis makes otherwise.
  virtual Simulated perturbed_baseline(const std::vector<double>& nominal, double x_max, int probe) const {
    (void)nominal;
    (void)x_max;
    (void)probe;
    return {};
  }
  /// The measured roughness (the RMS difference of two model curves) times this is the
  /// floor under the model scatter: 1 for a model of single runs (two runs' difference,
  /// sqrt(2) times a run's own deviation, a margin kept); for a model that is the mean of
  /// n runs against a recording of one, whose own chaos the mean does not have,
  /// sqrt((n + 1) / 2) (the recording's deviation from the mean over the two means'
  /// difference, n runs each).
  virtual double roughness_scale() const { return 1.0; }
  /// The perturbation, in words for the report.
  virtual std::string perturbation() const { return ""; }
  /// A chaotic model's run of `candidate` (-1: the baseline) at `values` on replicate
  /// k = 0, 1, ... of its contact network: another negligible perturbation, unlike the
  /// roughness probe's and the control's. A fit of a chaotic model picks the luckiest of
  /// the realisations it evaluates; the diagnosis reruns the best candidate and the
  /// refitted baseline at their fitted values on such replicates and names the candidate
  /// only if its gain holds there. Called only if replicable().
  virtual Simulated replicate(int candidate, const std::vector<double>& values, int k, double x_max) const {
    (void)k;
    return simulate(candidate, values, x_max);
  }
  /// True for a chaotic model with replicate() (false: a deterministic one, no check).
  virtual bool replicable() const { return false; }
  /// A candidate that carries a scatter of its own, measured on its simulations so far
  /// (absolute, per channel): a ballast of another kind scatters between samples unlike
  /// the model's. The diagnosis then judges the candidate against it (in place of the
  /// model's discrepancy, where larger) with the Gaussian likelihood's log-determinant
  /// added to its BIC, so that a vaguer model pays for its vagueness. Empty: none.
  virtual std::map<std::string, double> own_scatter(int candidate) const {
    (void)candidate;
    return {};
  }
  /// Finite-difference step of the fits, as a fraction of a parameter's range (larger
  /// for a model whose response is rough in its parameters).
  virtual double finite_difference_step() const { return 1e-3; }
  /// True for a model whose response is rough in its parameters (a DEM: another contact
  /// network for another value): a fitted candidate then takes the best of all the
  /// points its fit evaluated, and its 95 % interval also spans every evaluated point
  /// within Delta chi^2 = 3.84 (x chi^2/dof when above 1) + m of that best (a profile
  /// interval sampled by the fit), m how much the chi^2 of a rough model moves between
  /// values it cannot tell apart: sqrt(2 dof), the standard deviation of a chi^2
  /// variable, or, with replicates, where larger, the refitted baseline's chi^2 over them
  /// measured (1.96 sqrt(2) x their standard deviation); the local curvature alone is
  /// overconfident.
  virtual bool rough_response() const { return false; }
  /// False if simulate() must not run on several threads at once (the diagnosis then
  /// runs its simulations one after another).
  virtual bool thread_safe() const { return true; }
  /// The control range compared with the recording (e.g. a tension test's loading
  /// branch, up to the recorded failure).
  virtual std::pair<double, double> compared_range(const Recording& r) const = 0;
  /// Writes the parameter file of the fitted model (candidate -1: the refitted
  /// baseline) to `path`; returns lines for the report (derived values, how to rerun).
  virtual std::vector<std::string> write_parameter_file(int candidate, const std::vector<double>& values,
                                                        const Recording& r, const std::string& path) const = 0;
};

}  // namespace bg::diagnosis
