// calibrate_grid: the paper's three geogrid calibration tests (single rib, single
// junction, in-plane rotation; Chen, McDowell & Thom 2013, sec. 3.2; and, optionally, the
// single rib test of a transverse rib, which the paper does not have) on the FE grid of a
// product from meshes/ (fem/grid_calibration.hpp), on the paper's bonded-ball grid
// (coupling/bonded_calibration.hpp), or on both, overlaid; optionally fitting the FE
// product's free parameters / recalibrating the bonds to the targets first.
//   calibrate_grid params.prm
//   calibrate_grid --print-default-prm
// Outputs in the output directory: <test>.csv/.png (FE grid: curve and target),
// <test>.pvd with <test>_NNNN.vtu (the deformed FE specimen, for ParaView),
// <test>_reactions.csv (grip reactions at the end), calibrated_<product>.prm (the product
// file with the fitted entries); <test>_bonded.csv/.png and recalibrated_bonds.prm
// (bonded grid); <test>_compare.csv/.png (both: the two curves and their difference);
// summary.json (targets, results, errors, fitted values, the published bond set's
// results, the comparison, notes).

#include <deal.II/base/multithread_info.h>
#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "apps/common/curve_compare.hpp"
#include "apps/common/bonded_grid_parameters.hpp"
#include "apps/common/plot.hpp"
#include "apps/common/prm_input.hpp"
#include "dem/atomic_file.hpp"
#include "coupling/bonded_calibration.hpp"
#include "fem/grid_calibration.hpp"
#include "fem/product_file.hpp"

using namespace bg;
using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace {

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream o;
  o.precision(8);
  o << v;
  return o.str();
}
std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) o += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
  return o + "\"";
}

/// One test's curve as written and compared: x strain [-] or angle [degree], y force [N]
/// or moment [N m].
struct TestResult {
  std::string name;
  bool rotation = false;
  apps::Curve curve;
  double peak = 0, x_at_peak = 0, slope = 0;
  double failure_x = -1;              ///< where the first part fails (-1: nothing failed)
  double target_x = 0, target_y = 0;  ///< the failure point, or (max angle, target moment)
  std::string json;                   ///< its entry in summary.json
};

const char* kTestNames[4] = {"single_rib", "single_junction", "in_plane_rotation", "single_transverse_rib"};

/// CSV and PNG of one test of one grid model ("FE grid" or "bonded balls").
void write_test(const std::string& out, const std::string& product, const TestResult& r,
                const std::string& model, const std::string& suffix, double rotation_target) {
  const std::string base = out + "/" + r.name + suffix;
  {
    dem::AtomicOfstream csv(base + ".csv");
    csv << (r.rotation ? "angle_deg,moment_Nm\n" : "strain,force_N\n");
    for (std::size_t i = 0; i < r.curve.x.size(); ++i) csv << r.curve.x[i] << ',' << r.curve.y[i] << '\n';
    csv.commit();
  }
  const std::string xs = r.rotation ? "1" : "($1*100)", ys = r.rotation ? "2" : "($2/1000)";
  std::string body = "set datafile separator ','\nset grid\nset key left top\nset title '" + product + ": " +
                     r.name + " (" + model + ")' noenhanced\n";
  body += r.rotation ? "set xlabel 'rotation [degree]'\nset ylabel 'moment [N m]'\n"
                     : "set xlabel 'strain [%]'\nset ylabel 'force [kN]'\n";
  body += "plot '" + base + ".csv' every ::1 using " + xs + ":" + ys + " with linespoints lw 2 pt 7 ps 0.6 title '" +
          model + "'";
  if (r.rotation)
    body += ", x * " + json_number(rotation_target) + " with lines dt 2 lw 2 title 'target " +
            json_number(rotation_target) + " N m/degree'\n";
  else if (r.target_y > 0)
    body += ", '-' using 1:2 with points pt 9 ps 2.5 title 'target (failure)'\n" + json_number(100 * r.target_x) +
            "," + json_number(r.target_y / 1000) + "\ne\n";
  else
    body += "\n";  // no target (a transverse rib: not in the paper)
  apps::gnuplot_png(body, base + ".png");
}

std::string tension_json(const TestResult& r) {
  std::ostringstream js;
  const bool target = r.target_y > 0;  // none for a transverse rib unless the FE grid's
  js << "{\"test\": \"" << r.name << "\", \"peak_force_N\": " << json_number(r.peak)
     << ", \"strain_at_peak\": " << json_number(r.x_at_peak) << ", \"target_force_N\": "
     << (target ? json_number(r.target_y) : "null") << ", \"target_strain\": "
     << (target ? json_number(r.target_x) : "null") << ", \"force_relative_error\": "
     << (target ? json_number((r.peak - r.target_y) / r.target_y) : "null") << ", \"strain_relative_error\": "
     << (target ? json_number((r.x_at_peak - r.target_x) / r.target_x) : "null");
  return js.str();
}
std::string rotation_json(const TestResult& r, double target) {
  std::ostringstream js;
  js << "{\"test\": \"in_plane_rotation\", \"slope_Nm_per_degree\": " << json_number(r.slope)
     << ", \"target_Nm_per_degree\": " << json_number(target) << ", \"relative_error\": "
     << json_number((r.slope - target) / target);
  return js.str();
}

