// The DEM-FE coupling (coupling/grid_coupling) on problems with closed forms: a ball
// resting on a clamped rib loads it as a point load, and the rib's supports carry the
// ball's weight.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "coupling/grid_coupling.hpp"
#include "dem/checkpoint.hpp"
#include "dem/linear_contact.hpp"
#include "fem/elastic_brittle.hpp"
#include "fem/elasto_plastic.hpp"
#include "fem/grid_generator.hpp"
#include "fem/product_file.hpp"
#include "fixtures.hpp"

using namespace bg;
using namespace bg::fem;

namespace {
std::unique_ptr<dem::ContactModel> law(double kn) {
  dem::LinearContactParameters p;
  p.kn = kn;
  p.ks = 0.5 * kn;
  p.friction = 0.6;
  return std::make_unique<dem::LinearContact>(p);
}
}  // namespace

// A 10 mm ball (2600 kg/m^3) dropped onto the middle of a 100 mm rib (5 x 2 mm,
// E = 3 GPa) clamped at both ends comes to rest (local damping on the ball, mass
// damping on the rib); then the clamps' reactions carry its weight m g (0.5 %: the
// residual motion), the mid-span deflects by the fixed-fixed point-load value
// P L^3 / (192 E I) (1.5 %: shear deformation, about 0.3 % at L/h = 50; measured
// +0.5 %), and the ball sits one contact overlap m g / kn into it.
// The rib has its real density: a rib node (9e-5 kg) on the contact spring
// (kn = 1e5 N/m) oscillates at 3.3e4 rad/s, which the grid's sub-steps resolve because
// the contact is recomputed at each of them (with the force held over the DEM step
// instead, the ball chattered and never settled).
TEST(GridCoupling, BallRestingOnAClampedRib) {
  const double L = 0.1, r = 0.01, rho = 2600.0, kn = 1e5, g = 9.81;
  const SectionProperties sec = rectangle_section(5e-3, 2e-3);
  const GridDescription grid = straight_rib(10, L, sec);
  ElasticBrittleParameters mp;
  mp.density = 900.0;  // polypropylene, the real (light) rib
  auto mat = std::make_shared<ElasticBrittle>(mp);
  BeamModel model(grid, mat);
  ExplicitBeamDynamics dyn(model, 300.0);
  for (int node : {0, 10})
    for (int c = 0; c < 6; ++c) dyn.prescribe_velocity(node, c, 0.0);
  dem::SystemSettings st;
  st.dt = 2e-5;
  st.local_damping = 0.7;
  dem::System sys(st);
  sys.add_contact_model(law(kn));
  sys.gravity() = dem::GravitySchedule::constant(g);
  const int ball = sys.add_sphere(Vec3(0.5 * L, 0, 1e-3 + r + 1e-4), r, rho);
  coupling::GridCoupling coupling(sys, model, dyn, grid, law(kn));
  // the count the steps will take, known before the first (what a run reports when the
  // grid is laid): dt over the grid's stable sub-step, rounded up
  const int predicted = coupling.substeps_when_free();
  EXPECT_EQ(predicted, static_cast<int>(std::ceil(st.dt / coupling.grid_time_step())));
  coupling.run(25000);  // 0.5 s; at rest (kinetic energy of the rib ~1e-14 J) from ~0.2 s
  const double m = sys.body_mass()[ball], P = m * g;
  std::vector<Vec3> fi, mi;
  model.nodal_internal_forces(fi, mi);
  EXPECT_NEAR(fi[0].z() + fi[10].z(), P, 5e-3 * P);  // at a clamp the reaction is its internal force
  const double EI = mat->stiffness(sec).EIy;
  const double w = P * L * L * L / (192 * EI);
  EXPECT_NEAR(-model.displacement(5).z(), w, 0.015 * w);
  const double top = model.position(5).z() + 1e-3;
  EXPECT_NEAR(sys.body_position()[ball].z(), top + r - P / kn, 0.05 * P / kn);
  EXPECT_EQ(coupling.contact().contacts().size(), 1u);
  EXPECT_GT(coupling.substeps(), 1);
  EXPECT_EQ(coupling.substeps(), predicted);
  EXPECT_LT(coupling.candidate_list_builds(), 2500);  // the broad phase is kept over many steps
  std::printf("[ info ] ball on rib: deflection %.4g m (closed form %.4g), %d FE sub-steps per DEM step, "
              "%ld candidate lists in 25000 steps\n",
              -model.displacement(5).z(), w, coupling.substeps(), coupling.candidate_list_builds());
}

