// The paper's three calibration tests of a geogrid (Chen, McDowell & Thom 2013,
// sec. 3.2, Figs. 8-10, after Konietzky et al. 2004), rebuilt with the FE grid:
// - single rib: one longitudinal rib cut at the junction edges (length pitch - junction
//   size, thicker near both ends), both ends gripped (all six dofs), one pulled along
//   the rib; strain = elongation / rib length, force = the grip's reaction. Target
//   1.37 kN at 10.5 % at failure.
// - single junction: three junctions in a line (two ribs), the middle one with its cut
//   transverse ribs (half a pitch each side, free ends); the upper junction fixed, the
//   lower pulled; strain = elongation / (2 pitch). Target 1.26 kN at 9.2 %.
// - in-plane rotation: one junction with its ribs cut at half a pitch and gripped at the
//   cuts; the junction turned about the grid normal (a rigid block); moment = reaction
//   about the normal. Target 0.79 N m/degree.
// Displacement (rotation) control in equal increments; a curve ends when the force has
// dropped below 2 % of its peak after a rupture, or at the maximum strain (angle).
// Test-rig options for the mismatch diagnosis: a grip with slack (it travels before it
// takes up the specimen; the recorded control is the grip's travel, so the curve is the
// specimen's shifted by the slack, exact for a rigid grip with backlash), and a rib law in
// place of the product's.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "grid_generator.hpp"

namespace bg::fem {

enum class CalibrationTest { single_rib, single_junction, in_plane_rotation };

struct CalibrationSettings {
  int elements_per_rib = 6;
  int increments = 60;             ///< to the maximum strain or angle
  double max_strain = 0.15;        ///< tension tests [-]
  double max_angle_deg = 5.0;      ///< rotation test [degree]
  bool allow_rupture = true;       ///< false: elastic curve only (for fitting)
  /// A strain (tension tests) that must fall on the increment grid, e.g. the target
  /// failure strain, so that the curve has a point there (0: none). The increments are
  /// shortened slightly to put it there.
  double grid_point = 0.0;
  /// When set (a path prefix, e.g. "out/single_rib"), the deformed specimen is written
  /// every `snapshot_every` increments and at the end (<prefix>_NNNN.vtu, collected in
  /// <prefix>.pvd with the control value as time) and its grip reactions at the end
  /// (<prefix>_reactions.csv).
  std::string output_prefix;
  int snapshot_every = 5;
  /// Rotation test: the ribs are gripped at this fraction of the pitch from the junction
  /// centre (the paper does not give its grip distance; 0.5: the cut at mid-rib) [-]
  double rotation_grip_fraction = 0.5;
  /// Slack of the moving grip (tension tests [m], rotation test [degree]) [-]
  double grip_slack = 0.0;
  /// Rib material in place of the product's law (built from the product's rib
  /// parameters); empty: the product's law (elasto_plastic.hpp: make_beam_material).
  std::function<std::shared_ptr<const BeamMaterial>(const ElasticBrittleParameters&)> rib_law;
};

struct CalibrationCurve {
  CalibrationTest test;
  std::vector<double> x;  ///< strain [-] or angle [degree]
  std::vector<double> y;  ///< force [N] or moment [N m]
  double peak = 0.0;      ///< largest y
  double x_at_peak = 0.0;
  bool ruptured = false;
  std::string failed_part;  ///< "rib" or "junction" (first element to rupture)
  /// Largest fibre strain of the rib and of the junction elements at the last point.
  double rib_fibre_strain = 0.0, junction_fibre_strain = 0.0;
  /// Slope of y over x by least squares through the origin (rotation test) [N m/deg].
  double slope = 0.0;
  /// Grip travel per unit of control: the gauge length [m] (tension), 1 degree (rotation).
  double gauge = 1.0;
};

/// The gauge of test t for product p: rib length (single rib), 2 pitches (single
/// junction) [m]; 1 for the rotation test (its control is in degrees).
double calibration_gauge(CalibrationTest t, const Product& p);

CalibrationCurve run_calibration_test(CalibrationTest t, const Product& p,
                                      const CalibrationSettings& s);

/// Largest fibre strain of the rib and junction elements of test `t` when its control
/// variable is `x` (no rupture): what a rupture strain must be for failure at x.
void fibre_strains_at(CalibrationTest t, const Product& p, const CalibrationSettings& s,
                      double x, double& rib, double& junction);

const char* calibration_test_name(CalibrationTest t);

/// The product with its transverse ribs in place of its longitudinal ones (section and
/// pitch: pitch_y for square apertures, the lattice side for triangular ones), so that
/// single_rib on it is the single rib test of a transverse rib (the paper tests
/// longitudinal ribs only; a transverse test calibrates the TD bonds of the bonded grid).
Product transverse_rib_product(const Product& p);

}  // namespace bg::fem
