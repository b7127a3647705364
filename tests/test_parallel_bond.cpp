// Parallel bonds (Potyondy & Cundall 2004) against their closed forms: a pair of spheres
// driven by prescribed motions (both bodies fixed, i.e. kinematically driven), so the
// bond's incremental law integrates exactly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "dem/checkpoint.hpp"
#include "dem/linear_contact.hpp"
#include "dem/parallel_bond.hpp"
#include "dem/system.hpp"

using namespace bg::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kR = 1e-3;      // ball radius of the paper's geogrid [m]
constexpr double kGap = 1e-6;    // the balls do not touch: no contact force
constexpr double kDt = 1e-7;

struct Pair {
  std::unique_ptr<System> sys;
  int a = 0, b = 1;
};
// Two fixed (kinematically driven) balls along x, bonded with parameters p.
Pair make_pair(const ParallelBondParameters& p) {
  Pair out;
  SystemSettings s;
  s.dt = kDt;
  s.skin = 1e-4;
  out.sys = std::make_unique<System>(s);
  LinearContactParameters c;
  c.kn = c.ks = 1e5;
  out.sys->add_contact_model(std::make_unique<LinearContact>(c));
  out.sys->gravity() = GravitySchedule::constant(0.0);
  out.a = out.sys->add_sphere(Vec3::Zero(), kR, 900.0);
  out.b = out.sys->add_sphere(Vec3(2 * kR + kGap, 0, 0), kR, 900.0);
  out.sys->set_fixed(out.a, true);
  out.sys->set_fixed(out.b, true);
  const int t = out.sys->add_bond_type(p);
  out.sys->add_bond(0, 1, t);
  return out;
}
ParallelBondParameters ld_bond() {  // the paper's Table 2, LD bonds (Pa/m, Pa)
  ParallelBondParameters p;
  p.radius = 1e-3;
  p.kn = 4.2e11;
  p.ks = 5e5;
  p.tensile_strength = 1.53e8;
  p.shear_strength = 1.2e7;
  return p;
}
}  // namespace

// Axial: B moves away at v for n steps: the bond's normal increment is the change of the
// centres' distance since its last update, and its last update (the n-th step's forces)
// saw the distance after n - 1 moves, so Fn = kn A v (n - 1) dt (tension); the force on A
// points towards B and equals the reaction; the body force is exactly the bond force.
TEST(ParallelBond, AxialStiffnessIsKnTimesArea) {
  ParallelBondParameters p = ld_bond();
  p.tensile_strength = 1e300;
  Pair q = make_pair(p);
  const double v = 1e-3;
  q.sys->set_body_velocity(q.b, Vec3(v, 0, 0), Vec3::Zero());
  const int n = 1000;
  q.sys->run(n);
  const double A = kPi * 1e-6;
  const double expect = p.kn * A * v * (n - 1) * kDt;
  EXPECT_NEAR(q.sys->bonds()[0].fn, expect, 1e-9 * expect);  // (differences of 2 mm distances: 1e-16 m each)
  EXPECT_NEAR(q.sys->body_force()[q.a].x(), expect, 1e-9 * expect);
  EXPECT_NEAR(q.sys->body_force()[q.b].x(), -expect, 1e-9 * expect);
  EXPECT_EQ(q.sys->n_contacts(), 0u);
}

