// The pull-out box around the grid (coupling/pullout_box, fe_pullout_grid) and the
// rigid junction connectors of the explicit grid dynamics, against closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "coupling/fe_pullout_grid.hpp"
#include "coupling/pullout_box.hpp"
#include "coupling/pullout_test.hpp"
#include "dem/linear_contact.hpp"
#include "fem/elastic_brittle.hpp"
#include "fem/elasto_plastic.hpp"
#include "fem/explicit_dynamics.hpp"
#include "fem/grid_generator.hpp"
#include "fem/product_file.hpp"
#include "fixtures.hpp"

using namespace bg;
using namespace bg::fem;
using coupling::PulloutBox;

namespace {
dem::System box_system(const PulloutBox& box, double wall_height) {
  dem::SystemSettings st;
  st.dt = 1e-5;
  st.local_damping = 0.7;
  dem::System sys(st);
  dem::LinearContactParameters p;
  p.kn = p.ks = 1e7;
  p.friction = 0.6;
  sys.add_contact_model(std::make_unique<dem::LinearContact>(p));
  p.friction = 0.0;
  sys.add_contact_model(std::make_unique<dem::LinearContact>(p));  // 1: frictionless
  std::vector<dem::Wall> walls;
  Vec3 hi = box.hi;
  hi.z() = wall_height;
  dem::make_box_walls(box.lo, hi, false, 0, walls);
  for (auto& w : walls) sys.add_wall(w);
  return sys;
}
const double kPi = 3.14159265358979323846;
}  // namespace

// The front wall is cut into two frictionless pieces around the slot: their extents
// match the cut, and a ball (radius 17 mm, the paper's clump ball) pushed against the
// wall at the slot height is held by the slot's edges (the 12 mm slot is narrower than
// the ball): it stays in the box.
TEST(PulloutBox, SlotHoldsTheBallsBackAndIsFrictionless) {
  PulloutBox box;
  dem::System sys = box_system(box, 0.6);
  const double z = 0.2;
  coupling::open_slot(sys, box, z, 1);
  int below = -1, above = -1;
  for (std::size_t k = 0; k < sys.walls().size(); ++k) {
    if (sys.walls()[k].name == "slot_below") below = static_cast<int>(k);
    if (sys.walls()[k].name == "slot_above") above = static_cast<int>(k);
  }
  ASSERT_GE(below, 0);
  ASSERT_GE(above, 0);
  const dem::Wall& b = sys.walls()[below];
  const dem::Wall& a = sys.walls()[above];
  EXPECT_NEAR(b.center.z() + b.half_b, z - 0.006, 1e-12);
  EXPECT_NEAR(b.center.z() - b.half_b, 0.0, 1e-12);
  EXPECT_NEAR(a.center.z() - a.half_b, z + 0.006, 1e-12);
  EXPECT_NEAR(a.center.z() + a.half_b, 0.6, 1e-12);
  EXPECT_EQ(a.model, 1);
  EXPECT_EQ(b.model, 1);
  EXPECT_NEAR(b.normal().y(), -1.0, 1e-12);  // faces into the box
  const double r = 0.0168;
  const int ball = sys.add_sphere(Vec3(0.2, 0.6 - r - 0.001, z), r, 2600.0, Vec3(0, 0.5, 0));
  sys.gravity() = dem::GravitySchedule::constant(0.0);
  sys.run(20000);
  EXPECT_LT(sys.body_position()[ball].y(), 0.6);
  EXPECT_NEAR(sys.body_position()[ball].z(), z, 1e-6);  // symmetric edges: no vertical push
  EXPECT_THROW(coupling::open_slot(sys, box, 0.2, 1), std::invalid_argument);  // no "ymax" left
}

