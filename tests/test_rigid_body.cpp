// Rigid-body dynamics of clumps against independent answers:
//  - torque-free motion of an asymmetric body: an RK4 integration of Euler's equations
//    in the principal frame, and the Jacobi-elliptic closed form of the flip period
//    (Landau & Lifshitz, Mechanics, sec. 37);
//  - regular precession of an axisymmetric body (L&L sec. 33): the symmetry axis turns
//    about the fixed L at |L| / I_perp;
//  - mass and inertia of the two-ball clump from the union volume, by slicing;
//  - energy conservation of an undamped, frictionless gas of spheres and clumps in a
//    closed box, and no energy gain with friction;
//  - the critical time step and its check.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/linear_contact.hpp"
#include "dem/rigid_body_rotation.hpp"
#include "dem/system.hpp"

using namespace bg::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;

System make_free_system(double dt) {
  SystemSettings s;
  s.dt = dt;
  s.skin = 0.002;
  s.threads = 1;
  System sys(s);
  LinearContactParameters p;
  p.kn = 1e6;
  p.ks = 1e6;
  sys.add_contact_model(std::make_unique<LinearContact>(p));
  sys.gravity() = GravitySchedule::constant(0.0);
  return sys;
}

// Three unequal, overlapping spheres with non-collinear centres: all three principal
// moments differ (checked below). Its mass properties come from the grid integration;
// the tests use whatever moments the engine registered, so only the dynamics matter.
ClumpTemplate asymmetric_template() {
  ClumpTemplate t;
  t.centers = {Vec3(0, 0, 0), Vec3(0.011, 0, 0), Vec3(0.003, 0.009, 0.004)};
  t.radii = {0.010, 0.008, 0.006};
  return t;
}

// Euler's equations in the principal frame, I1 w1' = (I2 - I3) w2 w3 (cyclic).
Vec3 euler_rhs(const Vec3& w, const Vec3& I) {
  return Vec3((I.y() - I.z()) * w.y() * w.z() / I.x(), (I.z() - I.x()) * w.z() * w.x() / I.y(),
              (I.x() - I.y()) * w.x() * w.y() / I.z());
}
Vec3 rk4_step(const Vec3& w, const Vec3& I, double h) {
  const Vec3 k1 = euler_rhs(w, I);
  const Vec3 k2 = euler_rhs(w + 0.5 * h * k1, I);
  const Vec3 k3 = euler_rhs(w + 0.5 * h * k2, I);
  const Vec3 k4 = euler_rhs(w + h * k3, I);
  return w + h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
}

// Complete elliptic integral of the first kind K(k) by the arithmetic-geometric mean.
double elliptic_k(double k) {
  double a = 1.0, b = std::sqrt((1.0 - k) * (1.0 + k));
  for (int i = 0; i < 60 && std::abs(a - b) > 1e-16 * a; ++i) {
    const double an = 0.5 * (a + b);
    b = std::sqrt(a * b);
    a = an;
  }
  return kPi / (2.0 * a);
}

Quat fixed_rotation() {
  return Quat(Eigen::AngleAxisd(0.7, Vec3(0.3, -0.5, 0.8).normalized())).normalized();
}

// Body-frame angular velocity of body b: R^T w (the orientation is the principal frame).
Vec3 body_frame_omega(const System& sys, int b) {
  return sys.body_orientation()[b].conjugate() * sys.body_omega()[b];
}

struct TorqueFreeRun {
  double max_traj_err;  // max |w_body - w_rk4| / |w| over the samples
  double max_e_drift;   // max |E - E0| / E0
  bool l_exact;         // L bitwise constant
  Vec3 inertia;
  std::vector<double> t, w_mid;  // time series of the intermediate-axis component
};

