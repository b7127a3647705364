// Tests of the FE geogrid: sections, the co-rotational element, the deal.II beam model
// and its Newton solver, each against a closed form it does not compute itself.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <random>

#include "fem/beam_model.hpp"
#include "fem/beam_section.hpp"
#include "fem/corotational_beam.hpp"
#include "fem/elastic_brittle.hpp"
#include "fixtures.hpp"

using namespace bg::fem;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

// ---- sections ----------------------------------------------------------------------
// Timoshenko & Goodier's table of beta = J / (a c^3): a/c = 1: 0.141, 2: 0.229,
// 4: 0.281, 10: 0.312, infinity: 1/3 (printed to 3 digits: tolerance 2e-3 absolute).
TEST(BeamSection, RectangleTorsionMatchesTheTable) {
  const double c = 1e-3;
  for (const auto& [ratio, beta] : std::vector<std::pair<double, double>>{
           {1, 0.141}, {2, 0.229}, {4, 0.281}, {10, 0.312}, {1000, 1.0 / 3}}) {
    const SectionProperties s = rectangle_section(ratio * c, c);  // wide, flat
    EXPECT_NEAR(s.torsion / (ratio * c * c * c * c), beta, 2e-3) << ratio;
    const SectionProperties t = rectangle_section(c, ratio * c);  // tall: same J
    EXPECT_NEAR(t.torsion, s.torsion, 1e-12 * s.torsion);
    EXPECT_NEAR(s.iy, ratio * c * c * c * c / 12, 1e-15);
    EXPECT_NEAR(s.iz, c * std::pow(ratio * c, 3) / 12, 1e-15);
  }
}

// The polygon path on a rectangle reproduces the closed forms: A, I exactly (Green's
// theorem), J from the finite-difference Prandtl solve within 0.2 % of the series
// (grid-aligned edges: second order, extrapolated). On a circle (256-gon) J = pi r^4/2
// within 1 % (the staircase boundary converges at first order; the 256-gon itself is
// 1e-4 short in area), and I = pi r^4 / 4.
TEST(BeamSection, PolygonMatchesRectangleAndCircle) {
  const double b = 2.2e-3, h = 1.1e-3;
  const SectionProperties r = rectangle_section(b, h);
  const SectionProperties p = polygon_section(rectangle_outline(b, h));
  EXPECT_NEAR(p.area, r.area, 1e-15);
  EXPECT_NEAR(p.iy, r.iy, 1e-12 * r.iy);
  EXPECT_NEAR(p.iz, r.iz, 1e-12 * r.iz);
  EXPECT_NEAR(p.torsion, r.torsion, 2e-3 * r.torsion);
  // shifted polygon: moments are about the centroid
  auto shifted = rectangle_outline(b, h);
  for (auto& v : shifted) v += Eigen::Vector2d(5e-3, -3e-3);
  const SectionProperties q = polygon_section(shifted);
  EXPECT_NEAR(q.iy, r.iy, 1e-9 * r.iy);
  EXPECT_NEAR(q.iz, r.iz, 1e-9 * r.iz);

  const double rad = 1e-3;
  std::vector<Eigen::Vector2d> circle;
  for (int k = 0; k < 256; ++k)
    circle.emplace_back(rad * std::cos(2 * kPi * k / 256), rad * std::sin(2 * kPi * k / 256));
  const SectionProperties c = polygon_section(circle);
  EXPECT_NEAR(c.iy, kPi * std::pow(rad, 4) / 4, 1e-3 * kPi * std::pow(rad, 4) / 4);
  EXPECT_NEAR(c.torsion, kPi * std::pow(rad, 4) / 2, 1e-2 * kPi * std::pow(rad, 4) / 2);
}

// TG1-like vertical rib with concave sides: the area is b h - 2 (2/3) s h (two
// parabolic bows of depth s over the height h), and bowing the sides in lowers the
// in-plane second moment and the torsion constant below the plain rectangle's.
TEST(BeamSection, ConcaveRibIsBelowItsRectangle) {
  const double b = 1.2e-3, h = 3.0e-3, s = 0.25e-3;
  const SectionProperties c = polygon_section(concave_rib_outline(b, h, s, 64));
  EXPECT_NEAR(c.area, b * h - 2 * (2.0 / 3.0) * s * h, 1e-3 * b * h);
  const SectionProperties r = rectangle_section(b, h);
  EXPECT_LT(c.iz, r.iz);
  EXPECT_LT(c.torsion, r.torsion);
  EXPECT_GT(c.torsion, rectangle_section(b - 2 * s, h).torsion);
  EXPECT_GT(c.iy, c.iz);  // a vertical rectangle: stiffer out of plane
}

TEST(BeamSection, RejectsBadInput) {
  EXPECT_THROW(rectangle_section(-1e-3, 1e-3), std::invalid_argument);
  EXPECT_THROW(rectangle_section(1e-3, 0.0), std::invalid_argument);
  EXPECT_THROW(polygon_section({{0, 0}, {1, 0}}), std::invalid_argument);
  EXPECT_THROW(concave_rib_outline(1e-3, 1e-3, 0.6e-3), std::invalid_argument);
}

