// Rigid clump templates and their mass properties.
//
// A template is a set of spheres (centres in the body frame, radii). Mass, centre of
// mass and inertia come from the volume of the UNION of the spheres (overlap counted
// once), not from the sum of the spheres.
//  - Collinear templates (all centres on one line, e.g. the paper's two-ball clump):
//    the union is a solid of revolution with radius profile
//    rho(t) = max_k sqrt(r_k^2 - (t - t_k)^2). Between the breakpoints where the
//    maximising sphere changes, rho^2 is a quadratic in t, so V = int pi rho^2 dt,
//    the first moment, the axial moment int (pi/2) rho^4 dt and the transverse moment
//    int (pi/4 rho^4 + pi rho^2 t^2) dt are polynomial integrals evaluated exactly by
//    Gauss-Legendre quadrature (exact to round-off).
//  - Templates of spheres that do not overlap (e.g. a surcharge block of touching balls):
//    the sums of the spheres' volumes, moments and (parallel-axis) inertias, exact.
//  - General templates: midpoint-rule integration on a regular grid over the bounding
//    box with n cells per (smallest) radius; the error is estimated by comparing with
//    grids of twice the spacing and returned as `volume_error_bound`; the tests
//    check the bound holds against exact answers. The integral along z is done
//    exactly (each grid column meets the union in a union of z-intervals), so only a
//    2D midpoint sum remains. The fine grid's columns split by index parity into four
//    grids of twice the spacing whose mean is the fine result; the bound is
//    4 * max_p |V_2h,p - V_h| (the same for the inertia, Frobenius norm). It is an
//    a-posteriori estimate, not a guarantee: over 6300 random three-sphere templates
//    (12..96 cells per radius) the true error was typically 0.1 max_p |..| and at most
//    3.1 max_p |..| (factor 2 was exceeded in 0.1 % of cases, factor 4 never).
//    Relative volume error: about 1e-3 at 24 cells per radius, 5e-5 at 96 (bound 5e-4).
#pragma once
#include <vector>

#include "types.hpp"

namespace bg::dem {

struct ClumpTemplate {
  std::vector<Vec3> centers;   ///< sphere centres, body frame [m]
  std::vector<double> radii;   ///< sphere radii [m]

  /// The paper's two-ball clump: two spheres of radius r, centres a distance d apart
  /// along the body x axis, centred on the origin.
  static ClumpTemplate two_ball(double r, double d);
  /// Radius r of each ball in a two-ball clump with centres r*d_over_r apart whose
  /// union volume equals that of a sphere of radius R_eq.
  static double two_ball_radius_for_volume(double R_eq, double d_over_r);
};

struct MassProperties {
  double volume = 0.0;        ///< union volume [m^3]
  double mass = 0.0;          ///< [kg]
  Vec3 com = Vec3::Zero();    ///< centre of mass in the template frame [m]
  Mat3 inertia = Mat3::Zero();///< inertia tensor about the COM, template axes [kg m^2]
  Vec3 principal_moments = Vec3::Zero(); ///< ascending [kg m^2]
  Mat3 principal_axes = Mat3::Identity();///< columns: principal axes in template frame
  double volume_error_bound = 0.0;       ///< 0 for exact (collinear) templates [m^3]
  double inertia_error_bound = 0.0;      ///< Frobenius norm; 0 if exact [kg m^2]
  bool exact = false;
};

struct MassPropertiesOptions {
  int cells_per_radius = 24;  ///< grid resolution for general templates
  bool force_grid = false;    ///< use the grid even for collinear templates (tests)
};

/// Mass properties of the union of the template spheres at the given density.
MassProperties compute_mass_properties(const ClumpTemplate& t, double density,
                                       const MassPropertiesOptions& opt = {});

/// Volume of the intersection of two spheres (a lens); exact.
double sphere_sphere_intersection_volume(double r1, double r2, double d);

/// Volume of the part of a sphere (centre c, radius r) inside the ball of radius R
/// centred at the origin; exact.
double sphere_in_ball_volume(const Vec3& c, double r, double R);

// ---- Building blocks shared with measurement_sphere.cpp ---------------------------

/// Union of spheres with collinear centres as a solid of revolution about the line
/// origin + t * axis: on piece k, rho^2(t) = r2 - (t - tc)^2 for t in [t0, t1]
/// (one sphere dominates each piece; gaps between disjoint spheres have no piece).
struct RevolutionProfile {
  struct Piece {
    double t0, t1;  ///< piece limits along the axis [m]
    double tc, r2;  ///< centre (axis coordinate) and squared radius of the sphere
  };
  Vec3 origin = Vec3::Zero();
  Vec3 axis = Vec3::UnitX();
  std::vector<Piece> pieces;
};

/// Builds the profile of the union of the spheres into `out` (reusing its storage).
/// Returns false, leaving `out` unspecified, if the centres are not collinear (a
/// centre farther than 1e-10 * size from the line through the two most distant ones).
bool build_revolution_profile(const std::vector<Vec3>& centers,
                              const std::vector<double>& radii, RevolutionProfile& out);

/// Volume of the solid of revolution, int pi rho^2 dt; exact.
double profile_volume(const RevolutionProfile& p);

/// Grid integration of the union of spheres, optionally clipped to a ball (the clip
/// interval is intersected with each column's union). Returns volume, first and second
/// moments (about `ref`) for the fine grid and its four parity sub-grids.
struct GridMoments {
  double volume = 0.0;
  Vec3 first = Vec3::Zero();   ///< int (x - ref) dV
  Mat3 second = Mat3::Zero();  ///< int (x - ref)(x - ref)^T dV
};
struct GridIntegration {
  Vec3 ref = Vec3::Zero();
  GridMoments fine;
  GridMoments coarse[4];  ///< sub-grids of spacing 2h; their mean is `fine`
};
GridIntegration integrate_union_on_grid(const std::vector<Vec3>& centers,
                                        const std::vector<double>& radii,
                                        int cells_per_radius,
                                        const Vec3* clip_center = nullptr,
                                        double clip_radius = 0.0);
/// The volume error bound of a grid integration, 4 * max_p |V_2h,p - V_h| [m^3].
double grid_volume_error_bound(const GridIntegration& g);

}  // namespace bg::dem