// Spins the asymmetric clump at |w| with body-frame direction w_dir for `n` steps of dt.
TorqueFreeRun torque_free(const Vec3& w_dir, double w_mag, double dt, long n, int sample) {
  System sys = make_free_system(dt);
  const int tid = sys.add_template(asymmetric_template(), 2600.0);
  const int b = sys.add_body(tid, Vec3(0.1, -0.2, 0.3), fixed_rotation());
  const Vec3 I = sys.templates()[tid].inertia;
  const Vec3 wb0 = w_mag * w_dir.normalized();
  sys.set_body_velocity(b, Vec3::Zero(), sys.body_orientation()[b] * wb0);
  const Vec3 L0 = sys.body_angular_momentum()[b];
  const double E0 = sys.kinetic_energy();
  TorqueFreeRun out{0.0, 0.0, true, I, {}, {}};
  Vec3 w_ref = body_frame_omega(sys, b);
  const int sub = 10;  // RK4 at dt/10: error ~ (|w| dt/10)^4 per unit phase, negligible
  for (long k = 1; k <= n; ++k) {
    sys.step();
    for (int s = 0; s < sub; ++s) w_ref = rk4_step(w_ref, I, dt / sub);
    if (sys.body_angular_momentum()[b] != L0) out.l_exact = false;
    if (k % sample == 0) {
      const Vec3 wb = body_frame_omega(sys, b);
      out.max_traj_err = std::max(out.max_traj_err, (wb - w_ref).norm() / w_mag);
      out.max_e_drift = std::max(out.max_e_drift, std::abs(sys.kinetic_energy() - E0) / E0);
      out.t.push_back(sys.time());
      out.w_mid.push_back(wb.y());
    }
  }
  return out;
}
}  // namespace

// Spin near the major axis (stable: the body wobbles, w precesses in the body frame on
// a closed curve). |w| dt = 1e-3, 1e5 steps (100 rad of rotation).
//  - L: no torque, the engine adds dt * 0 to it: bitwise constant.
//  - Trajectory vs RK4: a second-order method has a global phase error
//    ~ C (|w| dt)^2 |w| t; the order is checked directly by halving dt (ratio 4 within
//    [3, 5]), and the bound at dt is that estimate with C = 1: 1e-6 * 100 = 1e-4
//    relative to |w| (measured 1.1e-6, i.e. C ~ 0.01).
//  - Energy: E = L.w/2 with L fixed depends only on the orientation; the scheme's
//    energy error is bounded (no drift) at O((|w| dt)^2): bound (|w| dt)^2 = 1e-6
//    relative (measured 7e-10).
TEST(TorqueFree, AsymmetricClumpFollowsEulerEquations) {
  const Vec3 dir(0.25, 0.35, 1.0);
  const TorqueFreeRun r = torque_free(dir, 100.0, 1e-5, 100000, 100);
  const Vec3 I = r.inertia;
  // All three moments distinct (by more than 5 %), ascending.
  EXPECT_GT(I.y() / I.x(), 1.05);
  EXPECT_GT(I.z() / I.y(), 1.05);
  EXPECT_TRUE(r.l_exact);
  EXPECT_LT(r.max_traj_err, 1e-4);
  EXPECT_LT(r.max_e_drift, 1e-6);
  // The intermediate component really oscillates (this is precession, not a spin
  // about a principal axis): its range over the run is a sizeable part of |w|.
  const auto mm = std::minmax_element(r.w_mid.begin(), r.w_mid.end());
  EXPECT_GT(*mm.second - *mm.first, 0.2 * 100.0);

  // Order of convergence over a shorter run (20 rad): error(dt) / error(dt/2) ~ 4.
  const TorqueFreeRun a = torque_free(dir, 100.0, 2e-5, 10000, 10);
  const TorqueFreeRun c = torque_free(dir, 100.0, 1e-5, 20000, 20);
  const double ratio = a.max_traj_err / c.max_traj_err;
  EXPECT_GT(ratio, 3.0);
  EXPECT_LT(ratio, 5.0);
}