// ---- the co-rotational element -------------------------------------------------------
namespace {
BeamElementState rest(const CorotationalBeam& b, const Vec3& X1, const Vec3& X2) {
  (void)b;
  return {X1, X2, Mat3::Identity(), Mat3::Identity()};
}
}  // namespace

// A rigid-body motion (large rotation + translation) leaves the local deformations at
// zero (to round-off) and the element force free; a pure stretch gives u = l - L0.
TEST(CorotationalBeam, RigidMotionIsStrainFree) {
  const Vec3 X1(0.1, 0.2, 0.0), X2(0.13, 0.24, 0.01);
  const CorotationalBeam beam(X1, X2, Vec3::UnitZ().cross(X2 - X1));
  const Mat3 Q = rotation_exp(Vec3(0.7, -1.9, 0.4));
  const Vec3 t(0.5, -0.2, 0.3);
  BeamElementState s{Q * X1 + t, Q * X2 + t, Q, Q};
  const Vec7 d = beam.local_deformation(s);
  EXPECT_LT(d.norm(), 1e-12);
  Vec7 f = Vec7::Constant(3.0);  // any local forces: B^T f_l must balance globally
  const Vec12 g = beam.internal_force(s, f);
  const Vec3 fsum = g.segment<3>(0) + g.segment<3>(6);
  const Vec3 msum = g.segment<3>(3) + g.segment<3>(9) + s.x1.cross(g.segment<3>(0)) +
                    s.x2.cross(g.segment<3>(6));
  EXPECT_LT(fsum.norm(), 1e-8);  // equilibrium of the element forces
  EXPECT_LT(msum.norm(), 1e-8);
  s.x2 = s.x1 + 1.1 * (s.x2 - s.x1);
  EXPECT_NEAR(beam.local_deformation(s)[0], 0.1 * beam.initial_length(), 1e-14);
}

// rotation_exp (Rodrigues, with its series below 1e-4 rad) against Eigen's angle-axis
// rotation, from 1e-12 rad to beyond pi.
TEST(CorotationalBeam, RotationExpIsTheAngleAxisRotation) {
  const Vec3 axis = Vec3(0.3, -0.8, 0.5).normalized();
  for (double a : {0.0, 1e-12, 1e-6, 9e-5, 1.1e-4, 0.01, 0.5, 2.0, 3.1, 4.0}) {
    const Mat3 ref = a == 0.0 ? Mat3::Identity() : Mat3(Eigen::AngleAxisd(a, axis).toRotationMatrix());
    EXPECT_LT((rotation_exp(a * axis) - ref).norm(), 1e-15) << a;
  }
}

// rotation_log is the inverse of rotation_exp on both of its branches (the series below
// 0.1 rad and the quaternion above), to 1e-15 relative.
TEST(CorotationalBeam, RotationLogInvertsRotationExp) {
  const Vec3 axis = Vec3(-0.2, 0.9, 0.4).normalized();
  for (double a : {1e-12, 1e-7, 1e-3, 0.05, 0.0999, 0.1001, 0.3, 1.5, 3.0}) {
    const Vec3 t = a * axis;
    EXPECT_LT((rotation_log(rotation_exp(t)) - t).norm(), 1e-15 * std::max(1.0, a)) << a;
  }
}

// The explicit loop's internal force (CorotationalBeam::internal_force from the
// kinematics, B^T f without forming B) equals b_matrix(s)^T f, the form the
// finite-difference test checks, on deformed states with large nodal rotations.
// The inverse log-map Jacobian's coefficient c = 1/t^2 - (1 + cos t) / (2 t sin t) against
// the closed form in extended precision (64-bit mantissa: at t = 1e-3 its cancellation
// leaves ~12 digits, at t >= 1e-2 ~15), on both sides of the series' 0.5 rad bound (above
// it the closed form in double, ~2 digits lost), and its t -> 0 limit 1/12 + t^2/720.
TEST(CorotationalBeam, LogMapCoefficientMatchesTheClosedForm) {
  for (const double t : {1e-3, 3e-3, 1e-2, 0.05, 0.1, 0.3, 0.4999, 0.5001, 1.0, 2.0, 3.0}) {
    const long double a = t;
    const long double ref = 1.0L / (a * a) - (1.0L + std::cos(a)) / (2.0L * a * std::sin(a));
    const double tol = t < 1e-2 ? 1e-11 : t < 0.5 ? 1e-14 : 1e-13;
    EXPECT_NEAR(log_map_coefficient(t * t), static_cast<double>(ref), tol * static_cast<double>(ref)) << t;
  }
  for (const double t : {0.0, 1e-8, 1e-5})
    EXPECT_NEAR(log_map_coefficient(t * t), 1.0 / 12 + t * t / 720, 1e-17) << t;
}

