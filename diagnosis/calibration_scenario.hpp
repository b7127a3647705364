// The paper's calibration tests (fem/calibration_tests.hpp) as a diagnosis scenario.
//
// Baseline uncertain parameters (refitted before any candidate): the Young's modulus of
// the part the test loads (rib: single rib; junction: single junction; x 0.5 .. 2) or the
// junction's in-plane spring (rotation test; x 0.2 .. 5). The rupture strain is not
// fitted: the loading branch up to the recorded failure is compared, and the rupture
// strain that puts the model's failure at the recorded one is derived
// (fem::fibre_strains_at) when the parameter file is written.
//
// Candidate missing physics:
//  - rib plasticity (tension tests): elasto-plastic polypropylene ribs
//    (fem/elasto_plastic.hpp): yield strain 1-8 %, post-yield stiffness ratio 0.1-0.9
//    (drawn PP grids soften from a few per cent strain);
//  - grip slack (all tests): the moving grip travels before it takes up the specimen:
//    0-2 mm in tension (a clamp that seats, a rib that slips in its jaws), 0-1 degree
//    in rotation (play in the rotating block).
#pragma once
#include <string>

#include "fem/calibration_tests.hpp"
#include "scenario.hpp"

namespace bg::diagnosis {

class CalibrationScenario final : public Scenario {
 public:
  /// `product_file`: the product's .prm (also the template of the written file).
  CalibrationScenario(fem::CalibrationTest t, const std::string& product_file, const fem::CalibrationSettings& s);
  std::string test_name() const override;
  RecordingSchema schema() const override;
  double control_scale() const override;
  std::string control_unit() const override;
  std::vector<ParameterSpec> baseline_parameters() const override;
  std::vector<CandidateSpec> candidates() const override;
  Simulated simulate(int candidate, const std::vector<double>& values, double x_max) const override;
  /// Each run builds its own FE model (no shared solver state): runs go side by side.
  bool thread_safe() const override { return true; }
  std::pair<double, double> compared_range(const Recording& r) const override;
  std::vector<std::string> write_parameter_file(int candidate, const std::vector<double>& values,
                                                const Recording& r, const std::string& path) const override;
  const fem::Product& product() const { return product_; }

 private:
  /// The product and settings for `values` of `candidate`.
  void configure(int candidate, const std::vector<double>& values, fem::Product& p, fem::CalibrationSettings& s) const;
  bool tension() const { return test_ != fem::CalibrationTest::in_plane_rotation; }
  fem::CalibrationTest test_;
  std::string product_file_;
  fem::Product product_;
  fem::CalibrationSettings settings_;
};

/// "single rib", "single junction", "in-plane rotation" -> the test (throws otherwise).
fem::CalibrationTest calibration_test_from(const std::string& name);

}  // namespace bg::diagnosis
