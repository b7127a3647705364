// Mass properties of clump templates against answers obtained independently of the
// implementation's max-profile quadrature:
//  - inclusion-exclusion: union = spheres - lenses, each lens split at its radical
//    plane into two spherical caps whose moments are integrated by hand below;
//  - the parallel-axis theorem for disjoint spheres (I_sphere = 2/5 m r^2);
//  - a fixed-seed Monte Carlo estimate with a tolerance of 5 standard errors.
// Cap of a sphere of radius r (centre at x = 0) cut at x = a, the part a <= x <= r:
//   V   = pi (r^2 (r - a) - (r^3 - a^3)/3)
//   Mx  = int x dV   = pi (r^2 - a^2)^2 / 4
//   X2  = int x^2 dV = pi (r^2 (r^3 - a^3)/3 - (r^5 - a^5)/5)
//   Iax = int (y^2 + z^2) dV = pi/2 (r^4 (r - a) - 2 r^2 (r^3 - a^3)/3 + (r^5 - a^5)/5)
// (a = -r gives the whole sphere: 4/3 pi r^3, 0, 4/15 pi r^5, 8/15 pi r^5).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/clump_template.hpp"

namespace bg::dem {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Volume, first moment and second moment tensor (int x x^T dV) about the origin, per
// unit density: inclusion-exclusion is exact on these linear quantities.
struct Moments {
  double V = 0.0;
  Vec3 S = Vec3::Zero();
  Mat3 Q = Mat3::Zero();
  Moments operator+(const Moments& o) const { return {V + o.V, S + o.S, Q + o.Q}; }
  Moments operator-(const Moments& o) const { return {V - o.V, S - o.S, Q - o.Q}; }
  Vec3 com() const { return S / V; }
  Mat3 inertia() const {  // about the centre of mass
    const Mat3 C = Q - V * com() * com().transpose();
    return C.trace() * Mat3::Identity() - C;
  }
};

// Axisymmetric solid about the line p + t u, from its 1D moments
// V, Mt = int t dV, T2 = int t^2 dV, Iax = int |w|^2 dV (w: distance from the axis):
// int x x^T = p p^T V + (p u^T + u p^T) Mt + u u^T T2 + Iax/2 (1 - u u^T).
struct Axial {
  double V, Mt, T2, Iax;
};
Moments to_3d(const Axial& a, const Vec3& p, const Vec3& u) {
  Moments m;
  m.V = a.V;
  m.S = p * a.V + u * a.Mt;
  m.Q = p * p.transpose() * a.V + (p * u.transpose() + u * p.transpose()) * a.Mt +
        u * u.transpose() * a.T2 + 0.5 * a.Iax * (Mat3::Identity() - u * u.transpose());
  return m;
}
Axial sphere_axial(double tc, double r) {
  const double V = 4.0 / 3.0 * kPi * std::pow(r, 3);
  return {V, tc * V, 4.0 / 15.0 * kPi * std::pow(r, 5) + tc * tc * V, 8.0 / 15.0 * kPi * std::pow(r, 5)};
}
// Cap of the sphere (centre tc, radius r) where dir * (t - tc) >= a, dir = +-1.
Axial cap_axial(double tc, double r, double a, double dir) {
  const double V = kPi * (r * r * (r - a) - (r * r * r - a * a * a) / 3.0);
  const double M = kPi * std::pow(r * r - a * a, 2) / 4.0;
  const double X2 = kPi * (r * r * (std::pow(r, 3) - std::pow(a, 3)) / 3.0 - (std::pow(r, 5) - std::pow(a, 5)) / 5.0);
  const double Iax = 0.5 * kPi * (std::pow(r, 4) * (r - a) - 2.0 * r * r * (std::pow(r, 3) - std::pow(a, 3)) / 3.0 +
                                  (std::pow(r, 5) - std::pow(a, 5)) / 5.0);
  return {V, tc * V + dir * M, tc * tc * V + 2.0 * tc * dir * M + X2, Iax};
}
// Lens of two overlapping spheres at ta < tb (neither inside the other): the caps
// beyond the radical plane t_p, (t_p - ta)^2 - ra^2 = (t_p - tb)^2 - rb^2.
Axial lens_axial(double ta, double ra, double tb, double rb) {
  const double d = tb - ta, tp = ta + (d * d + ra * ra - rb * rb) / (2.0 * d);
  const Axial A = cap_axial(ta, ra, tp - ta, +1.0), B = cap_axial(tb, rb, tb - tp, -1.0);
  return {A.V + B.V, A.Mt + B.Mt, A.T2 + B.T2, A.Iax + B.Iax};
}
Moments sphere_3d(const Vec3& c, double r) { return to_3d(sphere_axial(0.0, r), c, Vec3::UnitX()); }
Moments lens_3d(const Vec3& a, double ra, const Vec3& b, double rb) {
  const double d = (b - a).norm();
  return to_3d(lens_axial(0.0, ra, d, rb), a, (b - a) / d);
}

void expect_matrix_near(const Mat3& a, const Mat3& b, double tol) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(a(i, j), b(i, j), tol) << "entry " << i << "," << j;
}