// The surcharge block is one rigid clump whose weight is the surcharge: resting on the
// floor (a frictionless box, no walls touching it) it loads the floor with exactly its
// weight; an explicit bottom below the particles is refused.
TEST(PulloutBox, SurchargeBlockWeighsTheSurcharge) {
  PulloutBox box;
  dem::System sys = box_system(box, 0.3);
  sys.gravity() = dem::GravitySchedule::constant(9.81);
  coupling::SurchargeBlock blk;
  blk.force = 500.0;
  const int b = coupling::add_surcharge_block(sys, blk, box, 9.81);
  EXPECT_NEAR(sys.body_mass()[b] * 9.81, 500.0, 1e-9);
  EXPECT_EQ(sys.templates()[sys.body_template()[b]].local.size(), 19u * 29u);  // (0.4 - 0.01) / 0.02 by (0.6 - 0.01) / 0.02
  sys.run(20000);  // 0.2 s: falls 2 mm and settles
  double floor_load = 0.0;
  for (const auto& w : sys.walls())
    if (w.name == "zmin") floor_load = w.normal_load();
  EXPECT_NEAR(floor_load, 500.0, 0.005 * 500.0);
  for (const auto& w : sys.walls())
    if (w.name != "zmin") {
      EXPECT_EQ(w.contacts, 0) << w.name;
    }
  coupling::SurchargeBlock low = blk;
  low.bottom = 0.01;  // below the block already there
  EXPECT_THROW(coupling::add_surcharge_block(sys, low, box, 9.81), std::invalid_argument);
}

// The installation height: a ball of radius r under a rib of half-width w and half-depth
// t; with its centre under the rib the grid plane must be at z + r + t; offset by
// d > w in plan, at z + sqrt(r^2 - (d - w)^2) + t; outside the footprint it is ignored.
TEST(PulloutBox, InstallationHeightClearsTheHighestBall) {
  PulloutBox box;
  dem::System sys = box_system(box, 0.6);
  const double r = 0.0168, w = 0.002, t = 0.001, z = 0.18;
  std::vector<coupling::FlatRib> rib{{Vec3(0.1, 0.3, 0), Vec3(0.3, 0.3, 0), w, t}};
  const int s0 = sys.add_sphere(Vec3(0.2, 0.3 + 0.001, z), r, 2600.0);
  EXPECT_NEAR(coupling::installation_height(sys, rib, 0.0, 0.0), z + r + t, 1e-12);
  (void)s0;
  dem::System sys2 = box_system(box, 0.6);
  const double d = 0.01;
  sys2.add_sphere(Vec3(0.15, 0.3 - d, z + 0.01), r, 2600.0);
  sys2.add_sphere(Vec3(0.2, 0.3 + 0.05, z + 0.1), r, 2600.0);  // beside the rib: ignored
  EXPECT_NEAR(coupling::installation_height(sys2, rib, 1e-4, 0.0),
              z + 0.01 + std::sqrt(r * r - (d - w) * (d - w)) + t + 1e-4, 1e-12);
}

// TX130 and TG1 (75 mm triangular lattice, rows 65 mm apart) in the paper's box: too short
// for five points every other row on one line, so A..E step a row at a time along the
// diagonal ribs: each step back one row (pitch sqrt(3)/2 along the pull) and half a pitch
// across, every pair joined by a rib of the specimen, A frontmost inside the box; TX160
// (40 mm) keeps A..E on one line every other row.
TEST(PulloutBox, TriangularGridsGetObservationPointsInThePapersBox) {
  for (const char* name : {"TX130", "TG1", "TX160"}) {
    const Product p = read_product(std::string(BG_SOURCE_DIR) + "/meshes/" + name + ".prm");
    PulloutBox box;
    coupling::FeGridSettings s;
    SpecimenLabels lab;
    const GridDescription g = coupling::FePulloutGrid::lay(p, box, s, 0.2, lab);
    const double h = p.pitch_x * std::sqrt(3.0) / 2.0;
    const bool zigzag = std::string(name) != "TX160";
    for (int k = 0; k < 5; ++k) {
      const Vec3& x = g.nodes[lab.observation[k]].x;
      EXPECT_LT(x.y(), 0.6) << name;
      if (k == 0) continue;
      const Vec3& prev = g.nodes[lab.observation[k - 1]].x;
      if (zigzag) {
        EXPECT_NEAR(prev.y() - x.y(), h, 1e-9) << name << " point " << k;
        EXPECT_NEAR(std::abs(prev.x() - x.x()), 0.5 * p.pitch_x, 1e-9) << name << " point " << k;
      } else {
        EXPECT_NEAR(prev.y() - x.y(), 2 * h, 1e-9) << name << " point " << k;
        EXPECT_NEAR(prev.x(), x.x(), 1e-9) << name << " point " << k;
      }
    }
  }
}