TEST(CorotationalBeam, ExplicitInternalForceIsBTransposeF) {
  const Vec3 X1(0.1, 0.2, 0.0), X2(0.13, 0.24, 0.01);
  const CorotationalBeam beam(X1, X2, Vec3::UnitZ().cross(X2 - X1));
  for (int k = 0; k < 20; ++k) {
    const double a = 0.05 * k;
    const Mat3 Q = rotation_exp(Vec3(0.7, -1.9, 0.4) * (0.1 * k));
    BeamElementState s{Q * X1, Q * X2 + Vec3(1e-3 * a, -2e-3 * a, 5e-4),
                       rotation_exp(Vec3(0.3 * a, -0.2 * a, 0.5 * a)) * Q,
                       rotation_exp(Vec3(-0.4 * a, 0.1, 0.25 * a)) * Q};
    Vec7 f;
    f << 12.0, -0.3, 0.7, 0.2, 0.5, -0.4, 0.9;
    const Vec12 ref = beam.b_matrix(s).transpose() * f;
    const Vec12 fast = beam.internal_force(beam.kinematics(s), f);
    EXPECT_LT((fast - ref).norm(), 1e-10 * ref.norm()) << k;
  }
}

// Near the reference state the tangent is the linear 12 x 12 Timoshenko stiffness of a
// straight beam (Przemieniecki): for a cantilever along x, the tip load P along y gives
// v = P L^3 / (3 EI_z) + P L / (kappa G A) and the tip rotation P L^2 / (2 EI_z).
// The element's tangent, with node 1 clamped, must reproduce that flexibility.
TEST(CorotationalBeam, TangentAtRestIsTheTimoshenkoStiffness) {
  const double L = 0.05;
  const CorotationalBeam beam(Vec3::Zero(), Vec3(L, 0, 0), Vec3::UnitY());
  BeamStiffness k;
  k.EA = 1e4;
  k.GJ = 0.02;
  k.EIy = 0.03;
  k.EIz = 0.05;
  k.kGAy = 2e3;
  k.kGAz = 1.5e3;
  const Mat7 Kl = local_stiffness(k, L);
  const Mat12 K = beam.tangent(rest(beam, Vec3::Zero(), Vec3(L, 0, 0)), Vec7::Zero(), Kl);
  const Eigen::Matrix<double, 6, 6> K22 = K.block<6, 6>(6, 6);
  const Eigen::Matrix<double, 6, 6> C = K22.inverse();
  EXPECT_NEAR(C(1, 1), L * L * L / (3 * k.EIz) + L / k.kGAy, 1e-6 * C(1, 1));  // v / P_y
  EXPECT_NEAR(C(5, 1), L * L / (2 * k.EIz), 1e-6 * C(5, 1));                     // theta_z / P_y
  EXPECT_NEAR(C(2, 2), L * L * L / (3 * k.EIy) + L / k.kGAz, 1e-6 * C(2, 2));  // w / P_z
  EXPECT_NEAR(C(0, 0), L / k.EA, 1e-6 * C(0, 0));
  EXPECT_NEAR(C(3, 3), L / k.GJ, 1e-6 * C(3, 3));
}

// The tangent is the derivative of the internal force in a strongly deformed state:
// f(q + e dq) - f(q - e dq) = 2 e K dq to O(e^2) (relative 1e-4 here).
TEST(CorotationalBeam, TangentIsConsistentInADeformedState) {
  const double L = 0.04;
  const CorotationalBeam beam(Vec3::Zero(), Vec3(L, 0, 0), Vec3::UnitY());
  BeamStiffness k{1e4, 0.02, 0.03, 0.05, 2e3, 1.5e3};
  const Mat7 Kl = local_stiffness(k, L);
  BeamElementState s{Vec3(0.001, -0.002, 0.0005), Vec3(0.9 * L, 0.3 * L, -0.2 * L),
                     rotation_exp(Vec3(0.2, 0.3, -0.4)), rotation_exp(Vec3(-0.3, 0.5, 0.6))};
  auto force = [&](const BeamElementState& st) {
    return beam.internal_force(st, Kl * beam.local_deformation(st));
  };
  const Vec7 fl = Kl * beam.local_deformation(s);
  const Mat12 K = beam.tangent(s, fl, Kl);
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    Vec12 dq;
    for (int m = 0; m < 12; ++m) dq[m] = ((m % 6) >= 3 ? 1.0 : L) * u(g);
    const double e = 1e-4;
    const Vec12 df = force(CorotationalBeam::perturbed(s, e * dq)) -
                     force(CorotationalBeam::perturbed(s, -e * dq));
    const Vec12 expect = 2 * e * K * dq;
    EXPECT_LT((df - expect).norm(), 1e-4 * expect.norm()) << trial;
  }
}

// ---- the beam model on a deal.II mesh --------------------------------------------------