// A bond type given new parameters mid-way (a prepared grid run with another bond set):
// the bond keeps the force it carries, and its increments follow the new stiffness.
// Stretched by v (n - 1) dt at kn1 (the last of n moves is seen by the next update, as in
// the axial test), then by v m dt at kn2: Fn = (kn1 (n - 1) + kn2 m) A v dt; with
// a tensile strength below that force, it breaks in the first step after the change.
// A radius rule of half the size scales the bond's area by 1/4, and an unknown type or
// a negative stiffness is refused.
TEST(ParallelBond, NewParametersKeepTheForceAndChangeTheIncrements) {
  ParallelBondParameters p = ld_bond();
  p.tensile_strength = 1e300;
  Pair q = make_pair(p);
  const double v = 1e-3, A = kPi * 1e-6;
  q.sys->set_body_velocity(q.b, Vec3(v, 0, 0), Vec3::Zero());
  const int n = 600, m = 400;
  q.sys->run(n);
  ParallelBondParameters p2 = p;
  p2.kn = 3.7 * p.kn;
  q.sys->set_bond_type(0, p2);
  EXPECT_NEAR(q.sys->bonds()[0].fn, p.kn * A * v * (n - 1) * kDt, 1e-9 * p.kn * A * v * n * kDt);
  q.sys->run(m);
  const double expect = (p.kn * (n - 1) + p2.kn * m) * A * v * kDt;
  EXPECT_NEAR(q.sys->bonds()[0].fn, expect, 1e-9 * expect);
  EXPECT_EQ(q.sys->bond_types()[0].kn, p2.kn);

  ParallelBondParameters weak = p2;
  weak.tensile_strength = 0.5 * expect / A;  // below the stress it carries now
  q.sys->set_bond_type(0, weak);
  EXPECT_FALSE(q.sys->bonds()[0].broken);
  q.sys->step();
  EXPECT_TRUE(q.sys->bonds()[0].broken);

  Pair r = make_pair(p);
  ParallelBondParameters half = p;
  half.radius = 0.5e-3;
  r.sys->set_bond_type(0, half);
  EXPECT_DOUBLE_EQ(r.sys->bonds()[0].radius, 0.5e-3);
  r.sys->set_body_velocity(r.b, Vec3(v, 0, 0), Vec3::Zero());
  r.sys->run(n);
  EXPECT_NEAR(r.sys->bonds()[0].fn, p.kn * A / 4 * v * (n - 1) * kDt, 1e-9 * p.kn * A * v * n * kDt);

  EXPECT_THROW(r.sys->set_bond_type(1, p), std::invalid_argument);
  ParallelBondParameters bad = p;
  bad.kn = -1;
  EXPECT_THROW(r.sys->set_bond_type(0, bad), std::invalid_argument);
}

// Shear: B slides sideways by a small delta = 1e-6 m (the normal turns by delta / 2r =
// 5e-4 rad): Fs = ks A delta on A along the motion, to 1e-5 (the turn of the stored
// force into the new tangent plane costs ~1e-7); the body force adds the normal force's
// y component (elongation delta^2 / 4r, its share ~1e-5): 1e-4.
TEST(ParallelBond, ShearStiffnessIsKsTimesArea) {
  ParallelBondParameters p = ld_bond();
  p.ks = 4e9;
  Pair q = make_pair(p);
  const double v = 1e-2;
  q.sys->set_body_velocity(q.b, Vec3(0, v, 0), Vec3::Zero());
  const int n = 1000;  // delta = 1e-6 m
  q.sys->run(n);
  const double A = kPi * 1e-6;
  const double expect = p.ks * A * v * n * kDt;
  EXPECT_NEAR(q.sys->bonds()[0].fs.y(), expect, 1e-5 * expect);
  EXPECT_NEAR(q.sys->body_force()[q.a].y(), expect, 1e-4 * expect);
}

// Bending: A turns at -w and B at +w about z (normal along x): the contact points move
// together (no shear), the relative rotation 2 w t gives Mb = kn I 2 w t on A, about +z,
// which is the whole torque on A. Twisting likewise about x: Mt = ks J 2 w t.
TEST(ParallelBond, BendingAndTwistingStiffness) {
  const double w = 1.0;
  const int n = 1000;
  const double I = 0.25 * kPi * 1e-12, J = 0.5 * kPi * 1e-12;
  for (int axis : {2, 0}) {
    ParallelBondParameters p = ld_bond();
    p.ks = 4e9;
    p.tensile_strength = p.shear_strength = 1e300;
    Pair q = make_pair(p);
    Vec3 om = Vec3::Zero();
    om[axis] = w;
    q.sys->set_body_velocity(q.a, Vec3::Zero(), -om);
    q.sys->set_body_velocity(q.b, Vec3::Zero(), om);
    q.sys->run(n);
    const BondState& b = q.sys->bonds()[0];
    const double theta = 2 * w * n * kDt;  // 2e-4 rad
    if (axis == 2) {
      const double expect = p.kn * I * theta;
      EXPECT_NEAR(b.mb.z(), expect, 1e-6 * expect);
      EXPECT_LT(b.fs.norm(), 1e-9 * expect / kR);
    } else {
      const double expect = p.ks * J * theta;
      EXPECT_NEAR(b.mt, expect, 1e-6 * expect);
    }
  }
}