// Spin close to the intermediate axis (Dzhanibekov / tennis-racket effect): the body
// flips over periodically. Closed form (L&L sec. 37, I1 < I2 < I3): for
// L^2 > 2 E I2, w2 = w2m sn(tau, k), tau = t sqrt((I3 - I2)(L^2 - 2 E I1)/(I1 I2 I3)),
// k^2 = (I2 - I1)(2 E I3 - L^2) / ((I3 - I2)(L^2 - 2 E I1)); (for L^2 < 2 E I2 swap
// the roles of 1 and 3). sn has period 4K(k), so w2 changes sign every 2K(k)/sqrt(..).
// The intervals between sign changes of w2 (found by linear interpolation between
// samples) are compared with 2K/sqrt(..). |w| = 250 rad/s, |w| dt = 1.5e-3, 1.2e5 steps
// (about 5 flips, 0.143 s apart). Tolerance 10 (|w| dt)^2 = 2.25e-5 relative: the
// period error of a second-order scheme is O((|w| dt)^2) (near the separatrix the
// period depends on the energy only through ln(1/k'), and the energy error is itself
// O((|w| dt)^2)); the crossings are interpolated to ~(|w| dt)^3 (w2 has an inflection
// at its zeros). Measured: 1.0e-7.
TEST(TorqueFree, IntermediateAxisFlipPeriodMatchesEllipticSolution) {
  const Vec3 dir(0.0, 1.0, 0.05);
  const double w = 250.0, dt = 6e-6;
  const TorqueFreeRun r = torque_free(dir, w, dt, 120000, 1);
  Vec3 I = r.inertia;
  Vec3 wb = w * dir.normalized();
  const double E2 = (I.array() * wb.array().square()).sum();  // 2E
  const double L2 = (I.array().square() * wb.array().square()).sum();
  if (L2 < E2 * I.y()) {  // the other branch: relabel 1 <-> 3
    std::swap(I.x(), I.z());
  }
  const double I1 = I.x(), I2 = I.y(), I3 = I.z();
  const double lam = std::sqrt((I3 - I2) * (L2 - E2 * I1) / (I1 * I2 * I3));
  const double k2 = (I2 - I1) * (E2 * I3 - L2) / ((I3 - I2) * (L2 - E2 * I1));
  ASSERT_GT(k2, 0.0);
  ASSERT_LT(k2, 1.0);
  const double half_period = 2.0 * elliptic_k(std::sqrt(k2)) / lam;

  std::vector<double> crossings;
  for (std::size_t k = 1; k < r.t.size(); ++k)
    if ((r.w_mid[k - 1] < 0) != (r.w_mid[k] < 0)) {
      const double f = r.w_mid[k - 1] / (r.w_mid[k - 1] - r.w_mid[k]);
      crossings.push_back(r.t[k - 1] + f * (r.t[k] - r.t[k - 1]));
    }
  ASSERT_GE(crossings.size(), 4u) << "expected several flips in 1 s, half period "
                                  << half_period;
  for (std::size_t k = 1; k < crossings.size(); ++k)
    EXPECT_NEAR(crossings[k] - crossings[k - 1], half_period, 2.25e-5 * half_period)
        << "flip " << k;
  EXPECT_TRUE(r.l_exact);
  EXPECT_LT(r.max_e_drift, (w * dt) * (w * dt));
}

// Two-ball clump, two_ball(r, r), r = 16.8 mm, density 2600: the union of two balls of
// radius r with centres r apart. By slicing normal to the axis, with u measured from
// one ball's centre, the half x >= 0 is that ball from u = -r/2 to u = r, radius
// profile rho^2 = r^2 - u^2, at axial position x = u + r/2. Per unit density:
//   V      = 2 pi int (r^2 - u^2) du                         = 9/4 pi r^3,
//   I_axis = 2 (pi/2) int (r^2 - u^2)^2 du                   = 153/160 pi r^5,
//   I_perp = I_axis / 2 + 2 pi int (r^2 - u^2)(u + r/2)^2 du = 531/320 pi r^5
// (a disc of radius rho: polar moment pi rho^4/2, diametral pi rho^4/4, per thickness).
// Numbers: m = 0.08714322 kg, I_axis = 1.045300e-5, I_perp = 1.813903e-5 kg m^2, as
// quoted independently. The engine's collinear path is exact: tolerance 1e-12
// relative on the closed forms, 1e-6 on the 7-digit quoted values.
TEST(ClumpInertia, TwoBallMassAndInertiaAsRegistered) {
  const double r = 0.0168, rho = 2600.0;
  System sys = make_free_system(1e-5);
  const int tid = sys.add_template(ClumpTemplate::two_ball(r, r), rho);
  const BodyTemplate& t = sys.templates()[tid];
  const double m = rho * 9.0 / 4.0 * kPi * std::pow(r, 3);
  const double Ia = rho * 153.0 / 160.0 * kPi * std::pow(r, 5);
  const double Ip = rho * 531.0 / 320.0 * kPi * std::pow(r, 5);
  EXPECT_NEAR(t.mass, m, 1e-12 * m);
  EXPECT_NEAR(t.volume, m / rho, 1e-12 * m / rho);
  EXPECT_NEAR(t.inertia[0], Ia, 1e-12 * Ia);  // ascending: the axis first
  EXPECT_NEAR(t.inertia[1], Ip, 1e-12 * Ip);
  EXPECT_NEAR(t.inertia[2], Ip, 1e-12 * Ip);
  EXPECT_EQ(t.inertia[1], t.inertia[2]);  // made exactly equal: the symmetric path
  EXPECT_NEAR(t.mass, 0.08714322, 1e-6 * 0.08714322);
  EXPECT_NEAR(t.inertia[0], 1.045300e-5, 1e-6 * 1.045300e-5);
  EXPECT_NEAR(t.inertia[1], 1.813903e-5, 1e-6 * 1.813903e-5);
  // A body added from it carries the same values, and its spheres sit at -+r/2 on
  // the principal axis 0, about the centre of mass.
  const int b = sys.add_body(tid, Vec3(1, 2, 3), fixed_rotation());
  EXPECT_EQ(sys.body_mass()[b], t.mass);
  EXPECT_EQ(sys.body_inertia()[b], t.inertia);
  const Vec3 axis = sys.body_orientation()[b] * Vec3::UnitX();
  const Vec3 d = sys.sphere_position()[1] - sys.sphere_position()[0];
  EXPECT_NEAR(std::abs(d.dot(axis)), r, 1e-15);
  EXPECT_NEAR((0.5 * (sys.sphere_position()[0] + sys.sphere_position()[1]) -
               sys.body_position()[b]).norm(), 0.0, 1e-15);
}