// Small tip load on a 10-element cantilever: Timoshenko's deflection (the element is
// exact for end loads), v = P L^3/(3 EI) + P L/(kappa G A), to 1e-4 (geometric
// nonlinearity at v/L ~ 1e-4 is below that).
TEST(BeamModel, CantileverTipLoadMatchesTimoshenko) {
  const double L = 0.1;
  const SectionProperties sec = rectangle_section(4e-3, 2e-3);
  ElasticBrittleParameters mp;
  mp.youngs_modulus = 3e9;
  mp.poisson_ratio = 0.4;
  auto mat = std::make_shared<ElasticBrittle>(mp);
  BeamModel model(straight_rib(10, L, sec), mat);
  EXPECT_EQ(model.n_dofs(), 66u);
  model.set_prescribed(clamp(0));
  const BeamStiffness k = mat->stiffness(sec);
  for (int comp : {1, 2}) {  // in plane (about z) and out of plane (about y)
    const double EI = comp == 1 ? k.EIz : k.EIy;
    const double kGA = comp == 1 ? k.kGAy : k.kGAz;
    const double P = 1e-4 * 3 * EI / (L * L);  // v ~ 1e-4 L
    BeamModel m(straight_rib(10, L, sec), mat);
    m.set_prescribed(clamp(0));
    m.set_loads({{10, comp, P}});
    const auto rep = m.solve_to(1.0, 1.0);
    ASSERT_TRUE(rep.back().converged);
    const double expect = P * L * L * L / (3 * EI) + P * L / kGA;
    EXPECT_NEAR(m.displacement(10)[comp], expect, 1e-4 * expect) << comp;
    EXPECT_NEAR(m.reaction(0, comp), -P, 1e-6 * P);
  }
}

// Large rotation: an end moment M about z bends a cantilever into a circular arc of
// curvature M / EI (Euler's elastica; the classic roll-up test of Simo 1986). At
// M L / EI = pi the tip is at (0, 2 L / pi) from the root, the tip rotation is pi.
// 20 elements: the chord polygon of the arc, error ~ (pi/20)^2 / 24 ~ 1e-3 of L.
TEST(BeamModel, EndMomentRollsTheCantileverIntoAHalfCircle) {
  const double L = 0.1;
  const SectionProperties sec = rectangle_section(4e-3, 2e-3);
  ElasticBrittleParameters mp;
  auto mat = std::make_shared<ElasticBrittle>(mp);
  BeamModel m(straight_rib(20, L, sec), mat);
  m.set_prescribed(clamp(0));
  const double EI = mat->stiffness(sec).EIz;
  m.set_loads({{20, 5, kPi * EI / L}});
  const auto rep = m.solve_to(1.0, 0.1);
  ASSERT_TRUE(rep.back().converged);
  const Vec3 tip = m.position(20);
  EXPECT_NEAR(tip.x(), 0.0, 2e-3 * L);
  EXPECT_NEAR(tip.y(), 2 * L / kPi, 2e-3 * L);
  EXPECT_NEAR(tip.z(), 0.0, 1e-9);
  EXPECT_NEAR(rotation_log(m.rotation(20)).z(), kPi, 1e-2);  // ~pi (log near pi)
}

// Single rib in tension under displacement control (the paper's calibration test 1):
// elastic-brittle with E A chosen so that 1.37 kN is reached at 10.5 % strain. The
// force-strain curve is linear (N = E A u / L0 exactly in the co-rotational frame), the
// rib ruptures when the strain passes 10.5 %, and the solve goes on past the rupture
// with the force dropping to ~0 (no crash, no NaN).
TEST(BeamModel, SingleRibTensionRupturesAtItsStrength) {
  const double L = 0.06;
  const SectionProperties sec = rectangle_section(2.2e-3, 1.1e-3);
  ElasticBrittleParameters mp;
  mp.youngs_modulus = 1370.0 / (0.105 * sec.area);
  mp.rupture_strain = 0.105;
  auto mat = std::make_shared<ElasticBrittle>(mp);
  BeamModel m(straight_rib(6, L, sec), mat);
  auto bc = clamp(0);
  for (int c = 0; c < 6; ++c) bc.push_back({6, c, c == 0 ? 0.12 * L : 0.0});  // to 12 %
  m.set_prescribed(bc);
  const auto rep = m.solve_to(1.0, 0.05);
  bool ruptured = false;
  double peak = 0.0;
  for (const auto& r : rep) ruptured = ruptured || !r.ruptured.empty();
  ASSERT_TRUE(rep.back().converged);
  EXPECT_TRUE(ruptured);
  EXPECT_NEAR(m.load_factor(), 1.0, 1e-12);
  peak = std::abs(m.reaction(6, 0));
  EXPECT_LT(peak, 1e-3 * 1370.0);  // broken: the force has dropped
  // Before rupture (a fresh model to 10 %): linear, N = E A eps.
  BeamModel m2(straight_rib(6, L, sec), mat);
  auto bc2 = clamp(0);
  for (int c = 0; c < 6; ++c) bc2.push_back({6, c, c == 0 ? 0.10 * L : 0.0});
  m2.set_prescribed(bc2);
  const auto rep2 = m2.solve_to(1.0, 0.25);
  ASSERT_TRUE(rep2.back().converged);
  EXPECT_NEAR(m2.reaction(6, 0), 1370.0 * 0.10 / 0.105, 1e-6 * 1370.0);
  for (std::size_t e = 0; e < m2.n_elements(); ++e) EXPECT_FALSE(m2.broken(e));
}