void expect_principal_consistent(const MassProperties& mp) {
  const Mat3& A = mp.principal_axes;
  EXPECT_NEAR(A.determinant(), 1.0, 1e-12);
  expect_matrix_near(A.transpose() * A, Mat3::Identity(), 1e-12);
  expect_matrix_near(A * mp.principal_moments.asDiagonal() * A.transpose(), mp.inertia,
                     1e-12 * mp.inertia.norm());
  EXPECT_LE(mp.principal_moments[0], mp.principal_moments[1]);
  EXPECT_LE(mp.principal_moments[1], mp.principal_moments[2]);
}

// Collinear templates are exact to round-off: 1e-12 relative leaves room for the
// cancellation in sphere - lens sums (a few ulps of quantities of order V r^2).
constexpr double kExact = 1e-12;

TEST(ClumpMass, TwoEqualBallsAtDistanceR) {
  const double r = 0.0168, rho = 2600.0;
  const MassProperties mp = compute_mass_properties(ClumpTemplate::two_ball(r, r), rho);
  EXPECT_TRUE(mp.exact);
  EXPECT_EQ(mp.volume_error_bound, 0.0);
  const double V = 2.25 * kPi * r * r * r;  // 2 (4/3 pi r^3) - 5/12 pi r^3
  EXPECT_NEAR(mp.volume, V, kExact * V);
  EXPECT_NEAR(mp.mass, rho * V, kExact * rho * V);
  EXPECT_LT(mp.com.norm(), kExact * r);

  const Vec3 a(-0.5 * r, 0, 0), b(0.5 * r, 0, 0);
  const Moments ref = sphere_3d(a, r) + sphere_3d(b, r) - lens_3d(a, r, b, r);
  EXPECT_NEAR(ref.V, V, kExact * V);
  const Mat3 I = rho * ref.inertia();
  expect_matrix_near(mp.inertia, I, kExact * I.norm());
  // Elongated along x: the axial moment is the smallest, the other two equal.
  EXPECT_NEAR(mp.principal_moments[0], I(0, 0), kExact * I.norm());
  EXPECT_NEAR(mp.principal_moments[1], I(1, 1), kExact * I.norm());
  EXPECT_NEAR(mp.principal_moments[2], I(2, 2), kExact * I.norm());
  EXPECT_NEAR(std::abs(mp.principal_axes.col(0).x()), 1.0, 1e-12);
  expect_principal_consistent(mp);
}