void print_result(const TestResult& r, double rotation_target, const std::string& extra) {
  if (r.rotation)
    std::printf("  %-18s slope %.4g N m/degree (target %.4g, %+.1f %%)%s\n", r.name.c_str(), r.slope,
                rotation_target, 100 * (r.slope - rotation_target) / rotation_target, extra.c_str());
  else if (!(r.target_y > 0))
    std::printf("  %-18s peak %.4g kN at %.2f %% strain (no target)%s\n", r.name.c_str(), r.peak / 1000,
                100 * r.x_at_peak, extra.c_str());
  else
    std::printf("  %-18s peak %.4g kN at %.2f %% strain (target %.4g kN at %.2f %%; %+.1f %%, %+.1f %%)%s\n",
                r.name.c_str(), r.peak / 1000, 100 * r.x_at_peak, r.target_y / 1000, 100 * r.target_x,
                100 * (r.peak - r.target_y) / r.target_y, 100 * (r.x_at_peak - r.target_x) / r.target_x,
                extra.c_str());
}

/// Prints each note and returns them as a JSON array.
std::string print_notes(const std::vector<std::string>& notes) {
  std::string js = "[";
  for (std::size_t k = 0; k < notes.size(); ++k) {
    std::printf("  note: %s\n", notes[k].c_str());
    js += (k ? ", " : "") + json_string(notes[k]);
  }
  return js + "]";
}

struct Inputs {
  std::filesystem::path product_path;
  fem::Product product;
  std::string model, out;
  coupling::BondedGridOptions bo;
  coupling::BondedTestSettings bs;
  double rotation_rate = 2.0;
  fem::CalibrationSettings s;
  fem::CalibrationTargets t;
  bool run_test[4] = {true, true, true, false};
  double td_force = 0, td_strain = 0;  ///< the transverse rib's target (0: none; the FE grid's with bonded targets = fem grid)
  bool calibrate = true;
  bool bonded_to_fem = false;  ///< Calibration/bonded targets = fem grid
  double tol = 1e-3, bonded_tol = 0.01;
};

/// Test k's curve with its targets: the failure point, or (max angle, target moment).
TestResult make_result(int k, apps::Curve curve, double peak, double x_at_peak, double slope, const Inputs& in) {
  TestResult r;
  r.name = kTestNames[k];
  r.rotation = k == 2;
  r.curve = std::move(curve);
  r.peak = peak;
  r.x_at_peak = x_at_peak;
  r.slope = slope;
  r.target_x = k == 0 ? in.t.rib_strain : k == 1 ? in.t.junction_strain : k == 2 ? in.s.max_angle_deg : in.td_strain;
  r.target_y = k == 0   ? in.t.rib_force
               : k == 1 ? in.t.junction_force
               : k == 2 ? in.t.rotation_stiffness * in.s.max_angle_deg
                        : in.td_force;
  return r;
}