// Breakage in tension at sigma_c: the bond breaks in the first step where
// kn v t >= sigma_c, and then carries nothing; under tension plus bending it breaks
// earlier, when kn (v + 2 w R) t >= sigma_c (sigma_max = Fn/A + |Mb| R / I), and a
// bond pulled and twisted breaks in shear when ks (2 w t) R >= tau_c (tau = |Mt| R/J).
TEST(ParallelBond, BreaksAtItsStrengthsUnderCombinedLoads) {
  const double v = 1e-2, w = 5.0;
  auto break_step = [&](bool bend, bool twist, ParallelBondParameters p) {
    Pair q = make_pair(p);
    q.sys->set_body_velocity(q.b, Vec3(twist ? 0.0 : v, 0, 0), Vec3::Zero());
    if (bend || twist) {
      const Vec3 om = bend ? Vec3(0, 0, w) : Vec3(10 * w, 0, 0);
      q.sys->set_body_velocity(q.a, Vec3::Zero(), -om);
      q.sys->set_body_velocity(q.b, Vec3(twist ? 0.0 : v, 0, 0), om);
    }
    for (long k = 0; k < 2000000; ++k) {
      q.sys->step();
      if (q.sys->bonds()[0].broken) {
        EXPECT_EQ(q.sys->body_force()[q.a].norm(), 0.0);
        return k + 1;  // steps taken
      }
    }
    return -1L;
  };
  ParallelBondParameters p = ld_bond();
  p.shear_strength = 1e300;
  // kn v t = sigma_c at t = sigma_c / (kn v): step count ceil of that / dt
  const long tension = break_step(false, false, p);
  EXPECT_NEAR(tension, std::ceil(p.tensile_strength / (p.kn * v * kDt)), 1.0);
  const long combined = break_step(true, false, p);
  EXPECT_NEAR(combined, std::ceil(p.tensile_strength / (p.kn * (v + 2 * w * 1e-3) * kDt)), 1.0);
  EXPECT_LT(combined, tension);
  ParallelBondParameters s = ld_bond();
  s.ks = 4e10;
  s.tensile_strength = 1e300;
  const long shear = break_step(false, true, s);  // tau = ks J (2 w' t) R / J, w' = 10 w
  EXPECT_NEAR(shear, std::ceil(s.shear_strength / (s.ks * 2 * 10 * w * 1e-3 * kDt)), 1.0);
}

// A chain of N balls bonded in series (a rib of the bonded grid), the first held, the
// last pulled slowly: free interior balls, local damping to quasi-static. The force is
// kn A u / (N - 1), the series of N - 1 bonds (to 1e-3: the interior balls' inertia at
// the pull rate).
TEST(ParallelBond, ChainOfBondsIsASeriesOfSprings) {
  SystemSettings st;
  st.dt = 2e-8;
  st.skin = 1e-4;
  st.local_damping = 0.7;
  System sys(st);
  LinearContactParameters c;
  c.kn = c.ks = 1e5;
  sys.add_contact_model(std::make_unique<LinearContact>(c));
  sys.gravity() = GravitySchedule::constant(0.0);
  const int N = 6;
  for (int k = 0; k < N; ++k) sys.add_sphere(Vec3(k * (2 * kR + kGap), 0, 0), kR, 900.0);
  ParallelBondParameters p = ld_bond();
  p.tensile_strength = 1e300;
  const int t = sys.add_bond_type(p);
  for (int k = 0; k + 1 < N; ++k) sys.add_bond(k, k + 1, t);
  sys.set_fixed(0, true);
  sys.set_fixed(N - 1, true);
  ASSERT_LT(st.dt, sys.stable_time_step());
  const double v = 1e-4;
  sys.set_body_velocity(N - 1, Vec3(v, 0, 0), Vec3::Zero());
  sys.run(200000);
  sys.set_body_velocity(N - 1, Vec3::Zero(), Vec3::Zero());
  sys.run(100000);  // settle at the reached elongation
  const double u = sys.body_position()[N - 1].x() - (N - 1) * (2 * kR + kGap);
  const double expect = p.kn * kPi * 1e-6 * u / (N - 1);
  EXPECT_NEAR(sys.body_force()[0].x(), expect, 1e-3 * expect);
}

