// The pull-out test (apps/coupled_pullout) as a diagnosis scenario. Every simulation is a
// coupled_pullout process on the same prepared sample (Sample/sample file: ballast, grid
// laid and covered), so runs differ only by the physics under test; runs are cached in a
// work folder by their parameter text and run side by side as processes (thread-safe).
//
// Baseline uncertain parameters (refitted first, optional): the ballast-grid friction
// coefficient (Grid/friction, 0.3-0.9) and the ballast's own friction (Contact/friction,
// 0.3-1.0; off by default).
// Candidate missing physics:
//  - clamp compliance: the clamp, the load cell and the grid's free length outside the
//    box stretch in series with the test, so the recorded displacement is the grid's plus
//    (F - F0) / k, F0 the force when the test starts and the displacement is zeroed (exact for a series spring in a quasi-static pull: the curve is remapped, no
//    new run); k 20-2000 kN/m;
//  - clamp slack: the clamp travels a distance s before it pulls the grid (the grid loose
//    in the clamp, the bars and the load train seating), so the recorded curve is the
//    model's shifted by s along the displacement, flat at its first row before (a
//    remapping too, no new run); s 0.1-10 mm;
//  - particle angularity as rolling resistance (Contact/rolling friction, EPSD type C,
//    Ai et al. 2011; the paper's two-ball clumps roll more freely than angular ballast):
//    mu_r 0.01-0.3;
//  - surcharge restraint: the block held by a stiff load train instead of resting as a
//    dead weight (Pull-out/surcharge restraint: an upward k (z0 - z) on the block from the
//    start of the pull, at most its weight), k 10-1000 kN/m; offered only when the model
//    has a block;
//  - front-wall friction: a rough front wall (Pull-out/front wall friction: Coulomb
//    friction of the particles on the two walls around the slot during the pull;
//    Palmeira & Milligan 1989's front-wall effect), mu 0.05-0.9; offered only when the
//    model's front wall is frictionless (the paper's);
//  - ballast shape and grading (only when asked: ballast_shape): the ballast angular and
//    graded, not the model's: irregular 8-ball clumps (dem/angular_clump.hpp) with
//    elongation I/L = flatness S/I = the clump aspect ratio 0.7-1 (railway ballast's
//    typical 0.7 to equant; below it the smallest corner balls of the 31.5 mm particles,
//    ~ proportional to it, fall below the reduced box's 8 mm slot, which coupled_pullout
//    refuses: 6.6 mm at 0.6), graded 31.5-63 mm
//    (BS EN 13450's upper band), each value a sample of its own prepared from the model's
//    file (its seed, or shape_seed) with almost frictionless particles and five
//    compaction cycles per layer (long clumps need them to reach a laboratory density;
//    validation/paper_case/angular_graded.prm), cached in the work folder; the runs then
//    start from that sample (CandidateSpec::grid_only: another packing for every value);
//  - junction yield in rotation (fem/junction_rotation_yield.hpp, the calibration
//    candidate's law in the pull-out): each rib end's in-plane spring yields at a
//    relative angle and hardens at a fraction of its stiffness; yield angle 0.3-3 degrees,
//    post-yield ratio 0.1-0.9; written into a copy of the model's product file (Grid/
//    product file) per value pair; offered only for an FE grid whose product does not
//    yield in rotation already, and only when asked (junction_yield): a paper-size
//    pull-out's junctions turn by up to 6.7 degrees, through the range, but there the
//    strongest yield moved the mean force by 1 % (the DEM's chaos is larger): a pull-out
//    cannot tell it; the in-plane rotation test can.
//  - rib material nonlinearity (fem/elasto_plastic.hpp, the calibration candidate's law
//    in the pull-out's explicit grid): every rib element's axial force bilinear with
//    linear hardening; yield strain 0.3-4 % (the pull-out's ribs strain by ~1 % over
//    20 mm at paper size, the calibration candidate's 1-8 % spans a tension test to
//    rupture; measured at paper size: 1 % with ratio 0.3 within the chaos, 0.4 % with
//    0.1 -28 % of the force over 2-20 mm), post-yield ratio 0.1-0.9; in a copy of the
//    product file as junction yield;
//    offered only for an FE grid whose product's ribs do not yield already, and only when
//    asked (rib_plasticity).
// DEM curves of one sample are deterministic but chaotic in their parameters: the
// baseline rerun with the ballast-grid friction changed by 1e-6 parts by 12 % of the
// force's range within 5 mm of pull on the reduced box (another contact network); the
// diagnosis measures this roughness from such a rerun (perturbed_baseline) and takes it
// as a floor under the model scatter; and a fit of a chaotic model wins by chance (the
// best of its many runs), so a control candidate (roughness_control: the same
// perturbation with a parameter) is fitted alongside and a candidate counts only by its
// gain over the control's; the best candidate is then rerun at its fitted values, with
// the refitted baseline, on replicates (the friction changed by 3, 4, ... parts in a
// million) and named only if its gain holds there. Another sample gives another curve again: the
// `model scatter` (a fraction of each channel's recorded range, from runs on several
// samples) is a model discrepancy correlated along the displacement over a quarter of
// the recorded range by default (residual_analysis.hpp), and finite differences take
// 10 % of a parameter's range. With realisations = n every simulation is the mean of n
// runs whose friction differs by 10 k ppm (k = 0 .. n-1): the chaos averaged; the
// roughness probe, the control and the replicates are such means too, and the measured
// roughness is scaled by sqrt((n + 1) / 2) (roughness_scale: a one-run recording has the
// chaos the mean has not). Measured on one concealed case it did worse than one run,
// before that scaling and after it (README: the recording's own chaos is misfit no mean
// removes): leave it at 1.
#pragma once
#include <atomic>
#include <mutex>
#include <cmath>
#include <map>
#include <string>