/// The FE grid: fit (optional) and the three tests; returns the results and the part of
/// summary.json with the fitted parameters.
std::vector<TestResult> run_fem(const Inputs& in, std::string& fit_json) {
  fem::Product product = in.product;
  const fem::CalibrationTargets& t = in.t;
  fem::CalibrationFit fit;
  if (in.calibrate) {
    std::fprintf(stderr, "calibrating %s (FE grid) ...\n", product.name.c_str());
    fit = fem::calibrate_product(product, t, in.s, in.tol);
    std::vector<std::pair<std::string, std::string>> ov;
    for (const auto& f : fit.parameters) ov.push_back({f.entry, json_number(f.value)});
    fem::write_product_with(in.product_path.string(), in.out + "/calibrated_" + product.name + ".prm", ov,
                            "Calibrated by calibrate_grid to the paper's three calibration tests\n"
                            "(fitted entries: rib and junction E and rupture strain, junction spring).");
  }
  std::vector<TestResult> results;
  const fem::CalibrationTest tests[4] = {fem::CalibrationTest::single_rib, fem::CalibrationTest::single_junction,
                                         fem::CalibrationTest::in_plane_rotation, fem::CalibrationTest::single_rib};
  const fem::Product transverse = fem::transverse_rib_product(product);  // after the fit: the same material
  for (int k = 0; k < 4; ++k) {
    if (!in.run_test[k]) continue;
    std::fprintf(stderr, "running %s (FE grid) ...\n", kTestNames[k]);
    fem::CalibrationSettings sk = in.s;
    sk.grid_point = k == 0 ? t.rib_strain : k == 1 ? t.junction_strain : 0.0;
    sk.output_prefix = in.out + "/" + kTestNames[k];
    const fem::CalibrationCurve c = fem::run_calibration_test(tests[k], k == 3 ? transverse : product, sk);
    TestResult r = make_result(k, {c.x, c.y}, c.peak, c.x_at_peak, c.slope, in);
    if (c.ruptured) r.failure_x = c.x_at_peak;
    r.json = r.rotation ? rotation_json(r, t.rotation_stiffness) + "}"
                        : tension_json(r) + ", \"ruptured\": " + (c.ruptured ? "true" : "false") +
                              ", \"failed_part\": " + json_string(c.failed_part) + "}";
    write_test(in.out, product.name, r, "FE grid", "", t.rotation_stiffness);
    results.push_back(r);
    print_result(r, t.rotation_stiffness, c.ruptured ? ", failed in the " + c.failed_part : ", no failure");
  }
  std::ostringstream js;
  js << "\"fitted\": [";
  for (std::size_t k = 0; k < fit.parameters.size(); ++k) {
    const auto& f = fit.parameters[k];
    std::printf("  fitted %-36s %12.5g (from %.5g)%s\n", f.entry.c_str(), f.value, f.start,
                f.reached ? "" : "  TARGET NOT REACHED");
    js << (k ? ", " : "") << "{\"entry\": " << json_string(f.entry) << ", \"start\": " << json_number(f.start)
       << ", \"value\": " << json_number(f.value) << ", \"target_reached\": " << (f.reached ? "true" : "false")
       << ", \"note\": " << json_string(f.note) << "}";
  }
  js << "], \"fem_notes\": " << print_notes(fit.notes);
  fit_json = js.str();
  return results;
}

using apps::bond_set;
using apps::kBondSets;

TestResult bonded_result(int k, const coupling::BondedCurve& c, double slope, double first_break,
                         const Inputs& in) {
  TestResult r = make_result(k, {c.strain, c.force}, c.peak, c.strain_at_peak, slope, in);
  r.failure_x = c.broken_bonds > 0 ? c.strain_at_peak : -1.0;
  if (k == 2 && first_break >= 0)  // the last sample before the first bond broke
    for (double x : c.strain)
      if (x < first_break) r.failure_x = x;
  std::ostringstream js;
  js << (r.rotation ? rotation_json(r, in.t.rotation_stiffness) : tension_json(r)) << ", \"balls\": " << c.balls
     << ", \"bonds\": " << c.bonds << ", \"broken_bonds\": " << c.broken_bonds << ", \"time_step_s\": "
     << json_number(c.dt) << ", \"steps\": " << c.steps << "}";
  r.json = js.str();
  return r;
}

