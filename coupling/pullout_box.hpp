// The pull-out box of Chen, McDowell & Thom (2013), sec. 3.3 (DESIGN.md §1), around a
// geogrid of either model: the slot in the front wall, the surcharge block, and the
// height at which a grid can be laid on the lower half without touching a particle.
// Box frame: x across (width), y the pull direction (the clamp beyond y = hi.y), z up.
//  - Slot: the front wall (y = hi.y) becomes two frictionless rectangles below and above
//    an opening of `slot_height` at the grid plane; the grid passes through (the grid has
//    no contact with walls), particles cannot (slot height < their size).
//  - Surcharge block: the paper's "600 bonded balls weighted by their density": one rigid
//    clump of a single layer of touching balls covering the box (less a margin to the
//    side walls, so the walls carry none of it), its density set so that its weight is
//    the surcharge; it rests on the ballast and may tilt and settle with it.
#pragma once
#include <string>
#include <vector>

#include "dem/system.hpp"
#include "fem/grid_generator.hpp"

namespace bg::coupling {

using dem::Vec3;

struct PulloutBox {
  Vec3 lo = Vec3::Zero();
  Vec3 hi = Vec3(0.4, 0.6, 0.4);  ///< inner box [m]
  double slot_height = 0.012;     ///< opening of the front wall around the grid [m]
};

/// The front wall (named "ymax") split around a slot centred at z_slot: "slot_below" keeps
/// the wall's index, "slot_above" is added; both use `model` (a frictionless law).
/// Throws std::invalid_argument if there is no "ymax" wall or the slot leaves the box.
void open_slot(dem::System& sys, const PulloutBox& box, double z_slot, int model);
/// True for the two walls open_slot leaves of the front wall.
bool is_slot_wall(const dem::Wall& w);

struct SurchargeBlock {
  double force = 500.0;        ///< its weight [N]
  double ball_radius = 0.01;   ///< [m]
  double side_margin = 0.005;  ///< gap to each side wall [m]
  /// Bottom of the balls; a negative value places it `clearance` above the highest
  /// particle [m].
  double bottom = -1.0;
  double clearance = 0.002;    ///< [m]
};

/// Adds the block (a clump body) above the particles at gravity g [m/s^2]; returns its body
/// index. Throws std::invalid_argument naming the value if the block does not fit in the
/// box or an explicit bottom overlaps a particle.
int add_surcharge_block(dem::System& sys, const SurchargeBlock& b, const PulloutBox& box, double g);

/// A segment of a grid laid flat (its plan footprint, 2 width / 2 depth about it) for
/// installation_height().
struct FlatRib {
  Vec3 a, b;            ///< end points, z ignored [m]
  double half_width = 0.0, half_depth = 0.0;  ///< [m]
};

/// Lowest height of the grid's mid-plane at which none of `ribs` (swept rectangles along
/// the segments) overlaps a particle sphere, plus `clearance`. Spheres outside every
/// footprint are ignored; `floor` is returned if none is under the grid.
double installation_height(const dem::System& sys, const std::vector<FlatRib>& ribs, double clearance,
                           double floor);

}  // namespace bg::coupling

namespace bg::coupling {

/// Where a specimen lies in the box (both grid models): its rear junction row
/// `back_gap` in front of the back wall, the clamp row `clamp_outside` beyond the front
/// wall, as many apertures as fit, centred across with at least `side_gap` to a side wall.
struct GridPlacement {
  double back_gap = 0.03;       ///< back wall to the rear junction row [m]
  double clamp_outside = 0.02;  ///< front wall to the clamp row [m]
  double side_gap = 0.005;      ///< least gap between the grid and a side wall [m]
};

/// The generator's specimen (fem::generate_specimen, its frame: x towards the clamp, y
/// across) for the box and the rigid motion into the box frame: grid x -> box +y, grid
/// y -> box -x, mid-plane at height z (box = R grid + t).
struct GridLayout {
  fem::SpecimenSize size;
  fem::Mat3 R;
  fem::Vec3 t;
};
/// Throws std::invalid_argument if fewer than two junction rows or one pitch fit.
GridLayout lay_specimen(const fem::Product& p, const PulloutBox& box, const GridPlacement& s, double z,
                        int elements_per_rib);

}  // namespace bg::coupling