// The coupled energy balance closes: with no damping anywhere, a ball dropped 2 mm onto
// the clamped rib bounces on it; the ball's kinetic and potential energy, the contact
// spring's energy and the rib's strain and kinetic energy sum to the initial energy
// within 2 % of the energy the drop converts (m g 2 mm) over 0.1 s, several impacts
// (leapfrog energies, measured with half-step velocities, fluctuate by O(dt)); and
// halving the DEM step changes the ball's height history by under 1 % of the drop.
TEST(GridCoupling, EnergyBalanceOfABallBouncingOnARib) {
  const double L = 0.1, r = 0.01, rho = 2600.0, kn = 1e5, g = 9.81, drop = 2e-3;
  const SectionProperties sec = rectangle_section(5e-3, 2e-3);
  const GridDescription grid = straight_rib(10, L, sec);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  std::vector<double> heights[2];
  for (int run = 0; run < 2; ++run) {
    BeamModel model(grid, mat);
    ExplicitBeamDynamics dyn(model, 0.0);
    for (int node : {0, 10})
      for (int c = 0; c < 6; ++c) dyn.prescribe_velocity(node, c, 0.0);
    dem::SystemSettings st;
    st.dt = run == 0 ? 2e-5 : 1e-5;
    st.local_damping = 0.0;
    dem::System sys(st);
    sys.add_contact_model(law(kn));
    sys.gravity() = dem::GravitySchedule::constant(g);
    const int ball = sys.add_sphere(Vec3(0.5 * L, 0, 1e-3 + r + drop), r, rho);
    coupling::GridCoupling coupling(sys, model, dyn, grid, law(kn));
    const double m = sys.body_mass()[ball];
    auto energy = [&] {
      double e = sys.kinetic_energy() + m * g * sys.body_position()[ball].z() + model.strain_energy() +
                 dyn.kinetic_energy();
      for (const auto& c : coupling.contact().contacts()) e += 0.5 * kn * c.overlap * c.overlap;
      return e;
    };
    const double e0 = energy(), scale = m * g * drop;
    double worst = 0.0;
    int contact_steps = 0;
    const long steps = static_cast<long>(0.1 / st.dt), every = static_cast<long>(1e-4 / st.dt);
    for (long k = 0; k < steps; ++k) {
      coupling.step();
      if (!coupling.contact().contacts().empty()) ++contact_steps;
      worst = std::max(worst, std::abs(energy() - e0));
      if ((k + 1) % every == 0) heights[run].push_back(sys.body_position()[ball].z());
    }
    EXPECT_GT(contact_steps, steps / 10) << run;  // it did hit the rib, repeatedly
    EXPECT_LT(worst, 0.02 * scale) << run;
    std::printf("[ info ] bouncing ball, dt %.0e s: largest energy error %.3g of m g h\n", st.dt, worst / scale);
  }
  ASSERT_EQ(heights[0].size(), heights[1].size());
  double diff = 0.0;
  for (std::size_t k = 0; k < heights[0].size(); ++k) diff = std::max(diff, std::abs(heights[0][k] - heights[1][k]));
  EXPECT_LT(diff, 0.01 * drop);
}

