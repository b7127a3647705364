// The paper's own geogrid model: balls joined by parallel bonds (Chen, McDowell & Thom
// 2013, sec. 3.2, Fig. 7; bonds: dem/parallel_bond.hpp). It lives in coupling/ because
// the grid is laid out from the FE grid's product description (fem/), so that both grid
// models share their geometry: ribs, junction blocks, and specimens with square or
// triangular apertures.
//
// Layout (the paper gives no dimensions; each choice is a parameter):
// - a rib is `rows` x `layers` parallel chains of balls along its axis (two layers, as
//   the paper's "two-layer" model); the ball radius varies linearly from `end_radius` at
//   the rib ends to `mid_radius` at the rib centre ("smaller balls at the centre of the
//   ribs"), consecutive balls touching; rows sit side by side across the rib and layers
//   one above the other, touching;
// - a junction is a block of `junction_rows` x `junction_rows` x `junction_layers` balls
//   of `end_radius`, as wide as the product's junction (junction_rows_for) and as deep as
//   the ribs (junction_layers 0: `layers`) or deeper (a product whose junctions are
//   thicker than its ribs, e.g. SSLA30's 6.5 mm against 1.3-2 mm: one rib layer and three
//   junction layers); the ribs' layers sit at the block's mid-depth;
// - every pair of touching balls (gap below 1e-9 m) is bonded: bonds between the two
//   layers are the "Z" bonds, the others LD along longitudinal (and, triangular,
//   diagonal) ribs, TD along transverse ribs (Table 2's parameter sets); the in-plane
//   bonds inside a junction block and between a block and its ribs are the junction
//   ("J") bonds, Table 2's LD set by default (the paper has no separate junction set; a
//   recalibrated one is in bonded_calibration.hpp).
#pragma once
#include <array>
#include <utility>
#include <vector>

#include "dem/parallel_bond.hpp"
#include "dem/system.hpp"
#include "fem/grid_generator.hpp"

