// Single-particle and two-particle dynamics against closed-form answers.
#include <gtest/gtest.h>

#include <cmath>

#include "dem/clump_template.hpp"
#include "dem/linear_contact.hpp"
#include "dem/system.hpp"

using namespace bg::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;

System make_system(double dt, const LinearContactParameters& p, double alpha = 0.0) {
  SystemSettings s;
  s.dt = dt;
  s.local_damping = alpha;
  s.skin = 0.002;
  System sys(s);
  sys.add_contact_model(std::make_unique<LinearContact>(p));
  return sys;
}
}  // namespace

// Leapfrog under constant g: x(t) = x0 + v_{-1/2} t - g t^2/2 + g dt t/2 exactly
// (staggered velocity), so with v_{-1/2} = +g dt/2 the scheme reproduces x0 - g t^2/2.
TEST(FreeFall, MatchesParabola) {
  LinearContactParameters p;
  System sys = make_system(1e-4, p);
  sys.gravity() = GravitySchedule::constant(9.81);
  const double dt = 1e-4;
  const int b = sys.add_sphere({0, 0, 10}, 0.01, 2600, {0, 0, 0.5 * 9.81 * dt});
  sys.run(10000);
  const double t = sys.time();
  EXPECT_NEAR(t, 1.0, 1e-12);
  EXPECT_NEAR(sys.body_position()[b].z(), 10 - 0.5 * 9.81 * t * t, 1e-9);
  EXPECT_NEAR(sys.body_velocity()[b].z(), -9.81 * (t - 0.5 * dt), 1e-9);
}

// An applied force on a body (by id) adds to its weight: the same parabola with the net
// acceleration g - F/m, on a clump too, and it follows the body through a re-sort of
// the bodies (ids, not indices); cleared, the body falls freely again.
TEST(FreeFall, AppliedForceAddsToTheWeight) {
  LinearContactParameters p;
  const double dt = 1e-4;
  System sys = make_system(dt, p);
  sys.gravity() = GravitySchedule::constant(9.81);
  const int far = sys.add_sphere({5, 0, 10}, 0.01, 2600);
  const int tid = sys.add_template(ClumpTemplate::two_ball(0.01, 0.01), 2600);
  const int b = sys.add_body(tid, {0, 0, 10});
  const double m = sys.body_mass()[b], F = 0.3 * m * 9.81, a = 9.81 - F / m;
  sys.set_body_velocity(b, {0, 0, 0.5 * a * dt}, {0, 0, 0});
  const int id = sys.body_id()[b];
  sys.set_applied_force(id, {0, 0, F});
  sys.run(5000);
  sys.reorder_bodies({1, 0});  // the clump is body 0 now
  ASSERT_EQ(sys.body_id()[0], id);
  sys.run(5000);
  const double t = sys.time();
  EXPECT_NEAR(sys.body_position()[0].z(), 10 - 0.5 * a * t * t, 1e-9);
  EXPECT_NEAR(sys.body_velocity()[0].z(), -a * (t - 0.5 * dt), 1e-9);
  EXPECT_NEAR(sys.body_position()[1].z(), 10 - 0.5 * 9.81 * t * t - 0.5 * 9.81 * dt * t, 1e-9)  // the other: free
      << far;
  const double v_before = sys.body_velocity()[0].z();
  sys.clear_applied_forces();
  sys.run(100);
  EXPECT_NEAR(sys.body_velocity()[0].z(), v_before - 9.81 * 100 * dt, 1e-9);
  EXPECT_THROW(sys.set_applied_force(id, {0, 0, NAN}), std::invalid_argument);
}

