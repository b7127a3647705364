// The generator of synthetic recordings with a concealed effect (plain C++): it runs the
// full model of a calibration test with one effect switched on at a random magnitude,
// varies the specimen from repeat to repeat, adds load-cell noise, and writes only what a
// laboratory would have (control and measured channels). The effect and its magnitude
// go to a separate truth file that the diagnosis never reads: this library is linked by
// the generator app and the tests only, not by `diagnose`.
//
// Effects (their magnitude ranges are the generator's own, inside the physically
// plausible ranges, not the diagnosis's parameter ranges):
//  - none: the baseline physics (a null recording);
//  - rib plasticity (tension tests): yield strain 1.5-6 %, post-yield ratio 0.15-0.6;
//  - grip slack: 0.2-1.5 mm (tension), 0.1-0.6 degree (rotation);
//  - strain stiffening (tension tests; NOT in the diagnosis's library):
//    fem/strain_stiffening.hpp with c = 4-12.
// Realism: each repeat is a new specimen, its Young's modulus (rotation test: junction
// spring) and rupture strain scattered by `modulus_variation`, `rupture_variation`
// (normal, coefficient of variation); Gaussian load-cell noise of `noise` times the peak;
// the tension curves are sampled to failure and a few points past it.
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "diagnosis/recording.hpp"
#include "fem/calibration_tests.hpp"

namespace bg::diagnosis {

struct SyntheticSettings {
  std::string effect = "none";
  std::uint64_t seed = 1;
  int repeats = 1;
  int points = 60;                  ///< per repeat, on the loading branch
  double noise = 0.01;              ///< load-cell noise / peak [-]
  double modulus_variation = 0.03;  ///< specimen scatter of E (or the junction spring) [-]
  double rupture_variation = 0.03;  ///< specimen scatter of the rupture strain [-]
  /// Where in its range the effect's magnitude lies, each parameter in [0, 1]; < 0:
  /// drawn at random from the seed.
  double magnitude = -1.0;
  /// Pull-out: record the rib strains A-B .. D-E too (the paper's observation points on
  /// the central longitudinal rib, as strain gauges or tell-tales would), each with
  /// Gaussian noise of `noise` times its range; their draws follow the force's and the
  /// porosity's, so those two are the same with or without the strains.
  bool strains = false;
};

struct SyntheticTruth {
  std::string effect;
  std::vector<std::pair<std::string, double>> values;  ///< the effect's parameters (SI)
  std::uint64_t seed = 0;
};

/// The effects the generator knows (for messages): calibration tests, pull-out.
std::vector<std::string> synthetic_effects();
std::vector<std::string> synthetic_pullout_effects();

Recording make_calibration_recording(fem::CalibrationTest t, const fem::Product& p,
                                     const fem::CalibrationSettings& s, const SyntheticSettings& g,
                                     SyntheticTruth& truth);

/// A pull-out recording: the pull-out scenario's full model (a coupled_pullout run on
/// its sample) with one effect ("none", "clamp compliance": k 50-500 kN/m, "clamp slack":
/// 0.3-3 mm (log-uniform), "rolling
/// resistance": mu_r 0.05-0.25, "surcharge restraint": k 30-500 kN/m, "front wall
/// friction": mu 0.2-0.7, "junction rotation yield": yield angle 0.5-2.2 degrees and
/// post-yield ratio 0.15-0.6, "rib plasticity": yield strain 0.4-1.2 % (log-uniform) and
/// post-yield ratio 0.1-0.5, "ballast friction": the ballast's own friction 0.8-1.0 instead
/// of the model's, NOT in the library) at a magnitude from the seed, every `every`-th recorded
/// point, Gaussian noise of `noise` times the peak force on the force and of `noise` times
/// the porosity's range on the porosity (the strains only with SyntheticSettings::strains).
class PulloutScenario;
Recording make_pullout_recording(const PulloutScenario& model, double pull_distance, const SyntheticSettings& g,
                                 SyntheticTruth& truth, int every = 1);

/// The same recording of a pull-out curve already run (a coupled_pullout pullout.csv, read
/// by read_pullout_curve: e.g. a high-fidelity model's run that took an hour), with no
/// effect of the generator's own: its rows up to `pull_distance`, every `every`-th, and
/// the noise above, drawn from g.seed exactly as make_pullout_recording draws it for
/// effect "none" (so the same curve gives the same recording either way). g.effect must
/// be "none"; the truth names the curve's file.
Recording record_pullout_curve(const std::string& curve_file, double pull_distance, const SyntheticSettings& g,
                               SyntheticTruth& truth, int every = 1);

void write_truth(const std::string& path, const SyntheticTruth& t);

}  // namespace bg::diagnosis