/// The bonded-ball grid: recalibration of Table 2 (optional) and the three tests.
std::vector<TestResult> run_bonded(const Inputs& in, std::string& recal_json) {
  coupling::BondedTestSettings bs = in.bs;
  bs.max_strain = in.s.max_strain;
  coupling::BondedTestGeometry g;
  g.pitch_x = in.product.pitch_x;
  g.pitch_y = in.product.pitch_y;
  g.grip_fraction = in.s.rotation_grip_fraction;
  g.max_angle_deg = in.s.max_angle_deg;
  g.angular_rate = in.rotation_rate;
  g.transverse_rib_length =
      fem::calibration_gauge(fem::CalibrationTest::single_rib, fem::transverse_rib_product(in.product));
  coupling::BondedTestSettings bs_t = bs;  // the transverse rib test: its own length, the TD bonds as LD
  bs_t.rib_length = g.transverse_rib_length;
  coupling::BondedCurve curves[4];
  double slope = 0.0, first_break = -1.0;
  recal_json = "\"bonds_recalibrated\": false";
  if (in.calibrate) {
    std::fprintf(stderr, "recalibrating the bonds to the three targets (bonded balls) ...\n");
    coupling::BondedTargets bt{in.t.rib_force, in.t.rib_strain, in.t.junction_force, in.t.junction_strain,
                               in.t.rotation_stiffness};
    if (in.run_test[3]) {  // TD bonds to the transverse rib's target, when it has one
      bt.transverse_force = in.td_force;
      bt.transverse_strain = in.td_strain;
    }
    const coupling::FullBondRecalibration r = coupling::recalibrate_bonds(
        in.bo, bs, bt, g, in.bonded_tol, [](const std::string& line) { std::fprintf(stderr, "  %s\n", line.c_str()); });
    std::printf("bonded balls, published set (Table 2): rib %.4g kN at %.2f %%, junction %.4g kN at %.2f %%, "
                "rotation %.4g N m/degree\n",
                r.rib_published.peak / 1000, 100 * r.rib_published.strain_at_peak, r.junction_published.peak / 1000,
                100 * r.junction_published.strain_at_peak, r.rotation_published.slope);
    if (!r.transverse_published.strain.empty())
      std::printf("  published set, transverse rib: %.4g kN at %.2f %%\n", r.transverse_published.peak / 1000,
                  100 * r.transverse_published.strain_at_peak);
    std::ostringstream js, prm;
    prm << "# Bonds recalibrated by calibrate_grid to the three calibration tests' targets, "
        << (in.bonded_to_fem ? "the FE grid's own results\n# of " + in.product.name + " (Calibration/bonded targets = fem grid)"
                             : std::string("the paper's"))
        << "\n# (" << in.t.rib_force
        << " N at " << in.t.rib_strain << "; " << in.t.junction_force << " N at " << in.t.junction_strain << "; "
        << in.t.rotation_stiffness << " N m/degree"
        << (in.run_test[3] && in.td_force > 0
                ? "; transverse rib " + json_number(in.td_force) + " N at " + json_number(in.td_strain)
                : std::string())
        << ") for the layout of this run, in " << r.runs
        << " runs. Published (Table 2) values in the comments.\nsubsection Bonded grid\n";
    js << "\"bonds_recalibrated\": true, \"recalibration_runs\": " << r.runs << ", \"targets_reached\": "
       << (r.reached ? "true" : "false") << ", \"published_set\": {\"single_rib_peak_N\": "
       << json_number(r.rib_published.peak) << ", \"single_rib_strain_at_peak\": "
       << json_number(r.rib_published.strain_at_peak) << ", \"single_junction_peak_N\": "
       << json_number(r.junction_published.peak) << ", \"single_junction_strain_at_peak\": "
       << json_number(r.junction_published.strain_at_peak) << ", \"rotation_Nm_per_degree\": "
       << json_number(r.rotation_published.slope);
    if (!r.transverse_published.strain.empty())
      js << ", \"transverse_rib_peak_N\": " << json_number(r.transverse_published.peak)
         << ", \"transverse_rib_strain_at_peak\": " << json_number(r.transverse_published.strain_at_peak);
    js << "}, \"recalibrated_bonds\": [";
    for (int k = 0; k < 4; ++k) {
      const dem::ParallelBondParameters &a = bond_set(in.bo, k), &b = bond_set(r.options, k);
      prm << "  subsection " << kBondSets[k] << " bonds\n"
          << "    set normal stiffness = " << json_number(b.kn) << "   # " << json_number(a.kn) << "\n"
          << "    set shear stiffness  = " << json_number(b.ks) << "   # " << json_number(a.ks) << "\n"
          << "    set normal strength  = " << json_number(b.tensile_strength) << "   # "
          << json_number(a.tensile_strength) << "\n  end\n";
      js << (k ? ", " : "") << "{\"set\": \"" << kBondSets[k] << "\", \"kn_Pa_per_m\": " << json_number(b.kn)
         << ", \"ks_Pa_per_m\": " << json_number(b.ks) << ", \"sigma_c_Pa\": " << json_number(b.tensile_strength)
         << ", \"published_kn\": " << json_number(a.kn) << ", \"published_ks\": " << json_number(a.ks)
         << ", \"published_sigma_c\": " << json_number(a.tensile_strength) << "}";
      std::printf("  %-8s bonds: kn %.4g Pa/m (published %.4g), ks %.4g Pa/m (%.4g), sigma_c %.4g Pa (%.4g)\n",
                  kBondSets[k], b.kn, a.kn, b.ks, a.ks, b.tensile_strength, a.tensile_strength);
    }
    prm << "end\n";
    js << "], \"recalibration_notes\": " << print_notes(r.notes);
    recal_json = js.str();
    dem::AtomicOfstream f(in.out + "/recalibrated_bonds.prm");
    f << prm.str();
    f.commit();
    curves[0] = r.rib;
    curves[1] = r.junction;
    curves[2] = r.rotation;
    if (in.run_test[3])
      curves[3] = !r.transverse.strain.empty()
                      ? r.transverse
                      : coupling::bonded_single_rib_test(coupling::transverse_rib_options(r.options), bs_t);
    slope = r.rotation.slope;
    first_break = r.rotation.angle_at_first_break;
  } else {
    for (int k = 0; k < 4; ++k) {
      if (!in.run_test[k]) continue;
      std::fprintf(stderr, "running %s (bonded balls) ...\n", kTestNames[k]);
      if (k == 0) curves[0] = coupling::bonded_single_rib_test(in.bo, bs);
      if (k == 3) curves[3] = coupling::bonded_single_rib_test(coupling::transverse_rib_options(in.bo), bs_t);
      if (k == 1) curves[1] = coupling::bonded_single_junction_test(in.bo, bs, g.pitch_x);
      if (k == 2) {
        const coupling::BondedRotationCurve c = coupling::bonded_in_plane_rotation_test(
            in.bo, bs, g.pitch_x, g.pitch_y, g.grip_fraction, g.max_angle_deg, g.angular_rate);
        curves[2] = c;
        slope = c.slope;
        first_break = c.angle_at_first_break;
      }
    }
  }
  std::vector<TestResult> results;
  for (int k = 0; k < 4; ++k) {
    if (!in.run_test[k]) continue;
    results.push_back(bonded_result(k, curves[k], slope, first_break, in));
    write_test(in.out, in.product.name, results.back(), "bonded balls", "_bonded", in.t.rotation_stiffness);
    print_result(results.back(), in.t.rotation_stiffness,
                 ", bonded balls: " + std::to_string(curves[k].balls) + " balls, " + std::to_string(curves[k].bonds) +
                     " bonds");
  }
  return results;
}