// The stable time step includes the bonds: two free balls joined by a bond have the
// relative modes 2 kn A / m (axial), ks A (2/m + 2 a^2 / I_s) (shear with rotation),
// 2 kn I / I_s (bending) and 2 ks J / I_s (twisting); dt = 2 / sqrt(max).
TEST(ParallelBond, StableTimeStepIncludesTheBond) {
  ParallelBondParameters p = ld_bond();
  p.ks = 1e11;
  SystemSettings s;
  s.dt = 1e-9;
  System sys(s);
  LinearContactParameters c;
  c.kn = c.ks = 1.0;  // negligible contact springs
  sys.add_contact_model(std::make_unique<LinearContact>(c));
  sys.gravity() = GravitySchedule::constant(0.0);
  sys.add_sphere(Vec3::Zero(), kR, 900.0);
  sys.add_sphere(Vec3(2 * kR + kGap, 0, 0), kR, 900.0);
  sys.add_bond(0, 1, sys.add_bond_type(p));
  const double m = 900.0 * 4.0 / 3.0 * kPi * 1e-9, Is = 0.4 * m * kR * kR;
  const double A = kPi * 1e-6, I = 0.25 * kPi * 1e-12, J = 0.5 * kPi * 1e-12;
  const double a = kR + 0.5 * kGap;
  const double lmax = std::max({2 * p.kn * A / m, p.ks * A * (2 / m + 2 * a * a / Is),
                                2 * p.kn * I / Is, 2 * p.ks * J / Is});
  EXPECT_NEAR(sys.stable_time_step(), 2 / std::sqrt(lmax), 1e-6 * 2 / std::sqrt(lmax));
}

// A checkpoint holds the bonds (types, forces, moments, broken flags): a chain pulled
// to breaking part-way, saved, and continued, ends bitwise where the uninterrupted run
// ends.
TEST(ParallelBond, CheckpointKeepsTheBondState) {
  auto build = [](System& sys) {
    LinearContactParameters c;
    c.kn = c.ks = 1e5;
    sys.add_contact_model(std::make_unique<LinearContact>(c));
    sys.gravity() = GravitySchedule::constant(0.0);
    for (int k = 0; k < 5; ++k) sys.add_sphere(Vec3(k * (2 * kR + kGap), 1e-5 * k * k, 0), kR, 900.0);
    ParallelBondParameters p = ld_bond();
    p.tensile_strength = 2.5e4;  // reached after the save (the chain stretches ~3e-8 m per bond by then)
    const int t = sys.add_bond_type(p);
    for (int k = 0; k + 1 < 5; ++k) sys.add_bond(k, k + 1, t);
    sys.set_fixed(0, true);
    sys.set_fixed(4, true);
    sys.set_body_velocity(4, Vec3(2e-3, 1e-3, 0), Vec3::Zero());
  };
  SystemSettings st;
  st.dt = 2e-8;
  st.skin = 1e-4;
  st.local_damping = 0.3;
  System ref(st), res(st);
  build(ref);
  ref.run(3000);
  const std::string path = ::testing::TempDir() + "bg_bonds_" + std::to_string(getpid()) + ".h5";
  Checkpoint::save(ref, path);
  ref.run(6000);
  LinearContactParameters c;
  c.kn = c.ks = 1e5;
  res.add_contact_model(std::make_unique<LinearContact>(c));
  Checkpoint::load(res, path);
  std::remove(path.c_str());
  res.run(6000);
  ASSERT_EQ(ref.bonds().size(), res.bonds().size());
  EXPECT_GT(ref.broken_bonds().size(), 0u);  // something broke after the save
  for (std::size_t k = 0; k < ref.bonds().size(); ++k) {
    const BondState &a = ref.bonds()[k], &b = res.bonds()[k];
    EXPECT_EQ(a.broken, b.broken);
    EXPECT_EQ(std::memcmp(&a.fn, &b.fn, sizeof(double)), 0);
    EXPECT_EQ(std::memcmp(a.fs.data(), b.fs.data(), sizeof(Vec3)), 0);
    EXPECT_EQ(std::memcmp(a.mb.data(), b.mb.data(), sizeof(Vec3)), 0);
  }
  EXPECT_EQ(std::memcmp(ref.body_position()[2].data(), res.body_position()[2].data(), sizeof(Vec3)), 0);
}