// Head-on impact of two equal spheres, linear spring + dashpot. Closed form for a
// damped oscillator with m* = m/2: contact lasts pi / w_d with w_d = w0 sqrt(1-b^2),
// w0 = sqrt(kn/m*), and the restitution is e = exp(-b pi / sqrt(1 - b^2)). For b = 0 the
// duration is pi sqrt(m*/kn). The no-tension cap makes the real contact end slightly
// before the half period when b > 0 (the force reaches zero before the overlap does);
// the restitution is evaluated accordingly against the same ODE integrated with a
// tiny step (independent RK4), and the undamped case against the formula.
namespace {
struct ImpactResult { double duration; double restitution; };
// replaced_beta >= 0: after the first step (not yet touching) the law is replaced by one
// with that damping ratio (System::replace_contact_model)
ImpactResult impact(double beta, double dt, double replaced_beta = -1) {
  LinearContactParameters p;
  p.kn = 1e6;
  p.ks = 0;
  p.friction = 0;
  p.damping_normal = beta;
  System sys = make_system(dt, p);
  sys.gravity() = GravitySchedule::constant(0.0);
  const double r = 0.01, v0 = 0.5;
  sys.add_sphere({-r - 1e-4, 0, 0}, r, 2600, {v0, 0, 0});
  sys.add_sphere({r + 1e-4, 0, 0}, r, 2600, {-v0, 0, 0});
  double t_start = -1, t_end = -1;
  for (int k = 0; k < 200000 && t_end < 0; ++k) {
    if (k == 1 && replaced_beta >= 0) {
      EXPECT_EQ(sys.n_contacts(), 0u);
      p.damping_normal = replaced_beta;
      sys.replace_contact_model(0, std::make_unique<LinearContact>(p));
    }
    sys.step();
    const bool touching = sys.n_contacts() > 0;
    if (touching && t_start < 0) t_start = sys.time() - dt;
    if (!touching && t_start >= 0) t_end = sys.time() - dt;
  }
  const double v1 = sys.body_velocity()[1].x() - sys.body_velocity()[0].x();
  return {t_end - t_start, v1 / (2 * v0)};
}

// RK4 of m* x'' = -max(kn x + c x', 0), x(0)=0, x'(0)=vrel; returns (duration, e).
ImpactResult impact_ode(double beta) {
  const double r = 0.01, m = 2600 * 4.0 / 3.0 * kPi * r * r * r, ms = m / 2, kn = 1e6;
  const double c = 2 * beta * std::sqrt(ms * kn);
  auto acc = [&](double x, double v) { return -std::max(kn * x + c * v, 0.0) / ms; };
  double x = 0, v = 1.0, t = 0;
  const double h = 1e-8;
  while (true) {
    const double k1x = v, k1v = acc(x, v);
    const double k2x = v + 0.5 * h * k1v, k2v = acc(x + 0.5 * h * k1x, v + 0.5 * h * k1v);
    const double k3x = v + 0.5 * h * k2v, k3v = acc(x + 0.5 * h * k2x, v + 0.5 * h * k2v);
    const double k4x = v + h * k3v, k4v = acc(x + h * k3x, v + h * k3v);
    x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
    v += h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v);
    t += h;
    if (x <= 0 && t > h) break;
  }
  return {t, -v};
}
}  // namespace

TEST(NormalImpact, UndampedDurationAndRestitution) {
  const double r = 0.01, m = 2600 * 4.0 / 3.0 * kPi * r * r * r;
  const double tc = kPi * std::sqrt(0.5 * m / 1e6);
  const double dt = tc / 400;
  const ImpactResult res = impact(0.0, dt);
  // Contact start/end are detected to within one step each: tolerance 2 dt.
  EXPECT_NEAR(res.duration, tc, 2 * dt);
  // Leapfrog is symplectic: the elastic rebound speed is exact to O(dt^2) ~ 1e-5.
  EXPECT_NEAR(res.restitution, 1.0, 1e-4);
}