// Axisymmetric body, torque-free: L is fixed and the symmetry axis e turns about L at
// Omega = |L| / I_perp on a cone of fixed half-angle (L&L sec. 33). The engine uses
// this exact solution for each step; the error is accumulated round-off: after 2e5
// steps and ~170 rad of precession, tolerance 1e-9 relative on the angle (round-off
// of ~1e-16 per step, even if all of one sign, is 2e-11; measured 3e-12), and 2e-11
// on the cone (measured 3e-13).
TEST(TorqueFree, AxisymmetricClumpPrecessesAtLOverIperp) {
  const double r = 0.0168, dt = 1e-5;
  System sys = make_free_system(dt);
  const int tid = sys.add_template(ClumpTemplate::two_ball(r, r), 2600.0);
  const int b = sys.add_body(tid, Vec3::Zero(), fixed_rotation());
  const Vec3 I = sys.templates()[tid].inertia;
  // Body-frame w with a large transverse part, |w| ~ 100 rad/s (|w| dt = 1e-3).
  const Vec3 wb(60.0, 50.0, -60.0);
  sys.set_body_velocity(b, Vec3::Zero(), sys.body_orientation()[b] * wb);
  const Vec3 L = sys.body_angular_momentum()[b];
  const Vec3 Lh = L.normalized();
  const Vec3 u1 = Lh.unitOrthogonal(), u2 = Lh.cross(u1);
  auto axis = [&] { return Vec3(sys.body_orientation()[b] * Vec3::UnitX()); };
  const double cone = axis().dot(Lh);
  double phi = std::atan2(axis().dot(u2), axis().dot(u1));
  double unwrapped = 0.0;
  const long n = 200000;
  double max_cone_err = 0.0;
  for (long k = 0; k < n; ++k) {
    sys.step();
    const Vec3 e = axis();
    const double p = std::atan2(e.dot(u2), e.dot(u1));
    double dp = p - phi;
    if (dp > kPi) dp -= 2 * kPi;
    if (dp < -kPi) dp += 2 * kPi;
    unwrapped += dp;
    phi = p;
    max_cone_err = std::max(max_cone_err, std::abs(e.dot(Lh) - cone));
  }
  const double expect = L.norm() / I[1] * n * dt;
  EXPECT_GT(expect, 100.0);
  EXPECT_NEAR(unwrapped, expect, 1e-9 * expect);
  EXPECT_LT(max_cone_err, 2e-11);
  EXPECT_EQ(sys.body_angular_momentum()[b], L);
  // The spin about the symmetry axis, w . e = L_a / I_axis, is constant too.
  const double la = wb.x() * I[0];
  EXPECT_NEAR(sys.body_omega()[b].dot(axis()), la / I[0], 1e-10 * std::abs(la / I[0]));
}

