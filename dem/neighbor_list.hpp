// Verlet neighbour lists built from a cell list (linked-cell binning), O(N).
//
// Each sphere s has a share h_s of the skin: skin/2, or with skin_radius_ratio c > 0,
// min(skin/2, c r_s). Pairs (i < j, different bodies) whose surfaces are closer than
// h_i + h_j are listed, sorted by (i, j); sphere-wall candidates closer than 2 h_s
// likewise by (sphere, wall). The list is rebuilt when some sphere has moved more than
// h_s since the last build (or a wall and a sphere together more than 2 h_s), so no
// contact can be missed in between. With equal shares this is the classic Verlet list;
// with the ratio, small spheres (a bonded grid's 1 mm balls among 40 mm ballast) list
// only their near neighbours instead of every ball within the ballast's skin.
// On a rebuild the contact history of pairs that persist is carried over by a merge
// of the old and new sorted lists.
#pragma once
#include <vector>

#include "contact_model.hpp"
#include "types.hpp"
#include "wall.hpp"

namespace bg::dem {

struct NeighborList {
  // sphere-sphere candidates, sorted by (i, j), i < j
  std::vector<int> pi, pj;
  std::vector<ContactHistory> ph;
  std::vector<Vec3> pf;                ///< force on i (j gets -f); valid while touching
  std::vector<unsigned char> ptouch;  ///< 1 while touching
  std::vector<double> pfn;            ///< normal force (0 when open)
  // sphere-wall candidates, sorted by (sphere, wall)
  std::vector<int> ws, ww;
  std::vector<ContactHistory> wh;
  std::vector<Vec3> wf;                ///< force on the sphere; valid while touching
  std::vector<unsigned char> wtouch;
  std::vector<double> wfn;
};

struct NeighborBuildInput {
  const std::vector<Vec3>* x;
  const std::vector<double>* r;
  const std::vector<int>* body;
  const std::vector<Wall>* walls;
  double skin;
  int threads;
  double skin_radius_ratio = 0.0;  ///< c above; 0: every share is skin / 2
};

/// A sphere's share of the skin (see the top of this file).
inline double skin_share(double skin, double skin_radius_ratio, double r) {
  return skin_radius_ratio > 0 && skin_radius_ratio * r < 0.5 * skin ? skin_radius_ratio * r : 0.5 * skin;
}

/// Builds `nl` anew, carrying the history of `nl`'s current touching contacts over.
void build_neighbor_list(const NeighborBuildInput& in, NeighborList& nl);
/// Sizes the per-contact output arrays after pi/pj/ws/ww/ph/wh were set (a restart).
void reset_contact_outputs(NeighborList& nl);

/// Candidate pairs by brute force (O(N^2)), for tests.
std::vector<std::pair<int, int>> brute_force_pairs(const std::vector<Vec3>& x,
                                                   const std::vector<double>& r,
                                                   const std::vector<int>& body,
                                                   double skin, double skin_radius_ratio = 0.0);

/// Renumbers spheres: new_index[old] (-1 when removed). Entries of removed spheres are
/// dropped; a pair whose ends trade order is flipped (its history negated, as it is
/// stored as seen from i) and the lists are sorted again when the numbering is not
/// monotonic (a spatial re-sort).
void remap_neighbor_list(const std::vector<int>& new_index, NeighborList& nl);

}  // namespace bg::dem
