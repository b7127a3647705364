// Porosity in a PFC-style measurement sphere.
//
// n = 1 - V_solid / V_sphere, where V_solid is the volume of the union of particle
// spheres inside the measurement sphere; spheres of one clump that overlap each other
// are counted once (union per body). Bodies are independent (inter-body overlaps in a
// soft-contact DEM are small and, as in PFC, counted twice).
//  - A body entirely inside: its template union volume (exact).
//  - A body entirely outside: 0.
//  - A single sphere cut by the boundary: analytic sphere/ball intersection.
//  - A collinear multi-sphere body cut by the boundary: slices normal to the body axis
//    have concentric disc cross-sections (radius max_k rho_k(t)), each cut by the
//    measurement-sphere disc; the disc-disc intersection area is analytic and the 1D
//    integral along the axis is done by adaptive Gauss-Kronrod with breakpoints at the
//    sphere poles and the sphere-sphere switch planes (relative tolerance 1e-10).
//  - Other bodies cut by the boundary: regular-grid midpoint integration (documented
//    error bound, see clump_template.hpp).
#pragma once
#include <vector>

#include "types.hpp"

namespace bg::dem {

struct MeasurementSphere {
  Vec3 center = Vec3::Zero();  ///< [m]
  double radius = 0.0;         ///< [m]
};

/// Solid volume inside the measurement sphere. `body_of_sphere[k]` groups spheres
/// into rigid bodies; spheres of one body are assumed contiguous or not, either works.
/// With `body_group` (per body) only bodies of group 0 count (the particles, not the
/// balls of a bonded grid).
double solid_volume_in_sphere(const MeasurementSphere& m, const std::vector<Vec3>& pos,
                              const std::vector<double>& radius,
                              const std::vector<int>& body_of_sphere,
                              const std::vector<int>* body_group = nullptr);

/// Porosity n = 1 - V_solid / (4/3 pi R^3).
double porosity_in_sphere(const MeasurementSphere& m, const std::vector<Vec3>& pos,
                          const std::vector<double>& radius,
                          const std::vector<int>& body_of_sphere,
                          const std::vector<int>* body_group = nullptr);

}  // namespace bg::dem