namespace bg::coupling {

struct BondedGridOptions {
  double end_radius = 1.0e-3;   ///< ball radius near the junctions [m]
  double mid_radius = 0.8e-3;   ///< ball radius at the rib centre [m]
  int rows = 2;                 ///< balls across a rib [-]
  int junction_rows = 2;        ///< balls along a junction block's side [-] (junction_rows_for)
  int layers = 2;               ///< ball layers (the paper's two-layer model) [-]
  int junction_layers = 0;      ///< ball layers of a junction block; 0: `layers` [-]
  double density = 900.0;       ///< polypropylene [kg/m^3]
  dem::ParallelBondParameters ld, td, z, junction;  ///< the four bond types
};

/// Table 2 of the paper (biaxial grid): LD and TD bonds, R = 1 mm; the Z bonds are not in
/// the table: taken as the TD set, and the junction bonds as the LD set (stated
/// assumptions).
BondedGridOptions table2_options();

/// The k-th bond set (0 LD, 1 TD, 2 Z, 3 junction; the order of add_bond_types) and its
/// name (the parameter files' subsection "<name> bonds").
extern const char* const kBondSets[4];
dem::ParallelBondParameters& bond_set(BondedGridOptions& o, int k);
const dem::ParallelBondParameters& bond_set(const BondedGridOptions& o, int k);

/// The bond type indices registered in a System by add_bond_types.
struct BondTypes {
  int ld = -1, td = -1, z = -1, junction = -1;
};

struct BondedRib {
  std::vector<int> bodies;           ///< all balls (body indices)
  std::vector<int> start_balls, end_balls;  ///< the cross-sections at the two ends
  int first_bond = 0, n_bonds = 0;   ///< bonds [first, first + n) belong to it
};

/// Adds the balls and bonds of one rib from a to b (the centres of its end balls), in the
/// grid plane, the ball chains along the rib; bond_type_along for the bonds along and
/// across the rib, bond_type_z between the layers (types registered in sys).
BondedRib add_bonded_rib(dem::System& sys, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         const BondedGridOptions& o, int bond_type_along, int bond_type_z);

/// Registers the four bond types in sys.
BondTypes add_bond_types(dem::System& sys, const BondedGridOptions& o);

/// The junction block's balls per side that make it as wide as the product's junction
/// (at least the rib's rows).
int junction_rows_for(const fem::Product& p, const BondedGridOptions& o);

/// The junction block's ball layers: junction_layers, or the ribs' layers when it is 0.
int junction_layers_of(const BondedGridOptions& o);

/// A junction block: junction_rows x junction_rows x junction_layers_of(o) balls of the end radius centred at c, its
/// sides along x and y; internal touching pairs bonded (`bond_type_plane` in plane, Z
/// between layers).
std::vector<int> add_bonded_junction(dem::System& sys, const Eigen::Vector3d& c,
                                     const BondedGridOptions& o, int bond_type_plane,
                                     int bond_type_z);

/// Bonds every touching pair (|gap| below `tolerance`) with one ball in `a` and one in
/// `b` (bodies), with `type`; returns the number of bonds made. (A rib's end balls are
/// a little off the end radius, as its radii are scaled to span the rib: rib-to-block
/// bonds use a tolerance of 10 % of the radius, as PFC installs bonds across small gaps.)
int bond_touching(dem::System& sys, const std::vector<int>& a, const std::vector<int>& b,
                  int type, double tolerance = 1e-9);

/// Joins a rib end to a junction block: every ball of `rib_end` is bonded to the block
/// balls it touches (gap below 10 % of its radius) or, when it touches none (a rib that
/// meets the block's square side at an angle, triangular grids), to its nearest block
/// ball, as PFC bonds across a small gap. Returns the bonds made.
int bond_rib_to_block(dem::System& sys, const std::vector<int>& rib_end, const std::vector<int>& block,
                      int type);

/// The ball radii along a rib whose end-ball centres are L apart (add_bonded_rib's
/// profile: end radius to mid radius, scaled so that touching balls span L).
std::vector<double> rib_ball_radii(double L, const BondedGridOptions& o);

/// Distance from a junction block's centre `c` along the in-plane unit vector `t` at
/// which a rib's end cross-section (rows x layers balls of radius `rib_end_radius`)
/// first touches the block's balls without overlapping any: the centre of its balls.
double rib_start_distance(const dem::System& sys, const std::vector<int>& block, const Eigen::Vector3d& c,
                          const Eigen::Vector3d& t, const BondedGridOptions& o, double rib_end_radius);

/// The end points (end-ball centres) of a rib from block a (centre ca) towards block b
/// (centre cb) whose end balls just touch both blocks, the rib's own end radius
/// included; with `block_b` empty the rib ends at cb (a cut rib).
std::pair<Eigen::Vector3d, Eigen::Vector3d> place_rib(const dem::System& sys, const std::vector<int>& block_a,
                                                      const Eigen::Vector3d& ca, const std::vector<int>& block_b,
                                                      const Eigen::Vector3d& cb, const BondedGridOptions& o);

struct BondedSpecimen {
  std::vector<int> junction_first_ball;  ///< per junction (lattice order), its first ball
  std::vector<std::vector<int>> junction_balls;
  std::vector<int> clamp_balls;          ///< the balls of the front row of junctions
  std::array<int, 5> observation{{-1, -1, -1, -1, -1}};  ///< A..E: a ball of each junction
  std::vector<BondedRib> ribs;
  int balls = 0, bonds = 0;
};

/// The bonded-ball version of a specimen (the same lattice, clamp row and observation
/// points A..E as fem::generate_specimen), in the plane z = z0, square or triangular
/// apertures. Ribs run between the junction blocks: LD along x (square) or on the
/// diagonals (triangular), TD along y.
BondedSpecimen build_bonded_specimen(dem::System& sys, const fem::Product& p,
                                     const fem::SpecimenSize& s, const BondedGridOptions& o,
                                     double z0 = 0.0);
/// The same, the generator's frame placed rigidly: x -> R x + t (R a rotation about z).
BondedSpecimen build_bonded_specimen(dem::System& sys, const fem::Product& p,
                                     const fem::SpecimenSize& s, const BondedGridOptions& o,
                                     const Eigen::Matrix3d& R, const Eigen::Vector3d& t);

}  // namespace bg::coupling