/// FE vs bonded on each test: overlay, difference, and its measures, from 0 to the first
/// failure of the two (the curves' common range up to failure; the whole range if neither
/// fails); differences relative to the larger of the two curves' maxima in that range.
std::string compare_models(const Inputs& in, const std::vector<TestResult>& fe, const std::vector<TestResult>& bo) {
  std::ostringstream js;
  js << "\"comparison\": [";
  std::printf("FE grid vs bonded balls:\n");
  for (std::size_t k = 0; k < fe.size() && k < bo.size(); ++k) {
    const TestResult &a = fe[k], &b = bo[k];
    double x1 = std::min(a.curve.x.back(), b.curve.x.back());
    for (double f : {a.failure_x, b.failure_x})
      if (f > 0) x1 = std::min(x1, f);
    const apps::CurveDifference d = apps::compare_curves(a.curve, b.curve, 0.0, x1);
    double scale = 0.0;
    for (std::size_t i = 0; i < d.x.size(); ++i) scale = std::max({scale, std::abs(d.ya[i]), std::abs(d.yb[i])});
    const std::string base = in.out + "/" + a.name + "_compare";
    {
      dem::AtomicOfstream csv(base + ".csv");
      csv << (a.rotation ? "angle_deg,fe_moment_Nm,bonded_moment_Nm,difference_Nm\n"
                         : "strain,fe_force_N,bonded_force_N,difference_N\n");
      for (std::size_t i = 0; i < d.x.size(); ++i)
        csv << d.x[i] << ',' << d.ya[i] << ',' << d.yb[i] << ',' << d.ya[i] - d.yb[i] << '\n';
      csv.commit();
    }
    const std::string fx = a.rotation ? "1" : "($1*100)", fy = a.rotation ? "2" : "($2/1000)";
    const std::string fe_csv = in.out + "/" + a.name + ".csv", bo_csv = in.out + "/" + a.name + "_bonded.csv";
    std::string body = "set datafile separator ','\nset grid\nset key left top\nset title '" + in.product.name + ": " +
                       a.name + ", FE grid vs bonded balls' noenhanced\n";
    body += a.rotation ? "set xlabel 'rotation [degree]'\nset ylabel 'moment [N m]'\nset y2label 'FE - bonded [N m]'\n"
                       : "set xlabel 'strain [%]'\nset ylabel 'force [kN]'\nset y2label 'FE - bonded [kN]'\n";
    body += "set y2tics\nset ytics nomirror\nplot '" + fe_csv + "' every ::1 using " + fx + ":" + fy +
            " with linespoints lw 2 pt 7 ps 0.5 title 'FE grid', '" + bo_csv + "' every ::1 using " + fx + ":" + fy +
            " with lines lw 2 title 'bonded balls', '" + base + ".csv' every ::1 using " + fx + ":" +
            (a.rotation ? "4" : "($4/1000)") + " axes x1y2 with lines dt 2 lw 2 title 'difference (right axis)'\n";
    apps::gnuplot_png(body, base + ".png");
    const double rel_max = d.max_abs / scale, rel_rms = d.rms / scale;
    std::printf("  %-18s up to %s %.4g: max difference %.1f %% of the peak (at %.4g), RMS %.1f %%", a.name.c_str(),
                a.rotation ? "angle" : "strain", x1, 100 * rel_max, d.at_x, 100 * rel_rms);
    for (const auto& [who, f] : {std::pair<const char*, double>{"FE grid", a.failure_x}, {"bonded balls", b.failure_x}})
      std::printf("; %s %s", who, f >= 0 ? ("fails at " + json_number(f)).c_str() : "does not fail");
    std::printf("\n");
    js << (k ? ", " : "") << "{\"test\": \"" << a.name << "\", \"compared_up_to\": " << json_number(x1)
       << ", \"max_difference_relative\": " << json_number(rel_max) << ", \"rms_difference_relative\": "
       << json_number(rel_rms) << ", \"at\": " << json_number(d.at_x) << ", \"fe_failure\": "
       << json_number(a.failure_x) << ", \"bonded_failure\": " << json_number(b.failure_x) << ", \"fe_peak\": "
       << json_number(a.rotation ? a.slope : a.peak) << ", \"bonded_peak\": "
       << json_number(b.rotation ? b.slope : b.peak) << "}";
  }
  js << "]";
  return js.str();
}

