// Graded, angular ballast (dem/grading.hpp, dem/angular_clump.hpp and their use in
// dem/sample_preparation.hpp):
//  - sizes drawn by number from a sieve curve pass the sieves BY MASS as the curve says
//    (40000 draws: the mass fraction's sampling error is ~0.3 %, tolerance 1.5 %);
//  - an angular clump's union volume equals its equivalent sphere's, checked by Monte
//    Carlo (independent of the grid integration that scaled it; 400k points, ~0.3 %
//    standard error, tolerance 1.5 %), its dimensions follow the requested elongation and
//    flatness, its balls form one connected body;
//  - a scaled template equals the template of the scaled spheres (exact for a two-ball
//    clump: s^3 mass, s^5 inertia);
//  - a preparation with both: particles of the grading's sizes and several shapes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>
#include <vector>

#include "dem/angular_clump.hpp"
#include "dem/grading.hpp"
#include "dem/linear_contact.hpp"
#include "dem/random.hpp"
#include "dem/sample_preparation.hpp"
#include "dem/system.hpp"

using namespace bg::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;
// railway ballast, the middle of BS EN 13450's band for 31.5/50 mm ballast
Grading ballast_grading() {
  return Grading({{0.0224, 0.0}, {0.0315, 0.125}, {0.040, 0.475}, {0.050, 0.85}, {0.063, 1.0}});
}
}  // namespace

TEST(Grading, DrawnByNumberPassesTheSievesByMass) {
  const Grading g = ballast_grading();
  std::mt19937_64 rng(7);
  std::vector<double> d(40000);
  for (double& x : d) x = g.draw(rng);
  double total = 0.0;
  for (double x : d) {
    ASSERT_GE(x, 0.0224);
    ASSERT_LE(x, 0.063);
    total += x * x * x;
  }
  for (double sieve : {0.0315, 0.0355, 0.040, 0.045, 0.050, 0.056}) {
    double m = 0.0;
    for (double x : d)
      if (x < sieve) m += x * x * x;
    EXPECT_NEAR(m / total, g.passing(sieve), 0.015) << "sieve " << sieve;
  }
  EXPECT_NEAR(g.size_passing(0.5), 0.040 + 0.025 / 0.375 * 0.010, 1e-12);  // d50 by the curve
  EXPECT_DOUBLE_EQ(g.smallest(), 0.0224);
  EXPECT_DOUBLE_EQ(g.largest(), 0.063);
}

TEST(Grading, RefusesCurvesThatAreNotSieveCurves) {
  EXPECT_THROW(Grading({{0.04, 0.0}}), std::invalid_argument);
  EXPECT_THROW(Grading({{0.04, 0.0}, {0.03, 1.0}}), std::invalid_argument);                 // sizes down
  EXPECT_THROW(Grading({{0.03, 0.0}, {0.04, 0.6}, {0.05, 0.5}, {0.06, 1.0}}), std::invalid_argument);  // passing down
  EXPECT_THROW(Grading({{0.03, 0.1}, {0.05, 1.0}}), std::invalid_argument);                 // not from 0
  EXPECT_THROW(Grading({{0.03, 0.0}, {0.05, 0.9}}), std::invalid_argument);                 // not to 100 %
  EXPECT_THROW(Grading({{-0.01, 0.0}, {0.05, 1.0}}), std::invalid_argument);
}

TEST(AngularClump, VolumeOfTheEquivalentSphereByMonteCarlo) {
  const double R = 0.02;
  const auto shapes = angular_clumps(4, R, {}, 11);
  ASSERT_EQ(shapes.size(), 4u);
  std::mt19937_64 rng(3);
  for (const auto& t : shapes) {
    ASSERT_EQ(t.centers.size(), 8u);
    Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (std::size_t k = 0; k < t.centers.size(); ++k) {
      lo = lo.cwiseMin(t.centers[k] - Vec3::Constant(t.radii[k]));
      hi = hi.cwiseMax(t.centers[k] + Vec3::Constant(t.radii[k]));
    }
    const int n = 400000;
    int in = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3 p(lo.x() + (hi.x() - lo.x()) * uniform01(rng), lo.y() + (hi.y() - lo.y()) * uniform01(rng),
                   lo.z() + (hi.z() - lo.z()) * uniform01(rng));
      for (std::size_t k = 0; k < t.centers.size(); ++k)
        if ((p - t.centers[k]).squaredNorm() < t.radii[k] * t.radii[k]) {
          ++in;
          break;
        }
    }
    const double v = (hi - lo).prod() * in / n;
    EXPECT_NEAR(v / (4.0 / 3.0 * kPi * R * R * R), 1.0, 0.015);
    // one connected body: every corner ball overlaps the core
    for (std::size_t k = 1; k < t.centers.size(); ++k)
      EXPECT_LT((t.centers[k] - t.centers[0]).norm(), t.radii[k] + t.radii[0]);
  }
}

