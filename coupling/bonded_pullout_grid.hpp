// The paper's bonded-ball geogrid (bonded_grid.hpp; Chen, McDowell & Thom 2013, sec. 3.2)
// laid in the pull-out box, in the same place as the FE grid (lay_specimen): the same
// product, lattice, clamp row and observation points A..E. Its balls are DEM bodies of
// the ballast's System, so nothing couples them but the contacts themselves:
//  - body groups: grid balls kGridGroup, the clamp row's balls kClampGroup, the ballast
//    0, each pair of groups with its own linear law (the app's choice: grid-grid the law
//    the bonded grid was calibrated with, bonded_calibration.hpp, kn = ks = 1e6 N/m;
//    ballast-grid and wall-grid PFC's rule for ball stiffnesses in series, see
//    coupled_pullout.prm), friction 0.6 for ball, box and grid as in the paper;
//  - the clamp: its balls fixed (they ignore forces and keep their velocity), held still
//    while the sample is made, moved along +y at the clamp velocity in the pull; the
//    pull force is minus the y-sum of the bond and contact forces on them;
//  - held (PulloutGrid::hold): every grid ball fixed at rest;
//  - mass scaling: the balls' density times `density_scale` lengthens the critical step
//    (a 0.8 mm polypropylene ball, 1.9 mg, against a 2e6 N/m contact: sqrt(0.4 m / k) =
//    6e-7 s); their gravity is scaled by 1/density_scale so the grid weighs what the real
//    one weighs.
//  - damping: the grid balls get the FE grid's mass-proportional damping (20 /s: a drag
//    c m v of ~0.1 N at the paper's rate), not the ballast's local damping (which drags a
//    pulled grid by a share of the pull force: measured on the FE grid), except in the
//    equilibrium phases (PulloutGrid::set_settling: settling_local_damping);
//  - rupture: bonds break at their strengths only when set_rupture(true) (the pull);
//  - observation points A..E: the centroid of each junction's block of balls, as the FE
//    grid's are its junction nodes (one ball of the block, a corner, turned and tilted
//    with the block: a junction tilted by 0.3 rad as it drapes over the ballast moved it
//    by ~1 mm along the rib, 1.5 % of a 65 mm pitch, read as rib strain).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "bonded_grid.hpp"
#include "pullout_box.hpp"
#include "pullout_grid.hpp"

namespace bg::coupling {

struct BondedPulloutSettings : GridPlacement {
  BondedGridOptions options = table2_options();
  double density_scale = 1.0;  ///< grid ball mass scaling [-]
  double damping_rate = 20.0;  ///< mass-proportional damping of the grid balls (the FE grid's) [1/s]
  double local_damping = 0.0;  ///< Cundall local damping of the grid balls (not the ballast's) [-]
  double settling_local_damping = 0.0;  ///< the same in the equilibrium phases (PulloutGrid::set_settling) [-]
  bool rupture = true;         ///< bonds break at their strengths during the pull [-]
};

class BondedPulloutGrid final : public PulloutGrid {
 public:
  static constexpr int kGridGroup = 1, kClampGroup = 2;
  /// Contact model indices of the grid's laws (registered in the System).
  struct Laws {
    int ballast_grid = -1, grid_grid = -1, grid_wall = -1;
  };
  /// Registers the laws in sys (pair laws by body group, the grid's wall law) and the
  /// grid's gravity scaling.
  static void set_pair_laws(dem::System& sys, const Laws& laws, const BondedPulloutSettings& s);
  /// Rib footprints of the bonded specimen (ball chains as flat ribs) for installation_height().
  static std::vector<FlatRib> footprint(const fem::Product& p, const PulloutBox& box, const BondedPulloutSettings& s);

  /// Builds the specimen with its mid-plane at height z (pair laws: set_pair_laws);
  /// the clamp row held.
  BondedPulloutGrid(dem::System& sys, const fem::Product& p, const PulloutBox& box, const BondedPulloutSettings& s,
                    double z, const Laws& laws);
  /// Attaches to a specimen already in sys, restored from a checkpoint with `ex`.
  BondedPulloutGrid(dem::System& sys, const BondedPulloutSettings& s, const Laws& laws,
                    const dem::CheckpointExtras& ex);