// The engine advances a body whose spheres lie on its symmetry axis (a two-ball clump)
// by the axis alone (advance_axisymmetric), not the rotation matrix: it must give the
// general path's numbers bit for bit, i.e. advance_rotation's orientation and w, and
// sphere centres x + R(q) p for the template offsets p (R from the same quaternion).
TEST(TorqueFree, TwoBallShortcutEqualsTheGeneralPathBitForBit) {
  const double r = 0.0168, dt = 1e-5;
  System sys = make_free_system(dt);
  const int tid = sys.add_template(ClumpTemplate::two_ball(r, r), 2600.0);
  const int b = sys.add_body(tid, Vec3(0.1, 0.2, 0.3), fixed_rotation());
  sys.set_body_velocity(b, Vec3(0.1, -0.2, 0.05), sys.body_orientation()[b] * Vec3(60.0, 50.0, -60.0));
  Quat q = sys.body_orientation()[b];
  const Vec3 L = sys.body_angular_momentum()[b], I = sys.body_inertia()[b];
  Vec3 x = sys.body_position()[b];
  const Vec3 v = sys.body_velocity()[b];
  std::vector<Vec3> p;
  for (int s = 0; s < 2; ++s) p.push_back(sys.templates()[tid].local[s]);
  for (int k = 0; k < 1000; ++k) {
    sys.step();
    Mat3 R;
    const Vec3 w = advance_rotation(q, L, I, dt, R);
    x += dt * v;
    ASSERT_EQ(sys.body_orientation()[b].coeffs(), q.coeffs()) << k;
    ASSERT_EQ(sys.body_omega()[b], w) << k;
    for (int s = 0; s < 2; ++s) {
      ASSERT_EQ(sys.sphere_position()[s], Vec3(x + R * p[s])) << k;
      ASSERT_EQ(sys.sphere_velocity()[s], Vec3(v + w.cross(R * p[s]))) << k;
    }
  }
}

// ---- energy conservation of an undamped gas in a closed box -------------------------
namespace {
struct GasEnergy {
  double e0 = 0.0, e_scale = 0.0;  // initial total energy; initial kinetic energy
  double max_dev = 0.0;            // max |E - E0|
  double max_gain = 0.0;           // max (E - E0)
  double e_end = 0.0;
  long collisions_seen = 0;        // steps with at least one contact, a rough count
};

// Total energy at integer time n, second-order accurate: leapfrog stores v and L at
// half steps, so the kinetic part uses the means v_n = (v_{n-1/2} + v_{n+1/2})/2 and
// L_n likewise, with w_n = R_n I^-1 R_n^T L_n at the orientation q_n; the potential and
// the spring energy use x_n. (Pairing the half-step velocities with x_n directly would
// add an O(dt/t_c) oscillating term that hides the O((dt/t_c)^2) behaviour tested.)
struct State {
  std::vector<Vec3> v, L;
  std::vector<Quat> q;
  std::vector<Vec3> x;
  double pot = 0.0;
};
State snapshot(const System& sys) {
  State s{sys.body_velocity(), sys.body_angular_momentum(), sys.body_orientation(),
          sys.body_position(), 0.0};
  s.pot = sys.gravitational_potential() + sys.elastic_energy();
  return s;
}
double energy_at(const System& sys, const State& n, const State& next_half) {
  double e = n.pot;
  for (std::size_t b = 0; b < sys.n_bodies(); ++b) {
    const Vec3 v = 0.5 * (n.v[b] + next_half.v[b]);
    const Vec3 L = 0.5 * (n.L[b] + next_half.L[b]);
    const Mat3 R = n.q[b].toRotationMatrix();
    const Vec3 w = R * (R.transpose() * L).cwiseQuotient(sys.body_inertia()[b]);
    e += 0.5 * sys.body_mass()[b] * v.squaredNorm() + 0.5 * w.dot(L);
  }
  return e;
}

System make_gas(double mu, double dt) {
  SystemSettings s;
  s.dt = dt;
  s.skin = 0.002;
  s.local_damping = 0.0;
  s.threads = 1;
  System sys(s);
  LinearContactParameters p;
  p.kn = 1e6;
  p.ks = mu > 0 ? 1e6 : 0.0;
  p.friction = mu;
  sys.add_contact_model(std::make_unique<LinearContact>(p));
  sys.gravity() = GravitySchedule::constant(9.81);
  std::vector<Wall> walls;
  make_box_walls(Vec3::Zero(), Vec3::Constant(0.12), true, 0, walls);
  for (const auto& w : walls) sys.add_wall(w);
  // 4 x 4 x 4 lattice of 30 mm cells: 24 spheres (r 8..12 mm) and 8 two-ball clumps
  // (r = 7 mm, length 28 mm) in 32 of them, random velocities ~1 m/s and spins.
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int tid = sys.add_template(ClumpTemplate::two_ball(0.007, 0.007), 2600.0);
  int placed = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) {
        if ((i + j + k) % 2) continue;
        const Vec3 c(0.015 + 0.03 * i, 0.015 + 0.03 * j, 0.015 + 0.03 * k);
        const Vec3 v(u(rng), u(rng), u(rng));
        if (placed % 4 == 3) {
          const Quat q = Quat(u(rng) + 1.5, u(rng), u(rng), u(rng)).normalized();
          const int b = sys.add_body(tid, c, q, v);
          sys.set_body_velocity(b, v, 20.0 * Vec3(u(rng), u(rng), u(rng)));
        } else {
          sys.add_sphere(c, 0.010 + 0.002 * u(rng), 2600.0, v);
        }
        ++placed;
      }
  return sys;
}

