// Solid volume / porosity in a measurement sphere against independent answers:
//  - sphere-in-ball volumes from the textbook cap formula pi h^2 (3 r - h) / 3 with
//    cap heights from the radical plane (not the library's lens formula);
//  - inclusion-exclusion, V(A u B) n ball = V(A n ball) + V(B n ball) - V(lens), in
//    geometries where the lens lies wholly inside the ball, so every term is exact;
//  - fixed-seed Monte Carlo with a 4.5 standard-error tolerance where no closed form
//    exists;
//  - a simple-cubic lattice of touching spheres (solid fraction pi/6).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "dem/clump_template.hpp"
#include "dem/measurement_sphere.hpp"

namespace bg::dem {
namespace {

constexpr double kPi = 3.14159265358979323846;

double sphere_volume(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

// Intersection of spheres r1, r2 at distance d as two caps cut by the radical plane.
double cap_lens(double r1, double r2, double d) {
  if (d >= r1 + r2) return 0.0;
  if (d <= std::abs(r1 - r2)) return sphere_volume(std::min(r1, r2));
  const double x = (d * d + r1 * r1 - r2 * r2) / (2.0 * d), h1 = r1 - x, h2 = r2 - (d - x);
  return kPi * (h1 * h1 * (3.0 * r1 - h1) + h2 * h2 * (3.0 * r2 - h2)) / 3.0;
}

struct Estimate {
  double value, standard_error;
};
// Monte Carlo volume of (union of spheres) n ball, sampling the spheres' bounding box.
Estimate monte_carlo(const MeasurementSphere& m, const std::vector<Vec3>& c,
                     const std::vector<double>& r, int n, unsigned seed) {
  Vec3 lo = c[0], hi = c[0];
  for (std::size_t k = 0; k < c.size(); ++k) {
    lo = lo.cwiseMin(c[k] - Vec3::Constant(r[k]));
    hi = hi.cwiseMax(c[k] + Vec3::Constant(r[k]));
  }
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  int hits = 0;
  for (int i = 0; i < n; ++i) {
    const Vec3 p = lo + (hi - lo).cwiseProduct(Vec3(U(rng), U(rng), U(rng)));
    if ((p - m.center).norm() > m.radius) continue;
    for (std::size_t k = 0; k < c.size(); ++k)
      if ((p - c[k]).norm() <= r[k]) {
        ++hits;
        break;
      }
  }
  const double box = (hi - lo).prod(), f = static_cast<double>(hits) / n;
  return {box * f, box * std::sqrt(f * (1.0 - f) / n)};
}

double solid(const MeasurementSphere& m, const std::vector<Vec3>& c, const std::vector<double>& r) {
  return solid_volume_in_sphere(m, c, r, std::vector<int>(c.size(), 0));
}

TEST(MeasurementSphere, SingleSphereMatchesCapFormula) {
  MeasurementSphere m{Vec3(0.1, -0.2, 0.3), 1.0};
  const Vec3 u = Vec3(2.0, -3.0, 6.0) / 7.0;
  // inside, touching from inside, cut (centre in/on/out), touching from outside, outside
  for (const double d : {0.5, 0.7, 0.85, 1.0, 1.2, 1.3, 1.5}) {
    const double expected = cap_lens(0.3, 1.0, d);
    EXPECT_NEAR(solid(m, {m.center + d * u}, {0.3}), expected, 1e-14) << "d = " << d;
  }
  // A particle larger than the measurement sphere and containing it: V = V_ball.
  EXPECT_NEAR(solid(m, {m.center + 0.5 * u}, {2.0}), sphere_volume(1.0), 1e-14);
}

TEST(MeasurementSphere, TwoBallClumpInsideCountsUnionOnce) {
  const double r = 0.0168;
  MeasurementSphere m{Vec3(0.2, 0.3, 0.2), 0.1};
  const Vec3 u = Vec3(1.0, 1.0, -1.0).normalized(), c = m.center + Vec3(0.01, -0.02, 0.03);
  const std::vector<Vec3> pos = {c - 0.5 * r * u, c + 0.5 * r * u};
  const double V = 2.25 * kPi * r * r * r;  // not 2 * 4/3 pi r^3
  EXPECT_NEAR(solid(m, pos, {r, r}), V, 1e-12 * V);
  EXPECT_NEAR(porosity_in_sphere(m, pos, {r, r}, {5, 5}), 1.0 - V / sphere_volume(m.radius), 1e-15);
}

// R = 3 r, two-ball clump (d = r) tangential to the boundary at distance D = 2.05 r:
// both spheres are cut (|c| + r > R), the lens (within sqrt(3)/2 r of the clump
// centre) is inside (D + sqrt(3)/2 r <= R). Exact:
// 2 V(sphere n ball) - 5/12 pi r^3. Adaptive Gauss-Kronrod runs to 1e-10 relative.
TEST(MeasurementSphere, TwoBallCutTangentiallyMatchesInclusionExclusion) {
  const double r = 1.0, R = 3.0, D = 2.05;
  MeasurementSphere m{Vec3(-0.4, 0.25, 1.1), R};
  const std::vector<Vec3> pos = {m.center + Vec3(D, -0.5 * r, 0), m.center + Vec3(D, 0.5 * r, 0)};
  const double dist = std::hypot(D, 0.5 * r);
  ASSERT_GT(dist + r, R);
  ASSERT_LE(D + 0.5 * std::sqrt(3.0) * r, R);
  const double expected = 2.0 * cap_lens(r, R, dist) - 5.0 / 12.0 * kPi * r * r * r;
  EXPECT_NEAR(solid(m, pos, {r, r}), expected, 1e-9 * expected);
}

// Clump axis through the measurement centre (the discs in each slice are concentric):
// centres at 1.5 r and 2.5 r from the centre, R = 3 r; the inner sphere and the lens
// (which reaches 2.5 r) are inside, the outer sphere is cut.
TEST(MeasurementSphere, TwoBallCutRadiallyMatchesInclusionExclusion) {
  const double r = 1.0, R = 3.0;
  MeasurementSphere m{Vec3(0.3, 0.0, -0.2), R};
  const Vec3 u = Vec3(1.0, -2.0, 2.0) / 3.0;
  const std::vector<Vec3> pos = {m.center + 1.5 * r * u, m.center + 2.5 * r * u};
  const double expected = sphere_volume(r) + cap_lens(r, R, 2.5 * r) - 5.0 / 12.0 * kPi * r * r * r;
  EXPECT_NEAR(solid(m, pos, {r, r}), expected, 1e-9 * expected);
}

// Random unequal two-ball bodies, both spheres cut, lens inside: exact by
// inclusion-exclusion. The lens lies within max(rim radius, h) of its rim centre p_c,
// where h is the height of a cap that is more than a hemisphere (none for x >= 0):
// for |p - a| <= r1 and (p - a).u >= x, |p - p_c|^2 <= r1^2 - x^2 (x >= 0) or
// (r1 - x)^2 (x < 0). Tolerance 1e-10: the Gauss-Kronrod target. Without the
// breakpoints at the disc-disc regime changes this fails (errors up to ~1e-8).
TEST(MeasurementSphere, RandomCutTwoBallsMatchInclusionExclusion) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const auto random_unit = [&] {
    return Vec3(U(rng) - 0.5, U(rng) - 0.5, U(rng) - 0.5).normalized();
  };
  int checked = 0;
  while (checked < 300) {
    const double r1 = 1.0, r2 = 0.4 + 0.6 * U(rng), R = 2.0 + 3.0 * U(rng);
    const double d = r1 - r2 + 2.0 * r2 * (0.01 + 0.98 * U(rng));  // |r1 - r2| < d < r1 + r2
    const Vec3 u = random_unit(), mid = R * (0.3 + 0.7 * U(rng)) * random_unit();
    const Vec3 a = mid - 0.5 * d * u, b = mid + 0.5 * d * u;
    const double x = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
    const double reach = std::max({std::sqrt(r1 * r1 - x * x), x < 0 ? r1 - x : 0.0,
                                   d - x < 0 ? r2 - (d - x) : 0.0});
    const bool lens_inside = (a + x * u).norm() + reach <= R;
    const bool both_cut = std::abs(a.norm() - R) < r1 && std::abs(b.norm() - R) < r2;
    if (!lens_inside || !both_cut) continue;
    ++checked;
    MeasurementSphere m{Vec3::Zero(), R};
    const double expected = cap_lens(r1, R, a.norm()) + cap_lens(r2, R, b.norm()) - cap_lens(r1, r2, d);
    ASSERT_NEAR(solid(m, {a, b}, {r1, r2}), expected, 1e-10 * expected)
        << "r2 = " << r2 << ", d = " << d << ", R = " << R;
  }
}

// Oblique clump with its lens cut by the boundary: no closed form. Checked against
// Monte Carlo (4.5 standard errors) and against the clipped grid integration at 192
// cells per radius within that method's own bound (a different quadrature).
TEST(MeasurementSphere, TwoBallCutObliquelyMatchesMonteCarloAndGrid) {
  const double r = 1.0, R = 3.0;
  MeasurementSphere m{Vec3(0.0, 0.0, 0.0), R};
  const Vec3 u = Vec3(0.3, 0.8, -0.5).normalized(), c(2.6, 0.9, 0.6);
  const std::vector<Vec3> pos = {c - 0.5 * r * u, c + 0.5 * r * u};
  const double V = solid(m, pos, {r, r});
  const Estimate mc = monte_carlo(m, pos, {r, r}, 4'000'000, 11);
  EXPECT_NEAR(V, mc.value, 4.5 * mc.standard_error);
  const GridIntegration g = integrate_union_on_grid(pos, {r, r}, 192, &m.center, R);
  const double bound = grid_volume_error_bound(g);
  EXPECT_NEAR(V, g.fine.volume, bound);
  EXPECT_LT(bound, 1e-3 * V);
}

// A non-collinear body cut by the boundary takes the grid path (default resolution):
// its error is within the grid's bound, the Monte Carlo within 4.5 standard errors.
TEST(MeasurementSphere, NonCollinearBodyCutMatchesMonteCarlo) {
  const double r = 1.0, s = 1.85;
  MeasurementSphere m{Vec3(0.5, -0.5, 0.0), 3.5};
  std::vector<Vec3> pos;
  for (int k = 0; k < 3; ++k) {
    const double a = 2.0 * kPi * k / 3.0;
    pos.push_back(m.center + Vec3(3.2, 0, 0) + s / std::sqrt(3.0) * Vec3(0, std::cos(a), std::sin(a)));
  }
  const double V = solid(m, pos, {r, r, r});
  std::vector<Vec3> rel;
  for (const Vec3& p : pos) rel.push_back(p - m.center);
  const Vec3 origin = Vec3::Zero();
  const GridIntegration g =
      integrate_union_on_grid(rel, {r, r, r}, MassPropertiesOptions{}.cells_per_radius, &origin, m.radius);
  EXPECT_NEAR(V, g.fine.volume, 1e-12 * V);  // it is the grid path
  const double bound = grid_volume_error_bound(g);
  const Estimate mc = monte_carlo(m, pos, {r, r, r}, 4'000'000, 12);
  EXPECT_NEAR(V, mc.value, 4.5 * mc.standard_error + bound);
  EXPECT_GT(V, 0.1 * mc.value);  // really cut, not empty
}

// Simple-cubic lattice, spacing a, sphere radius a/2, one body per sphere.
struct Lattice {
  std::vector<Vec3> pos;
  std::vector<double> radius;
  std::vector<int> body;
};
Lattice simple_cubic(double a, double extent, const Vec3& shift) {
  Lattice L;
  const int n = static_cast<int>(std::ceil(extent / a)) + 1;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        L.pos.push_back(a * Vec3(i, j, k) + shift);
        L.radius.push_back(0.5 * a);
        L.body.push_back(3 + 7 * static_cast<int>(L.body.size()));  // arbitrary ids
      }
  return L;
}

// The finite-lattice answer is the sum of exact sphere-in-ball volumes over the sites
// (cap formula), to round-off.
TEST(MeasurementSphere, SimpleCubicLatticeEqualsSumOverSites) {
  const double a = 1.0;
  MeasurementSphere m{Vec3::Zero(), 10.0 * a};
  const Lattice L = simple_cubic(a, m.radius + a, Vec3(0.31, 0.17, 0.43));
  double expected = 0.0;
  for (const Vec3& p : L.pos) expected += cap_lens(0.5 * a, m.radius, p.norm());
  EXPECT_NEAR(solid_volume_in_sphere(m, L.pos, L.radius, L.body), expected, 1e-12 * expected);
}

// Porosity -> 1 - pi/6 (solid fraction pi/6 of the touching-sphere cubic packing).
// (1) Deterministic bound: split space into the lattice cubes, each holding its
//     inscribed sphere. Cubes wholly inside the ball contribute exactly pi/6 of their
//     volume, cubes wholly outside nothing; a cube cut by the boundary (its centre
//     within sqrt(3)/2 a of the surface) contributes an error of at most pi/6 a^3.
//     So |n - (1 - pi/6)| <= (pi/6) a^3 N_cut / V_ball, a surface/volume bound of
//     order 3 sqrt(3) (pi/6) a / R (0.27 at R = 10 a: loose).
// (2) Sharp, statistical: averaged over a uniformly random translation of the lattice,
//     the expected solid volume is exactly (pi/6) V_ball (each sphere's expected
//     volume inside the ball is V_sphere V_ball / a^3). The mean over 64 random
//     translations must lie within 4 standard errors of the mean of 1 - pi/6, and that
//     standard error must be small (< 2e-3) for the check to mean something.
TEST(MeasurementSphere, SimpleCubicLatticePorosityTendsToOneMinusPiOverSix) {
  const double a = 1.0, n_inf = 1.0 - kPi / 6.0;
  MeasurementSphere m{Vec3::Zero(), 10.0 * a};
  const double V_ball = sphere_volume(m.radius);

  const Lattice fixed = simple_cubic(a, m.radius + a, Vec3(0.31, 0.17, 0.43));
  int n_cut = 0;
  for (const Vec3& p : fixed.pos) n_cut += std::abs(p.norm() - m.radius) < 0.5 * std::sqrt(3.0) * a;
  const double n_fixed = porosity_in_sphere(m, fixed.pos, fixed.radius, fixed.body);
  EXPECT_LE(std::abs(n_fixed - n_inf), kPi / 6.0 * a * a * a * n_cut / V_ball);

  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> U(0.0, a);
  const int K = 64;
  double s = 0.0, s2 = 0.0;
  for (int k = 0; k < K; ++k) {
    const Lattice L = simple_cubic(a, m.radius + a, Vec3(U(rng), U(rng), U(rng)));
    const double n = porosity_in_sphere(m, L.pos, L.radius, L.body);
    s += n;
    s2 += n * n;
  }
  const double mean = s / K, se = std::sqrt((s2 / K - mean * mean) / (K - 1));
  EXPECT_LT(se, 2e-3);
  EXPECT_NEAR(mean, n_inf, 4.0 * se);
}

// Arbitrary, interleaved body ids give the same answer as grouped ones.
TEST(MeasurementSphere, BodyIdsNeedNotBeContiguous) {
  const double r = 1.0, R = 3.0;
  MeasurementSphere m{Vec3(1.0, 2.0, 3.0), R};
  const auto clump = [&](const Vec3& c, const Vec3& u) {
    return std::vector<Vec3>{m.center + c - 0.5 * r * u, m.center + c + 0.5 * r * u};
  };
  const auto inside = clump(Vec3(0.2, 0.1, -0.3), Vec3::UnitZ());
  const auto cut = clump(Vec3(2.05, 0, 0), Vec3::UnitY());
  const auto outside = clump(Vec3(0, 6.0, 0), Vec3::UnitX());
  const std::vector<Vec3> pos = {cut[1], inside[0], outside[0], cut[0], outside[1], inside[1]};
  const std::vector<int> ids = {42, -7, 1000, 42, 1000, -7};
  const double expected = 2.25 * kPi + 2.0 * cap_lens(r, R, std::hypot(2.05, 0.5)) - 5.0 / 12.0 * kPi;
  const double V = solid_volume_in_sphere(m, pos, std::vector<double>(6, r), ids);
  EXPECT_NEAR(V, expected, 1e-9 * expected);
}

// A sphere wholly outside contributes nothing and is dropped, so a non-collinear body
// whose remaining spheres are collinear and inside is exact: here 2.25 pi r^3.
TEST(MeasurementSphere, SpheresOutsideTheBallAreDropped) {
  const double r = 1.0;
  MeasurementSphere m{Vec3::Zero(), 3.0};
  const std::vector<Vec3> pos = {Vec3(-0.5, 0, 0), Vec3(0.5, 0, 0), Vec3(0.0, 4.5, 0.0)};
  EXPECT_NEAR(solid(m, pos, {r, r, 0.6 * r}), 2.25 * kPi, 1e-12);
}

}  // namespace
}  // namespace bg::dem