// Re-sorting the bodies (System::sort_bodies_spatially, done every few hundred steps in
// the pull-out box) must carry the bonds to the spheres' new indices: the bonded chain
// of ChainOfBondsIsASeriesOfSprings, reversed half-way through the pull, ends with the
// same state as without the reordering (bitwise: the same arithmetic on the same pairs,
// only the stored orientation of each bond flips) and no bond lost.
TEST(ParallelBond, BondsFollowReorderedBodies) {
  auto run = [](bool reorder) {
    SystemSettings st;
    st.dt = 2e-8;
    st.skin = 1e-4;
    st.local_damping = 0.7;
    auto sys = std::make_unique<System>(st);
    LinearContactParameters c;
    c.kn = c.ks = 1e5;
    sys->add_contact_model(std::make_unique<LinearContact>(c));
    sys->gravity() = GravitySchedule::constant(0.0);
    const int N = 6;
    for (int k = 0; k < N; ++k) sys->add_sphere(Vec3(k * (2 * kR + kGap), 0, 0), kR, 900.0);
    ParallelBondParameters p = ld_bond();
    p.tensile_strength = 1e300;
    const int t = sys->add_bond_type(p);
    for (int k = 0; k + 1 < N; ++k) sys->add_bond(k, k + 1, t);
    sys->set_fixed(0, true);
    sys->set_fixed(N - 1, true);
    sys->set_body_velocity(N - 1, Vec3(1e-4, 0, 0), Vec3::Zero());
    sys->run(20000);
    if (reorder) {
      std::vector<int> order(N);
      for (int k = 0; k < N; ++k) order[k] = N - 1 - k;
      sys->reorder_bodies(order);
    }
    sys->run(20000);
    return sys;
  };
  const auto a = run(false), b = run(true);
  ASSERT_EQ(b->bonds().size(), 5u);
  const int N = 6;
  for (int k = 0; k < N; ++k) {
    const int kb = N - 1 - k;  // the same ball after the reversal
    EXPECT_NEAR((a->body_position()[k] - b->body_position()[kb]).norm(), 0.0, 1e-15) << k;
  }
  // the left end's reaction (body 0 in a, body N-1 in b) is the chain's tension
  EXPECT_GT(a->body_force()[0].x(), 0.0);
  EXPECT_NEAR(a->body_force()[0].x(), b->body_force()[N - 1].x(), 1e-9 * a->body_force()[0].x());
}