// The FE grid laid in the paper's box: the clamp row 20 mm beyond the front wall, the
// rear row at least the back gap from the back wall, centred across, the grid plane at
// the given height, and the observation points A..E inside the box on the central
// longitudinal rib, A frontmost, one pitch apart.
TEST(PulloutBox, FeGridLaidInTheBox) {
  const Product p = read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA30.prm");
  PulloutBox box;
  coupling::FeGridSettings s;
  SpecimenLabels lab;
  const GridDescription g = coupling::FePulloutGrid::lay(p, box, s, 0.2, lab);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (const auto& n : g.nodes) {
    EXPECT_NEAR(n.x.z(), 0.2, 1e-12);
    xmin = std::min(xmin, n.x.x());
    xmax = std::max(xmax, n.x.x());
    ymin = std::min(ymin, n.x.y());
    ymax = std::max(ymax, n.x.y());
  }
  EXPECT_NEAR(ymax, 0.62, 1e-9);
  EXPECT_GE(ymin, s.back_gap - 1e-9);
  EXPECT_LT(ymin, s.back_gap + p.pitch_x);
  EXPECT_NEAR(xmin + xmax, 0.4, 1e-9);
  EXPECT_GE(xmin, s.side_gap - 1e-9);
  for (int n : lab.clamp_nodes) EXPECT_NEAR(g.nodes[n].x.y(), 0.62, 1e-9);
  for (int k = 0; k < 5; ++k) {
    const Vec3& x = g.nodes[lab.observation[k]].x;
    EXPECT_LT(x.y(), 0.6);
    EXPECT_NEAR(x.x(), 0.2, 0.5 * p.pitch_y);
    if (k > 0) {
      EXPECT_NEAR(g.nodes[lab.observation[k - 1]].x.y() - x.y(), p.pitch_x, 1e-9);
    }
  }
  // a product with elasto-plastic ribs and junctions yielding in rotation (what the
  // diagnosis writes) is taken: its connectors carry the yield, the grid is built
  Product py = p;
  py.rib_yield = {0.02, 0.4};
  py.junction_rotation_yield = {0.01, 0.3};
  const GridDescription gy = coupling::FePulloutGrid::lay(py, box, s, 0.2, lab);
  ASSERT_FALSE(gy.connectors.empty());
  for (const auto& c : gy.connectors) EXPECT_EQ(c.rotation_yield.yield_angle, 0.01);
  dem::System sys{dem::SystemSettings{}};
  EXPECT_NO_THROW(coupling::FePulloutGrid(sys, py, box, s, 0.2, dem::LinearContactParameters{}));
  // a product too coarse for a narrow box is refused with its name
  PulloutBox narrow = box;
  narrow.hi.x() = 0.05;
  try {
    coupling::FePulloutGrid::lay(p, narrow, s, 0.2, lab);
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("does not fit"), std::string::npos) << e.what();
  }
}

