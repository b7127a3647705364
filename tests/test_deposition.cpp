// Small depositions and the porosity they reach, against published packing fractions.
//  - Monodisperse frictional spheres poured into a box: random loose to poured packings
//    have solid fractions 0.55-0.61 (Scott 1960, Nature 188: poured 0.59-0.61; Onoda &
//    Liniger 1990, PRL 64: random loose limit 0.555), porosity 0.39-0.45.
//  - Two-ball clumps (balls of radius r, centres r apart: aspect ratio 3r/2r = 1.5) by
//    the project's SamplePreparation (one layer, no compaction): elongated convex-ish
//    grains of aspect ~1.5 pack denser than spheres (the density maximum of
//    spherocylinders/dimers/ellipsoids near aspect 1.5: Williams & Philipse 2003, PRE 67;
//    Donev et al. 2004, Science 303); poured frictional packings: solid fraction
//    ~0.56-0.62. For this very clump (two_ball(r, r), friction 0.6) settled under
//    gravity in the 0.4 x 0.6 m box, a peer code gives a bulk solid fraction of 0.53
//    (DESIGN.md sec. 1; bulk, i.e. including the loose top and wall layers). Band:
//    solid fraction 0.52-0.62, porosity 0.38-0.48.
// Both are measured with porosity_in_sphere in measurement spheres of radius 3 R_eq
// centred in the box, which hold only ~15 grains: the local solid fraction fluctuates
// by ~0.02-0.03 (standard deviation) at this size, and the box is only 6 grain
// diameters wide (walls loosen the packing within about one diameter; the spheres
// stay 1.5 diameters from the side walls, but the wall-induced layering reaches
// further). The mean over three overlapping spheres along the axis is used, and the
// literature bands are widened by 0.02 each side for these two effects.
//
// Damping: both settle with contact dashpots (beta = 0.3) and NO local damping in the
// final equilibration. With Cundall local damping alpha = 0.7 a poured bed of this size
// creeps for seconds (unbalanced-force ratio stuck near 0.1-0.6, porosity ~0.5, see the
// report); the preparation phases run with alpha = 0.7 as in the project, then the
// test turns it off and cycles to equilibrium (mean unbalanced-force ratio < 1e-2).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/linear_contact.hpp"
#include "dem/measurement_sphere.hpp"
#include "dem/sample_preparation.hpp"
#include "dem/system.hpp"

using namespace bg::dem;

namespace {
constexpr double kBox = 0.12;  // box width [m]
constexpr double kReq = 0.01;  // equivalent sphere radius [m]

LinearContactParameters contact() {
  LinearContactParameters p;
  p.kn = 1e7;  // 1e8 in the project; the overlaps (~1e-7 m here) do not matter
  p.ks = 1e7;
  p.friction = 0.6;
  p.damping_normal = 0.3;
  p.damping_shear = 0.3;
  return p;
}

// Mean porosity over three measurement spheres of radius 3 R_eq on the box axis, at
// heights z0, z0 + R_eq, z0 + 2 R_eq.
double central_porosity(const System& sys, double z0) {
  double sum = 0.0;
  for (int k = 0; k < 3; ++k) {
    const MeasurementSphere m{Vec3(0.5 * kBox, 0.5 * kBox, z0 + k * kReq), 3 * kReq};
    sum += porosity_in_sphere(m, sys.sphere_position(), sys.sphere_radius(),
                              sys.sphere_body());
  }
  return sum / 3.0;
}

// Cycles (local damping alpha) until the mean unbalanced-force ratio has stayed below
// `ratio` for 10 checks in a row (checked every 1000 steps: 0.05 s of calm; the ratio
// of a bed that is still collapsing dips below the limit now and then), for at most
// `max_steps`. Returns the largest ratio of the last 10 checks.
double cycle_to_equilibrium(System& sys, double ratio, long max_steps, double alpha = 0.0) {
  sys.settings().local_damping = alpha;
  std::vector<double> last;
  for (long k = 0; k < max_steps; k += 1000) {
    sys.run(1000);
    last.push_back(sys.mean_unbalanced_force_ratio());
    if (last.size() >= 10 &&
        *std::max_element(last.end() - 10, last.end()) < ratio)
      break;
  }
  return last.size() >= 10 ? *std::max_element(last.end() - 10, last.end()) : 1e300;
}

double top_of_bed(const System& sys) {
  double top = 0.0;
  for (std::size_t s = 0; s < sys.n_spheres(); ++s)
    top = std::max(top, sys.sphere_position()[s].z() + sys.sphere_radius()[s]);
  return top;
}
}  // namespace