// Fully independent check: sample the bounding box [-3r/2, 3r/2] x [-r, r]^2 and
// average the indicator times 1, y^2 + z^2, x^2 + z^2. The COM is 0 by symmetry, so the
// sampled moments about the origin are the central ones. Tolerance: 5 standard errors
// of each estimate (computed from the same sample; fixed seed, so deterministic).
TEST(ClumpMass, TwoBallMatchesMonteCarlo) {
  const double r = 1.0;
  const MassProperties mp = compute_mass_properties(ClumpTemplate::two_ball(r, r), 1.0);
  std::mt19937_64 rng(20240611);
  std::uniform_real_distribution<double> ux(-1.5 * r, 1.5 * r), uy(-r, r);
  const double box = 3.0 * r * 4.0 * r * r;
  const int N = 2'000'000;
  double s[3] = {0, 0, 0}, s2[3] = {0, 0, 0};
  for (int i = 0; i < N; ++i) {
    const double x = ux(rng), y = uy(rng), z = uy(rng);
    const double q = y * y + z * z;
    if ((x + 0.5 * r) * (x + 0.5 * r) + q > r * r && (x - 0.5 * r) * (x - 0.5 * r) + q > r * r)
      continue;
    const double f[3] = {1.0, q, x * x + z * z};
    for (int k = 0; k < 3; ++k) s[k] += f[k], s2[k] += f[k] * f[k];
  }
  const double expected[3] = {mp.volume, mp.inertia(0, 0), mp.inertia(1, 1)};
  for (int k = 0; k < 3; ++k) {
    const double mean = s[k] / N, se = box * std::sqrt((s2[k] / N - mean * mean) / N);
    EXPECT_NEAR(box * mean, expected[k], 5.0 * se) << "moment " << k;
  }
}

// Unequal radii, once with the radical plane between the centres and once beyond the
// smaller sphere's centre (its part inside the union is then more than a hemisphere).
TEST(ClumpMass, UnequalBallsMatchInclusionExclusion) {
  struct Case { double ra, rb, d; };
  for (const Case c : {Case{1.0, 0.6, 1.1}, Case{1.0, 0.5, 0.8}}) {
    ClumpTemplate t;
    const Vec3 p(0.2, -0.4, 0.7), u = Vec3(1.0, 2.0, 2.0) / 3.0;
    t.centers = {p, p + c.d * u};
    t.radii = {c.ra, c.rb};
    const MassProperties mp = compute_mass_properties(t, 1.0);
    const Moments ref = sphere_3d(t.centers[0], c.ra) + sphere_3d(t.centers[1], c.rb) -
                        lens_3d(t.centers[0], c.ra, t.centers[1], c.rb);
    EXPECT_TRUE(mp.exact);
    EXPECT_NEAR(mp.volume, ref.V, kExact * ref.V);
    EXPECT_LT((mp.com - ref.com()).norm(), kExact);
    expect_matrix_near(mp.inertia, ref.inertia(), kExact * ref.inertia().norm());
    expect_principal_consistent(mp);
  }
}

TEST(ClumpMass, ContainedSphereAddsNothing) {
  ClumpTemplate t;
  const Vec3 c(0.3, 0.2, -0.1);
  t.centers = {c, c + Vec3(0.0, 0.5, 0.0)};
  t.radii = {1.0, 0.4};  // 0.5 + 0.4 < 1: fully inside
  const MassProperties mp = compute_mass_properties(t, 3.0);
  const double V = 4.0 / 3.0 * kPi;
  EXPECT_NEAR(mp.volume, V, kExact * V);
  EXPECT_LT((mp.com - c).norm(), kExact);
  expect_matrix_near(mp.inertia, 0.4 * 3.0 * V * Mat3::Identity(), kExact * V);
}

// Disjoint spheres: sum of spheres, inertia by the parallel-axis theorem
// I = sum_k [2/5 m_k r_k^2 1 + m_k (|d_k|^2 1 - d_k d_k^T)], d_k = c_k - com.
TEST(ClumpMass, DisjointBallsSumWithParallelAxis) {
  ClumpTemplate t;
  const Vec3 p(1.0, -2.0, 0.5), u = Vec3(2.0, -1.0, 2.0) / 3.0;
  t.centers = {p, p + 2.5 * u};
  t.radii = {1.0, 0.7};
  const double rho = 2.0;
  const MassProperties mp = compute_mass_properties(t, rho);
  double m = 0.0;
  Vec3 s = Vec3::Zero();
  for (int k = 0; k < 2; ++k) {
    const double mk = rho * 4.0 / 3.0 * kPi * std::pow(t.radii[k], 3);
    m += mk;
    s += mk * t.centers[k];
  }
  const Vec3 com = s / m;
  Mat3 I = Mat3::Zero();
  for (int k = 0; k < 2; ++k) {
    const double mk = rho * 4.0 / 3.0 * kPi * std::pow(t.radii[k], 3);
    const Vec3 d = t.centers[k] - com;
    I += 0.4 * mk * t.radii[k] * t.radii[k] * Mat3::Identity() +
         mk * (d.squaredNorm() * Mat3::Identity() - d * d.transpose());
  }
  EXPECT_TRUE(mp.exact);
  EXPECT_NEAR(mp.mass, m, kExact * m);
  EXPECT_LT((mp.com - com).norm(), kExact);
  expect_matrix_near(mp.inertia, I, kExact * I.norm());
}