// Junction connector in a chain: rib A (clamped at its root) - connector - rib B, an
// end moment M about the grid normal z at B's tip. Pure bending: the tip rotation is
// M (L_A / EI + 1 / k_rot + L_B / EI), the compliances in series, of which the
// connector's own angle (connector_rotation) is M / k_rot; a moment about x (torsion)
// passes the connector through its stiff penalty: M (L_A + L_B) / GJ, its in-plane
// angle zero.
TEST(BeamModel, JunctionConnectorAddsItsRotationCompliance) {
  const double L = 0.03;
  const SectionProperties sec = rectangle_section(3e-3, 1.5e-3);
  ElasticBrittleParameters mp;
  auto mat = std::make_shared<ElasticBrittle>(mp);
  const BeamStiffness k = mat->stiffness(sec);
  GridDescription g = connector_chain(L, sec);
  const double k_rot = 0.79 * 180.0 / kPi;  // the paper's 0.79 N m/degree
  const double k_pen = 1e4 * k.EA;
  g.connectors.push_back({3, 4, Vec3::UnitZ(), k_rot, k_pen, 0.0, {}});
  for (int comp : {5, 3}) {
    BeamModel m(g, mat);
    m.set_prescribed(clamp(0));
    const double M = 1e-3;
    m.set_loads({{7, comp, M}});
    const auto rep = m.solve_to(1.0, 1.0);
    ASSERT_TRUE(rep.back().converged);
    const double rot = rotation_log(m.rotation(7))[comp - 3];
    const double expect = comp == 5 ? M * (2 * L / k.EIz + 1 / k_rot) : M * 2 * L / k.GJ;
    EXPECT_NEAR(rot, expect, 2e-3 * expect) << comp;
    // (node 4, on rib B's side, turns further than node 3: log(R_3 R_4^T) is negative)
    if (comp == 5) EXPECT_NEAR(m.connector_rotation(0), -M / k_rot, 2e-3 * M / k_rot);
    else EXPECT_NEAR(m.connector_rotation(0), 0.0, 1e-3 * M / k_rot);
  }
}

// The same chain with a junction that yields in rotation (junction_rotation_yield.hpp):
// the connector's share of the tip rotation is M / k below the yield moment k phi_y and
// phi_y + (M - k phi_y) / (r k) above it (bilinear, post-yield ratio r), the ribs' share
// M 2 L / EI_z throughout (the explicit dynamics: ExplicitDynamics.YieldingJunction...).
TEST(BeamModel, YieldingJunctionConnectorFollowsTheBilinearMoment) {
  const double L = 0.03;
  const SectionProperties sec = rectangle_section(3e-3, 1.5e-3);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  const BeamStiffness k = mat->stiffness(sec);
  GridDescription g = connector_chain(L, sec);
  const double k_rot = 0.5, phi_y = 0.01, r = 0.3;  // a soft junction: the ribs' share stays small
  g.connectors.push_back({3, 4, Vec3::UnitZ(), k_rot, 1e4 * k.EA, 0.0, {phi_y, r}});
  BeamModel m(g, mat);
  m.set_prescribed(clamp(0));
  const double M_max = 2.5 * k_rot * phi_y;  // well past yield
  m.set_loads({{7, 5, M_max}});
  for (double lam : {0.2, 0.38, 0.6, 0.8, 1.0}) {
    const auto rep = m.solve_to(lam, 0.05);
    ASSERT_TRUE(rep.back().converged) << lam;
    const double M = lam * M_max;
    const double expect = M * 2 * L / k.EIz + bilinear_connector_angle(M, k_rot, phi_y, r);
    EXPECT_NEAR(rotation_log(m.rotation(7))[2], expect, 2e-3 * expect) << lam;
  }
  g.connectors.back().rotation_yield.post_yield_ratio = 1.5;
  EXPECT_THROW(BeamModel(g, mat), std::invalid_argument);
}

// The internal forces and moments are the gradient of the strain energy (elements and
// junction connector, whose force is in closed form): in a deformed state with the
// connector's nodes turned apart by ~0.2 rad in and out of plane, every force and moment
// component at the connector's nodes matches the central difference of the energy
// (translations: shifts of h; rotations: spins exp(h e_k) R) to 1e-5 of the largest.
TEST(BeamModel, InternalForcesAreTheEnergyGradientAtAConnector) {
  const double L = 0.03;
  const SectionProperties sec = rectangle_section(3e-3, 1.5e-3);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  GridDescription g = connector_chain(L, sec);
  g.connectors.push_back({3, 4, Vec3(0.1, 0.2, 1.0).normalized(), 13.0, 2e4, 30.0, {}});
  BeamModel m(g, mat);
  const Vec3 turn_a(0.05, -0.08, 0.2), turn_b(-0.03, 0.04, -0.1);
  m.set_node_state(3, g.nodes[3].x + Vec3(1e-4, -2e-4, 3e-4), rotation_exp(turn_a));
  m.set_node_state(4, g.nodes[4].x + Vec3(-1e-4, 1e-4, 0.0), rotation_exp(turn_b));
  m.set_node_state(5, g.nodes[5].x + Vec3(2e-4, 1e-4, -1e-4), rotation_exp(Vec3(0.01, 0.02, -0.05)));
  std::vector<Vec3> f, mo;
  m.nodal_internal_forces(f, mo);
  double scale = 0.0;
  for (int node : {3, 4}) scale = std::max({scale, f[node].cwiseAbs().maxCoeff() * 1e-3, mo[node].cwiseAbs().maxCoeff()});
  for (int node : {3, 4})
    for (int c = 0; c < 6; ++c) {
      const Vec3 x0 = m.position(node);
      const Mat3 R0 = m.rotation(node);
      auto energy_at = [&](double h) {
        Vec3 x = x0;
        Mat3 R = R0;
        if (c < 3) x[c] += h;
        else R = rotation_exp(h * Vec3::Unit(c - 3)) * R0;
        m.set_node_state(node, x, R);
        const double e = m.strain_energy();
        m.set_node_state(node, x0, R0);
        return e;
      };
      const double h = c < 3 ? 1e-8 : 1e-6;
      const double fd = (energy_at(h) - energy_at(-h)) / (2 * h);
      const double got = c < 3 ? f[node][c] : mo[node][c - 3];
      // forces are compared in N over mm (1e-3 m), moments in N m
      const double unit = c < 3 ? 1e-3 : 1.0;
      EXPECT_NEAR(got * unit, fd * unit, 1e-5 * scale) << "node " << node << " component " << c;
    }
}