// A bond vibrated across its axis does not creep. B oscillates sideways, y = a sin(w t):
// the force must follow the distance, Fn = kn A (sqrt(L0^2 + y^2) - L0) with y where the
// bond's last update saw it (the step's start), at every step, and come back to ~zero
// with the distance after whole periods. An increment dv . n dt with one normal misstates each step's lengthening
// by |du_s|^2 / (2 L0): summed over 400 periods of 500 steps (a = 0.1 mm, 100 Hz, du_s up
// to 1.3e-6 m), a ratchet of 400 * 500 * (a w dt)^2 / 2 / (2 L0) = 39 um, 124 N against
// the cycle's 7.8 N (the law before session 33 ended at -124 N). With the distance's own
// change as the increment, the force tracks it to round-off (1e-9 of the cycle's largest).
TEST(ParallelBond, TransverseVibrationDoesNotCreep) {
  ParallelBondParameters p = ld_bond();
  p.kn = 1e12;
  p.tensile_strength = p.shear_strength = 1e300;
  Pair q = make_pair(p);
  const double a = 1e-4, w = 2 * kPi * 100.0, dt = 2e-5;
  q.sys->settings().dt = dt;
  const int per = 500, periods = 400;  // per * dt = 1 / 100 Hz
  const double A = kPi * 1e-6, L0 = 2 * kR + kGap;
  auto expected = [&](double y) { return p.kn * A * (std::sqrt(L0 * L0 + y * y) - L0); };
  double largest = 0.0, worst = 0.0;
  for (int k = 0; k < per * periods; ++k) {
    // the velocity over this step: the secant of the prescribed path, so the positions
    // follow y = a sin(w t) exactly at every step
    const double t0 = k * dt, t1 = t0 + dt;
    q.sys->set_body_velocity(q.b, Vec3(0, a * (std::sin(w * t1) - std::sin(w * t0)) / dt, 0), Vec3::Zero());
    q.sys->step();
    const double fn = q.sys->bonds()[0].fn, e = expected(a * std::sin(w * t0));
    largest = std::max(largest, std::abs(e));
    worst = std::max(worst, std::abs(fn - e));
  }
  EXPECT_NEAR(largest, p.kn * A * a * a / (2 * L0), 1e-3 * largest);  // the cycle loads it: 7.8 N
  EXPECT_LT(worst, 1e-9 * largest);
  const Vec3 d = q.sys->body_position()[q.b] - q.sys->body_position()[q.a];
  ASSERT_NEAR(d.norm(), L0, 1e-12);  // back where it started after whole periods
  // its last update saw y = a sin(-w dt): the force there, not a creep
  EXPECT_NEAR(q.sys->bonds()[0].fn, expected(a * std::sin(-w * dt)), 1e-9 * largest);
  EXPECT_LT(std::abs(q.sys->bonds()[0].fn), 1e-3 * largest);
}