// Three spheres on an oblique line: A-B and B-C overlap, A-C do not, so
// union = A + B + C - lens(A,B) - lens(B,C) exactly.
TEST(ClumpMass, ThreeCollinearBallsMatchInclusionExclusion) {
  ClumpTemplate t;
  const Vec3 p(0.1, 0.2, 0.3), u = Vec3(1.0, 2.0, 3.0).normalized();
  t.centers = {p, p + 1.2 * u, p + 2.1 * u};
  t.radii = {0.8, 0.6, 0.7};
  const MassProperties mp = compute_mass_properties(t, 1.0);
  const Moments ref = sphere_3d(t.centers[0], 0.8) + sphere_3d(t.centers[1], 0.6) +
                      sphere_3d(t.centers[2], 0.7) - lens_3d(t.centers[0], 0.8, t.centers[1], 0.6) -
                      lens_3d(t.centers[1], 0.6, t.centers[2], 0.7);
  EXPECT_TRUE(mp.exact);
  EXPECT_NEAR(mp.volume, ref.V, kExact * ref.V);
  EXPECT_LT((mp.com - ref.com()).norm(), kExact);
  expect_matrix_near(mp.inertia, ref.inertia(), kExact * ref.inertia().norm());
  expect_principal_consistent(mp);
}

TEST(ClumpMass, SingleSphereIsExact) {
  ClumpTemplate t;
  t.centers = {Vec3(1.0, 2.0, 3.0)};
  t.radii = {0.7};
  const MassProperties mp = compute_mass_properties(t, 5.0);
  const double m = 5.0 * 4.0 / 3.0 * kPi * std::pow(0.7, 3);
  EXPECT_TRUE(mp.exact);
  EXPECT_NEAR(mp.mass, m, kExact * m);
  EXPECT_LT((mp.com - t.centers[0]).norm(), kExact);
  expect_matrix_near(mp.inertia, 0.4 * m * 0.49 * Mat3::Identity(), kExact * m);
}

TEST(ClumpMass, TwoBallRadiusForVolume) {
  // DESIGN.md: a 40 mm sphere and d = r give r = 20 mm * (16/27)^(1/3) = 16.80 mm.
  const double r = ClumpTemplate::two_ball_radius_for_volume(0.020, 1.0);
  EXPECT_NEAR(r, 0.020 * std::cbrt(16.0 / 27.0), 1e-15);
  EXPECT_NEAR(r * 1e3, 16.80, 0.005);
  const double V = compute_mass_properties(ClumpTemplate::two_ball(r, r), 1.0).volume;
  EXPECT_NEAR(V, 4.0 / 3.0 * kPi * std::pow(0.020, 3), kExact * V);
  // Touching balls: each has half the volume; coincident balls: one sphere.
  EXPECT_NEAR(ClumpTemplate::two_ball_radius_for_volume(1.0, 2.0), std::cbrt(0.5), 1e-15);
  EXPECT_NEAR(ClumpTemplate::two_ball_radius_for_volume(1.0, 0.0), 1.0, 1e-15);
}

