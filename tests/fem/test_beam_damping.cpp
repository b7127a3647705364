// Stiffness-proportional (Rayleigh) damping of the explicit FE grid: the deformation
// rate it acts on, the damping ratio it gives a mode (zeta = beta omega / 2, Clough &
// Penzien), that it leaves rigid-body motion alone, and its stable step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>

#include "fem/beam_model.hpp"
#include "fem/beam_section.hpp"
#include "fem/corotational_beam.hpp"
#include "fem/elastic_brittle.hpp"
#include "fem/explicit_dynamics.hpp"
#include "fixtures.hpp"

using namespace bg::fem;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

// d' = B q' (B tested against differences of the exact kinematics elsewhere) and, on its
// own, the central difference of d along the motion q' (O(h^2) ~ 1e-10 relative); a
// rigid motion (a velocity plus a spin about any point) gives d' = 0 to round-off.
TEST(CorotationalBeam, DeformationRateIsBTimesTheVelocities) {
  const double L = 0.04;
  const CorotationalBeam beam(Vec3(0.01, 0, 0), Vec3(0.01 + L, 0.002, 0), Vec3::UnitY());
  std::mt19937_64 g(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    BeamElementState s{Vec3(0.01, 0, 0) + 0.2 * L * Vec3(u(g), u(g), u(g)),
                       Vec3(0.01 + L, 0.002, 0) + 0.2 * L * Vec3(u(g), u(g), u(g)),
                       rotation_exp(0.8 * Vec3(u(g), u(g), u(g))), Mat3::Identity()};
    s.R2 = rotation_exp(0.4 * Vec3(u(g), u(g), u(g))) * s.R1;
    Vec12 qd;
    for (int i = 0; i < 12; ++i) qd[i] = (i % 6) < 3 ? 0.1 * u(g) : 3.0 * u(g);
    const Vec7 rate = beam.deformation_rate(beam.kinematics(s), qd);
    const Vec7 ref = beam.b_matrix(s) * qd;
    EXPECT_LT((rate - ref).norm(), 1e-12 * ref.norm()) << trial;
    const double h = 1e-6;
    const Vec7 fd = (beam.local_deformation(CorotationalBeam::perturbed(s, h * qd)) -
                     beam.local_deformation(CorotationalBeam::perturbed(s, -h * qd))) /
                    (2 * h);
    EXPECT_LT((rate - fd).norm(), 1e-6 * ref.norm()) << trial;
    // rigid: v_i = v0 + omega x (x_i - c), w_i = omega
    const Vec3 v0(u(g), u(g), u(g)), om(5 * u(g), 5 * u(g), 5 * u(g)), c(u(g), u(g), u(g));
    Vec12 rigid;
    rigid << v0 + om.cross(s.x1 - c), om, v0 + om.cross(s.x2 - c), om;
    const Vec7 zero = beam.deformation_rate(beam.kinematics(s), rigid);
    EXPECT_LT(zero.norm(), 1e-12 * (v0.norm() / L + om.norm())) << trial;
  }
}

// A cantilever released from a static tip deflection (mostly its first mode) decays at
// the damping ratio zeta_1 = beta omega_1 / 2 (omega_1 Euler-Bernoulli's, the 10-element
// mesh within ~1 % of it; the higher modes, with zeta ~6 times larger, are gone after the
// first cycle). zeta from the logarithmic decrement of the tip's maxima over cycles 2-6:
// tolerance 3 % of zeta (the mesh's 1 % plus the maxima sampled at dt ~ T/2000).
// Undamped (beta = 0) the same measure gives |zeta| < 1.5e-3 (measured 7.6e-4: what is
// left of the higher modes; at zeta = 0.005 they still add ~4 %, so the checks are at
// 0.02 and 0.01).
TEST(ExplicitDynamics, StiffnessDampingDecaysTheFirstModeAtBetaOmegaOverTwo) {
  const double L = 0.1;
  const SectionProperties sec = rectangle_section(4e-3, 2e-3);
  ElasticBrittleParameters mp;
  auto mat = std::make_shared<ElasticBrittle>(mp);
  const double EI = mat->stiffness(sec).EIy;
  const double omega = 1.8751 * 1.8751 * std::sqrt(EI / (mp.density * sec.area * std::pow(L, 4)));
  auto measured_zeta = [&](double zeta_target) {
    BeamModel m(straight_rib(10, L, sec), mat);
    m.set_prescribed(clamp(0));
    m.set_loads({{10, 2, 1e-3}});
    EXPECT_TRUE(m.solve_to(1.0, 1.0).back().converged);
    ExplicitBeamDynamics dyn(m);
    dyn.set_stiffness_damping(2.0 * zeta_target / omega);
    for (int c = 0; c < 6; ++c) dyn.prescribe_velocity(0, c, 0.0);
    const double dt = 0.9 * dyn.stable_time_step();
    std::vector<double> maxima;
    double z0 = m.displacement(10).z(), z1 = z0;
    const long steps = static_cast<long>(6.5 * 2 * kPi / omega / dt);
    for (long k = 0; k < steps; ++k) {
      dyn.step(dt);
      const double z2 = m.displacement(10).z();
      if (z1 > z0 && z1 >= z2 && z1 > 0) maxima.push_back(z1);
      z0 = z1;
      z1 = z2;
    }
    EXPECT_GE(maxima.size(), 6u);
    if (maxima.size() < 6) return -1.0;
    const double delta = std::log(maxima[0] / maxima[5]) / 5.0;  // the first maximum is after one cycle
    const double zeta = delta / std::sqrt(4 * kPi * kPi + delta * delta);
    std::printf("[ info ] zeta %.4f: measured %.5f (%zu maxima, dt %.3g s = %.3g of the undamped bound)\n",
                zeta_target, zeta, maxima.size(), dt, dt / m.element_stable_time_step());
    return zeta;
  };
  EXPECT_NEAR(measured_zeta(0.02), 0.02, 0.03 * 0.02);
  EXPECT_NEAR(measured_zeta(0.01), 0.01, 0.03 * 0.01);
  EXPECT_LT(std::abs(measured_zeta(0.0)), 1.5e-3);
}