  std::string model() const override { return "bonded"; }
  void set_clamp_velocity(double v) override;
  double clamp_displacement() const override;
  double pull_force() const override;
  std::array<Vec3, 5> observation_points() const override;
  std::array<Vec3, 5> observation_reference() const override { return reference_; }
  void hold(bool on) override;
  bool held() const override { return held_; }
  void set_rupture(bool on) override { sys_.set_bond_rupture(on && s_.rupture); }
  void set_settling(bool on) override;
  bool settling() const override { return settling_; }
  /// Largest bond stress over its strength, max(sigma / sigma_c, tau / tau_c) [-].
  double max_fibre_strain() const override;
  int broken() const override;
  double length_inside() const override { return length_inside_; }
  double height() const override { return z_; }
  double half_thickness() const override;
  double mass() const override;
  std::string summary_line() const override;
  std::vector<std::array<Vec3, 2>> segments() const override;
  Vec3 contact_force() const override;
  Vec3 wall_force() const override;
  int contacts() const override;
  void write_vtu(const std::string& path) const override;
  void save(dem::CheckpointExtras& ex) const override;
  void load(const dem::CheckpointExtras& ex) override;

  /// Moves every grid ball from where it was laid to shape(laid position), at rest (e.g.
  /// into a prepared FE grid's deformed shape, fe_grid_shape.hpp: both grid models on the
  /// same ballast). Call it before the first step after construction. The bonds take the
  /// new shape's stretch (normal force kn A (L - L0)); with `turn` (how the material laid
  /// at X has turned) also its bending, twist and shear: every grid bond is loaded as the
  /// motion of its two balls, each carried to shape(X) and turned by turn(X), would have
  /// loaded it (dem::load_bond_by_motion); without it they start unbent, as if the grid
  /// had been laid in that shape. The observation points keep their laid reference, so
  /// A..E read the new shape's strains; the clamp row follows the map too (an FE grid's
  /// clamp junctions are held in translation while the sample is made, free to turn), and
  /// the clamp displacement counts from its place after the move.
  void conform(const std::function<Vec3(const Vec3&)>& shape, const std::function<dem::Mat3(const Vec3&)>& turn = {});
  /// The deepest overlap of a grid ball with a ballast sphere now (a grid conformed to a
  /// shape whose ribs were thinner than its balls cuts into the ballast that rested on them).
  struct Overlap {
    double depth = 0.0;   ///< [m]
    double radius = 0.0;  ///< of the grid ball [m]
    Vec3 where = Vec3::Zero();  ///< the grid ball's centre [m]
  };
  Overlap deepest_ballast_overlap() const;

  int balls() const;
  int bonds() const;
  /// Gives the grid's bonds the LD, TD, Z and junction sets of `o` (a prepared sample's
  /// grid run with another bond set, as a loaded FE grid takes the run's material): the
  /// bonds keep their current forces, their stiffnesses and strengths become o's. Returns
  /// one line per set that changed ("" if none did).
  std::string apply_bond_set(const BondedGridOptions& o);
  /// The grid's bond sets: LD, TD, Z, junction.
  std::array<dem::ParallelBondParameters, 4> bond_set() const;

 private:
  bool is_grid(int body) const { return sys_.body_group()[body] != 0; }
  dem::System& sys_;
  BondedPulloutSettings s_;
  std::array<std::vector<int>, 5> observation_blocks_;  // body ids of each observation junction's balls
  std::array<int, 4> bond_types_{{0, 1, 2, 3}};  // System bond types of LD, TD, Z, junction
  std::array<Vec3, 5> reference_;
  double clamp_y0_ = 0.0;  // mean y of the clamp balls at installation
  double clamp_v_ = 0.0;
  bool clamp_applied_ = false;  // the clamp balls move at clamp_v_ already
  double length_inside_ = 0.0, z_ = 0.0;
  bool held_ = false;
  bool settling_ = false;
};

}  // namespace bg::coupling