void declare(ParameterHandler& prm) {
  prm.enter_subsection("Grid");
  prm.declare_entry("product file", "../../meshes/SSLA20.prm", Patterns::FileName(),
                    "Product description; a relative path is taken from this .prm file's folder [-]");
  prm.declare_entry("grid model", "fem", Patterns::Selection("fem|bonded|both"),
                    "fem: the deal.II beam grid; bonded: the paper's grid of parallel-bonded "
                    "balls; both: the two, overlaid, with their difference [-]");
  prm.leave_subsection();
  prm.enter_subsection("Bonded grid");
  apps::declare_bonded_grid_parameters(prm);
  prm.declare_entry("rib length", "0.053", Patterns::Double(),
                    "Single rib test: grip to grip (the FE rib: pitch - junction size) [m]");
  prm.declare_entry("strain rate", "5", Patterns::Double(),
                    "Pull speed / rib length (0.2 to 10 give the same peak within 0.1 %) [1/s]");
  prm.declare_entry("samples", "300", Patterns::Integer(10), "Curve points to the maximum strain [-]");
  prm.declare_entry("local damping", "0.7", Patterns::Double(), "Cundall alpha for the quasi-static pull [-]");
  prm.declare_entry("rotation rate", "2", Patterns::Double(), "Rotation test: the block's angular speed [rad/s]");
  prm.declare_entry("recalibration tolerance", "0.01", Patterns::Double(),
                    "Relative tolerance of each recalibrated target (with Calibration/calibrate) [-]");
  prm.leave_subsection();
  prm.enter_subsection("Tests");
  prm.declare_entry("single rib", "true", Patterns::Bool(), "Run the single rib tension test [-]");
  prm.declare_entry("single junction", "true", Patterns::Bool(), "Run the single junction test [-]");
  prm.declare_entry("in-plane rotation", "true", Patterns::Bool(), "Run the in-plane rotation test [-]");
  prm.declare_entry("single transverse rib", "false", Patterns::Bool(),
                    "Run the single rib test on a transverse rib too (its section, pitch - junction size "
                    "long, the bonded grid's TD bonds; not in the paper, so no target; with Calibration/"
                    "bonded targets = fem grid the TD bonds are recalibrated to the FE transverse rib's "
                    "failure point, as the LD bonds to the FE single rib) [-]");
  prm.declare_entry("elements per rib", "6", Patterns::Integer(1), "Beam elements per rib [-]");
  prm.declare_entry("increments", "60", Patterns::Integer(1), "Load increments to the maximum [-]");
  prm.declare_entry("maximum strain", "0.15", Patterns::Double(), "Tension tests run to this strain [-]");
  prm.declare_entry("maximum angle", "5", Patterns::Double(), "Rotation test runs to this angle [degree]");
  prm.declare_entry("rotation grip fraction", "0.2", Patterns::Double(),
                    "Rotation test: ribs gripped at this fraction of the pitch from the junction "
                    "centre (not in the paper; see the README on its effect) [-]");
  prm.leave_subsection();
  prm.enter_subsection("Targets");
  prm.declare_entry("single rib force", "1370", Patterns::Double(), "Force at failure [N]");
  prm.declare_entry("single rib strain", "0.105", Patterns::Double(), "Strain at failure [-]");
  prm.declare_entry("single junction force", "1260", Patterns::Double(), "Force at failure [N]");
  prm.declare_entry("single junction strain", "0.092", Patterns::Double(), "Strain at failure [-]");
  prm.declare_entry("in-plane rotation stiffness", "0.79", Patterns::Double(),
                    "Moment per angle [N m/degree]");
  prm.leave_subsection();
  prm.enter_subsection("Calibration");
  prm.declare_entry("calibrate", "true", Patterns::Bool(),
                    "Fit E and rupture strains of ribs and junctions and the junction spring "
                    "to the targets before running the tests [-]");
  prm.declare_entry("tolerance", "1e-3", Patterns::Double(), "Relative tolerance of each fit [-]");
  prm.declare_entry("bonded targets", "paper", Patterns::Selection("paper|fem grid"),
                    "What the bonds are recalibrated to: paper, the Targets section (with calibrate); fem grid, "
                    "the FE grid's own three results (its rib and junction failure points, its rotation slope; "
                    "after its fit if calibrate is true, as the product file has it if not), so that both "
                    "grid models are the same grid in the three tests (grid model = both; the bonds are then "
                    "recalibrated whatever calibrate says) [-]");
  prm.leave_subsection();
  prm.enter_subsection("Output");
  prm.declare_entry("directory", "output/calibrate_grid", Patterns::DirectoryName(),
                    "Output folder (created) [-]");
  prm.leave_subsection();
}