// A free rib spinning in its plane and translating, with beta giving zeta = 1 at the
// mesh's highest frequency: the damping acts on deformation only, so the kinetic energy
// stays (the centrifugal stretch of a 0.08 m rib at 20 rad/s is ~1e-9 of it; a damping
// of the motion itself would take a share beta omega_max ~ 1 per step).
TEST(ExplicitDynamics, StiffnessDampingLeavesRigidMotion) {
  const SectionProperties sec = rectangle_section(4e-3, 2e-3);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  BeamModel m(straight_rib(8, 0.08, sec), mat);
  ExplicitBeamDynamics dyn(m);
  const double dt0 = m.element_stable_time_step();
  dyn.set_stiffness_damping(dt0);  // zeta = beta / dt0 = 1
  const Vec3 om(0, 0, 20.0), v0(0.3, -0.1, 0.05), c = 0.5 * (m.position(0) + m.position(8));
  for (int n = 0; n <= 8; ++n) dyn.set_velocity(n, v0 + om.cross(m.position(n) - c), om);
  const double e0 = dyn.kinetic_energy();
  const double dt = 0.9 * dyn.stable_time_step();
  for (int k = 0; k < static_cast<int>(0.3 / 20.0 / dt); ++k) dyn.step(dt);  // 0.3 rad
  EXPECT_NEAR(dyn.kinetic_energy(), e0, 1e-5 * e0);
  // and the rib turned as a body: its end-to-end direction by 0.3 rad
  const Vec3 axis = (m.position(8) - m.position(0)).normalized();
  EXPECT_NEAR(std::atan2(axis.y(), axis.x()), 0.3, 2e-3);
}

// The damped stable step: at zeta_max = beta omega_max / 2 = 1 it is (sqrt 2 - 1) of the
// undamped element bound; free vibration at 0.9 of it stays bounded and loses energy,
// and stepping well above the damped bound (2.5 times the undamped one) blows up.
TEST(ExplicitDynamics, StiffnessDampedStableStep) {
  const SectionProperties sec = rectangle_section(4e-3, 2e-3);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  auto run = [&](double factor_of_damped) {
    BeamModel m(straight_rib(8, 0.08, sec), mat);
    ExplicitBeamDynamics dyn(m);
    const double dt0 = m.element_stable_time_step();
    dyn.set_stiffness_damping(dt0);
    EXPECT_NEAR(dyn.stable_time_step(), (std::sqrt(2.0) - 1.0) * dt0, 1e-12 * dt0);
    return stir_and_step(dyn, 8, factor_of_damped * dyn.stable_time_step());
  };
  const StirredEnergy stable = run(0.9);
  EXPECT_LT(stable.peak, 2.0);
  EXPECT_LT(stable.final, 0.5);
  EXPECT_GT(run(2.5 / (std::sqrt(2.0) - 1.0)).peak, 1e3);
  BeamModel m(straight_rib(2, 0.08, sec), mat);
  ExplicitBeamDynamics dyn(m);
  EXPECT_THROW(dyn.set_stiffness_damping(-1e-6), std::invalid_argument);
}