// Contact surfaces of a real specimen: on SSLA20's 0.7 x 0.4 m grid (7 x 11 junctions)
// every straight line of ribs with its junction arms is one surface: 7 longitudinal and
// 11 transverse lines; on TX130, transverse and diagonal lines in three directions.
TEST(GridCoupling, ContactSurfacesAreTheStraightLinesOfRibs) {
  const Product p = read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm");
  SpecimenLabels lab;
  const GridDescription g = generate_specimen(p, SpecimenSize{}, lab);
  const std::vector<int> s = coupling::contact_surfaces(g);
  ASSERT_EQ(s.size(), g.elements.size());
  EXPECT_EQ(*std::max_element(s.begin(), s.end()) + 1, 7 + 11);
  for (std::size_t e = 0; e < g.elements.size(); ++e) {  // a surface is straight
    const Vec3 t = (g.nodes[g.elements[e].n2].x - g.nodes[g.elements[e].n1].x).normalized();
    EXPECT_TRUE(std::abs(t.x()) > 0.999 || std::abs(t.y()) > 0.999) << e;
  }
  const Product tx = read_product(std::string(BG_SOURCE_DIR) + "/meshes/TX130.prm");
  SpecimenLabels lt;
  const GridDescription gt = generate_specimen(tx, SpecimenSize{}, lt);
  const std::vector<int> st = coupling::contact_surfaces(gt);
  std::vector<std::set<int>> by_direction(3);
  for (std::size_t e = 0; e < gt.elements.size(); ++e) {
    const Vec3 t = (gt.nodes[gt.elements[e].n2].x - gt.nodes[gt.elements[e].n1].x).normalized();
    const int d = std::abs(t.x()) < 0.01 ? 0 : t.x() * t.y() > 0 ? 1 : 2;
    by_direction[d].insert(st[e]);
  }
  for (int d = 0; d < 3; ++d) EXPECT_GT(by_direction[d].size(), 3u) << d;
  for (int a = 0; a < 3; ++a)  // no surface turns a corner
    for (int b = a + 1; b < 3; ++b)
      for (int q : by_direction[a]) EXPECT_EQ(by_direction[b].count(q), 0u);
}

// The DEM's critical time step knows the grid: with the coupling installed, a sphere's
// bound sqrt(I / (k r^2)) = sqrt(0.4 m / k) (the rotational one, below sqrt(m / k)) uses
// the sphere-rib law's stiffness when it is the stiffest (here 100x the particle law),
// and a time step above it is refused.
TEST(GridCoupling, CriticalTimeStepIncludesTheRibContact) {
  const SectionProperties sec = rectangle_section(5e-3, 2e-3);
  const GridDescription grid = straight_rib(4, 0.1, sec);
  BeamModel model(grid, std::make_shared<ElasticBrittle>(ElasticBrittleParameters{}));
  ExplicitBeamDynamics dyn(model);
  dem::SystemSettings st;
  st.dt = 1e-4;
  dem::System sys(st);
  sys.add_contact_model(law(1e5));
  const int ball = sys.add_sphere(Vec3(0.05, 0, 0.02), 0.01, 2600.0);
  const double alone = sys.critical_time_step();
  EXPECT_NEAR(alone, std::sqrt(0.4 * sys.body_mass()[ball] / 1e5), 1e-12);
  {
    coupling::GridCoupling coupling(sys, model, dyn, grid, law(1e7));
    EXPECT_NEAR(sys.critical_time_step(), std::sqrt(0.4 * sys.body_mass()[ball] / 1e7), 1e-12);
    EXPECT_THROW(sys.check_time_step(), std::invalid_argument);
  }
  EXPECT_EQ(sys.critical_time_step(), alone);  // uninstalled with the coupling
}

