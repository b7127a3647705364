// The single rib (and junction) calibration test in bonded form (the paper, sec. 3.2, Fig. 9): a rib of
// bonded balls (bonded_grid.hpp) whose two end cross-sections are the grips, "rows of
// particles" moved at constant velocity apart (one held, one pulled); the strain is the
// grip displacement over the initial grip distance, the force the held grip's reaction
// (the sum of the bond and contact forces on its balls). Explicit DEM with Cundall local
// damping (quasi-static: the pull lasts many wave transits, checked by the rate test),
// dt = safety x the network's stable step. The curve ends when, after bonds broke, the
// force has dropped below 2 % of its peak, or at the maximum strain.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "bonded_grid.hpp"

namespace bg::coupling {

struct BondedTestSettings {
  double rib_length = 0.053;     ///< grip to grip [m]
  double max_strain = 0.15;      ///< [-]
  double strain_rate = 5.0;      ///< pull speed / rib length [1/s] (quasi-static: 0.2 to 10 change the peak by 0.1 %)
  double local_damping = 0.7;    ///< Cundall alpha [-]
  double dt_safety = 0.5;        ///< fraction of the stable time step [-]
  int samples = 300;             ///< curve points to the maximum strain (the failure strain's resolution)
  double contact_stiffness = 1e6;  ///< ball-ball linear contact kn = ks [N/m]
  double friction = 0.6;         ///< ball-ball friction (tan 31 degrees) [-]
  // Checkpoints (single rib and junction tests): the full DEM state and the curve so far.
  std::string checkpoint;        ///< HDF5 checkpoint file; empty: none
  int checkpoint_every = 0;      ///< samples between checkpoints [-]
  bool resume = false;           ///< continue from `checkpoint` if it exists
  int stop_after = 0;            ///< stop after this many samples in total (0: run to the end)
};

struct BondedCurve {
  std::vector<double> strain, force;  ///< [-], [N]
  double peak = 0.0, strain_at_peak = 0.0;
  int balls = 0, bonds = 0, broken_bonds = 0;
  double dt = 0.0;
  long steps = 0;
  bool resumed = false;          ///< continued from a checkpoint
};

BondedCurve bonded_single_rib_test(const BondedGridOptions& o, const BondedTestSettings& s);

/// The options with the TD bonds as the LD set, so that bonded_single_rib_test on them
/// (with the transverse rib's length) is the single rib test of a transverse rib.
BondedGridOptions transverse_rib_options(const BondedGridOptions& o);

/// The single junction test in bonded form (Fig. 8): three junction blocks one `pitch`
/// apart joined by two ribs (LD bonds), the middle block with its cut transverse ribs
/// (half a pitch, TD bonds, free ends); the first block held, the last pulled; strain =
/// grip displacement / (2 pitch), force = the held block's reaction.
BondedCurve bonded_single_junction_test(const BondedGridOptions& o, const BondedTestSettings& s,
                                        double pitch);

/// A recalibrated LD bond set for the single rib targets: the bonded rib is linear in kn
/// up to failure and fails at a load proportional to sigma_c, so from one run with the
/// given set, kn' = kn (F_t / eps_t) / S (S the measured secant stiffness at eps_t) and
/// sigma_c' = sigma_c F_t / F_peak; the result is checked by a second run (`check`).
struct BondRecalibration {
  BondedGridOptions options;
  BondedCurve before, check;
};
BondRecalibration recalibrate_ld_bonds(const BondedGridOptions& o, const BondedTestSettings& s,
                                       double target_force, double target_strain);

/// The in-plane rotation test in bonded form (Fig. 10): a junction block with its four
/// cut ribs (square grid), the ribs gripped at `grip_fraction` of the pitch from the
/// junction centre; the block is turned as a rigid body about the grid normal (its balls
/// driven kinematically, as the paper's rigid block of walls) at `angular_rate` to
/// `max_angle_deg`. Returns the angle [degree] in `strain` and the moment about the
/// normal on the block [N m] in `force`; `slope` [N m/degree] by least squares through
/// the origin over the samples before the first bond breaks (the elastic range), whose
/// angle is `angle_at_first_break` (-1: none broke).
struct BondedRotationCurve : BondedCurve {
  double slope = 0.0;
  double angle_at_first_break = -1.0;  ///< [degree]
};
BondedRotationCurve bonded_in_plane_rotation_test(const BondedGridOptions& o, const BondedTestSettings& s,
                                                  double pitch_x, double pitch_y, double grip_fraction,
                                                  double max_angle_deg, double angular_rate);

/// The paper's three calibration targets (sec. 3.2).
struct BondedTargets {
  double rib_force = 1370.0, rib_strain = 0.105;          ///< at failure [N], [-]
  double junction_force = 1260.0, junction_strain = 0.092;  ///< at failure [N], [-]
  double rotation_stiffness = 0.79;                       ///< [N m/degree]
  /// A transverse rib's failure point (not in the paper; e.g. the FE grid's): the TD
  /// bonds are recalibrated to it as the LD bonds to the single rib; 0: TD as given.
  double transverse_force = 0.0, transverse_strain = 0.0;  ///< [N], [-]
};

/// Geometry and drive of the junction and rotation tests.
struct BondedTestGeometry {
  double pitch_x = 0.065, pitch_y = 0.065;  ///< [m]
  double grip_fraction = 0.2;               ///< rotation test grips, fraction of the pitch [-]
  double max_angle_deg = 5.0;               ///< [degree]
  double angular_rate = 2.0;                ///< [rad/s]
  double transverse_rib_length = 0.053;     ///< the transverse rib test's grip distance [m]
};

/// A recalibration of Table 2 to all three targets, one physical knob per target, in
/// the order in which they decouple:
/// 1. LD bonds (kn, sigma_c) to the single rib (recalibrate_ld_bonds: one rescaling),
///    and, given a transverse target, TD bonds to the transverse rib test the same way
///    (before step 3: the rotation test bends two transverse ribs);
/// 2. junction bonds (kn, sigma_c; the in-plane bonds in and around the blocks) to the
///    single junction test: sigma_c' = sigma_c F_t / F_peak (the junction fails first once
///    it is the weakest section) and kn by the secant method on the specimen's compliance
///    eps_peak / F_peak, which is affine in 1/kn for springs in series;
/// 3. one shear-to-normal stiffness ratio ks/kn for all four bond types (at most 1), by
///    the secant method on log(slope) vs log(ks/kn), to the rotation target: tension
///    tests do not load the shear springs, the rotation test's ribs bend through them
///    (Table 2's ks is ~1e-6 of its LD kn, and the slope 1/35 of the target).
/// Then the three tests are run again with the final set (`rib`, `junction`, `rotation`).
/// `reached` is false, with a note, when a target stays beyond `tolerance` (relative);
/// `log`, if given, receives one line per run.
struct FullBondRecalibration {
  BondedGridOptions published, options;
  BondedCurve rib_published, junction_published;
  BondedRotationCurve rotation_published;
  BondedCurve rib, junction;
  BondedRotationCurve rotation;
  BondedCurve transverse_published, transverse;  ///< with a transverse target only
  int runs = 0;
  bool reached = true;
  std::vector<std::string> notes;
};
FullBondRecalibration recalibrate_bonds(const BondedGridOptions& o, const BondedTestSettings& s,
                                        const BondedTargets& t, const BondedTestGeometry& g,
                                        double tolerance = 0.01,
                                        const std::function<void(const std::string&)>& log = {});

}  // namespace bg::coupling