TEST(NormalImpact, RestitutionVersusDampingRatio) {
  const double r = 0.01, m = 2600 * 4.0 / 3.0 * kPi * r * r * r;
  const double tc = kPi * std::sqrt(0.5 * m / 1e6);
  for (double beta : {0.05, 0.2, 0.5}) {
    const ImpactResult sim = impact(beta, tc / 1000);
    const ImpactResult ode = impact_ode(beta);
    // Damped-oscillator formula (valid while the no-tension cap is inactive); the cap
    // only matters for the last part of the rebound, so the formula is a bound check
    // at small beta and the ODE is the reference at all beta.
    const double e_formula = std::exp(-beta * kPi / std::sqrt(1 - beta * beta));
    EXPECT_NEAR(sim.restitution, ode.restitution, 5e-3) << "beta " << beta;
    EXPECT_NEAR(sim.duration, ode.duration, 2 * tc / 1000) << "beta " << beta;
    if (beta <= 0.05) {
      EXPECT_NEAR(sim.restitution, e_formula, 0.01);
    }
    EXPECT_GE(sim.restitution, e_formula - 0.01);  // the cap only adds rebound energy
  }
}

// A law replaced between steps (System::replace_contact_model: the pull-out's own
// dashpots after an undamped preparation) takes over every contact of its index, the
// inline linear path included: an impact begun undamped and replaced with beta = 0.2
// before the spheres touch rebounds as the damped ODE does.
TEST(NormalImpact, ReplacedLawTakesOver) {
  const double r = 0.01, m = 2600 * 4.0 / 3.0 * kPi * r * r * r;
  const double tc = kPi * std::sqrt(0.5 * m / 1e6);
  EXPECT_NEAR(impact(0.0, tc / 1000, 0.2).restitution, impact_ode(0.2).restitution, 5e-3);
  System sys = make_system(tc / 1000, LinearContactParameters{});
  EXPECT_THROW(sys.replace_contact_model(1, std::make_unique<LinearContact>(LinearContactParameters{})),
               std::invalid_argument);
}

// Why the pull-out's ballast takes contact dashpots, not Cundall's local damping: local
// damping acts on each body's own velocity, dashpots on relative velocities only. Two
// spheres overlapping by d0 and drifting together at V along their line of centres, no
// gravity, no walls, push apart. Their relative motion is that of the undamped pair
// either way (local damping takes alpha f from each, front and back: the relative
// acceleration 2 f / m is unchanged), so each gets the impulse J = m u, u = d0 sqrt(kn /
// (2 m)); but with both moving forward (V > u) both damping forces point backwards, and
// the pair's momentum falls by 2 alpha J: the drift ends at V - alpha u. With dashpots
// the momentum stays 2 m V to round-off.
TEST(LocalDamping, BrakesUniformMotionDashpotsDoNot) {
  const double r = 0.01, m = 2600 * 4.0 / 3.0 * kPi * r * r * r, V = 0.2, kn = 1e6, d0 = 1e-5;
  auto drift = [&](double alpha, double beta) {
    LinearContactParameters p;
    p.kn = p.ks = kn;
    p.friction = 0.6;
    p.damping_normal = p.damping_shear = beta;
    System sys = make_system(1e-6, p, alpha);
    sys.gravity() = GravitySchedule::constant(0.0);
    sys.add_sphere({-r + 0.5 * d0, 0, 0}, r, 2600, {V, 0, 0});
    sys.add_sphere({r - 0.5 * d0, 0, 0}, r, 2600, {V, 0, 0});
    sys.run(2000);  // the contact lasts ~ pi / 2 sqrt(m / (2 kn)) = 1.2e-4 s
    EXPECT_EQ(sys.n_contacts(), 0u);
    return 0.5 * (sys.body_velocity()[0] + sys.body_velocity()[1]).x();
  };
  EXPECT_NEAR(drift(0.0, 0.3), V, 1e-14);
  const double u = d0 * std::sqrt(kn / (2 * m));  // 0.068 m/s < V
  EXPECT_NEAR(drift(0.7, 0.0), V - 0.7 * u, 1e-3 * 0.7 * u);
}