// Stiffness-proportional damping: a free ball on a bond to a fixed one, set moving along
// the bond, rings down as the Kelvin-Voigt oscillator m x'' + beta k x' + k x = 0 with
// k = kn A: its logarithmic decrement is 2 pi zeta / sqrt(1 - zeta^2), zeta = beta w / 2,
// w = sqrt(k / m). The viscous force is not stored: after the ring-down the bond's force
// is its elastic k x alone.
TEST(ParallelBond, StiffnessDampingRingsDownAsKelvinVoigt) {
  ParallelBondParameters p = ld_bond();
  p.tensile_strength = p.shear_strength = 1e300;
  const double A = kPi * 1e-6, k = p.kn * A, m = 900.0 * 4.0 / 3.0 * kPi * kR * kR * kR;
  const double w = std::sqrt(k / m), zeta = 0.05;
  p.damping = 2 * zeta / w;
  Pair q = make_pair(p);
  q.sys->settings().local_damping = 0.0;
  q.sys->set_fixed(q.b, false);
  q.sys->set_body_velocity(q.b, Vec3(1e-3, 0, 0), Vec3::Zero());
  const double L0 = 2 * kR + kGap;
  std::vector<double> peaks;
  double prev2 = 0, prev1 = 0;
  const int steps = static_cast<int>(12 * 2 * kPi / w / kDt);  // 12 periods, ~106 steps each
  for (int s = 0; s < steps; ++s) {
    q.sys->step();
    const double x = (q.sys->body_position()[q.b] - q.sys->body_position()[q.a]).norm() - L0;
    if (s >= 2 && prev1 > prev2 && prev1 >= x) peaks.push_back(prev1);
    prev2 = prev1;
    prev1 = x;
  }
  ASSERT_GE(peaks.size(), 10u);
  const double decrement = std::log(peaks.front() / peaks[9]) / 9.0;
  EXPECT_NEAR(decrement, 2 * kPi * zeta / std::sqrt(1 - zeta * zeta), 0.02 * decrement);
  // (the last step's force is of the length before its move: prev2)
  EXPECT_NEAR(q.sys->bonds()[0].fn, k * prev2, 1e-6 * k * peaks.front());
  // a checkpoint keeps the damping with the bond type
  const std::string path = ::testing::TempDir() + "bg_bond_damping_" + std::to_string(getpid()) + ".h5";
  Checkpoint::save(*q.sys, path);
  SystemSettings st;
  System back(st);
  back.add_contact_model(std::make_unique<LinearContact>(LinearContactParameters{}));
  Checkpoint::load(back, path);
  std::remove(path.c_str());
  ASSERT_EQ(back.bond_types().size(), 1u);
  EXPECT_EQ(back.bond_types()[0].damping, p.damping);
  // undamped (beta = 0) the same ring keeps its amplitude
  ParallelBondParameters u = p;
  u.damping = 0.0;
  Pair r = make_pair(u);
  r.sys->settings().local_damping = 0.0;
  r.sys->set_fixed(r.b, false);
  r.sys->set_body_velocity(r.b, Vec3(1e-3, 0, 0), Vec3::Zero());
  double most = 0.0;
  for (int s = 0; s < steps; ++s) {
    r.sys->step();
    if (s > steps - 200)
      most = std::max(most, (r.sys->body_position()[r.b] - r.sys->body_position()[r.a]).norm() - L0);
  }
  EXPECT_NEAR(most, 1e-3 / w, 0.01 * 1e-3 / w);
}

// A bond loaded by the closed form of a motion (load_bond_by_motion: a bonded grid put
// into another model's deformed shape) against the incremental law summed along that
// motion: both balls kinematically driven at constant velocities and spins, each turning
// by ~0.012 rad and the pair by 5e-3 rad against each other, stretched by 0.1 % and
// sheared. The closed form is taken at the positions and orientations the last update
// saw; the increments of shear and rotation run one step ahead of the moves (1/N), the
// moments agree to second order in the rotations (1e-3 of their scale), and the shear
// differs by the balls' arms: the closed form carries the material point (a R n0), the
// increments the arm along the current normal (a w x n dt), apart by a |phi|^2 / 2 per ball.
TEST(ParallelBond, LoadsOfAMotionAreTheIncrementsSummedAlongIt) {
  ParallelBondParameters p = ld_bond();
  p.ks = 4e9;
  p.tensile_strength = p.shear_strength = 1e300;
  Pair q = make_pair(p);
  const int n = 4000;
  const double T = n * kDt;
  const Vec3 wa = Vec3(0.008, -0.004, 0.006) / T, wb = wa + Vec3(0.004, 0.0, -0.003) / T;
  const Vec3 vb = Vec3(2e-6, 3e-6, -1e-6) / T;
  q.sys->set_body_velocity(q.a, Vec3::Zero(), wa);
  q.sys->set_body_velocity(q.b, vb, wb);
  const Vec3 x0a = q.sys->body_position()[q.a], x0b = q.sys->body_position()[q.b];
  const Quat qa0 = q.sys->body_orientation()[q.a], qb0 = q.sys->body_orientation()[q.b];
  q.sys->run(n - 1);
  const Vec3 xa = q.sys->body_position()[q.a], xb = q.sys->body_position()[q.b];
  const Mat3 Ra = (q.sys->body_orientation()[q.a] * qa0.conjugate()).toRotationMatrix();
  const Mat3 Rb = (q.sys->body_orientation()[q.b] * qb0.conjugate()).toRotationMatrix();
  q.sys->step();  // its bond update sees xa, xb, Ra, Rb
  const BondState& inc = q.sys->bonds()[0];
  BondState closed = inc;
  load_bond_by_motion(p, closed, x0a, x0b, kR, kR, xa, xb, Ra, Rb);
  const double A = kPi * 1e-6, I = 0.25 * kPi * 1e-12, J = 0.5 * kPi * 1e-12;
  // shear: the spins' arms, a |wa + wb| T, and the translation's 3 um
  const double fn_scale = p.kn * A * 2e-6, fs_scale = p.ks * A * kR * ((wa + wb) * T).norm(),
               mb_scale = p.kn * I * 5e-3, mt_scale = p.ks * J * 4e-3;
  const double fs_arms = p.ks * A * kR * 0.5 * ((wa * T).squaredNorm() + (wb * T).squaredNorm());
  EXPECT_NEAR(closed.fn, inc.fn, 1e-9 * fn_scale);  // both the change of the centres' distance
  EXPECT_NEAR(closed.length, inc.length, 1e-15);
  EXPECT_LT((closed.fs - inc.fs).norm(), 1.5 * fs_arms + 1e-3 * fs_scale)
      << closed.fs.transpose() << " / " << inc.fs.transpose();
  EXPECT_LT((closed.mb - inc.mb).norm(), 1e-3 * mb_scale) << closed.mb.transpose() << " / " << inc.mb.transpose();
  EXPECT_NEAR(closed.mt, inc.mt, 1e-3 * mt_scale);
  // the loads are those of the motion's size: not zero, not another motion's
  EXPECT_GT(closed.fs.norm(), 0.25 * fs_scale);
  EXPECT_GT(closed.mb.norm(), 0.5 * mb_scale);
  EXPECT_GT(std::abs(closed.mt), 0.5 * mt_scale);
}