GasEnergy run_gas(double mu, double dt, long nsteps, int every) {
  System sys = make_gas(mu, dt);
  EXPECT_LT(dt, sys.critical_time_step());
  GasEnergy g;
  State prev = snapshot(sys);
  sys.step();
  State cur = snapshot(sys);
  g.e0 = energy_at(sys, prev, cur);
  g.e_scale = 0.0;
  for (std::size_t b = 0; b < sys.n_bodies(); ++b)
    g.e_scale += 0.5 * sys.body_mass()[b] * sys.body_velocity()[b].squaredNorm();
  for (long k = 1; k < nsteps; ++k) {
    if (k % every == 0) {
      prev = snapshot(sys);
      sys.step();
      cur = snapshot(sys);
      const double e = energy_at(sys, prev, cur);
      g.max_dev = std::max(g.max_dev, std::abs(e - g.e0));
      g.max_gain = std::max(g.max_gain, e - g.e0);
      g.e_end = e;
    } else {
      sys.step();
    }
    if (sys.n_contacts() + sys.n_wall_contacts() > 0) ++g.collisions_seen;
  }
  return g;
}
}  // namespace

// Frictionless (ks = 0), undamped: the only forces are gravity and the normal springs,
// which derive from E = K + m g h + kn delta^2 / 2. Leapfrog is symplectic: it keeps a
// shadow energy within O((dt/t_c)^2) of E, with no secular drift while the force is
// smooth. The normal force switches on at delta = 0 (continuous, with a kink), so each
// collision adds an O((dt/t_c)^2) error of random sign (time reversibility makes the
// entry and exit errors largely cancel); a first-order scheme would instead lose or
// gain O(dt/t_c) of the collision energy each time. Here t_c = pi sqrt(m*/kn) = 1.7e-4 s
// for the lightest pair (8 mm spheres), dt = 2.5e-6 s: eps = (dt/t_c)^2 = 2.3e-4; over
// the 2e5 steps (0.5 s) about 62000 steps have at least one contact open. Bound: |E - E0| <= 2 eps K0 (K0: initial
// translational kinetic energy; measured 0.54 eps K0); and the O(dt^2) nature is
// checked by doubling dt: the error must grow by a factor in [2, 8] (measured 3.2),
// where a first-order error would only double and a drift would scale with the steps.
TEST(EnergyConservation, FrictionlessUndampedGasInClosedBox) {
  const double dt = 2.5e-6;
  const GasEnergy a = run_gas(0.0, dt, 200000, 50);
  const double m_min = 2600.0 * 4.0 / 3.0 * kPi * std::pow(0.008, 3);
  const double tc = kPi * std::sqrt(0.5 * m_min / 1e6);
  const double eps = (dt / tc) * (dt / tc);
  EXPECT_GT(a.collisions_seen, 20000);  // steps with contacts: it is a colliding gas
  EXPECT_LT(a.max_dev, 2.0 * eps * a.e_scale);
  const GasEnergy b = run_gas(0.0, 2 * dt, 100000, 25);
  EXPECT_LT(b.max_dev, 2.0 * 4.0 * eps * b.e_scale);
  EXPECT_GT(b.max_dev / a.max_dev, 2.0);
  EXPECT_LT(b.max_dev / a.max_dev, 8.0);
}