// A checkpointed coupled run resumes bitwise: a ball thrown obliquely onto the rib
// (friction, shear springs in the history), run to a step k at which it touches the rib,
// saved (DEM checkpoint + the grid's state in its extras), loaded into a fresh system,
// grid and coupling, and run 1500 more steps, ends with the ball and every node where
// the uninterrupted run of k + 1500 steps has them, bit for bit.
TEST(GridCoupling, CheckpointedCoupledRunResumesBitwise) {
  const SectionProperties sec = rectangle_section(5e-3, 2e-3);
  const GridDescription grid = straight_rib(10, 0.1, sec);
  auto mat = std::make_shared<ElasticBrittle>(ElasticBrittleParameters{});
  dem::SystemSettings st;
  st.dt = 2e-5;
  struct Run {
    std::unique_ptr<BeamModel> model;
    std::unique_ptr<ExplicitBeamDynamics> dyn;
    std::unique_ptr<dem::System> sys;
    std::unique_ptr<coupling::GridCoupling> coupling;
  };
  auto make = [&](bool add_ball) {
    Run r;
    r.model = std::make_unique<BeamModel>(grid, mat);
    r.dyn = std::make_unique<ExplicitBeamDynamics>(*r.model, 50.0);
    for (int node : {0, 10})
      for (int c = 0; c < 6; ++c) r.dyn->prescribe_velocity(node, c, 0.0);
    r.sys = std::make_unique<dem::System>(st);
    r.sys->add_contact_model(law(1e5));
    r.sys->gravity() = dem::GravitySchedule::constant(9.81);
    if (add_ball) r.sys->add_sphere(Vec3(0.04, 0.001, 0.0115), 0.01, 2600.0, Vec3(0.05, 0.02, -0.1));
    r.coupling = std::make_unique<coupling::GridCoupling>(*r.sys, *r.model, *r.dyn, grid, law(1e5));
    return r;
  };
  // stop the first part at a step with the ball on the rib (a shear spring to carry)
  Run first = make(true);
  first.coupling->run(1000);
  long k = 1000;
  while (first.coupling->contact().history().empty() && k < 20000) {
    first.coupling->step();
    ++k;
  }
  ASSERT_FALSE(first.coupling->contact().history().empty());
  ASSERT_GT(first.coupling->contact().history().begin()->second.fs.norm(), 0.0);
  Run whole = make(true);
  whole.coupling->run(k + 1500);
  const std::string file = std::string(BG_BINARY_DIR) + "/coupled_resume.h5";
  dem::CheckpointExtras ex;
  first.coupling->save(ex);
  dem::Checkpoint::save(*first.sys, file, ex);
  Run second = make(false);
  dem::CheckpointExtras in;
  dem::Checkpoint::load(*second.sys, file, &in);
  second.coupling->load(in);
  second.coupling->run(1500);
  EXPECT_EQ(second.sys->body_position()[0], whole.sys->body_position()[0]);
  EXPECT_EQ(second.sys->body_velocity()[0], whole.sys->body_velocity()[0]);
  for (int n = 0; n <= 10; ++n) EXPECT_EQ(second.model->position(n), whole.model->position(n)) << n;
  EXPECT_EQ(second.dyn->time(), whole.dyn->time());
  dem::CheckpointExtras bad;
  EXPECT_THROW(second.coupling->load(bad), std::runtime_error);
}