// Textbook cap volume pi h^2 (3 r - h) / 3 with the cap heights from the radical plane.
TEST(ClumpMass, SphereSphereIntersectionVolume) {
  const auto lens = [](double r1, double r2, double d) {
    const double x = (d * d + r1 * r1 - r2 * r2) / (2.0 * d), h1 = r1 - x, h2 = r2 - (d - x);
    return kPi * (h1 * h1 * (3.0 * r1 - h1) + h2 * h2 * (3.0 * r2 - h2)) / 3.0;
  };
  for (const double d : {0.45, 0.6, 1.0, 1.3, 1.55}) {
    EXPECT_NEAR(sphere_sphere_intersection_volume(1.0, 0.6, d), lens(1.0, 0.6, d), 1e-14);
    EXPECT_NEAR(sphere_sphere_intersection_volume(0.6, 1.0, d), lens(1.0, 0.6, d), 1e-14);
  }
  EXPECT_EQ(sphere_sphere_intersection_volume(1.0, 0.6, 1.6), 0.0);   // touching
  EXPECT_EQ(sphere_sphere_intersection_volume(1.0, 0.6, 3.0), 0.0);   // disjoint
  const double small = 4.0 / 3.0 * kPi * std::pow(0.6, 3);
  EXPECT_NEAR(sphere_sphere_intersection_volume(1.0, 0.6, 0.3), small, 1e-15);  // inside
  EXPECT_NEAR(sphere_sphere_intersection_volume(1.0, 0.6, 0.4 + 1e-12), small, 1e-11);
  EXPECT_NEAR(sphere_sphere_intersection_volume(1.0, 1.0, 1.0), 5.0 / 12.0 * kPi, 1e-15);
}

TEST(ClumpMass, SphereInBallVolume) {
  const double r = 0.5, R = 2.0;
  EXPECT_NEAR(sphere_in_ball_volume(Vec3(0.3, 0.4, 0.0), r, R), 4.0 / 3.0 * kPi * 0.125, 1e-15);
  EXPECT_EQ(sphere_in_ball_volume(Vec3(0.0, 2.6, 0.0), r, R), 0.0);
  // Centre on the boundary: the ball's surface is curved towards the centre, so less
  // than half; the cap formula gives the value.
  const double d = R, x = (d * d + r * r - R * R) / (2.0 * d), h1 = r - x, h2 = R - (d - x);
  EXPECT_NEAR(sphere_in_ball_volume(Vec3(0.0, 0.0, R), r, R),
              kPi * (h1 * h1 * (3 * r - h1) + h2 * h2 * (3 * R - h2)) / 3.0, 1e-14);
  EXPECT_NEAR(sphere_in_ball_volume(Vec3(0.1, 0.0, 0.0), 5.0, R), 4.0 / 3.0 * kPi * 8.0, 1e-13);
}

// ---- General (grid) path ----------------------------------------------------------
// The grid result must lie within its own returned error bound of the exact answer, and
// at 96 cells per radius the bound must be below 1e-3 of the volume (documented
// accuracy: ~5e-5 relative error, bound ~5e-4).
void expect_within_bound(const MassProperties& mp, const Moments& ref, double density) {
  EXPECT_FALSE(mp.exact);
  EXPECT_GT(mp.volume_error_bound, 0.0);
  EXPECT_LE(std::abs(mp.volume - ref.V), mp.volume_error_bound);
  const Mat3 I = density * ref.inertia();
  EXPECT_LE((mp.inertia - I).norm(), mp.inertia_error_bound);
  expect_principal_consistent(mp);
}

TEST(ClumpMassGrid, SingleOffsetSphereWithinBound) {
  ClumpTemplate t;
  t.centers = {Vec3(0.37, -1.21, 2.05)};
  t.radii = {0.8};
  MassPropertiesOptions opt;
  opt.force_grid = true;
  opt.cells_per_radius = 96;
  const MassProperties mp = compute_mass_properties(t, 2.0, opt);
  const Moments ref = sphere_3d(t.centers[0], 0.8);
  expect_within_bound(mp, ref, 2.0);
  EXPECT_LT(mp.volume_error_bound, 1e-3 * ref.V);
  EXPECT_LT(mp.inertia_error_bound, 1e-3 * (2.0 * ref.inertia()).norm());
}

TEST(ClumpMassGrid, TwoBallAgreesWithExactPath) {
  MassPropertiesOptions opt;
  opt.force_grid = true;
  opt.cells_per_radius = 96;
  const ClumpTemplate t = ClumpTemplate::two_ball(1.0, 1.0);
  const MassProperties mp = compute_mass_properties(t, 1.0, opt);
  const Moments ref = sphere_3d(t.centers[0], 1.0) + sphere_3d(t.centers[1], 1.0) -
                      lens_3d(t.centers[0], 1.0, t.centers[1], 1.0);
  expect_within_bound(mp, ref, 1.0);
  EXPECT_LT(mp.volume_error_bound, 1e-3 * ref.V);
}