// With friction (mu = 0.5, ks = kn) and still no damping, friction only dissipates: the
// total energy, now including the shear springs' fs^2 / (2 ks), may never rise above
// E0 by more than the integration error bound of the frictionless case, 2 eps K0.
// (Measured: it never rises at all, to round-off.) It must also fall markedly: the gas
// loses more than half its kinetic energy in 0.5 s (measured: E falls by 0.30 J of
// K0 = 0.17 J plus potential, as the bodies come to rest on the floor).
TEST(EnergyConservation, FrictionalUndampedGasNeverGainsEnergy) {
  const double dt = 2.5e-6;
  const GasEnergy a = run_gas(0.5, dt, 200000, 50);
  const double m_min = 2600.0 * 4.0 / 3.0 * kPi * std::pow(0.008, 3);
  const double tc = kPi * std::sqrt(0.5 * m_min / 1e6);
  const double eps = (dt / tc) * (dt / tc);
  EXPECT_LT(a.max_gain, 2.0 * eps * a.e_scale);
  EXPECT_LT(a.e_end, a.e0 - 0.5 * a.e_scale);
}

// ---- time step ------------------------------------------------------------------------
// For a lone sphere (mass m, I = 2/5 m r^2, lever r about every axis) the estimate is
// min(sqrt(m/k), sqrt(I/(k r^2))) = sqrt(0.4 m / k) with k = max(kn, ks).
TEST(TimeStep, CriticalStepOfASphereAndTheCheck) {
  const double r = 0.012, rho = 2600.0;
  const double m = rho * 4.0 / 3.0 * kPi * r * r * r;
  for (const auto& kk : {std::pair<double, double>{1e8, 1e8}, {1e7, 3e7}, {5e6, 1e6}}) {
    SystemSettings s;
    s.dt = 1e-6;
    System sys(s);
    LinearContactParameters p;
    p.kn = kk.first;
    p.ks = kk.second;
    sys.add_contact_model(std::make_unique<LinearContact>(p));
    sys.add_sphere(Vec3::Zero(), r, rho);
    const double k = std::max(kk.first, kk.second);
    const double expect =
        std::min(std::sqrt(m / k), std::sqrt(0.4 * m * r * r / (k * r * r)));
    EXPECT_NEAR(sys.critical_time_step(), expect, 1e-14 * expect) << kk.first;
    EXPECT_NEAR(sys.critical_time_step(), std::sqrt(0.4 * m / k), 1e-14 * expect);

    // Below: no throw. Above: std::invalid_argument naming dt; with the override: none.
    sys.settings().dt = 0.99 * expect;
    EXPECT_NO_THROW(sys.check_time_step());
    sys.settings().dt = 1.01 * expect;
    try {
      sys.check_time_step();
      ADD_FAILURE() << "check_time_step accepted dt above the critical step";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("dt"), std::string::npos) << msg;
      EXPECT_NE(msg.find("critical"), std::string::npos) << msg;
    }
    EXPECT_THROW(sys.check_time_step(), std::invalid_argument);
    sys.settings().allow_dt_above_critical = true;
    EXPECT_NO_THROW(sys.check_time_step());
  }
}