// The stored shear force and bending moment follow the bond's normal as it turns (a pair
// spinning rigidly: no relative motion, no increments), each keeping its magnitude: the
// shear force in the plane of the turn ends along the turned tangent, the moment along
// the axis of the turn stays there. Exact for a projection and rescaling (the rescaling
// undoes the projection's cos of each step's angle), so to round-off: a few ulp a step,
// at most linearly accumulated, 1e-11 relative over 20 000 steps of 1e-4 rad (2 rad in
// all). Steps of 0.0099 rad put the rescaling's root near the top of its series' range
// (delta = tan^2 = 9.8e-5: a wrong delta^2 term would be off by 2e-7 over 200 steps), one
// step of 0.3 rad beyond it (the exact root). Also with one of them zero (the moment of
// an unbent bond: update_bond then turns each on its own).
TEST(ParallelBond, StoredShearAndBendingTurnWithTheNormalKeepingTheirMagnitudes) {
  ParallelBondParameters p;
  p.radius = kR;
  p.kn = 1e12;
  p.ks = 1e11;
  const Vec3 k = Vec3(1, 2, -0.5).normalized();  // the axis of the turn
  const Vec3 n0 = k.unitOrthogonal();
  const Vec3 t0 = k.cross(n0);
  for (const double mb : {2.5e-3, 0.0}) {
    for (const auto& [steps, total] : {std::pair{20000, 2.0}, std::pair{200, 1.98}, std::pair{1, 0.3}}) {
      BondState b;
      b.radius = kR;
      b.length = 2 * kR;
      b.fn = 0.7;
      b.fs = 1.3 * t0;
      b.mb = mb * k;
      for (int s = 1; s <= steps; ++s) {
        const Vec3 n = Eigen::AngleAxisd(total * s / steps, k) * n0;
        update_bond(p, b, n, 2 * kR, Vec3::Zero(), Vec3::Zero(), kDt);
      }
      const Vec3 n = Eigen::AngleAxisd(total, k) * n0;
      const Vec3 t = k.cross(n);
      EXPECT_NEAR((b.fs - 1.3 * t).norm(), 0.0, 1e-11 * 1.3) << "mb " << mb << ", steps " << steps;
      EXPECT_NEAR((b.mb - mb * k).norm(), 0.0, 1e-11 * 2.5e-3) << "mb " << mb << ", steps " << steps;
      EXPECT_NEAR(b.fn, 0.7, 1e-15);
    }
  }
}