// Equilateral triangle of side s, unequal radii chosen so that no two spheres touch:
// exact = sum of spheres (parallel-axis theorem via the second moments).
TEST(ClumpMassGrid, ThreeDisjointSpheresInTriangle) {
  ClumpTemplate t;
  const double s = 2.5;
  t.centers = {Vec3(0, 0, 0.1), Vec3(s, 0, 0.1), Vec3(0.5 * s, 0.5 * std::sqrt(3.0) * s, 0.1)};
  t.radii = {1.0, 0.9, 1.1};
  MassPropertiesOptions opt;
  opt.cells_per_radius = 96;
  opt.force_grid = true;  // the grid's bound on a case with a closed form
  const MassProperties mp = compute_mass_properties(t, 1.0, opt);
  Moments ref;
  for (int k = 0; k < 3; ++k) ref = ref + sphere_3d(t.centers[k], t.radii[k]);
  expect_within_bound(mp, ref, 1.0);
  EXPECT_LT(mp.volume_error_bound, 1e-3 * ref.V);
  // without forcing the grid, disjoint spheres take the exact sum
  const MassProperties ex = compute_mass_properties(t, 1.0);
  EXPECT_TRUE(ex.exact);
  EXPECT_NEAR(ex.volume, ref.V, 1e-12 * ref.V);
  EXPECT_NEAR(ex.mass, ref.V, 1e-12 * ref.V);
}

// Equal spheres at the corners of an equilateral triangle of side s with
// sqrt(3) r < s < 2 r: every pair overlaps, but the point closest to all three centres
// (the circumcentre, at s / sqrt(3)) is outside each sphere, so there is no triple
// overlap and union = 3 spheres - 3 lenses exactly.
TEST(ClumpMassGrid, ThreeOverlappingSpheresNoTripleOverlap) {
  const double r = 1.0, s = 1.85 * r;
  ClumpTemplate t;
  t.centers = {Vec3(0, 0, 0), Vec3(s, 0, 0), Vec3(0.5 * s, 0.5 * std::sqrt(3.0) * s, 0)};
  t.radii = {r, r, r};
  MassPropertiesOptions opt;
  opt.cells_per_radius = 96;
  const MassProperties mp = compute_mass_properties(t, 1.0, opt);
  Moments ref;
  for (int k = 0; k < 3; ++k)
    ref = ref + sphere_3d(t.centers[k], r) - lens_3d(t.centers[k], r, t.centers[(k + 1) % 3], r);
  expect_within_bound(mp, ref, 1.0);
  EXPECT_LT(mp.volume_error_bound, 1e-3 * ref.V);
  EXPECT_LT(mp.inertia_error_bound, 1e-3 * ref.inertia().norm());
}

// The bound must also hold at the default (coarse) resolution, for many placements,
// sizes and orientations of a no-triple-overlap triangle.
TEST(ClumpMassGrid, BoundHoldsForRandomTriangles) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (int trial = 0; trial < 25; ++trial) {
    const double r = 0.5 + U(rng), s = (std::sqrt(3.0) + (2.0 - std::sqrt(3.0)) * U(rng)) * r;
    const Quat q = Quat(U(rng), U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5).normalized();
    const Vec3 shift(U(rng), U(rng), U(rng));
    ClumpTemplate t;
    for (int k = 0; k < 3; ++k) {
      const double a = 2.0 * kPi * k / 3.0;
      t.centers.push_back(shift + q * Vec3(s / std::sqrt(3.0) * std::cos(a), s / std::sqrt(3.0) * std::sin(a), 0));
      t.radii.push_back(r);
    }
    const MassProperties mp = compute_mass_properties(t, 1.0);
    Moments ref;
    for (int k = 0; k < 3; ++k)
      ref = ref + sphere_3d(t.centers[k], r) - lens_3d(t.centers[k], r, t.centers[(k + 1) % 3], r);
    expect_within_bound(mp, ref, 1.0);
  }
}

}  // namespace
}  // namespace bg::dem