// ---- explicit dynamics ----------------------------------------------------------------
#include "fem/explicit_dynamics.hpp"

// A cantilever released from its static tip-load deflection (mostly the first mode,
// ~97 % of the energy) vibrates at Euler-Bernoulli's first frequency
// omega_1 = 1.8751^2 sqrt(E I / (rho A L^4)); 10 elements with lumped masses and rotary
// inertia are within ~1 % of it (shear deformation at L/h = 50: 0.1 %). The period is
// measured between upward zero crossings of the tip over 3 periods; tolerance 2 %.
TEST(ExplicitDynamics, CantileverVibratesAtItsFirstFrequency) {
  const double L = 0.1;
  const SectionProperties sec = rectangle_section(4e-3, 2e-3);
  ElasticBrittleParameters mp;
  auto mat = std::make_shared<ElasticBrittle>(mp);
  BeamModel m(straight_rib(10, L, sec), mat);
  m.set_prescribed(clamp(0));
  const double EI = mat->stiffness(sec).EIy;  // vertical bending (deflection along z)
  m.set_loads({{10, 2, 1e-3}});
  ASSERT_TRUE(m.solve_to(1.0, 1.0).back().converged);
  ExplicitBeamDynamics dyn(m);
  for (int c = 0; c < 6; ++c) dyn.prescribe_velocity(0, c, 0.0);
  const double dt = 0.9 * m.element_stable_time_step();
  const double omega = 1.8751 * 1.8751 * std::sqrt(EI / (mp.density * sec.area * std::pow(L, 4)));
  const double period = 2 * kPi / omega;
  std::vector<double> crossings;
  double prev = m.displacement(10).z();
  const long steps = static_cast<long>(3.6 * period / dt);
  for (long k = 0; k < steps; ++k) {
    dyn.step(dt);
    const double z = m.displacement(10).z();
    if (prev < 0 && z >= 0) crossings.push_back(dyn.time() - dt * z / (z - prev));
    prev = z;
  }
  ASSERT_GE(crossings.size(), 3u);
  const double measured = (crossings.back() - crossings.front()) / (crossings.size() - 1);
  EXPECT_NEAR(measured, period, 0.02 * period);
}

// The element bound is a real stability limit: undamped free vibration at 0.9 of it
// stays bounded (kinetic energy below the initial elastic energy scale), at 2.5 times it
// blows up (the mesh's highest frequency is at least half the element bound here).
TEST(ExplicitDynamics, ElementBoundSeparatesStableFromUnstable) {
  const SectionProperties sec = rectangle_section(4e-3, 2e-3);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  auto run = [&](double factor) {
    BeamModel m(straight_rib(8, 0.08, sec), mat);
    ExplicitBeamDynamics dyn(m);
    return stir_and_step(dyn, 8, factor * m.element_stable_time_step()).peak;
  };
  EXPECT_LT(run(0.9), 2.0);
  EXPECT_GT(run(2.5), 1e3);
}

// ---- more closed forms and benchmarks ---------------------------------------------------
// Torsion: a tip torque T twists a cantilever by T L / (G J), J from the series; axial:
// a tip force P stretches it by P L / (E A). And swapping b and h swaps the bending
// planes exactly: the in-plane tip deflection of the b x h rib equals the out-of-plane
// one of the h x b rib, and for a slender rib (L/h = 100, shear < 1e-3) the ratio of
// its two deflections is (b/h)^2. The tip deflection is the same for 1, 3 and 10
// elements (the element is exact for end loads: a patch test of refinement).
TEST(BeamModel, TorsionAxialAndTheSwappedSection) {
  const double L = 0.2;
  const SectionProperties sec = rectangle_section(4e-3, 2e-3), swapped = rectangle_section(2e-3, 4e-3);
  ElasticBrittleParameters mp;
  auto mat = std::make_shared<ElasticBrittle>(mp);
  const double G = mp.youngs_modulus / (2 * (1 + mp.poisson_ratio));
  auto tip = [&](const SectionProperties& s, int comp, double load, int n) {
    BeamModel m(straight_rib(n, L, s), mat);
    m.set_prescribed(clamp(0));
    m.set_loads({{n, comp, load}});
    EXPECT_TRUE(m.solve_to(1.0, 1.0).back().converged);
    return comp < 3 ? m.displacement(n)[comp] : rotation_log(m.rotation(n))[comp - 3];
  };
  const double T = 1e-4;
  EXPECT_NEAR(tip(sec, 3, T, 4), T * L / (G * sec.torsion), 1e-4 * T * L / (G * sec.torsion));
  const double P = 10.0;
  EXPECT_NEAR(tip(sec, 0, P, 4), P * L / (mp.youngs_modulus * sec.area), 1e-6 * P * L / (mp.youngs_modulus * sec.area));
  const double Q = 1e-3;
  const double v_in = tip(sec, 1, Q, 10), w_out = tip(sec, 2, Q, 10);
  EXPECT_NEAR(tip(swapped, 2, Q, 10), v_in, 1e-9 * v_in);
  EXPECT_NEAR(w_out / v_in, std::pow(4e-3 / 2e-3, 2), 2e-3 * 4.0);
  for (int n : {1, 3}) EXPECT_NEAR(tip(sec, 1, Q, n), v_in, 1e-6 * v_in) << n;
}

