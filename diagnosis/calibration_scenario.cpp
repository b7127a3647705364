#include "calibration_scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "fem/product_file.hpp"
#include "residual_analysis.hpp"

namespace bg::diagnosis {

namespace {
std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
}  // namespace

fem::CalibrationTest calibration_test_from(const std::string& name) {
  if (name == "single rib") return fem::CalibrationTest::single_rib;
  if (name == "single junction") return fem::CalibrationTest::single_junction;
  if (name == "in-plane rotation") return fem::CalibrationTest::in_plane_rotation;
  throw std::invalid_argument("test '" + name + "' is not a calibration test (single rib, single junction, in-plane rotation)");
}

CalibrationScenario::CalibrationScenario(fem::CalibrationTest t, const std::string& product_file,
                                         const fem::CalibrationSettings& s)
    : test_(t), product_file_(product_file), product_(fem::read_product(product_file)), settings_(s) {
  settings_.allow_rupture = false;
  settings_.output_prefix.clear();
}

std::string CalibrationScenario::test_name() const { return fem::calibration_test_name(test_); }

RecordingSchema CalibrationScenario::schema() const {
  // a tension test may be recorded as extension (grip travel): strain = extension / gauge
  if (tension()) return {"strain", {"force"}, "extension", 1.0 / fem::calibration_gauge(test_, product_)};
  return {"angle", {"moment"}, "", 1.0};
}
double CalibrationScenario::control_scale() const { return tension() ? 100.0 : 1.0; }
std::string CalibrationScenario::control_unit() const { return tension() ? "%" : "degree"; }

std::vector<ParameterSpec> CalibrationScenario::baseline_parameters() const {
  switch (test_) {
    case fem::CalibrationTest::single_rib: {
      const double E = product_.rib_material.youngs_modulus;
      return {{"rib Young's modulus", "Pa", 0.5 * E, 2 * E, E, true, 1e-9, "GPa"}};
    }
    case fem::CalibrationTest::single_junction: {
      const double E = product_.junction_material.youngs_modulus;
      return {{"junction Young's modulus", "Pa", 0.5 * E, 2 * E, E, true, 1e-9, "GPa"}};
    }
    case fem::CalibrationTest::in_plane_rotation: {
      const double k = product_.junction_rotation_stiffness;
      return {{"junction rotation stiffness", "N m/rad", 0.2 * k, 5 * k, k, true, 1.0, "N m/rad"}};
    }
  }
  return {};
}

std::vector<CandidateSpec> CalibrationScenario::candidates() const {
  std::vector<CandidateSpec> c;
  if (tension())
    c.push_back({"rib_plasticity", "rib material nonlinearity (elasto-plastic polypropylene)",
                 "the ribs yield and harden: drawn polypropylene softens from a few per cent strain, so the "
                 "force-strain curve bends over before rupture instead of staying straight",
                 {{"yield strain", "-", 0.01, 0.08, 0.03, false, 100.0, "%"},
                  {"post-yield stiffness ratio", "-", 0.1, 0.9, 0.5, false, 1.0, "-"}},
                 {{0.02, 0.3}, {0.05, 0.3}, {0.03, 0.6}}});
  if (tension())
    c.push_back({"grip_slack", "grip slack (the clamp takes up the specimen late)",
                 "the moving grip travels before it holds the rib (jaws seating, the rib slipping in them), so "
                 "the recorded strain runs ahead of the specimen's and the curve starts late",
                 {{"grip slack", "m", 0.0, 2e-3, 0.5e-3, false, 1e3, "mm"}},
                 {{0.3e-3}, {1e-3}}});
  else
    c.push_back({"grip_slack", "play in the rotating grip",
                 "the block that turns the junction has play: it rotates before it bears on the junction, so "
                 "the moment starts late",
                 {{"grip play", "degree", 0.0, 1.0, 0.25, false, 1.0, "degree"}},
                 {{0.1}, {0.4}}});
  if (!tension())
    c.push_back({"junction_rotation_yield", "junction yield in rotation (elasto-plastic junction)",
                 "the junction's polymer yields when the ribs turn about it: past a yield angle the moment grows "
                 "at a fraction of the initial stiffness, so the moment-angle curve bends over instead of staying "
                 "straight (the paper fits it with a straight line of best fit)",
                 {{"rotation yield angle", "degree", 0.3, 3.0, 1.2, false, 1.0, "degree"},
                  {"rotation post-yield ratio", "-", 0.1, 0.9, 0.5, false, 1.0, "-"}},
                 {{0.7, 0.3}, {1.8, 0.3}, {1.2, 0.6}}});
  return c;
}

void CalibrationScenario::configure(int candidate, const std::vector<double>& v, fem::Product& p,
                                    fem::CalibrationSettings& s) const {
  p = product_;
  s = settings_;
  const auto base = baseline_parameters();
  if (v.size() < base.size()) throw std::invalid_argument("calibration scenario: too few values");
  switch (test_) {
    case fem::CalibrationTest::single_rib: p.rib_material.youngs_modulus = v[0]; break;
    case fem::CalibrationTest::single_junction: p.junction_material.youngs_modulus = v[0]; break;
    case fem::CalibrationTest::in_plane_rotation: p.junction_rotation_stiffness = v[0]; break;
  }
  if (candidate < 0) return;
  const auto cands = candidates();
  const CandidateSpec& c = cands.at(static_cast<std::size_t>(candidate));
  const std::size_t k = base.size();
  if (v.size() != k + c.parameters.size()) throw std::invalid_argument("calibration scenario: wrong number of values");
  if (c.key == "rib_plasticity") {
    p.rib_yield.yield_strain = v[k];
    p.rib_yield.post_yield_ratio = v[k + 1];
  } else if (c.key == "grip_slack") {
    s.grip_slack = v[k];
  } else if (c.key == "junction_rotation_yield") {
    p.junction_rotation_yield.yield_angle = v[k] * 3.14159265358979323846 / 180.0;
    p.junction_rotation_yield.post_yield_ratio = v[k + 1];
  }
}

Simulated CalibrationScenario::simulate(int candidate, const std::vector<double>& values, double x_max) const {
  fem::Product p;
  fem::CalibrationSettings s;
  configure(candidate, values, p, s);
  const double xm = 1.02 * x_max;
  // increments about 1/3 of a per cent of strain (or 1/20 degree): the curve's own
  // linear interpolation error is then far below any recording's noise
  if (tension()) {
    s.max_strain = xm;
    s.increments = std::max(20, static_cast<int>(std::ceil(xm / 0.003)));
  } else {
    s.max_angle_deg = xm;
    s.increments = std::max(20, static_cast<int>(std::ceil(xm / 0.05)));
  }
  const fem::CalibrationCurve c = fem::run_calibration_test(test_, p, s);
  Simulated out;
  out.x = c.x;
  out.y[tension() ? "force" : "moment"] = c.y;
  return out;
}

std::pair<double, double> CalibrationScenario::compared_range(const Recording& r) const {
  double last = -1e300;
  for (const auto& rep : r.repeats) last = std::max(last, rep.x.back());
  if (!(last > 0))
    throw std::invalid_argument("recording '" + r.file + "': its " + r.control + " ends at " + num(last) +
                                ", so it does not overlap the simulated test (" + r.control +
                                " from 0 up); the control must be positive in tension or rotation");
  if (!tension()) return {0.0, last};
  // the loading branch: up to the earliest recorded peak (failure) of the repeats
  double end = 1e300;
  for (const auto& rep : r.repeats) {
    const auto& y = rep.y.at("force");
    std::size_t k = 0;
    for (std::size_t i = 0; i < y.size(); ++i)
      if (std::isfinite(y[i]) && (!std::isfinite(y[k]) || y[i] > y[k])) k = i;
    end = std::min(end, rep.x[k]);
  }
  return {0.0, end};
}

std::vector<std::string> CalibrationScenario::write_parameter_file(int candidate, const std::vector<double>& v,
                                                                   const Recording& r, const std::string& path) const {
  fem::Product p;
  fem::CalibrationSettings s;
  configure(candidate, v, p, s);
  std::vector<std::pair<std::string, std::string>> ov;
  std::vector<std::string> lines;
  switch (test_) {
    case fem::CalibrationTest::single_rib:
      ov.push_back({"Rib material/Young's modulus", num(p.rib_material.youngs_modulus)});
      break;
    case fem::CalibrationTest::single_junction:
      ov.push_back({"Junction material/Young's modulus", num(p.junction_material.youngs_modulus)});
      break;
    case fem::CalibrationTest::in_plane_rotation:
      ov.push_back({"Junction/rotation stiffness", num(p.junction_rotation_stiffness)});
      break;
  }
  if (p.rib_yield.yields()) {
    ov.push_back({"Rib material/yield strain", num(p.rib_yield.yield_strain)});
    ov.push_back({"Rib material/post-yield stiffness ratio", num(p.rib_yield.post_yield_ratio)});
  }
  const bool turns = p.junction_rotation_yield.yields();
  if (turns) {
    ov.push_back({"Junction/rotation yield angle", num(p.junction_rotation_yield.yield_angle * 180.0 / 3.14159265358979323846)});
    ov.push_back({"Junction/rotation post-yield ratio", num(p.junction_rotation_yield.post_yield_ratio)});
  }
  if (tension()) {
    // the rupture strain that puts the model's failure at the recorded one
    const double xf = compared_range(r).second;
    double rib = 0, junction = 0;
    fem::CalibrationSettings q = s;
    fem::fibre_strains_at(test_, p, q, xf, rib, junction);
    const bool rib_test = test_ == fem::CalibrationTest::single_rib;
    const double e = rib_test ? rib : junction;
    if (e > 0) {
      ov.push_back({rib_test ? "Rib material/rupture strain" : "Junction material/rupture strain", num(e * (1 + 1e-4))});
      lines.push_back(std::string(rib_test ? "rib" : "junction") + " rupture strain " + num(e * (1 + 1e-4)) +
                      ": the model then fails at the recorded " + num(100 * xf) + " %");
    }
  }
  if (s.grip_slack > 0)
    lines.push_back("the grip slack (" + num(tension() ? 1e3 * s.grip_slack : s.grip_slack) +
                    (tension() ? " mm" : " degree") +
                    ") belongs to the test rig, not the product: it is not in the product file");
  fem::write_product_with(product_file_, path, ov,
                          "Written by diagnose: " + product_.name + " refitted to the " + test_name() +
                              " recording " + r.file + "\n(the entries the diagnosis changed are listed in its report)");
  lines.push_back("product file " + path + ": rerun the calibration with it (calibrate_grid, `set product file`, "
                  "Calibration/calibrate = false to keep these values) or a pull-out (coupled_pullout, "
                  "Grid/product file)");
  return lines;
}

}  // namespace bg::diagnosis