// Contact laws per pair of body groups: a sphere of group 1 striking one of group 0
// (pair law kn = 4e6) and, separately, two of group 0 (particle law kn = 1e6). Undamped
// impacts last pi sqrt(m*/kn): the group-1 impact half as long. The bonded-grid pull-out
// uses this for ballast-ballast, ballast-grid and grid-grid contacts.
// The unbalanced-force ratio by body group, on a configuration worked by hand (no
// gravity, at rest, so each contact force is kn times its overlap): group 0 a pair
// overlapping by d (force F each), group 1 a pair overlapping by 3 d (3 F each) and a
// lone ball (0). Group 0: F / F = 1; group 1: (3F + 3F + 0) / 3 / 3F = 2/3; all:
// (2F + 6F) / 5 / ((F + 3F) / 2) = 0.8.
TEST(UnbalancedForceRatio, ByBodyGroup) {
  LinearContactParameters p;
  p.kn = 1e6;
  p.friction = 0.5;
  System sys = make_system(1e-6, p);
  sys.gravity() = GravitySchedule::constant(0.0);
  const double r = 0.01, d = 1e-4;
  sys.add_sphere({-(r - 0.5 * d), 0, 0}, r, 2600);
  sys.add_sphere({r - 0.5 * d, 0, 0}, r, 2600);
  const int c = sys.add_sphere({-(r - 1.5 * d), 1, 0}, r, 2600);
  const int e = sys.add_sphere({r - 1.5 * d, 1, 0}, r, 2600);
  const int lone = sys.add_sphere({0, 2, 0}, r, 2600);
  for (int b : {c, e, lone}) sys.set_body_group(b, 1);
  sys.step();
  ASSERT_EQ(sys.n_contacts(), 2u);
  EXPECT_NEAR(sys.mean_unbalanced_force_ratio(0), 1.0, 1e-9);
  EXPECT_NEAR(sys.mean_unbalanced_force_ratio(1), 2.0 / 3.0, 1e-9);
  EXPECT_NEAR(sys.mean_unbalanced_force_ratio(), 0.8, 1e-9);
  EXPECT_NEAR(sys.mean_unbalanced_force_ratio(-1), 0.8, 1e-9);
  EXPECT_EQ(sys.mean_unbalanced_force_ratio(2), 0.0);  // no body in the group: nothing unbalanced
}

TEST(NormalImpact, PairLawsByBodyGroup) {
  const double r = 0.01, m = 2600 * 4.0 / 3.0 * kPi * r * r * r;
  auto duration = [&](int group_b) {
    LinearContactParameters p;
    p.kn = 1e6;
    p.ks = 0;
    p.friction = 0;
    const double tc = kPi * std::sqrt(0.5 * m / 4e6);
    System sys = make_system(tc / 400, p);
    LinearContactParameters q = p;
    q.kn = 4e6;
    const int stiff = sys.add_contact_model(std::make_unique<LinearContact>(q));
    sys.set_pair_model(0, 1, stiff);
    sys.gravity() = GravitySchedule::constant(0.0);
    sys.add_sphere({-r - 1e-4, 0, 0}, r, 2600, {0.5, 0, 0});
    const int b = sys.add_sphere({r + 1e-4, 0, 0}, r, 2600, {-0.5, 0, 0});
    sys.set_body_group(b, group_b);
    EXPECT_EQ(sys.pair_model(0, b), group_b == 1 ? stiff : 0);
    double t0 = -1, t1 = -1;
    for (int k = 0; k < 100000 && t1 < 0; ++k) {
      sys.step();
      const bool touching = sys.n_contacts() > 0;
      if (touching && t0 < 0) t0 = sys.time();
      if (!touching && t0 >= 0) t1 = sys.time();
    }
    return std::pair{t1 - t0, tc / 400};
  };
  const auto [soft, dt] = duration(0);
  const auto [stiff, dt2] = duration(1);
  EXPECT_NEAR(soft, kPi * std::sqrt(0.5 * m / 1e6), 2 * dt);
  EXPECT_NEAR(stiff, kPi * std::sqrt(0.5 * m / 4e6), 2 * dt2);
  LinearContactParameters p;
  System sys = make_system(1e-5, p);
  EXPECT_THROW(sys.set_pair_model(0, 1, 3), std::invalid_argument);
  EXPECT_THROW(sys.set_pair_model(-1, 1, 0), std::invalid_argument);
}