TEST(AngularClump, FlakyAndElongatedAsAsked) {
  // L >= I >= S along the principal axes; the ratios near the settings (the balls round
  // the ellipsoid's extents off, so +-0.15 around the scattered +-10 %)
  for (const auto& [e, f] : {std::pair{0.7, 0.7}, std::pair{0.9, 0.5}}) {
    AngularClumpSettings s;
    s.elongation = e;
    s.flatness = f;
    s.balls = 10;
    for (const auto& t : angular_clumps(6, 0.02, s, 5)) {
      const Vec3 lis = principal_dimensions(t);
      EXPECT_GE(lis.x(), lis.y());
      EXPECT_GE(lis.y(), lis.z());
      EXPECT_NEAR(lis.y() / lis.x(), e, 0.15 + 0.1 * e) << "elongation";
      EXPECT_NEAR(lis.z() / lis.y(), f, 0.15 + 0.1 * f) << "flatness";
    }
  }
  // the same seed, the same shapes; another seed, others
  const auto a = angular_clumps(2, 0.02, {}, 5), b = angular_clumps(2, 0.02, {}, 5), c = angular_clumps(2, 0.02, {}, 6);
  EXPECT_EQ(a[1].centers[3], b[1].centers[3]);
  EXPECT_NE(a[1].centers[3], c[1].centers[3]);
  EXPECT_THROW(angular_clumps(1, 0.02, {2, 0.7, 0.7, 0.1}, 1), std::invalid_argument);
  EXPECT_THROW(angular_clumps(1, 0.02, {8, 1.2, 0.7, 0.1}, 1), std::invalid_argument);
}

TEST(ScaledTemplate, EqualsTheTemplateOfTheScaledSpheres) {
  System sys;
  const ClumpTemplate t = ClumpTemplate::two_ball(0.01, 0.012);
  const int a = sys.add_template(t, 2600.0);
  const double s = 1.37;
  const int b = sys.add_scaled_template(a, s);
  const int c = sys.add_template(ClumpTemplate::two_ball(0.01 * s, 0.012 * s), 2600.0);
  const BodyTemplate& B = sys.templates()[b];
  const BodyTemplate& C = sys.templates()[c];
  EXPECT_NEAR(B.mass / C.mass, 1.0, 1e-12);
  EXPECT_NEAR(B.volume / C.volume, 1.0, 1e-12);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(B.inertia[k] / C.inertia[k], 1.0, 1e-12);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR((B.local[k] - C.local[k]).norm(), 0.0, 1e-15);
    EXPECT_NEAR(B.radius[k], C.radius[k], 1e-15);
  }
  EXPECT_THROW(sys.add_scaled_template(a, -1.0), std::invalid_argument);
  EXPECT_THROW(sys.add_scaled_template(99, 1.0), std::invalid_argument);
}

TEST(SamplePreparation, GradedAngularBallastOfTheCurvesSizesAndSeveralShapes) {
  SystemSettings ss;
  ss.dt = 5e-6;
  ss.threads = 1;
  System sys(ss);
  LinearContactParameters cp;
  cp.kn = cp.ks = 1e7;
  cp.friction = 0.5;
  cp.damping_normal = cp.damping_shear = 0.3;
  const int m = sys.add_contact_model(std::make_unique<LinearContact>(cp));
  PreparationParameters pp;
  pp.preparation_models = pp.final_models = {m, m};
  pp.box_hi = Vec3(0.25, 0.25, 0.3);
  pp.wall_height = 0.6;
  pp.grading = Grading({{0.0315, 0.0}, {0.040, 0.4}, {0.050, 1.0}});
  pp.equivalent_radius = 0.5 * pp.grading.size_passing(0.5);
  const auto shapes = angular_clumps(3, pp.equivalent_radius, {}, 9);
  pp.clump = shapes[0];
  pp.more_clumps = {shapes[1], shapes[2]};
  pp.expansion_stages = 4;
  pp.steps_per_expansion_stage = 50;
  pp.gravity_ramp_time = 0.02;
  pp.settle_max_time = 0.04;
  LayerSpec layer;
  layer.count = 60;
  layer.fill_height = 0.5;
  layer.trim_height = 10.0;
  pp.layers = {layer};
  SamplePreparation prep(sys, pp);
  prep.initialise();
  prep.run({}, {}, 0);
  ASSERT_EQ(sys.n_bodies(), 60u);
  std::set<long long> shape_keys;  // scale-invariant: a corner's radius over the core's
  double vmin = 1e300, vmax = 0.0;
  for (std::size_t b = 0; b < sys.n_bodies(); ++b) {
    const int t = sys.body_template()[b];
    ASSERT_GE(t, 0);
    const BodyTemplate& bt = sys.templates()[t];
    shape_keys.insert(std::llround(1e6 * bt.radius[1] / bt.radius[0]));
    vmin = std::min(vmin, bt.volume);
    vmax = std::max(vmax, bt.volume);
    // each clump's equivalent diameter inside the curve (sizes binned at 1 %: 1.5 % slack)
    const double d = 2.0 * std::cbrt(bt.volume * 3.0 / (4.0 * kPi));
    EXPECT_GE(d, 0.0315 / 1.015);
    EXPECT_LE(d, 0.050 * 1.015);
    EXPECT_GT(sys.body_position()[b].z(), 0.0);
  }
  // sizes spread over the curve (the largest particle at least 1.2 x the smallest's size)
  EXPECT_GT(std::cbrt(vmax / vmin), 1.2);
  EXPECT_EQ(shape_keys.size(), 3u);  // all three shapes used
  // templates: 3 shapes + at most one per shape and 1 % bin (50 / 31.5: 47 bins)
  EXPECT_LE(sys.templates().size(), 3u + 3u * 48u);
  EXPECT_GT(sys.templates().size(), 3u + 10u);
}
