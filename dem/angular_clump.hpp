// Irregular multi-sphere clumps for angular, flaky and elongated ballast, in the spirit
// of the multi-ball ballast clumps that followed the two-ball one (Lu & McDowell 2007,
// Powders Technol. 173: 8-ball and 10-ball clumps with asperities; Ferellec & McDowell
// 2010, Granular Matter 12: spheres placed inside a particle's surface).
// Each shape is drawn from a seed:
//  - the particle's dimensions L >= I >= S (an ellipsoid of semi-axes 1, e, e f with
//    elongation e = I / L and flatness f = S / I, each scattered by +- `variation`;
//    railway ballast: I/L ~ 0.7, S/I ~ 0.7, BS EN 933-3/-4 flakiness and shape indices);
//  - a core sphere (radius 0.85 S/2) at the centre;
//  - `balls - 1` corner spheres at points spread over the ellipsoid's surface (the two
//    tips of the long axis first, then farthest-point sampling, so corners do not
//    cluster), each just reaching its point radially and overlapping the core
//    (radius rho_k = max(0.55 (|p_k| - rho_core), (0.35..0.5) S/2), at most |p_k|), so
//    the clump is one connected body whose
//    surface has bumps and corners instead of the two-ball clump's round profile;
//  - the whole scaled so the UNION volume equals the sphere of the equivalent radius
//    (volume from clump_template's grid integration at 48 cells per radius; the
//    volume scales as the cube of the size, so one rescaling is exact).
#pragma once
#include <cstdint>
#include <vector>

#include "clump_template.hpp"

namespace bg::dem {

struct AngularClumpSettings {
  int balls = 8;            ///< spheres per clump (>= 3): a core and corners
  double elongation = 0.7;  ///< I / L [-], in (0, 1]
  double flatness = 0.7;    ///< S / I [-], in (0, 1]
  double variation = 0.1;   ///< each shape's e and f scattered uniformly by +- this fraction
};

/// `count` different shapes from `seed`, each of union volume 4/3 pi R^3 (R: the
/// equivalent radius), body frame at the core's centre. Throws std::invalid_argument
/// on settings outside the ranges above.
std::vector<ClumpTemplate> angular_clumps(int count, double equivalent_radius, const AngularClumpSettings& s,
                                          std::uint64_t seed);

/// The clump's extents along its principal axes of inertia, longest first (L, I, S) [m].
Vec3 principal_dimensions(const ClumpTemplate& t);

}  // namespace bg::dem
