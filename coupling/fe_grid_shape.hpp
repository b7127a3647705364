// The deformed shape of an FE grid as a map of its laid configuration: a material point
// laid at X (box frame) goes where the grid has carried it. Used to put a bonded-ball grid
// (bonded_pullout_grid.hpp) in the place and shape of the FE grid of a prepared sample, so
// the two grid models can be pulled out of the very same ballast.
//  - Junctions: a point within a junction block (in plan within half the product's
//    junction size of its centre node) moves rigidly with that node, x_c + R_c (X - X_c).
//  - Ribs: the nearest rib element's reference chord X1 X2 (direction e0) and the
//    point's position xi in [0, 1] along it and offset d from it; the centre line is the
//    element's cubic (Hermite) curve through the nodes, tangent to R1 e0 and R2 e0, in the
//    corotated frame of the current chord length l = |x2 - x1| (the corotational beam's
//    own shape, corotational_beam.hpp),
//      c(xi) = h00 x1 + h10 l R1 e0 + h01 x2 + h11 l R2 e0,
//    and the offset turns with the section there: the nodes' rotations interpolated along
//    it (slerp), turned by the least rotation that makes the section normal to the
//    cubic's tangent c'(xi) (the beam's own section: its rotation varies along the element
//    as the cubic's slope does, quadratically, not linearly as the slerp alone),
//      R(xi) = rot(slerp(R1, R2, xi) e0 -> c'(xi)) slerp(R1, R2, xi),   x = c(xi) + R(xi) d.
//  - The rotation of the material there, R_c or R(xi), so that a bonded grid's bonds can
//    carry the FE grid's bending and twist as well as its stretch (dem/parallel_bond.hpp,
//    load_bond_by_motion).
// A rigid motion of the grid maps every point rigidly; a uniform stretch of the centre
// lines stretches the points' distances along them by the same strain (tests).
#pragma once
#include <utility>
#include <vector>

#include "dem/types.hpp"

namespace bg::fem {
class BeamModel;
struct GridDescription;
}  // namespace bg::fem

namespace bg::coupling {

using dem::Mat3;
using dem::Vec3;

class FeGridShape {
 public:
  /// `laid`: the grid as laid (box frame); `now`: its model in the current state;
  /// `junction_nodes`: the junctions' centre nodes; `junction_size`: their plan size [m].
  FeGridShape(const fem::GridDescription& laid, const fem::BeamModel& now, const std::vector<int>& junction_nodes,
              double junction_size);
  /// Where the material point laid at X is now.
  Vec3 map(const Vec3& X) const;
  /// How the material at X has turned (a junction block's centre node's rotation, or a rib
  /// section's R(xi)).
  Mat3 rotation(const Vec3& X) const;
  /// Both at once.
  std::pair<Vec3, Mat3> place(const Vec3& X) const;

 private:
  struct Node {
    Vec3 X, x;
    Mat3 R;
  };
  struct Rib {
    int n1, n2;
  };
  std::vector<Node> nodes_;
  std::vector<Rib> ribs_;
  std::vector<int> junctions_;
  double half_size_;
};

}  // namespace bg::coupling