#include "scenario.hpp"

namespace bg::diagnosis {

struct PulloutScenarioSettings {
  std::string app;          ///< the coupled_pullout binary
  std::string base_prm;     ///< the baseline model (a coupled_pullout .prm)
  std::string sample_file;  ///< the prepared sample every run starts from
  std::string work_dir;     ///< cache of runs (created)
  int threads = 1;          ///< per run
  bool refit_friction = true;  ///< refit Grid/friction as the baseline's parameter
  /// refit the ballast's own friction (Contact/friction) as a baseline parameter too: a
  /// mis-calibrated ballast is then not mistaken for missing physics, at the price of
  /// absorbing much of a rolling resistance (the two strengthen the ballast alike)
  bool refit_ballast_friction = false;
  /// measure the model's chaotic roughness (the baseline rerun with the ballast-grid
  /// friction changed by one part in a million) as a floor under the model scatter
  bool measure_roughness = true;
  double model_scatter = 0.0;  ///< DEM scatter / recorded range of a channel [-]
  /// its correlation length / the recorded displacement range (another sample shifts
  /// whole stretches of the curve); 0: independent per point [-]
  double scatter_correlation = 0.25;
  /// per-channel scatter in the channel's units, in place of model_scatter (e.g. the
  /// porosity, whose level differs between samples more than its range) [channel unit]
  std::map<std::string, double> channel_scatter;
  /// offer junction yield in rotation as a candidate (an FE grid whose product does not
  /// yield in rotation already); off by default: in a paper-size pull-out the strongest
  /// yield of its range turned the junctions five times further and moved the mean force
  /// by 1 %, within the DEM's chaos (README), so a pull-out cannot tell it
  bool junction_yield = false;
  /// offer rib material nonlinearity as a candidate (the ribs elasto-plastic: an FE grid
  /// whose product's ribs do not yield already); off by default (README: its effect at
  /// paper size)
  bool rib_plasticity = false;
  /// every simulation the mean of this many realisations of the model on the sample: the
  /// ballast-grid friction (refitted, perturbed or the model's) changed by 10 k parts in
  /// a million for k = 1 .. n-1, another contact network each; the mean of n has about
  /// 1/sqrt(n) of one run's chaotic roughness (measured: README), at n times the cost.
  /// It does not average the scatter between samples (model_scatter).
  int realisations = 1;
  /// offer ballast shape and grading as a candidate (angular graded clumps, a sample
  /// prepared for each value of its aspect ratio: a handful of preparations, each as
  /// long as the model's own sample's)
  bool ballast_shape = false;
  /// the preparation seed of its samples; 0: the model file's (Preparation/seed)
  int shape_seed = 0;
  /// samples of its ballast per value (seeds seed + 1000 k, k = 0 .. n-1): its curve at a
  /// value is their mean, and with n >= 2 the spread between them is its own scatter
  /// (own_scatter): angular graded ballast in a small box packs and bears far more
  /// variably than the model's two-ball clumps (README), and the candidate is judged
  /// against the scatter of its own ballast, not the model's
  int shape_samples = 1;
};

/// A coupled_pullout run's curve from its pullout.csv: displacement [m], force [N],
/// porosity and the strains A-E, on its recorded rows (rows whose displacement does not
/// grow are skipped). Throws std::invalid_argument if the file cannot be read.
Simulated read_pullout_curve(const std::string& path);

class PulloutScenario final : public Scenario {
 public:
  explicit PulloutScenario(const PulloutScenarioSettings& s);
  std::string test_name() const override { return "pullout"; }
  RecordingSchema schema() const override;
  double control_scale() const override { return 1e3; }
  std::string control_unit() const override { return "mm"; }
  std::vector<ParameterSpec> baseline_parameters() const override;
  std::vector<CandidateSpec> candidates() const override;
  Simulated simulate(int candidate, const std::vector<double>& values, double x_max) const override {
    return simulate_with(candidate, values, x_max, {});
  }
  /// simulate() with further .prm entries ("subsection/entry", value) outside the
  /// library: the synthetic generator's out-of-library effects (the diagnosis never sets them).
  Simulated simulate_with(int candidate, const std::vector<double>& values, double x_max,
                          const std::vector<std::pair<std::string, std::string>>& extra) const;
  std::pair<double, double> compared_range(const Recording& r) const override;
  std::vector<std::string> write_parameter_file(int candidate, const std::vector<double>& values,
                                                const Recording& r, const std::string& path) const override;
  double model_scatter(const std::string& channel) const override {
    return s_.channel_scatter.count(channel) ? 0.0 : s_.model_scatter;
  }
  double model_scatter_absolute(const std::string& channel) const override {
    const auto it = s_.channel_scatter.find(channel);
    return it != s_.channel_scatter.end() ? it->second : 0.0;
  }
  double model_scatter_correlation() const override { return s_.scatter_correlation; }
  Simulated perturbed_baseline(const std::vector<double>& nominal, double x_max, int probe) const override;
  double roughness_scale() const override {
    return s_.realisations > 1 ? std::sqrt(0.5 * (s_.realisations + 1.0)) : 1.0;
  }
  std::string perturbation() const override {
    return "the ballast-grid friction changed by one part in a million";
  }
  Simulated replicate(int candidate, const std::vector<double>& values, int k, double x_max) const override;
  bool replicable() const override { return true; }
  /// The ballast-shape candidate with shape_samples >= 2: the spread of one of its
  /// samples' curves about their mean, pooled over every value run so far (per channel,
  /// the RMS over the pulled points of the between-sample standard deviation), times
  /// sqrt(1 + 1 / n) for the recording's own sample against a mean of n; empty otherwise.
  std::map<std::string, double> own_scatter(int candidate) const override;
  double finite_difference_step() const override { return 0.1; }
  bool rough_response() const override { return true; }
  /// The runs made (not taken from the cache) so far.
  int runs_made() const;