// Full circle: M = 2 pi E I / L rolls the cantilever into a circle of circumference L:
// the tip comes back to the root and the middle node sits a diameter L / pi away.
// 40 elements, the chord polygon: ~ (2 pi / 40)^2 / 24 ~ 1e-3 relative.
TEST(BeamModel, EndMomentRollsTheCantileverIntoAFullCircle) {
  const double L = 0.1;
  const SectionProperties sec = rectangle_section(4e-3, 2e-3);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  BeamModel m(straight_rib(40, L, sec), mat);
  m.set_prescribed(clamp(0));
  m.set_loads({{40, 5, 2 * kPi * mat->stiffness(sec).EIz / L}});
  ASSERT_TRUE(m.solve_to(1.0, 0.05).back().converged);
  EXPECT_LT(m.position(40).norm(), 5e-3 * L);
  EXPECT_NEAR(m.position(20).x(), 0.0, 5e-3 * L);
  EXPECT_NEAR(m.position(20).y(), L / kPi, 5e-3 * L);
}

// Bathe & Bolourchi's 45-degree bend (1979): a quarter... an eighth of a circle, R = 100,
// unit square section, E = 1e7, nu = 0 (GJ = 8.333e5 as in the benchmark), clamped at
// one end, a tip force of 600 normal to the plane of the bend. Published tip
// displacements: Bathe & Bolourchi (53.4 along the load, -23.5 back along the chord
// direction, -13.4 towards the centre); Simo & Vu-Quoc (1986) 53.37 / -23.48 / -13.50.
// 16 elements, tolerance 1.5 % of the deflection. The tip displacement converges
// under mesh refinement (8, 16, 32 elements: each change at most half the previous).
TEST(BeamModel, BatheBolourchiFortyFiveDegreeBend) {
  SectionProperties sq;
  sq.area = 1.0;
  sq.iy = sq.iz = 1.0 / 12.0;
  sq.torsion = 1.0 / 6.0;  // the benchmark's GJ = 8.333e5 with G = 5e6
  sq.width = sq.depth = 1.0;
  ElasticBrittleParameters mp;
  mp.youngs_modulus = 1e7;
  mp.poisson_ratio = 0.0;
  auto mat = std::make_shared<ElasticBrittle>(mp);
  auto tip = [&](int n) {
    GridDescription g;
    const double R = 100.0;
    for (int k = 0; k <= n; ++k) {
      const double th = 0.25 * kPi * k / n;
      g.nodes.push_back({Vec3(R * std::sin(th), 0.0, R * (1 - std::cos(th))), ""});
    }
    for (int k = 0; k < n; ++k) g.elements.push_back({k, k + 1, 0, Vec3::UnitY(), 0});
    g.sections.push_back(sq);
    BeamModel m(g, mat);
    m.set_prescribed(clamp(0));
    m.set_loads({{n, 1, 600.0}});
    EXPECT_TRUE(m.solve_to(1.0, 0.1).back().converged);
    return m.displacement(n);
  };
  const Vec3 d16 = tip(16);
  EXPECT_NEAR(d16.y(), 53.4, 0.8);
  EXPECT_NEAR(d16.x(), -23.5, 0.8);
  EXPECT_NEAR(d16.z(), -13.4, 0.8);
  const Vec3 d8 = tip(8), d32 = tip(32);
  EXPECT_LT((d32 - d16).norm(), 0.5 * (d16 - d8).norm() + 1e-6);
}

// Undamped explicit free vibration conserves the total energy (kinetic + strain): a
// cantilever released from its static tip-load deflection (mostly the first mode), over
// 5 periods of the fundamental. (Leapfrog's kinetic energy is taken at the half steps,
// so the sum oscillates by O(omega dt) of the energy in each mode; a smooth start keeps
// that small.) Tolerance 1 %.
TEST(ExplicitDynamics, UndampedFreeVibrationConservesEnergy) {
  const SectionProperties sec = rectangle_section(4e-3, 2e-3);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  BeamModel m(straight_rib(8, 0.08, sec), mat);
  m.set_prescribed(clamp(0));
  m.set_loads({{8, 2, 1e-3}});
  ASSERT_TRUE(m.solve_to(1.0, 1.0).back().converged);
  ExplicitBeamDynamics dyn(m);
  for (int c = 0; c < 6; ++c) dyn.prescribe_velocity(0, c, 0.0);
  const double e0 = m.strain_energy();
  ASSERT_GT(e0, 0.0);
  const double dt = 0.5 * m.element_stable_time_step();
  const double EI = mat->stiffness(sec).EIy, rhoA = 900.0 * sec.area;
  const double period = 2 * kPi / (1.8751 * 1.8751 * std::sqrt(EI / (rhoA * std::pow(0.08, 4))));
  double dev = 0.0;
  for (long k = 0; k < static_cast<long>(5 * period / dt); ++k) {
    dyn.step(dt);
    if (k % 20 == 0) dev = std::max(dev, std::abs(dyn.kinetic_energy() + m.strain_energy() - e0));
  }
  EXPECT_LT(dev, 0.01 * e0);
}