// The plastic state goes through a checkpoint: elasto-plastic ribs' plastic strain and
// hardening and a yielding junction's plastic angle, set by hand, saved with the grid's
// state and loaded into a fresh model come back exactly; a checkpoint written before
// these arrays existed loads as an elastic grid's (zero plastic state).
TEST(GridCoupling, CheckpointKeepsThePlasticState) {
  const SectionProperties sec = rectangle_section(3e-3, 1.5e-3);
  GridDescription grid = connector_chain(0.03, sec);
  grid.connectors.push_back({3, 4, Vec3::UnitZ(), 0.5, 1e6, 0.0, {0.01, 0.3}});
  auto mat = make_beam_material(ElasticBrittleParameters{}, YieldParameters{0.01, 0.3});
  auto make = [&](std::unique_ptr<BeamModel>& model, std::unique_ptr<ExplicitBeamDynamics>& dyn,
                  std::unique_ptr<dem::System>& sys) {
    model = std::make_unique<BeamModel>(grid, mat);
    dyn = std::make_unique<ExplicitBeamDynamics>(*model, 0.0, true);
    sys = std::make_unique<dem::System>(dem::SystemSettings{});
    sys->add_contact_model(law(1e5));
    return std::make_unique<coupling::GridCoupling>(*sys, *model, *dyn, grid, law(1e5));
  };
  std::unique_ptr<BeamModel> m1, m2;
  std::unique_ptr<ExplicitBeamDynamics> d1, d2;
  std::unique_ptr<dem::System> s1, s2;
  auto c1 = make(m1, d1, s1);
  for (int e = 0; e < static_cast<int>(m1->n_elements()); ++e) {
    ElementMaterialState st;
    st.plastic_strain = 1e-3 * (e + 1) / 3.0;
    st.hardening = 2e-3 * (e + 1) / 7.0;
    st.max_fibre_strain = 0.02 + 1e-3 * e;
    m1->set_material_state(e, st);
  }
  m1->set_connector_state(0, {-0.0123456789, 0.0234567891});
  dem::CheckpointExtras ex;
  c1->save(ex);
  auto c2 = make(m2, d2, s2);
  c2->load(ex);
  for (int e = 0; e < static_cast<int>(m1->n_elements()); ++e) {
    EXPECT_EQ(m2->material_state(e).plastic_strain, m1->material_state(e).plastic_strain) << e;
    EXPECT_EQ(m2->material_state(e).hardening, m1->material_state(e).hardening) << e;
    EXPECT_EQ(m2->material_state(e).max_fibre_strain, m1->material_state(e).max_fibre_strain) << e;
  }
  EXPECT_EQ(m2->connector_state(0).plastic_angle, -0.0123456789);
  EXPECT_EQ(m2->connector_state(0).hardening, 0.0234567891);
  ex.arrays.erase("grid_plastic");
  ex.arrays.erase("grid_connector_plastic");
  std::unique_ptr<BeamModel> m3;
  std::unique_ptr<ExplicitBeamDynamics> d3;
  std::unique_ptr<dem::System> s3;
  auto c3 = make(m3, d3, s3);
  c3->load(ex);
  EXPECT_EQ(m3->material_state(1).plastic_strain, 0.0);
  EXPECT_EQ(m3->material_state(1).max_fibre_strain, m1->material_state(1).max_fibre_strain);
  EXPECT_EQ(m3->connector_state(0).plastic_angle, 0.0);
}

// The grid's contacts enter the DEM network's stable step as springs to ground: a ball
// resting on the rib (the sphere-rib law 100x stiffer than the particle law) has the
// stable step of the same ball on a wall with that law (1e-3: the rib's contact point is
// on the box surface, the wall's halfway into the overlap, so their arms differ by
// delta / 2 = 5e-4 of the radius; measured 3.6e-4).
TEST(GridCoupling, StableTimeStepSeesTheRibContacts) {
  const SectionProperties sec = rectangle_section(5e-3, 2e-3);
  const GridDescription grid = straight_rib(10, 0.1, sec);
  BeamModel model(grid, std::make_shared<ElasticBrittle>(ElasticBrittleParameters{}));
  ExplicitBeamDynamics dyn(model);
  for (int n = 0; n <= 10; ++n)
    for (int c = 0; c < 6; ++c) dyn.prescribe_velocity(n, c, 0.0);  // a rigid rib
  dem::SystemSettings st;
  st.dt = 1e-6;
  dem::System sys(st);
  sys.add_contact_model(law(1e5));
  sys.add_sphere(Vec3(0.05, 0, 0.011 - 1e-5), 0.01, 2600.0);
  coupling::GridCoupling coupling(sys, model, dyn, grid, law(1e7));
  coupling.step();
  ASSERT_EQ(coupling.contact().contacts().size(), 1u);
  const double on_rib = sys.stable_time_step();
  dem::System ref(st);
  ref.add_contact_model(law(1e5));
  const int wall_model = ref.add_contact_model(law(1e7));
  dem::Wall w;
  w.model = wall_model;
  w.center = Vec3(0.05, 0, 0.001);
  w.half_a = w.half_b = 0.05;
  ref.add_wall(w);
  ref.add_sphere(sys.body_position()[0], 0.01, 2600.0);
  ref.step();
  ASSERT_EQ(ref.n_wall_contacts(), 1u);
  EXPECT_NEAR(on_rib, ref.stable_time_step(), 1e-3 * on_rib);
  EXPECT_LT(on_rib, 0.5 * std::sqrt(sys.body_mass()[0] / 1e5));  // the stiff rib law governs
}