// 250 spheres of radius R_eq placed at random without overlap in a 0.1 x 0.1 x 0.4 m
// region of the box and poured under gravity. Bed ~0.15 m: the measurement spheres
// (radius 0.03 m, centres at 0.05..0.07 m) stay >= 2 R_eq from the floor and >= 4 R_eq
// below the surface. Band: porosity 0.39-0.45 widened to [0.37, 0.47]; measured 0.408.
TEST(Deposition, PouredSpheresReachPouredPorosity) {
  SystemSettings st;
  st.dt = 5e-6;
  st.skin = 0.001;
  st.local_damping = 0.0;
  st.threads = 1;
  System sys(st);
  sys.add_contact_model(std::make_unique<LinearContact>(contact()));
  std::vector<Wall> walls;
  make_box_walls(Vec3::Zero(), Vec3(kBox, kBox, 0.6), false, 0, walls);
  for (const auto& w : walls) sys.add_wall(w);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> placed;
  while (placed.size() < 250) {
    const Vec3 c(kReq + 0.1 * u(rng), kReq + 0.1 * u(rng), kReq + 0.4 * u(rng));
    bool ok = true;
    for (const Vec3& q : placed)
      if ((q - c).norm() < 2.05 * kReq) { ok = false; break; }
    if (!ok) continue;
    placed.push_back(c);
    sys.add_sphere(c, kReq, 2600.0);
  }
  ASSERT_LT(st.dt, 0.25 * sys.critical_time_step());  // sqrt(0.4 m/k) = 2.1e-5 s
  sys.gravity() = GravitySchedule::constant(9.81);
  // 0.6 s: the fill has landed. (After 0.3 s a few spheres that bounced off the pile
  // are still in the air and keep the ratio above 1e-2 for a long while when they
  // land; with local damping they would float down at 0.3 g for longer still.)
  sys.run(120000);
  const double ratio = cycle_to_equilibrium(sys, 1e-2, 100000);
  EXPECT_LT(ratio, 1e-2);
  const double bed = top_of_bed(sys);
  EXPECT_GT(bed, 0.05 + 2 * kReq + 3 * kReq + 4 * kReq);  // spheres well inside the bed
  const double n = central_porosity(sys, 0.05);
  EXPECT_GT(n, 0.37);
  EXPECT_LT(n, 0.47);
}

namespace {
// One untrimmed layer of `count` two-ball clumps (R_eq = kReq) in the kBox x kBox box,
// filled over `fill_height`, settled under the 0.1 s gravity ramp for at most 0.3 s.
PreparationParameters one_layer_of_two_ball_clumps(ModelChoice prep_models, ModelChoice final_models,
                                                   int count, double fill_height) {
  PreparationParameters pp;
  pp.preparation_models = prep_models;
  pp.final_models = final_models;
  pp.box_lo = Vec3::Zero();
  pp.box_hi = Vec3(kBox, kBox, 0.3);
  pp.wall_height = 0.5;
  pp.equivalent_radius = kReq;
  const double r = ClumpTemplate::two_ball_radius_for_volume(kReq, 1.0);
  pp.clump = ClumpTemplate::two_ball(r, r);
  pp.gravity_ramp_time = 0.1;
  pp.settle_max_time = 0.3;
  LayerSpec layer;
  layer.count = count;
  layer.fill_bottom = 0.0;
  layer.fill_height = fill_height;
  layer.trim_height = 10.0;  // keep all
  pp.layers = {layer};
  return pp;
}
}  // namespace