// A node that belongs to no element (a dangling rib end left in the description) and an
// element with an unknown node or section are refused with a clear message.
TEST(BeamModel, RejectsBrokenMeshes) {
  const SectionProperties sec = rectangle_section(4e-3, 2e-3);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  GridDescription g = straight_rib(3, 0.1, sec);
  g.nodes.push_back({Vec3(0.5, 0.5, 0), "dangling"});
  try {
    BeamModel m(g, mat);
    ADD_FAILURE() << "accepted a node outside every element";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("element"), std::string::npos) << e.what();
  }
  GridDescription h = straight_rib(3, 0.1, sec);
  h.elements.push_back({2, 9, 0, Vec3::UnitY(), 0});
  EXPECT_THROW(BeamModel(h, mat), std::invalid_argument);
  GridDescription k = straight_rib(3, 0.1, sec);
  k.elements[0].section = 4;
  EXPECT_THROW(BeamModel(k, mat), std::invalid_argument);
}

// Largest difference between the analytic B and central differences of the exact
// kinematics, relative to B's largest entry, the translational columns scaled by the
// element length L (the same units as the rotations').
static double b_matrix_error(const CorotationalBeam& beam, const BeamElementState& s, double L) {
  Mat7x12 Da = beam.b_matrix(s), Df = beam.b_matrix_fd(s);
  for (int m = 0; m < 12; ++m)
    if ((m % 6) < 3) {
      Da.col(m) *= L;
      Df.col(m) *= L;
    }
  return (Da - Df).cwiseAbs().maxCoeff() / Df.cwiseAbs().maxCoeff();
}

// The analytic B (variation of the element frame and of the log map) equals central
// differences of the exact kinematics in strongly deformed, twisted states: 1e-7
// relative to the largest entry (the differences are O(h^2) ~ 1e-10, the round-off
// of the perturbed states ~1e-9).
TEST(CorotationalBeam, AnalyticBMatchesFiniteDifferences) {
  const double L = 0.04;
  const CorotationalBeam beam(Vec3(0.01, 0, 0), Vec3(0.01 + L, 0.002, 0), Vec3::UnitY());
  std::mt19937_64 g(21);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double big = trial < 10 ? 0.3 : 1.2;  // moderate and large rotations
    BeamElementState s{Vec3(0.01, 0, 0) + 0.2 * L * Vec3(u(g), u(g), u(g)),
                       Vec3(0.01 + L, 0.002, 0) + 0.2 * L * Vec3(u(g), u(g), u(g)),
                       rotation_exp(big * Vec3(u(g), u(g), u(g))), Mat3::Identity()};
    s.R2 = rotation_exp(0.4 * Vec3(u(g), u(g), u(g))) * s.R1;  // local rotations < ~1 rad
    EXPECT_LT(b_matrix_error(beam, s, L), 1e-7) << trial;
  }
}

// The same at local rotations of 0.01-0.1 rad (the elements' usual state in a
// pull-out, where the log map's coefficient c(|theta|) is near 1/12). A
// c off by 1/60 (1/10 instead of 1/12) moves B by ~2e-5 of its largest entry at 0.05 rad,
// far beyond the 1e-7.
TEST(CorotationalBeam, AnalyticBMatchesFiniteDifferencesAtSmallLocalRotations) {
  const double L = 0.04;
  const CorotationalBeam beam(Vec3(0.01, 0, 0), Vec3(0.01 + L, 0, 0), Vec3::UnitY());
  std::mt19937_64 g(22);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    BeamElementState s{Vec3(0.01, 0, 0) + 1e-3 * L * Vec3(u(g), u(g), u(g)),
                       Vec3(0.01 + L, 0, 0) + 1e-3 * L * Vec3(u(g), u(g), u(g)),
                       rotation_exp(0.04 * Vec3(u(g), u(g), u(g))), Mat3::Identity()};
    s.R2 = rotation_exp(0.04 * Vec3(u(g), u(g), u(g))) * s.R1;
    const Vec7 d = beam.local_deformation(s);
    const double t1 = d.segment<3>(1).norm(), t2 = d.segment<3>(4).norm();
    ASSERT_LT(std::max(t1, t2), 0.1) << trial;  // the series' range
    ASSERT_GT(std::max(t1, t2), 0.01) << trial;
    EXPECT_LT(b_matrix_error(beam, s, L), 1e-7) << trial;
  }
}