// Rigid connectors in the explicit dynamics: the chain rib - connector - rib of
// BeamModel.JunctionConnectorAddsItsRotationCompliance with an end moment about the grid
// normal (the junction spring as compliant as the ribs), integrated with mass damping to
// rest, turns by the static answer M (2 L / EI + 1 / k_rot) (1 %), although its stable step (connector penalties left
// out) is over ten times the penalty model's.
TEST(ExplicitDynamics, RigidConnectorsGiveTheStaticJunctionRotation) {
  const double L = 0.03;
  const SectionProperties sec = rectangle_section(3e-3, 1.5e-3);
  ElasticBrittleParameters mp;
  auto mat = std::make_shared<ElasticBrittle>(mp);
  const BeamStiffness k = mat->stiffness(sec);
  GridDescription g = connector_chain(L, sec);
  const double k_rot = k.EIz / (2 * L);  // as compliant as the two ribs: the spring counts
  g.connectors.push_back({3, 4, Vec3::UnitZ(), k_rot, 1e4 * k.EA, 0.0, {}});
  BeamModel m(g, mat);
  ExplicitBeamDynamics penalty(m, 0.0, false);
  ExplicitBeamDynamics dyn(m, 0.0, true);
  EXPECT_GT(dyn.stable_time_step(), 10 * penalty.stable_time_step());
  // damping near critical for the slowest mode, about the 60 mm cantilever's first
  // bending mode in plane, omega_1 = 1.8751^2 sqrt(E I / (rho A L^4)), softened by the
  // spring (by ~1/sqrt(2))
  const double Lt = 2 * L;
  const double omega =
      1.8751 * 1.8751 * std::sqrt(k.EIz / (mp.density * sec.area * std::pow(Lt, 4))) / std::sqrt(2.0);
  ExplicitBeamDynamics damped(m, 2.0 * omega, true);
  for (int c = 0; c < 6; ++c) damped.prescribe_velocity(0, c, 0.0);
  const double M = 1e-3;
  std::vector<Vec3> f(m.n_nodes(), Vec3::Zero()), mo(m.n_nodes(), Vec3::Zero());
  mo[7] = Vec3(0, 0, M);
  damped.set_external(f, mo);
  const double h = 0.5 * damped.stable_time_step();
  const long steps = static_cast<long>(40.0 * 2 * kPi / omega / h);
  for (long s = 0; s < steps; ++s) damped.step(h);
  const double expect = M * (2 * L / k.EIz + 1 / k_rot);
  EXPECT_NEAR(rotation_log(m.rotation(7)).z(), expect, 0.01 * expect);
  // the tied nodes stay together
  EXPECT_LT((m.position(3) - m.position(4)).norm(), 1e-12);
}