 private:
  /// coupled_pullout on the sample with these entries (subsection/entry = value): the
  /// mean of `realisations` runs.
  Simulated run(const std::vector<std::pair<std::string, std::string>>& entries, double x_max) const;
  /// One coupled_pullout run (cached).
  Simulated run_one(const std::vector<std::pair<std::string, std::string>>& entries, double x_max) const;
  // The .prm entries of the baseline's refitted parameters and the candidate's run-time
  // parameter (values v as simulate() takes them); key: the candidate's, k: the index of
  // its first parameter in v.
  std::vector<std::pair<std::string, std::string>> prm_entries(int candidate, const std::vector<double>& v,
                                                               std::string& key, std::size_t& k) const;
  /// A copy of the model's product file with these entries, in the work folder, named by
  /// its content (written once, atomically): its absolute path.
  std::string product_with(const std::vector<std::pair<std::string, std::string>>& overrides) const;
  /// The ballast-shape candidate's .prm entries of the ballast at aspect ratio e.
  static std::vector<std::pair<std::string, std::string>> shape_entries(double e);
  /// The product-file entries of a candidate that changes the product (junction yield,
  /// rib plasticity: its parameters v[k], v[k + 1]); empty for any other.
  static std::vector<std::pair<std::string, std::string>> product_entries(const std::string& key,
                                                                          const std::vector<double>& v, std::size_t k);
  /// Its sample k (0 .. shape_samples - 1) at aspect ratio e, prepared once in the work
  /// folder: its absolute path.
  std::string shape_sample(double e, int k = 0) const;
  PulloutScenarioSettings s_;
  std::string product_file_;  // the model's product file, absolute
  bool yielding_junction_ = false;  // the junction-yield candidate applies
  bool yielding_ribs_ = false;      // the rib-plasticity candidate applies
  double nominal_friction_ = 0.6, nominal_ballast_friction_ = 0.6;
  bool has_block_ = true;  // the model has a surcharge block (the restraint candidate applies)
  bool smooth_front_wall_ = true;  // the model's front wall is frictionless (the front-wall candidate applies)
  mutable std::atomic<int> runs_{0};
  int model_seed_ = 12345;  // the model file's Preparation/seed (coupled_pullout's default)
  // the shape candidate's between-sample variance per value run (value text -> channel ->
  // mean over the points of the variance between its samples)
  mutable std::mutex spread_mutex_;
  mutable std::map<std::string, std::map<std::string, double>> shape_spread_;
};

}  // namespace bg::diagnosis