// The damping forces of a rib - junction connector - rib chain (penalty connector) at
// rest, from BeamModel::explicit_internal_forces with and without it. For random nodal
// velocities (the tied nodes together but for a relative spin about the normal, so the
// in-plane rotation spring's share is ~5 % of the total) they dissipate:
// q'. f_d = beta (B q')^T K_l (B q') + the connector's springs on the relative motion > 0
// (K_l positive definite at rest), equal to that sum built from every element's B and
// K_l and the connector's springs alone. For a rigid velocity field (a velocity plus a
// spin, the same at the tied nodes) they vanish.
TEST(BeamModel, StiffnessDampingForcesDissipateAndSpareRigidMotion) {
  const double L = 0.03, beta = 1e-5;
  const SectionProperties sec = rectangle_section(3e-3, 1.5e-3);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  const BeamStiffness k = mat->stiffness(sec);
  GridDescription g = connector_chain(L, sec);
  const double k_rot = k.EIz / (2 * L), k_pen = 1e4 * k.EA;
  g.connectors.push_back({3, 4, Vec3::UnitZ(), k_rot, k_pen, 0.0, {}});
  BeamModel m(g, mat);
  const int nn = static_cast<int>(m.n_nodes());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto damping_forces = [&](const std::vector<Vec3>& v, const std::vector<Vec3>& w, std::vector<Vec3>& fd,
                            std::vector<Vec3>& md) {
    std::vector<Vec3> f0, m0, f1, m1;
    m.explicit_internal_forces(f0, m0, 1, nullptr);
    BeamModel::RateDamping d{beta, &v, &w};
    m.explicit_internal_forces(f1, m1, 1, nullptr, &d);
    fd.resize(nn);
    md.resize(nn);
    for (int n = 0; n < nn; ++n) {
      fd[n] = f1[n] - f0[n];
      md[n] = m1[n] - m0[n];
    }
  };
  for (int trial = 0; trial < 5; ++trial) {
    std::vector<Vec3> v(nn), w(nn), fd, md;
    for (int n = 0; n < nn; ++n) {
      v[n] = 1e-4 * Vec3(u(rng), u(rng), u(rng));
      w[n] = 0.1 * Vec3(u(rng), u(rng), u(rng));
    }
    // the tied nodes as the rigid connectors move them (together but for a relative spin
    // about the normal): the penalties' share (1e4 EA) would otherwise swamp the rest
    v[4] = v[3];
    w[4] = w[3] + Vec3(0, 0, u(rng));
    damping_forces(v, w, fd, md);
    double power = 0.0;
    for (int n = 0; n < nn; ++n) power += fd[n].dot(v[n]) + md[n].dot(w[n]);
    // the same from the pieces: every element's beta (B q')^T K_l (B q'), the connector's springs
    double expect = 0.0;
    for (std::size_t e = 0; e < m.n_elements(); ++e) {
      const auto& el = g.elements[e];
      const CorotationalBeam beam(g.nodes[el.n1].x, g.nodes[el.n2].x, el.across);
      const BeamElementState s{g.nodes[el.n1].x, g.nodes[el.n2].x, Mat3::Identity(), Mat3::Identity()};
      Vec12 qd;
      qd << v[el.n1], w[el.n1], v[el.n2], w[el.n2];
      const Vec7 r = beam.b_matrix(s) * qd;
      expect += beta * r.dot(local_stiffness(k, beam.initial_length()) * r);
    }
    const Vec3 dv = v[3] - v[4], dw = w[3] - w[4];
    expect += beta * (k_pen * dv.squaredNorm() + k_pen * (dw.squaredNorm() - dw.z() * dw.z()) + k_rot * dw.z() * dw.z());
    const double spring = beta * k_rot * dw.z() * dw.z();
    if (trial == 0) std::printf("[ info ] dissipation %.6g W, of it the connector's spring %.3g W\n", power, spring);
    EXPECT_GT(power, 0.0) << trial;
    EXPECT_NEAR(power, expect, 1e-7 * expect) << trial;  // agree to ~1e-8; the spring alone is ~5 %
    // rigid: v = v0 + om x (x - c), w = om everywhere
    const Vec3 v0(u(rng), u(rng), u(rng)), om(u(rng), u(rng), u(rng));
    for (int n = 0; n < nn; ++n) {
      v[n] = v0 + om.cross(m.position(n));
      w[n] = om;
    }
    damping_forces(v, w, fd, md);
    double largest = 0.0;
    for (int n = 0; n < nn; ++n) largest = std::max({largest, fd[n].norm(), md[n].norm() / L});
    EXPECT_LT(largest, 1e-9 * beta * k.EA * (v0.norm() + om.norm() * L) / L) << trial;
  }
}