// The chain of RigidConnectorsGiveTheStaticJunctionRotation with a junction that yields
// in rotation (junction_rotation_yield.hpp), in the explicit dynamics (the pull-out's):
// the tip moment ramped slowly (each stage over 30 periods of the slowest mode, then
// held 20, mass damping near critical) to 2.5 times the yield moment k phi_y and back to
// half of that. The tip rotation follows the bilinear closed form of the static test
// (ribs M 2 L / EI_z, connector M / k below M_y = k phi_y and phi_y + (M - M_y) / (r k)
// above), and after unloading the connector's plastic angle stays: its share is
// phi_p + M / k with phi_p = phi_max - M_max / k (1 %: the static test's 0.2 % plus the
// damped dynamics' lag). A spring whose state were not committed every step would come
// back elastically (phi_p = 0: 45 % off here).
TEST(ExplicitDynamics, YieldingJunctionFollowsTheBilinearMomentAndKeepsItsPlasticAngle) {
  const double L = 0.03;
  const SectionProperties sec = rectangle_section(3e-3, 1.5e-3);
  ElasticBrittleParameters mp;
  auto mat = std::make_shared<ElasticBrittle>(mp);
  const BeamStiffness k = mat->stiffness(sec);
  GridDescription g = connector_chain(L, sec);
  const double k_rot = 0.5, phi_y = 0.01, r = 0.3;
  g.connectors.push_back({3, 4, Vec3::UnitZ(), k_rot, 1e4 * k.EA, 0.0, {phi_y, r}});
  BeamModel m(g, mat);
  // the slowest mode: rib B turning on the softened spring (r k) about the junction,
  // with rib A's compliance in series, omega^2 = k_s / J_B, J_B = rho A L^3 / 3
  const double ks = 1.0 / (1.0 / (r * k_rot) + 2 * L / k.EIz);
  const double omega = std::sqrt(ks / (mp.density * sec.area * L * L * L / 3.0));
  ExplicitBeamDynamics dyn(m, 2.0 * omega, true);
  for (int c = 0; c < 6; ++c) dyn.prescribe_velocity(0, c, 0.0);
  const double h = 0.5 * dyn.stable_time_step(), period = 2 * kPi / omega;
  const double My = k_rot * phi_y, M_max = 2.5 * My;
  std::vector<Vec3> f(m.n_nodes(), Vec3::Zero()), mo(m.n_nodes(), Vec3::Zero());
  double M = 0.0;
  auto ramp_to = [&](double target) {
    const long ramp = static_cast<long>(30 * period / h), hold = static_cast<long>(20 * period / h);
    const double from = M;
    for (long s = 0; s < ramp + hold; ++s) {
      M = s < ramp ? from + (target - from) * (s + 1.0) / ramp : target;
      mo[7] = Vec3(0, 0, M);
      dyn.set_external(f, mo);
      dyn.step(h);
    }
  };
  auto connector_share = [&](double Mm) { return bilinear_connector_angle(Mm, k_rot, phi_y, r); };
  for (double lam : {0.3, 0.7, 1.0}) {
    ramp_to(lam * M_max);
    const double expect = M * 2 * L / k.EIz + connector_share(M);
    EXPECT_NEAR(rotation_log(m.rotation(7)).z(), expect, 0.01 * expect) << lam;
  }
  const double phi_p = connector_share(M_max) - M_max / k_rot;
  // (phi = log(R_a R_b^T): negative when rib B turns ahead of rib A)
  EXPECT_NEAR(-m.connector_state(0).plastic_angle, phi_p, 0.01 * phi_p);
  ramp_to(0.5 * M_max);
  const double expect = M * 2 * L / k.EIz + phi_p + M / k_rot;
  EXPECT_NEAR(rotation_log(m.rotation(7)).z(), expect, 0.01 * expect);
}

// An elasto-plastic rib (elasto_plastic.hpp) in the explicit dynamics, with the rupture
// checks off as in the pull-out's preparation: a 4-element bar pulled at a strain rate
// of 1/s (the axial wave crosses it ~300 times meanwhile) to 3 % strain, held, pushed
// back to 1.5 %, held. Its axial force follows the 1D return map's closed form: E A eps_y
// + E_t A (eps - eps_y) at 3 % (E_t = r E), E A (eps - eps_p) after unloading with the
// plastic strain eps_p = 3 % - sigma_max / E kept (1 %: the transient of the reversal,
// v / c ~ 3e-5 in strain, damped during the holds). The plastic strain is committed in
// every step, checked or not.
TEST(ExplicitDynamics, PlasticRibYieldsAndUnloadsElasticallyWithoutRuptureChecks) {
  const double L = 0.03;
  const SectionProperties sec = rectangle_section(3e-3, 1.5e-3);
  ElasticBrittleParameters mp;
  const YieldParameters y{0.01, 0.3};
  BeamModel m(straight_rib(4, L, sec), make_beam_material(mp, y));
  const double E = mp.youngs_modulus, c = std::sqrt(E / mp.density);
  const double omega = kPi * c / (2 * L);  // the bar's first axial mode (fixed-fixed ends moving)
  ExplicitBeamDynamics dyn(m, omega, false);
  dyn.set_rupture_checks(false);
  for (int comp = 0; comp < 6; ++comp) {
    dyn.prescribe_velocity(0, comp, 0.0);
    dyn.prescribe_velocity(4, comp, 0.0);
  }
  const double h = 0.5 * dyn.stable_time_step(), rate = 1.0;
  auto move = [&](double strain_change) {
    const double v = (strain_change > 0 ? 1 : -1) * rate * L;
    const long steps = static_cast<long>(std::abs(strain_change) / rate / h + 0.5);
    dyn.prescribe_velocity(4, 0, v);
    for (long s = 0; s < steps; ++s) dyn.step(h);
    dyn.prescribe_velocity(4, 0, 0.0);
    for (long s = 0; s < static_cast<long>(50 * 2 * kPi / omega / h); ++s) dyn.step(h);
  };
  move(0.03);
  const double eps1 = m.displacement(4).x() / L;
  ASSERT_NEAR(eps1, 0.03, 1e-3);
  const double s1 = E * (y.yield_strain + y.post_yield_ratio * (eps1 - y.yield_strain));
  for (int e = 0; e < 4; ++e) EXPECT_NEAR(m.axial_force(e), s1 * sec.area, 0.01 * s1 * sec.area) << e;
  const double eps_p = eps1 - s1 / E;
  for (int e = 0; e < 4; ++e) EXPECT_NEAR(m.material_state(e).plastic_strain, eps_p, 0.01 * eps_p) << e;
  move(-0.015);
  const double eps2 = m.displacement(4).x() / L;
  const double s2 = E * (eps2 - eps_p);
  for (int e = 0; e < 4; ++e) EXPECT_NEAR(m.axial_force(e), s2 * sec.area, 0.01 * s2 * sec.area) << e;
  for (int e = 0; e < 4; ++e) EXPECT_FALSE(m.broken(e));
}