// The coupled step's loops run on the threads (element forces, node updates, rigid
// junction pairs, the sphere-rib narrow phase) and each writes only its own node, pair
// or sphere; the contacts are then applied in sphere order. So one and two threads give
// bitwise the same grid and the same balls: 24 balls (apart, so no ball-ball contact
// whose DEM sums could differ), too big for the apertures, dropped on an SSLA20
// specimen with its junction connectors, 1500 steps.
TEST(GridCoupling, OneAndTwoThreadsGiveBitwiseTheSameCoupledRun) {
  const Product p = read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm");
  SpecimenLabels lab;
  const GridDescription g = generate_specimen(p, SpecimenSize{}, lab);
  ASSERT_FALSE(g.connectors.empty());
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (const auto& n : g.nodes) {
    lo = lo.cwiseMin(n.x);
    hi = hi.cwiseMax(n.x);
  }
  ElasticBrittleParameters r = p.rib_material, j = p.junction_material;
  r.density *= 100;
  j.density *= 100;
  struct Run {
    std::unique_ptr<BeamModel> model;
    std::unique_ptr<ExplicitBeamDynamics> dyn;
    std::unique_ptr<dem::System> sys;
    std::unique_ptr<coupling::GridCoupling> coupling;
    std::set<int> touched;  // balls that met the grid
  };
  auto run = [&](int threads) {
    Run q;
    q.model = std::make_unique<BeamModel>(
        g, std::vector<std::shared_ptr<const BeamMaterial>>{std::make_shared<ElasticBrittle>(r),
                                                            std::make_shared<ElasticBrittle>(j)});
    q.dyn = std::make_unique<ExplicitBeamDynamics>(*q.model, 20.0, true);
    q.dyn->set_threads(threads);
    for (int n : lab.clamp_nodes)
      for (int c = 0; c < 6; ++c) q.dyn->prescribe_velocity(n, c, 0.0);
    dem::SystemSettings st;
    st.dt = 5e-6;
    st.threads = threads;
    q.sys = std::make_unique<dem::System>(st);
    q.sys->add_contact_model(law(1e6));
    q.sys->gravity() = dem::GravitySchedule::constant(9.81);
    for (int k = 0; k < 24; ++k) {  // a 6 x 4 lattice, 40 mm balls, a little off the ribs' lines
      const double x = lo.x() + (0.5 + k % 6) / 6.0 * (hi.x() - lo.x()) + 0.003 * (k % 5);
      const double y = lo.y() + (0.5 + k / 6) / 4.0 * (hi.y() - lo.y()) + 0.002 * (k % 3);
      q.sys->add_sphere(Vec3(x, y, hi.z() + 0.041), 0.04, 2600.0, Vec3(0.01 * (k % 4), 0.0, -0.5));
    }
    q.coupling = std::make_unique<coupling::GridCoupling>(*q.sys, *q.model, *q.dyn, g, law(1e6));
    for (int k = 0; k < 1500; ++k) {
      q.coupling->step();
      for (const auto& c : q.coupling->contact().contacts()) q.touched.insert(c.sphere);
    }
    return q;
  };
  const Run one = run(1), two = run(2);
  EXPECT_GE(one.touched.size(), 18u);  // most balls reached the grid (measured 21)
  EXPECT_GT(one.model->displacement(lab.junction_nodes[lab.junction_nodes.size() / 2]).norm(), 0.0);
  for (std::size_t n = 0; n < g.nodes.size(); ++n) {
    ASSERT_EQ(one.model->position(static_cast<int>(n)), two.model->position(static_cast<int>(n))) << n;
    ASSERT_EQ(one.model->rotation(static_cast<int>(n)), two.model->rotation(static_cast<int>(n))) << n;
  }
  for (std::size_t b = 0; b < one.sys->body_position().size(); ++b) {
    EXPECT_EQ(one.sys->body_position()[b], two.sys->body_position()[b]) << b;
    EXPECT_EQ(one.sys->body_omega()[b], two.sys->body_omega()[b]) << b;
  }
  EXPECT_EQ(one.coupling->contact().contacts().size(), two.coupling->contact().contacts().size());
}