// ---- stable time step of the contact network ------------------------------------------
// Two free equal spheres (m, I = 2/5 m r^2) touching along x, kn and ks: the network
// has a normal mode of the relative displacement, lambda = 2 kn / m, and a shear mode in
// which the spheres move apart sideways while spinning the same way, the contact point
// slipping by u + 2 a theta: lambda = ks (2/m + 2 a^2 / I) ~ 7 ks / m (a = r - delta/2,
// the arm to the contact point). On one sphere resting on a floor: kn / m and
// ks (1/m + a^2/I) ~ 3.5 ks / m. dt_stable =
// 2 (sqrt(1 + xi^2) - xi) / (sqrt(lambda_max) sqrt(1 + alpha)) (central differences
// with a lagged dashpot of modal damping ratio xi; local damping alpha). Tolerance
// 1e-9: Lanczos on a 12-DOF system finds the extreme eigenvalue to round-off.
TEST(TimeStep, StableStepOfSmallNetworksMatchesTheirEigenfrequencies) {
  const double r = 0.01, rho = 2600.0;
  const double m = rho * 4.0 / 3.0 * kPi * r * r * r;
  struct Case { double kn, ks, beta, alpha; bool floor; };
  for (const Case c : {Case{1e7, 1e7, 0.0, 0.0, false}, Case{1e7, 2e6, 0.0, 0.0, false},
                       Case{1e7, 1e7, 0.3, 0.7, false}, Case{1e7, 1e7, 0.0, 0.0, true},
                       Case{2e6, 1e7, 0.2, 0.0, true}}) {
    SystemSettings s;
    s.dt = 1e-7;
    s.local_damping = c.alpha;
    System sys(s);
    LinearContactParameters p;
    p.kn = c.kn;
    p.ks = c.ks;
    p.damping_normal = p.damping_shear = c.beta;
    sys.add_contact_model(std::make_unique<LinearContact>(p));
    sys.gravity() = GravitySchedule::constant(0.0);
    double lambda;
    if (c.floor) {
      Wall w;
      w.center = Vec3::Zero();
      w.e1 = Vec3::UnitX();
      w.e2 = Vec3::UnitY();
      w.half_a = w.half_b = 1.0;
      sys.add_wall(w);
      sys.add_sphere(Vec3(0, 0, r - 1e-6), r, rho);
      const double a = r - 0.5e-6;  // the arm to the contact point (mid-overlap)
      lambda = std::max(c.kn / m, c.ks * (1 / m + a * a / (0.4 * m * r * r)));
    } else {
      sys.add_sphere(Vec3::Zero(), r, rho);
      sys.add_sphere(Vec3(2 * r - 1e-6, 0, 0), r, rho);
      const double a = r - 0.5e-6;
      lambda = std::max(2 * c.kn / m, c.ks * (2 / m + 2 * a * a / (0.4 * m * r * r)));
    }
    sys.step();  // finds the contact
    ASSERT_EQ(sys.n_contacts() + sys.n_wall_contacts(), 1u);
    const double xi = c.beta;
    const double expect =
        2.0 * (std::sqrt(1 + xi * xi) - xi) / (std::sqrt(lambda) * std::sqrt(1 + c.alpha));
    EXPECT_NEAR(sys.stable_time_step(), expect, 1e-9 * expect)
        << c.kn << " " << c.ks << " " << c.beta << " " << c.alpha << " " << c.floor;
  }
}

// The bound is the real one: a chain of 10 touching spheres between two walls, no
// damping, run at 0.98 and 1.02 of the stable step from a small random disturbance. Below
// the step the energy stays bounded (leapfrog: within a few per cent); above it the
// fastest mode grows without bound (by orders of magnitude in 20000 steps).
TEST(TimeStep, StableStepSeparatesBoundedFromExplodingMotion) {
  const double r = 0.01, rho = 2600.0;
  auto run = [&](double factor) {
    SystemSettings s;
    s.dt = 1e-7;
    s.skin = 0.0;
    System sys(s);
    LinearContactParameters p;
    p.kn = p.ks = 1e7;
    p.friction = 1e6;  // no sliding: the network stays linear
    sys.add_contact_model(std::make_unique<LinearContact>(p));
    sys.gravity() = GravitySchedule::constant(0.0);
    const double ov = 2e-5;  // pre-compression: contacts stay closed
    for (int side : {0, 1}) {
      Wall w;
      w.center = Vec3(side == 0 ? 0.0 : 10 * (2 * r - ov) + ov, 0, 0);
      w.e1 = side == 0 ? Vec3::UnitY() : Vec3::UnitZ();
      w.e2 = side == 0 ? Vec3::UnitZ() : Vec3::UnitY();
      w.half_a = w.half_b = 1.0;
      sys.add_wall(w);
    }
    std::mt19937_64 g(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 0; k < 10; ++k) {
      const int b = sys.add_sphere(Vec3(r - ov / 2 + k * (2 * r - ov), 0, 0), r, rho);
      sys.set_body_velocity(b, 1e-4 * Vec3(u(g), u(g), u(g)), 1e-2 * Vec3(u(g), u(g), u(g)));
    }
    sys.step();
    const double dts = sys.stable_time_step();
    sys.settings().dt = factor * dts;
    sys.settings().allow_dt_above_critical = true;
    const double e0 = sys.kinetic_energy() + sys.elastic_energy();
    double emax = e0;
    for (int k = 0; k < 20000; ++k) {
      sys.step();
      emax = std::max(emax, sys.kinetic_energy() + sys.elastic_energy());
      if (emax > 1e6 * e0) break;
    }
    return emax / e0;
  };
  EXPECT_LT(run(0.98), 2.0);
  EXPECT_GT(run(1.02), 1e3);
}