// A free SSLA30 grid with rigid connectors, mass-scaled as in the pull-out app, stirred
// by random nodal velocities and left alone (no damping, no contacts): at the step the
// coupling uses, its energy stays bounded and no fibre strain grows (an integrator that
// lets the tied rotations drift apart fails this within a few thousand steps).
TEST(ExplicitDynamics, FreeGridWithRigidConnectorsStaysBounded) {
  Product p = read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA30.prm");
  p.rib_material.density *= 100;
  p.junction_material.density *= 100;
  PulloutBox box;
  box.hi = Vec3(0.2, 0.36, 0.16);
  coupling::FeGridSettings s;
  SpecimenLabels lab;
  const GridDescription g = coupling::FePulloutGrid::lay(p, box, s, 0.08, lab);
  BeamModel m(g, std::vector<std::shared_ptr<const BeamMaterial>>{std::make_shared<ElasticBrittle>(p.rib_material),
                                                                  std::make_shared<ElasticBrittle>(p.junction_material)});
  ExplicitBeamDynamics dyn(m, 0.0, true);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t n = 0; n < m.n_nodes(); ++n)
    dyn.set_velocity(static_cast<int>(n), 0.01 * Vec3(u(rng), u(rng), u(rng)), 1.0 * Vec3(u(rng), u(rng), u(rng)));
  // tied nodes start with equal tied velocities
  for (const auto& c : m.connectors()) dyn.set_velocity(c.a, dyn.velocity()[c.b], dyn.angular_velocity()[c.b]);
  const double h = 0.5 * dyn.stable_time_step();
  dyn.step(h);
  const double e0 = dyn.kinetic_energy() + m.strain_energy();
  double emax = e0, strain = 0;
  for (int k = 0; k < 20000; ++k) {
    dyn.step(h);
    emax = std::max(emax, dyn.kinetic_energy() + m.strain_energy());
  }
  for (std::size_t e = 0; e < m.n_elements(); ++e) strain = std::max(strain, m.fibre_strain(static_cast<int>(e)));
  std::printf("[ info ] free grid: energy %.3g J -> max %.3g J over 20000 steps of %.3g s, fibre strain %.3g\n", e0,
              emax, h, strain);
  EXPECT_LT(emax, 1.5 * e0);
  EXPECT_LT(strain, 0.01);
}