int run(const std::string& file) {
  ParameterHandler prm;
  declare(prm);
  apps::parse_prm(prm, file);
  Inputs in;
  prm.enter_subsection("Grid");
  in.product_path = prm.get("product file");
  if (in.product_path.is_relative()) in.product_path = std::filesystem::absolute(file).parent_path() / in.product_path;
  in.model = prm.get("grid model");
  prm.leave_subsection();
  prm.enter_subsection("Bonded grid");
  auto pos = [&](const std::string& where, const std::string& key) {
    const double v = prm.get_double(key);
    apps::require_positive(where + key, v);
    return v;
  };
  in.bo = apps::get_bonded_grid_options(prm, "Bonded grid/");
  const int junction_rows = in.bo.junction_rows;
  in.bs.rib_length = pos("Bonded grid/", "rib length");
  in.bs.strain_rate = pos("Bonded grid/", "strain rate");
  in.bs.samples = prm.get_integer("samples");
  in.bs.local_damping = prm.get_double("local damping");
  in.rotation_rate = pos("Bonded grid/", "rotation rate");
  in.bonded_tol = pos("Bonded grid/", "recalibration tolerance");
  if (!(in.bs.local_damping >= 0 && in.bs.local_damping < 1))
    throw apps::InputError("parameter 'Bonded grid/local damping' = " + prm.get("local damping") +
                           " is not allowed: it must be in [0, 1)");
  prm.leave_subsection();
  fem::CalibrationSettings& s = in.s;
  prm.enter_subsection("Tests");
  in.run_test[0] = prm.get_bool("single rib");
  in.run_test[1] = prm.get_bool("single junction");
  in.run_test[2] = prm.get_bool("in-plane rotation");
  in.run_test[3] = prm.get_bool("single transverse rib");
  s.elements_per_rib = prm.get_integer("elements per rib");
  s.increments = prm.get_integer("increments");
  s.max_strain = prm.get_double("maximum strain");
  apps::require_positive("Tests/maximum strain", s.max_strain);
  s.max_angle_deg = prm.get_double("maximum angle");
  apps::require_positive("Tests/maximum angle", s.max_angle_deg);
  s.rotation_grip_fraction = prm.get_double("rotation grip fraction");
  apps::require_positive("Tests/rotation grip fraction", s.rotation_grip_fraction);
  prm.leave_subsection();
  fem::CalibrationTargets& t = in.t;
  prm.enter_subsection("Targets");
  t.rib_force = prm.get_double("single rib force");
  t.rib_strain = prm.get_double("single rib strain");
  t.junction_force = prm.get_double("single junction force");
  t.junction_strain = prm.get_double("single junction strain");
  t.rotation_stiffness = prm.get_double("in-plane rotation stiffness");
  for (const auto& [n, v] : std::vector<std::pair<std::string, double>>{
           {"single rib force", t.rib_force}, {"single rib strain", t.rib_strain},
           {"single junction force", t.junction_force}, {"single junction strain", t.junction_strain},
           {"in-plane rotation stiffness", t.rotation_stiffness}})
    apps::require_positive("Targets/" + n, v);
  prm.leave_subsection();
  if (t.rib_strain >= s.max_strain || t.junction_strain >= s.max_strain)
    throw apps::InputError("parameter 'Tests/maximum strain' = " + json_number(s.max_strain) +
                           " is not allowed: it must exceed the target strains (" + json_number(t.rib_strain) +
                           ", " + json_number(t.junction_strain) + ")");
  prm.enter_subsection("Calibration");
  in.calibrate = prm.get_bool("calibrate");
  in.tol = prm.get_double("tolerance");
  apps::require_positive("Calibration/tolerance", in.tol);
  in.bonded_to_fem = prm.get("bonded targets") == "fem grid";
  prm.leave_subsection();
  prm.enter_subsection("Output");
  in.out = prm.get("directory");
  prm.leave_subsection();
  try {
    in.product = fem::read_product(in.product_path.string());
  } catch (const std::invalid_argument& e) {
    throw apps::InputError(std::string("parameter 'Grid/product file': ") + e.what());
  }
  in.bo.junction_rows = junction_rows > 0 ? junction_rows : coupling::junction_rows_for(in.product, in.bo);
  if (in.model != "fem" && in.calibrate && !(in.run_test[0] && in.run_test[1] && in.run_test[2]))
    throw apps::InputError("parameter 'Calibration/calibrate' = true with grid model = " + in.model +
                           " is not allowed unless all three tests run (the bonds are recalibrated to all three)");
  if (in.bonded_to_fem && !(in.model == "both" && in.run_test[0] && in.run_test[1] && in.run_test[2]))
    throw apps::InputError("parameter 'Calibration/bonded targets' = fem grid is not allowed with grid model = " +
                           in.model + (in.model == "both" ? " and not all three tests" : "") +
                           ": it needs grid model = both and all three tests (the FE grid's results are the targets)");
  std::filesystem::create_directories(in.out);

  std::printf("product %s, grid model %s%s\n", in.product.name.c_str(), in.model.c_str(),
              in.calibrate ? ", calibrated" : "");
  std::vector<TestResult> fe, bonded;
  std::string fit_json, recal_json, cmp_json;
  if (in.model != "bonded") fe = run_fem(in, fit_json);
  Inputs ib = in;  // the bonded grid's inputs: its targets are the FE grid's results with bonded targets = fem grid
  if (in.bonded_to_fem) {
    for (int k = 0; k < 2; ++k)
      if (fe[k].failure_x < 0)
        throw apps::InputError("parameter 'Calibration/bonded targets' = fem grid: the FE grid's " +
                               std::string(kTestNames[k]) + " did not fail by 'Tests/maximum strain' = " +
                               json_number(in.s.max_strain) + ", so it has no failure point to be a target "
                               "(allowed: a larger maximum strain)");
    ib.t.rib_force = fe[0].peak;
    ib.t.rib_strain = fe[0].x_at_peak;
    ib.t.junction_force = fe[1].peak;
    ib.t.junction_strain = fe[1].x_at_peak;
    ib.t.rotation_stiffness = fe[2].slope;
    if (in.run_test[3]) {
      if (fe[3].failure_x < 0)
        throw apps::InputError("parameter 'Calibration/bonded targets' = fem grid: the FE grid's "
                               "single_transverse_rib did not fail by 'Tests/maximum strain' = " +
                               json_number(in.s.max_strain) + ", so it has no failure point to be a target "
                               "(allowed: a larger maximum strain, or single transverse rib = false)");
      ib.td_force = fe[3].peak;
      ib.td_strain = fe[3].x_at_peak;
    }
    ib.calibrate = true;
    std::printf("bonded targets: the FE grid's results (rib %.4g kN at %.2f %%, junction %.4g kN at %.2f %%, "
                "rotation %.4g N m/degree)\n",
                ib.t.rib_force / 1000, 100 * ib.t.rib_strain, ib.t.junction_force / 1000, 100 * ib.t.junction_strain,
                ib.t.rotation_stiffness);
    if (in.run_test[3])
      std::printf("bonded targets: the FE transverse rib, %.4g kN at %.2f %% (the TD bonds)\n", ib.td_force / 1000,
                  100 * ib.td_strain);
  }
  if (in.model != "fem") bonded = run_bonded(ib, recal_json);
  if (in.model == "both") cmp_json = compare_models(ib, fe, bonded);

  dem::AtomicOfstream js(in.out + "/summary.json");
  js << "{\n  \"product\": " << json_string(in.product.name) << ",\n  \"grid_model\": \"" << in.model << "\",\n"
     << "  \"calibrated\": " << (in.calibrate ? "true" : "false");
  if (in.model != "fem")
    js << ",\n  \"bonded_targets\": {\"source\": \"" << (in.bonded_to_fem ? "fem grid" : "paper")
       << "\", \"single_rib_force_N\": " << json_number(ib.t.rib_force) << ", \"single_rib_strain\": "
       << json_number(ib.t.rib_strain) << ", \"single_junction_force_N\": " << json_number(ib.t.junction_force)
       << ", \"single_junction_strain\": " << json_number(ib.t.junction_strain)
       << ", \"rotation_Nm_per_degree\": " << json_number(ib.t.rotation_stiffness)
       << ", \"transverse_rib_force_N\": " << (ib.td_force > 0 ? json_number(ib.td_force) : "null")
       << ", \"transverse_rib_strain\": " << (ib.td_force > 0 ? json_number(ib.td_strain) : "null") << "}";
  for (const auto* part : {&fe, &bonded}) {
    if (part->empty()) continue;
    js << ",\n  \"" << (part == &fe ? "tests" : "bonded_tests") << "\": [\n";
    for (std::size_t k = 0; k < part->size(); ++k) js << "    " << (*part)[k].json << (k + 1 < part->size() ? "," : "") << "\n";
    js << "  ]";
  }
  for (const std::string* part : {&fit_json, &recal_json, &cmp_json})
    if (!part->empty()) js << ",\n  " << *part;
  js << "\n}\n";
  js.commit();
  std::printf("results in %s/\n", in.out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  dealii::MultithreadInfo::set_thread_limit(1);  // deal.II's own task threads off (ours are explicit)
  std::string file;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--print-default-prm") {
      ParameterHandler prm;
      declare(prm);
      prm.print_parameters(std::cout, ParameterHandler::PRM);
      return 0;
    } else if (a == "-h" || a == "--help") {
      std::puts("usage: calibrate_grid params.prm | --print-default-prm");
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "error: unknown option '%s' (allowed: --print-default-prm)\n", a.c_str());
      return 2;
    } else file = a;
  }
  if (file.empty()) {
    std::fprintf(stderr, "usage: calibrate_grid params.prm\n");
    return 2;
  }
  return apps::run_guarded([&] { return run(file); });
}