// SamplePreparation, one layer: 250 spheres generated at 0.6 R_eq in a 0.42 m fill
// region, expanded, replaced by two-ball clumps of the same volume with random
// orientations, settled under gravity ramped 98.1 -> 9.81 m/s^2 (alpha = 0.7 as in the
// project), no trimming, no compaction; then cycled to equilibrium without local
// damping. Band: porosity 0.38-0.48 widened to [0.36, 0.50]; measured 0.455 (and 0.495,
// with the unbalanced-force ratio at 0.2, before the final equilibration).
TEST(Deposition, SamplePreparationTwoBallClumpsPorosity) {
  SystemSettings st;
  st.dt = 5e-6;  // critical step for these clumps at kn = 1e7: 1.9e-5 s
  st.skin = 0.001;
  st.local_damping = 0.7;
  st.threads = 1;
  System sys(st);
  // As in the project: local damping while preparing and no dashpots (both together
  // make contacts at the friction limit chatter, see stable_time_step.cpp); the final
  // models, used for the equilibration without local damping, have the dashpots.
  LinearContactParameters undamped = contact();
  undamped.damping_normal = undamped.damping_shear = 0.0;
  const int prep_particle = sys.add_contact_model(std::make_unique<LinearContact>(undamped));
  const int prep_wall = sys.add_contact_model(std::make_unique<LinearContact>(undamped));
  const int particle_model = sys.add_contact_model(std::make_unique<LinearContact>(contact()));
  const int wall_model = sys.add_contact_model(std::make_unique<LinearContact>(contact()));

  PreparationParameters pp = one_layer_of_two_ball_clumps({prep_particle, prep_wall}, {particle_model, wall_model},
                                                           250, 0.42);
  pp.equilibrium_ratio = 1e-3;  // settle phases run their full time (as when calibrated)
  SamplePreparation prep(sys, pp);
  prep.initialise();
  prep.run({}, {}, 0);
  ASSERT_EQ(sys.n_bodies(), 250u);
  for (std::size_t b = 0; b < sys.n_bodies(); ++b) ASSERT_NE(sys.body_template()[b], -1);
  {
    // A check on the procedure: with local damping 0.7 the bed is still loose and
    // moving when the settle phases end (recorded in the report; not asserted).
    std::printf("[ info ] after SamplePreparation (alpha 0.7): ratio %.3g, porosity %.3f\n",
                sys.mean_unbalanced_force_ratio(), central_porosity(sys, 0.05));
  }
  const double ratio = cycle_to_equilibrium(sys, 1e-2, 160000);
  // Two-ball clumps roll about their axis on the free surface, undamped by dashpots or
  // local damping, so the mean ratio of this small bed may stay a few 1e-2 (a handful
  // of rollers); a bed still collapsing would be at 0.2 and above.
  EXPECT_LT(ratio, 0.1);
  // Every clump is in the box.
  for (const Vec3& x : sys.body_position()) {
    EXPECT_GT(x.x(), 0.0);
    EXPECT_LT(x.x(), kBox);
    EXPECT_GT(x.y(), 0.0);
    EXPECT_LT(x.y(), kBox);
    EXPECT_GT(x.z(), 0.0);
  }
  const double bed = top_of_bed(sys);
  EXPECT_GT(bed, 0.05 + 2 * kReq + 3 * kReq + 3 * kReq);
  const double n = central_porosity(sys, 0.05);
  std::printf("[ info ] after equilibration: ratio %.3g, porosity %.3f, bed top %.3f m\n",
              ratio, n, bed);
  EXPECT_GT(n, 0.36);
  EXPECT_LT(n, 0.50);
}

// An instability in a preparation phase (here a body's velocity made NaN after the
// generation, as a blow-up would) stops the preparation at the next record (500 steps)
// with the phase, the step and the body, instead of running the later phases on it (a
// trim would then delete what flew off: a bonded grid at too low a density scale lost
// all its ballast that way before the pull-out noticed).
TEST(Deposition, SamplePreparationStopsAtAnInstability) {
  SystemSettings st;
  st.dt = 5e-6;
  st.skin = 0.001;
  st.local_damping = 0.7;
  st.threads = 1;
  System sys(st);
  const int m = sys.add_contact_model(std::make_unique<LinearContact>(contact()));
  const PreparationParameters pp = one_layer_of_two_ball_clumps({m, m}, {m, m}, 40, 0.3);
  SamplePreparation prep(sys, pp);
  prep.initialise();
  std::string what;
  int phase = -1;
  try {
    prep.run(
        [&](const PhaseProgress& p) {
          if (phase < 0 && p.phase.find("settle") != std::string::npos && sys.n_bodies() > 7) {
            phase = p.index;
            const double nan = std::numeric_limits<double>::quiet_NaN();
            sys.set_body_velocity(7, Vec3(nan, 0, 0), Vec3::Zero());
          }
        },
        {}, 0);
  } catch (const std::runtime_error& e) {
    what = e.what();
  }
  ASSERT_GE(phase, 0);
  EXPECT_NE(what.find("instability in the sample preparation"), std::string::npos) << what;
  EXPECT_NE(what.find("settle"), std::string::npos) << what;
  EXPECT_NE(what.find("non-finite position"), std::string::npos) << what;
  EXPECT_NE(what.find("id " + std::to_string(sys.body_id()[7])), std::string::npos) << what;
}