namespace {
// A stand-in grid for the pull-out driver: it records, at every clamp-velocity call
// (one per DEM step), whether the grid is in its settling state, and the velocity.
class RecordingGrid final : public coupling::PulloutGrid {
 public:
  std::vector<std::pair<bool, double>> calls;
  std::string model() const override { return "recording"; }
  void set_clamp_velocity(double v) override {
    calls.emplace_back(settling_, v);
    d_ += v * 1e-5;
  }
  double clamp_displacement() const override { return d_; }
  double pull_force() const override { return 0.0; }
  std::array<Vec3, 5> observation_points() const override { return ref(); }
  std::array<Vec3, 5> observation_reference() const override { return ref(); }
  void hold(bool on) override { held_ = on; }
  bool held() const override { return held_; }
  void set_rupture(bool) override {}
  void set_settling(bool on) override { settling_ = on; }
  bool settling() const override { return settling_; }
  double max_fibre_strain() const override { return 0.0; }
  int broken() const override { return 0; }
  double length_inside() const override { return 0.5; }
  double height() const override { return 0.0; }
  double half_thickness() const override { return 0.001; }
  double mass() const override { return 0.1; }
  std::string summary_line() const override { return ""; }
  std::vector<std::array<Vec3, 2>> segments() const override { return {}; }
  Vec3 contact_force() const override { return Vec3::Zero(); }
  int contacts() const override { return 0; }
  void write_vtu(const std::string&) const override {}
  void save(dem::CheckpointExtras&) const override {}
  void load(const dem::CheckpointExtras&) override {}

 private:
  static std::array<Vec3, 5> ref() {
    std::array<Vec3, 5> r;
    for (int k = 0; k < 5; ++k) r[k] = Vec3(0, 0.05 * k, 0);
    return r;
  }
  bool settling_ = false, held_ = true;
  double d_ = 0.0;
};
}  // namespace

// The settling under the block is an equilibrium phase, the pull is not: the driver puts
// the grid in its settling state (PulloutGrid::set_settling: the grid's settling damping)
// for every step of the settling, and out of it for every step of the pull, also when a
// run is stopped during the settling and resumed.
TEST(PulloutTest, GridSettlesUnderTheBlockAndIsPulledWithoutItsSettlingDamping) {
  for (const bool stop_in_settling : {false, true}) {
    PulloutBox box;
    box.hi = Vec3(0.2, 0.2, 0.2);
    dem::System sys = box_system(box, 0.2);
    sys.add_sphere(Vec3(0.1, 0.1, 0.05), 0.02, 2600);  // one stone falling to the floor
    RecordingGrid grid;
    coupling::PulloutSettings s;
    s.pull_rate = 0.1;
    s.ramp_time = 0.0;
    s.pull_distance = 1e-3;  // 100 steps of 1e-5 s
    s.record_interval = 5e-4;
    s.settle_max_time = 2e-3;  // 200 steps: still falling, so the whole limit
    s.measurement.center = Vec3(0.1, 0.1, 0.1);
    s.measurement.radius = 0.05;
    dem::CheckpointExtras at_stop;
    {
      coupling::PulloutTest test(sys, grid, s);
      long n = 0;
      const bool done = test.run({}, [&](const dem::CheckpointExtras& e) { at_stop = e; }, 0,
                                 [&] { return stop_in_settling && ++n == 50; });
      if (stop_in_settling) {
        ASSERT_FALSE(done);
        grid.set_settling(false);  // as a fresh process would build it
        coupling::PulloutTest resumed(sys, grid, s);
        resumed.resume(at_stop);
        ASSERT_TRUE(resumed.run({}, {}, 0));
      } else {
        ASSERT_TRUE(done);
      }
    }
    ASSERT_GT(grid.calls.size(), 250u);
    std::size_t settle = 0, pull = 0;
    for (const auto& [settling, v] : grid.calls) {
      if (v == 0.0 && pull == 0) {
        EXPECT_TRUE(settling);
        ++settle;
      } else {
        EXPECT_FALSE(settling) << "v = " << v;
        ++pull;
      }
    }
    EXPECT_GE(settle, 199u);
    EXPECT_GE(pull, 99u);
    EXPECT_FALSE(grid.settling());
  }
}
