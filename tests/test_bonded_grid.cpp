// The bonded-ball rib (coupling/bonded_grid) and its single rib test in bonded form,
// against the closed forms of its bond network.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "coupling/bonded_calibration.hpp"
#include "coupling/bonded_grid.hpp"
#include "coupling/bonded_pullout_grid.hpp"
#include "coupling/fe_grid_shape.hpp"
#include "coupling/fe_pullout_grid.hpp"
#include "fem/elasto_plastic.hpp"
#include "dem/linear_contact.hpp"
#include "fem/product_file.hpp"
#include "app_runner.hpp"

using namespace bg;
using namespace bg::coupling;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

// Layout: rows x layers chains of touching balls spanning the rib exactly (end-ball
// centres at its ends), radii from the end radius at the ends to the mid radius at the
// centre (to the scaling that makes them span), every touching pair bonded once: along
// and across the rib with the rib's type, between the layers with the Z type. (Off the
// centre row the chains zigzag slightly as the radius changes: gaps up to ~3e-7 m,
// 3e-4 of a radius, between balls along them.)
TEST(BondedGrid, RibLayoutAndBonds) {
  dem::System sys;
  sys.add_contact_model(std::make_unique<dem::LinearContact>(dem::LinearContactParameters{}));
  BondedGridOptions o = table2_options();
  o.rows = 3;
  const auto types = add_bond_types(sys, o);
  const double L = 0.053;
  const BondedRib rib = add_bonded_rib(sys, Eigen::Vector3d::Zero(), Eigen::Vector3d(L, 0, 0), o,
                                       types.ld, types.z);
  const int per_section = o.rows * o.layers;
  const int n = static_cast<int>(rib.bodies.size()) / per_section;
  ASSERT_EQ(static_cast<int>(rib.bodies.size()), n * per_section);
  EXPECT_NEAR(n, std::lround(L / (o.end_radius + o.mid_radius)) + 1, 1);
  EXPECT_EQ(rib.n_bonds, per_section * (n - 1) + n * (o.rows - 1) * o.layers + n * o.rows * (o.layers - 1));
  const auto& x = sys.body_position();
  const auto& r = sys.sphere_radius();
  EXPECT_NEAR(x[rib.start_balls[0]].x(), 0.0, 1e-15);
  EXPECT_NEAR(x[rib.end_balls[0]].x(), L, 1e-12);
  const double r_end = r[rib.start_balls[0]], r_mid = r[rib.bodies[(n / 2) * per_section]];
  EXPECT_NEAR(r_mid / r_end, o.mid_radius / o.end_radius, 0.05);
  for (const auto& b : sys.bonds()) {  // every bond joins touching balls
    const double gap = (x[sys.sphere_body()[b.j]] - x[sys.sphere_body()[b.i]]).norm() - r[b.i] - r[b.j];
    EXPECT_LT(std::abs(gap), 1e-3 * o.mid_radius);
    const bool vertical = std::abs((x[b.j] - x[b.i]).normalized().z()) > 0.9;
    EXPECT_EQ(b.type, vertical ? types.z : types.ld);
  }
}

// The single rib test in bonded form with Table 2's LD bonds: pure tension loads only
// the rows x layers chains along the rib, each n - 1 bonds in series, so
// F = rows layers kn A L / (n - 1) * strain; the rib fails when one bond reaches sigma_c,
// at F = rows layers sigma_c A and strain (n - 1) sigma_c / (kn L). Tolerances 2 %: the
// curve is sampled every 2 % of the failure strain, and the held grip lags the pulled
// one by the quasi-static error of the pull (measured below 1 % at this rate).
TEST(BondedGrid, SingleRibTestMatchesTheBondSeries) {
  BondedGridOptions o = table2_options();
  BondedTestSettings s;
  s.rib_length = 0.01;
  s.strain_rate = 2.0;
  s.max_strain = 0.25;
  s.samples = 60;
  const BondedCurve c = bonded_single_rib_test(o, s);
  const int per_section = o.rows * o.layers;
  const int n = c.balls / per_section;
  const double A = kPi * o.ld.radius * o.ld.radius;
  const double slope = per_section * o.ld.kn * A * s.rib_length / (n - 1);
  // elastic part, at 10 % strain
  std::size_t k = 0;
  while (k + 1 < c.strain.size() && c.strain[k] < 0.1) ++k;
  EXPECT_NEAR(c.force[k] / c.strain[k], slope, 0.02 * slope);
  EXPECT_NEAR(c.peak, per_section * o.ld.tensile_strength * A, 0.02 * per_section * o.ld.tensile_strength * A);
  const double eps_f = (n - 1) * o.ld.tensile_strength / (o.ld.kn * s.rib_length);
  EXPECT_NEAR(c.strain_at_peak, eps_f, 0.02 * eps_f);
  EXPECT_GT(c.broken_bonds, 0);
  EXPECT_LT(c.force.back(), 0.02 * c.peak);
}

// The transverse rib's test (transverse_rib_options: the TD bonds as the LD set) is the
// same bond series with Table 2's TD set: 180 times softer than the FE transverse rib
// (E A ~ 90 N against 16 kN), it does not fail by 25 % strain (its bonds would at
// (n - 1) sigma_c / (kn L), ~2). Its bonds (kn A = 1.3e4 N/m) are 80 times softer than
// the ball contacts (1e6 N/m) that form as the rows straighten: the test's step must
// respect the contacts too (it blew up at 0.25 % strain on the bonds' step alone).
TEST(BondedGrid, TransverseRibOfTable2IsTheSoftTdBondSeries) {
  const BondedGridOptions o = table2_options();
  BondedTestSettings s;
  s.strain_rate = 2.0;
  s.max_strain = 0.25;
  s.samples = 50;
  const BondedCurve c = bonded_single_rib_test(transverse_rib_options(o), s);
  const int per_section = o.rows * o.layers;
  const int n = c.balls / per_section;
  const double A = kPi * o.td.radius * o.td.radius;
  const double slope = per_section * o.td.kn * A * s.rib_length / (n - 1);
  std::size_t k = 0;
  while (k + 1 < c.strain.size() && c.strain[k] < 0.1) ++k;
  EXPECT_NEAR(c.force[k] / c.strain[k], slope, 0.02 * slope);
  EXPECT_NEAR(c.force.back() / c.strain.back(), slope, 0.03 * slope);
  EXPECT_EQ(c.broken_bonds, 0);
  EXPECT_NEAR(c.strain.back(), 0.25, 0.01);
  std::printf("[ info ] Table 2 transverse rib: E A = %.0f N\n", slope);
}

// The bonded SSLA20 specimen uses the FE generator's lattice: one junction block per FE
// junction (77 on the 0.7 x 0.4 m specimen), one bonded rib per FE rib (136), the clamp
// balls are the front row's junction blocks, and A..E sit on the FE observation
// junctions. Every rib end is bonded to its junction block (no loose rib).
TEST(BondedGrid, SquareSpecimenFollowsTheFeLattice) {
  dem::System sys;
  sys.add_contact_model(std::make_unique<dem::LinearContact>(dem::LinearContactParameters{}));
  const fem::Product p = fem::read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm");
  BondedGridOptions o = table2_options();
  o.junction_rows = junction_rows_for(p, o);  // 12 mm blocks: 6 x 6 balls
  EXPECT_EQ(o.junction_rows, 6);
  const BondedSpecimen b = build_bonded_specimen(sys, p, fem::SpecimenSize{}, o);
  EXPECT_EQ(b.junction_balls.size(), 77u);
  EXPECT_EQ(b.ribs.size(), 136u);
  const int block = o.junction_rows * o.junction_rows * o.layers;
  EXPECT_EQ(b.clamp_balls.size(), 7u * block);
  for (int k = 0; k < 5; ++k) ASSERT_GE(b.observation[k], 0);
  EXPECT_NEAR(sys.body_position()[b.observation[0]].x() - sys.body_position()[b.observation[1]].x(), 0.065,
              1e-9);
  // every ball is bonded to at least two others (a connected grid, no loose ends)
  std::vector<int> degree(sys.n_bodies(), 0);
  for (const auto& bd : sys.bonds()) {
    ++degree[sys.sphere_body()[bd.i]];
    ++degree[sys.sphere_body()[bd.j]];
  }
  for (std::size_t k = 0; k < degree.size(); ++k) EXPECT_GE(degree[k], 2) << k;
  std::printf("[ info ] bonded SSLA20 specimen: %d balls, %d bonds (%.0f balls per aperture)\n",
              b.balls, b.bonds, b.balls / (10.0 * 6.0));
}

// The single junction test in bonded form (three junction blocks, two ribs, the middle
// block's cut transverse ribs): every section of the load path has rows x layers = 4
// bonds in parallel, so the specimen fails when one of them reaches sigma_c, at
// 4 sigma_c A (2 %, the sampling), and the force then drops.
TEST(BondedGrid, SingleJunctionTestFailsAtTheParallelBondStrength) {
  BondedGridOptions o = table2_options();
  BondedTestSettings s;
  s.strain_rate = 2.0;
  s.max_strain = 0.3;
  const BondedCurve c = bonded_single_junction_test(o, s, 0.02);
  const double strength = 4 * o.ld.tensile_strength * kPi * o.ld.radius * o.ld.radius;
  EXPECT_NEAR(c.peak, strength, 0.02 * strength);
  EXPECT_GT(c.broken_bonds, 0);
  EXPECT_LT(c.force.back(), 0.02 * c.peak);
}

// Junction blocks deeper than the ribs (junction layers, for products whose junctions
// are thicker than their ribs: SSLA30's 6.5 mm against 1.3-2 mm): one rib layer and a
// three-layer block of 6 x 6 balls. The block has 3 x 36 balls, 3 x 60 in-plane bonds
// (junction type) and 2 x 36 Z bonds; the ribs sit at its mid-depth and each of their
// end balls is bonded to one ball of its middle layer. In the single junction test every
// section of the load path then has rows x 1 = 2 bonds in parallel: it fails at
// 2 sigma_c A (2 %, the sampling), half the two-layer grid's strength.
TEST(BondedGrid, DeeperJunctionBlocksCarryOneLayerRibsAtMidDepth) {
  dem::System sys;
  sys.add_contact_model(std::make_unique<dem::LinearContact>(dem::LinearContactParameters{}));
  const fem::Product p = fem::read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA30.prm");
  BondedGridOptions o = table2_options();
  o.layers = 1;
  o.junction_layers = 3;
  o.junction_rows = junction_rows_for(p, o);
  ASSERT_EQ(o.junction_rows, 6);
  EXPECT_EQ(junction_layers_of(o), 3);
  const auto types = add_bond_types(sys, o);
  const std::vector<int> block = add_bonded_junction(sys, Eigen::Vector3d::Zero(), o, types.junction, types.z);
  ASSERT_EQ(block.size(), 108u);
  int plane = 0, z = 0;
  for (const auto& b : sys.bonds()) (b.type == types.z ? z : plane) += 1;
  EXPECT_EQ(plane, 180);
  EXPECT_EQ(z, 72);
  const auto& x = sys.body_position();
  double zmin = 1e9, zmax = -1e9;
  for (int b : block) zmin = std::min(zmin, x[b].z()), zmax = std::max(zmax, x[b].z());
  EXPECT_NEAR(zmax - zmin, 4 * o.end_radius, 1e-12);
  // a rib from this block's +x side, placed and joined as the specimen builder does
  const Eigen::Vector3d cb(p.pitch_x, 0, 0);
  const auto [ra, rb] = place_rib(sys, block, Eigen::Vector3d::Zero(), {}, cb, o);
  const BondedRib rib = add_bonded_rib(sys, ra, rb, o, types.ld, types.z);
  for (int b : rib.bodies) EXPECT_NEAR(x[b].z(), 0.0, 1e-12);
  const std::size_t before = sys.bonds().size();
  EXPECT_EQ(bond_rib_to_block(sys, rib.start_balls, block, types.junction), o.rows);
  for (std::size_t k = before; k < sys.bonds().size(); ++k) {
    EXPECT_NEAR(x[sys.sphere_body()[sys.bonds()[k].i]].z(), 0.0, 1e-12);
    EXPECT_NEAR(x[sys.sphere_body()[sys.bonds()[k].j]].z(), 0.0, 1e-12);
  }

  BondedTestSettings s;
  s.strain_rate = 2.0;
  s.max_strain = 0.3;
  o.junction_rows = 2;  // the test's own blocks, as the two-layer test above
  const BondedCurve c = bonded_single_junction_test(o, s, 0.02);
  const double strength = 2 * o.ld.tensile_strength * kPi * o.ld.radius * o.ld.radius;
  EXPECT_NEAR(c.peak, strength, 0.02 * strength);
  EXPECT_GT(c.broken_bonds, 0);
}

// The in-plane rotation test in bonded form: turning the junction block bends its four
// gripped ribs; the moment grows with the angle, and, since Table 2's shear stiffness is
// negligible (ks = 5e5 Pa/m), the in-plane stiffness comes from the normal springs only:
// doubling kn doubles the slope (within 5 %: the shear springs and the quasi-static lag).
TEST(BondedGrid, InPlaneRotationScalesWithTheNormalStiffness) {
  BondedTestSettings s;
  s.samples = 10;
  BondedGridOptions o = table2_options();
  const BondedRotationCurve a = bonded_in_plane_rotation_test(o, s, 0.065, 0.065, 0.2, 1.0, 1.0);
  for (std::size_t k = 1; k < a.force.size(); ++k) EXPECT_GT(a.force[k], a.force[k - 1]) << k;
  EXPECT_GT(a.slope, 0.0);
  o.ld.kn *= 2;
  o.td.kn *= 2;
  o.z.kn *= 2;
  o.junction.kn *= 2;
  const BondedRotationCurve b = bonded_in_plane_rotation_test(o, s, 0.065, 0.065, 0.2, 1.0, 1.0);
  EXPECT_NEAR(b.slope / a.slope, 2.0, 0.1);
}

// A recalibrated LD set brings the bonded rib onto the paper's target: after the
// rescaling of kn and sigma_c, the check run fails at 1.37 kN (2 %) and 10.5 % strain
// (3 %: the curve's sampling, 0.4 % strain, and the quasi-static lag).
TEST(BondedGrid, RecalibratedBondsMeetTheRibTarget) {
  BondedTestSettings s;
  s.rib_length = 0.01;
  s.strain_rate = 2.0;
  s.max_strain = 0.3;
  s.samples = 75;
  const BondRecalibration r = recalibrate_ld_bonds(table2_options(), s, 1370.0, 0.105);
  EXPECT_NEAR(r.check.peak, 1370.0, 0.02 * 1370.0);
  EXPECT_NEAR(r.check.strain_at_peak, 0.105, 0.03 * 0.105);
  EXPECT_GT(r.options.ld.kn, table2_options().ld.kn);  // the published set is too soft here
}

// Triangular apertures (TX130) in bonded form, on the FE generator's lattice: one
// junction block per FE junction and one bonded rib per FE rib, in the three directions
// (transverse along y, diagonals at +-60 degrees to it); blocks as wide as the product's
// junction. No two balls overlap (the ribs start where their end balls first touch the
// block), every rib end is bonded to its block by at least one bond per end ball, and
// the grid is connected.
TEST(BondedGrid, TriangularSpecimenFollowsTheFeLattice) {
  const fem::Product p = fem::read_product(std::string(BG_SOURCE_DIR) + "/meshes/TX130.prm");
  const fem::SpecimenSize size;
  fem::SpecimenLabels lab;
  const fem::GridDescription g = fem::generate_specimen(p, size, lab);
  const std::size_t fe_ribs = lab.rib_elements.size() / static_cast<std::size_t>(size.elements_per_rib);
  dem::System sys;
  sys.add_contact_model(std::make_unique<dem::LinearContact>(dem::LinearContactParameters{}));
  BondedGridOptions o = table2_options();
  o.junction_rows = junction_rows_for(p, o);
  EXPECT_EQ(o.junction_rows, std::lround(p.junction_size / 2e-3));
  const BondedSpecimen b = build_bonded_specimen(sys, p, size, o);
  EXPECT_EQ(b.junction_balls.size(), lab.junction_nodes.size());
  EXPECT_EQ(b.ribs.size(), fe_ribs);
  ASSERT_GT(fe_ribs, 10u);
  const auto& x = sys.body_position();
  const auto& r = sys.sphere_radius();
  int directions[3] = {0, 0, 0};
  for (const BondedRib& rib : b.ribs) {
    const Eigen::Vector3d d = x[rib.end_balls[0]] - x[rib.start_balls[0]];
    const double angle = std::atan2(std::abs(d.x()), std::abs(d.y())) * 180.0 / kPi;  // from y
    if (std::abs(angle) < 1.0) ++directions[0];
    else if (std::abs(angle - 60.0) < 1.0) ++directions[d.x() * d.y() > 0 ? 1 : 2];
    else ADD_FAILURE() << "rib at " << angle << " degrees from y";
  }
  for (int k = 0; k < 3; ++k) EXPECT_GT(directions[k], 0) << k;
  for (std::size_t i = 0; i < sys.n_bodies(); ++i)
    for (std::size_t j = i + 1; j < sys.n_bodies(); ++j)
      ASSERT_GT((x[j] - x[i]).norm() - r[i] - r[j], -1e-5 * r[i]) << i << " " << j;  // place_rib: to ~1e-9 m
  // rib-to-block bonds: bonds joining a rib's end ball to a block ball
  std::vector<int> block_of(sys.n_bodies(), -1);
  for (std::size_t k = 0; k < b.junction_balls.size(); ++k)
    for (int q : b.junction_balls[k]) block_of[q] = static_cast<int>(k);
  std::vector<int> bonds_at(sys.n_bodies(), 0), degree(sys.n_bodies(), 0);
  for (const auto& bd : sys.bonds()) {
    const int i = sys.sphere_body()[bd.i], j = sys.sphere_body()[bd.j];
    ++degree[i];
    ++degree[j];
    if ((block_of[i] >= 0) != (block_of[j] >= 0)) ++bonds_at[block_of[i] >= 0 ? j : i];
  }
  for (const BondedRib& rib : b.ribs)
    for (const auto* end : {&rib.start_balls, &rib.end_balls})
      for (int q : *end) EXPECT_GE(bonds_at[q], 1) << q;
  for (std::size_t k = 0; k < degree.size(); ++k) EXPECT_GE(degree[k], 2) << k;
  std::printf("[ info ] bonded TX130 specimen: %d balls, %d bonds, %zu ribs\n", b.balls, b.bonds,
              b.ribs.size());
}

// A checkpointed bonded test resumes bitwise: the single rib pulled past failure with a
// checkpoint every 10 samples, stopped after 25 and resumed from the checkpoint at 20,
// gives the same curve, bit for bit, and the same step count as the uninterrupted run.
TEST(BondedGrid, CheckpointedRibTestResumesBitwise) {
  BondedGridOptions o = table2_options();
  BondedTestSettings s;
  s.rib_length = 0.01;
  s.strain_rate = 2.0;
  s.max_strain = 0.3;
  s.samples = 50;
  const BondedCurve whole = bonded_single_rib_test(o, s);
  ASSERT_GT(whole.broken_bonds, 0);
  const std::string file = bg::testing::scratch_dir("bonded_resume") + "/rib.h5";
  BondedTestSettings part = s;
  part.checkpoint = file;
  part.checkpoint_every = 10;
  part.stop_after = 25;
  const BondedCurve first = bonded_single_rib_test(o, part);
  EXPECT_EQ(first.strain.size(), 26u);
  BondedTestSettings rest = part;
  rest.stop_after = 0;
  rest.resume = true;
  const BondedCurve resumed = bonded_single_rib_test(o, rest);
  EXPECT_TRUE(resumed.resumed);
  ASSERT_EQ(resumed.strain.size(), whole.strain.size());
  for (std::size_t k = 0; k < whole.strain.size(); ++k) {
    EXPECT_EQ(resumed.strain[k], whole.strain[k]) << k;
    EXPECT_EQ(resumed.force[k], whole.force[k]) << k;
  }
  EXPECT_EQ(resumed.steps, whole.steps);
  EXPECT_EQ(resumed.broken_bonds, whole.broken_bonds);
  EXPECT_EQ(resumed.peak, whole.peak);
}

// The bonded grid's observation points A..E in the box are its junctions' centres, as the
// FE grid's are its junction nodes: laid, they are the FE grid's points (the same
// lattice and placement, lay_specimen, to round-off), and a junction block turned and
// tilted about its centre as a rigid body leaves its point where it was, while its
// corner ball (the point before session 33) moves by millimetres: a strain read between
// corner balls carries the junctions' turns.
TEST(BondedGrid, PulloutObservationPointsAreTheJunctionCentres) {
  const fem::Product p = fem::read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA30.prm");
  const PulloutBox box;
  const double z = 0.2;
  dem::System sys;
  for (int m = 0; m < 4; ++m)
    sys.add_contact_model(std::make_unique<dem::LinearContact>(dem::LinearContactParameters{}));
  BondedPulloutSettings bs;
  bs.options.layers = 1;
  bs.options.junction_layers = 3;  // the FE-sections grid: the corner ball 2 mm below the mid-plane
  bs.options.junction_rows = 0;    // from the junction's size, as the app's default: 6 x 6
  const BondedPulloutGrid::Laws laws{1, 2, 3};
  BondedPulloutGrid::set_pair_laws(sys, laws, bs);
  BondedPulloutGrid bonded(sys, p, box, bs, z, laws);
  dem::System fe_sys;
  fe_sys.add_contact_model(std::make_unique<dem::LinearContact>(dem::LinearContactParameters{}));
  FePulloutGrid fe(fe_sys, p, box, FeGridSettings{}, z, dem::LinearContactParameters{});
  const auto xb = bonded.observation_reference(), xf = fe.observation_reference();
  const auto now = bonded.observation_points();
  for (int k = 0; k < 5; ++k) {
    EXPECT_LT((xb[k] - xf[k]).norm(), 1e-9) << "point " << k;
    EXPECT_LT((now[k] - xb[k]).norm(), 1e-15) << "point " << k;
  }
  const auto strains0 = observation_strains(bonded);
  for (double e : strains0) EXPECT_NEAR(e, 0.0, 1e-12);
  // turn junction A's block rigidly by 0.3 rad about the rib's axis (a tilt as it drapes)
  // and 0.1 rad in plane about its centre
  const int nb = static_cast<int>(sys.n_bodies());
  int corner = -1;
  double farthest = 0.0;
  std::vector<int> block;
  for (int b = 0; b < nb; ++b) {
    if (sys.body_group()[b] == 0) continue;
    const Vec3 d = sys.body_position()[b] - xb[0];
    if (std::abs(d.x()) < 6.5e-3 && std::abs(d.y()) < 6.5e-3 && std::abs(d.z()) < 2.5e-3) {
      block.push_back(b);
      if (d.norm() > farthest) farthest = d.norm(), corner = b;
    }
  }
  ASSERT_EQ(block.size(), 108u);  // 6 x 6 x 3 balls of 1 mm radius
  const Vec3 corner0 = sys.body_position()[corner];
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.1, Vec3::UnitZ()) * Eigen::AngleAxisd(0.3, Vec3::UnitX())).toRotationMatrix();
  for (int b : block)
    sys.set_body_pose(b, xb[0] + R * (sys.body_position()[b] - xb[0]), sys.body_orientation()[b]);
  EXPECT_GT((sys.body_position()[corner] - corner0).norm(), 1e-3);
  EXPECT_LT((bonded.observation_points()[0] - xb[0]).norm(), 1e-12);
  for (double e : observation_strains(bonded)) EXPECT_NEAR(e, 0.0, 1e-12);
}

// Sample grid = conform (coupling/fe_grid_shape.hpp): a bonded grid put where a prepared FE
// grid's nodes carried it, checked against closed-form motions of the FE grid's nodes.
namespace {
struct ConformFixture {
  fem::Product p = fem::read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA30.prm");
  PulloutBox box;
  double z = 0.2;
  dem::System sys;
  BondedPulloutSettings bs;
  BondedPulloutGrid::Laws laws{1, 2, 3};
  std::unique_ptr<BondedPulloutGrid> bonded;
  fem::SpecimenLabels labels;
  fem::GridDescription laid;
  std::unique_ptr<fem::BeamModel> model;
  ConformFixture() {
    for (int m = 0; m < 4; ++m) sys.add_contact_model(std::make_unique<dem::LinearContact>(dem::LinearContactParameters{}));
    bs.options.layers = 1;
    bs.options.junction_layers = 3;
    bs.options.junction_rows = 0;
    BondedPulloutGrid::set_pair_laws(sys, laws, bs);
    bonded = std::make_unique<BondedPulloutGrid>(sys, p, box, bs, z, laws);
    laid = FePulloutGrid::lay(p, box, FeGridSettings{}, z, labels);
    model = std::make_unique<fem::BeamModel>(
        laid, std::vector<std::shared_ptr<const fem::BeamMaterial>>{fem::make_beam_material(p.rib_material, p.rib_yield),
                                                                    fem::make_beam_material(p.junction_material, p.junction_yield)});
  }
  /// Every FE node moved by (position, rotation) = f(laid position).
  template <class F>
  FeGridShape shape(F f) {
    for (std::size_t n = 0; n < laid.nodes.size(); ++n) {
      const auto [x, R] = f(laid.nodes[n].x);
      model->set_node_state(static_cast<int>(n), x, R);
    }
    return FeGridShape(laid, *model, labels.junction_nodes, p.junction_size);
  }
  /// Every FE node on a circular arc of radius rho about the line along x at (y0, z + rho),
  /// turned by its arc angle (y - y0) / rho about x.
  FeGridShape arc(double rho, double y0) {
    return shape([&](const Vec3& X) {
      const double phi = (X.y() - y0) / rho;
      return std::pair{Vec3(X.x(), y0 + rho * std::sin(phi), z + rho - rho * std::cos(phi)),
                       Eigen::AngleAxisd(phi, Vec3::UnitX()).toRotationMatrix()};
    });
  }
  /// Laid positions of the grid balls, by body.
  std::vector<Vec3> positions() const {
    std::vector<Vec3> out(sys.n_bodies());
    for (std::size_t b = 0; b < sys.n_bodies(); ++b) out[b] = sys.body_position()[b];
    return out;
  }
  bool in_junction(const Vec3& X) const {
    for (int n : labels.junction_nodes) {
      const Vec3 d = X - laid.nodes[n].x;
      if (std::max(std::abs(d.x()), std::abs(d.y())) <= 0.5 * p.junction_size + 1e-3) return true;
    }
    return false;
  }
  /// On a longitudinal rib's line (its x a junction column's): not a transverse rib's ball.
  bool on_ld_rib(const Vec3& X) const {
    for (int n : labels.junction_nodes)
      if (std::abs(X.x() - laid.nodes[n].x.x()) < 2e-3) return true;
    return false;
  }
};
}  // namespace

TEST(ConformToFeGrid, RigidMotionOfTheFeGridMovesTheBondedGridRigidly) {
  ConformFixture f;
  const Eigen::Matrix3d Q = (Eigen::AngleAxisd(0.05, Vec3(0.3, -0.2, 1).normalized())).toRotationMatrix();
  const Vec3 t(1e-3, 4e-3, -2e-3);
  const FeGridShape s = f.shape([&](const Vec3& X) { return std::pair{Vec3(Q * X + t), Q}; });
  const std::vector<Vec3> X0 = f.positions();
  const auto ref = f.bonded->observation_reference();
  f.bonded->conform([&](const Vec3& X) { return s.map(X); }, [&](const Vec3& X) { return s.rotation(X); });
  double worst = 0.0;
  for (std::size_t b = 0; b < X0.size(); ++b) worst = std::max(worst, (f.sys.body_position()[b] - (Q * X0[b] + t)).norm());
  EXPECT_LT(worst, 1e-12);  // the Hermite centre line of a rigidly moved beam is its chord, moved
  double turned = 0.0;
  for (std::size_t b = 0; b < X0.size(); ++b) turned = std::max(turned, (s.rotation(X0[b]) - Q).norm());
  EXPECT_LT(turned, 1e-12);  // every section turned as the grid
  for (const auto& bd : f.sys.bonds()) {  // every bond keeps its laid length and carries nothing
    EXPECT_NEAR((f.sys.sphere_position()[bd.j] - f.sys.sphere_position()[bd.i]).norm(), bd.length, 1e-12);
    const auto& tp = f.sys.bond_types()[bd.type];
    const double A = kPi * bd.radius * bd.radius, I = 0.25 * A * bd.radius * bd.radius;
    ASSERT_LT(std::abs(bd.fn) + bd.fs.norm(), 1e-9 * tp.kn * A * bd.length);  // ~1e-12 m of motion
    ASSERT_LT(bd.mb.norm() + std::abs(bd.mt), 1e-9 * tp.kn * I);              // ~1e-9 rad
  }
  const auto now = f.bonded->observation_points();
  for (int k = 0; k < 5; ++k) EXPECT_LT((now[k] - (Q * ref[k] + t)).norm(), 1e-12);
  for (double e : observation_strains(*f.bonded)) EXPECT_NEAR(e, 0.0, 1e-12);
}

TEST(ConformToFeGrid, StretchedFeGridStretchesTheRibBondsAndTheirForce) {
  // the FE grid stretched uniformly along the pull by eps, unturned: every LD bond along a
  // rib (not touching a junction block, which moves rigidly with its centre node) is
  // eps longer, and one step later carries kn A eps L0; A..E read eps. (The bonds across
  // a transverse rib, along y too, keep their length: a section turns with its centre
  // line, it does not stretch.)
  ConformFixture f;
  const double eps = 2e-3, y0 = 0.1;
  const FeGridShape s = f.shape([&](const Vec3& X) {
    return std::pair{Vec3(X.x(), y0 + (1 + eps) * (X.y() - y0), X.z()), Eigen::Matrix3d::Identity().eval()};
  });
  const std::vector<Vec3> X0 = f.positions();
  f.bonded->conform([&](const Vec3& X) { return s.map(X); });
  for (double e : observation_strains(*f.bonded)) EXPECT_NEAR(e, eps, 1e-12);
  const auto& body = f.sys.sphere_body();
  const auto& bonds = f.sys.bonds();
  std::vector<int> checked;
  for (std::size_t k = 0; k < bonds.size(); ++k) {
    const auto& bd = bonds[k];
    const Vec3 a = X0[body[bd.i]], b = X0[body[bd.j]];
    if (f.in_junction(a) || f.in_junction(b) || !f.on_ld_rib(a) || std::abs((b - a).y()) < 0.999 * (b - a).norm())
      continue;
    // (the rows' x follows the balls' radii as the rib tapers: a bond slightly off y)
    const Vec3 d = b - a;
    const double expected = std::sqrt(std::pow((1 + eps) * d.y(), 2) + d.x() * d.x() + d.z() * d.z()) / d.norm() - 1;
    const double L = (f.sys.sphere_position()[bd.j] - f.sys.sphere_position()[bd.i]).norm();
    EXPECT_NEAR(L / bd.length - 1, expected, 1e-10) << "bond " << k;
    EXPECT_NEAR(expected, eps, 1e-3 * eps);
    checked.push_back(static_cast<int>(k));
  }
  EXPECT_GT(checked.size(), 1000u);
  f.sys.settings().dt = 1e-9;
  f.sys.step();
  for (int k : checked) {
    const auto& bd = f.sys.bonds()[k];
    const auto& tp = f.sys.bond_types()[bd.type];
    const double A = kPi * bd.radius * bd.radius;
    ASSERT_NEAR(bd.fn / (tp.kn * A * eps * bd.length / (1 + eps)), 1.0, 1e-3) << "bond " << k;
  }
}

TEST(ConformToFeGrid, BentFeGridCarriesTheRibsOntoItsArc) {
  // the FE grid's nodes on a circular arc of radius rho about an axis along x (each node
  // turned by its arc angle): the ribs' balls (one layer, at the mid-plane) land on the
  // arc, as the beams' cubic curves do; a chord between the nodes would be ~L^2 / (8 rho)
  // = 21 um inside it for the 13 mm elements
  ConformFixture f;
  const double rho = 1.0, y0 = 0.3;
  const FeGridShape s = f.arc(rho, y0);
  const std::vector<Vec3> X0 = f.positions();
  f.bonded->conform([&](const Vec3& X) { return s.map(X); });
  double worst = 0.0;
  int n = 0;
  for (std::size_t b = 0; b < X0.size(); ++b) {
    if (f.in_junction(X0[b])) continue;
    const Vec3 x = f.sys.body_position()[b];
    const double r = std::hypot(x.y() - y0, x.z() - (f.z + rho));
    worst = std::max(worst, std::abs(r - (rho - (X0[b].z() - f.z))));
    ++n;
  }
  EXPECT_GT(n, 5000);
  EXPECT_LT(worst, 2e-6);
}

TEST(ConformToFeGrid, BentFeGridBendsTheRibBonds) {
  // the arc of the test above, the bonds loaded by the sections' turns (conform with
  // rotations): a bond along a longitudinal rib between balls dy apart turns by dy / rho
  // about x, so it carries the pure-bending moment Mb = kn I dy / rho along x (on i, j
  // ahead), no twist and (the rows' sections turning alike) next to no shear; a bond
  // across the rib, between the rows, carries none. The cubic curve's slope is the arc's
  // to (L / rho)^2 ~ 2e-4 of the turn.
  ConformFixture f;
  const double rho = 1.0, y0 = 0.3;
  const FeGridShape s = f.arc(rho, y0);
  const std::vector<Vec3> X0 = f.positions();
  f.bonded->conform([&](const Vec3& X) { return s.map(X); }, [&](const Vec3& X) { return s.rotation(X); });
  const auto& body = f.sys.sphere_body();
  int along = 0, across = 0;
  for (const auto& bd : f.sys.bonds()) {
    const Vec3 a = X0[body[bd.i]], b = X0[body[bd.j]], d = b - a;
    if (f.in_junction(a) || f.in_junction(b) || !f.on_ld_rib(a)) continue;
    const auto& tp = f.sys.bond_types()[bd.type];
    const double A = kPi * bd.radius * bd.radius, I = 0.25 * A * bd.radius * bd.radius;
    if (std::abs(d.y()) > 0.999 * d.norm()) {
      // (the rows follow the balls' radii as the rib tapers: a bond a little off y bends
      // about its own normal's perpendicular and twists by the rest of the turn)
      const Vec3 nb = (f.sys.sphere_position()[bd.j] - f.sys.sphere_position()[bd.i]).normalized();
      const Vec3 theta = d.y() / rho * Vec3::UnitX();
      const Vec3 expect = tp.kn * I * (theta - theta.dot(nb) * nb);
      ASSERT_LT((bd.mb - expect).norm(), 1e-3 * expect.norm()) << "bond along the rib: " << bd.mb.transpose();
      ASSERT_NEAR(bd.mt, tp.ks * 2 * I * theta.dot(nb), 1e-3 * tp.ks * 2 * I * theta.norm());
      ASSERT_LT(bd.fs.norm(), 1e-3 * tp.ks * A * std::abs(d.y()));  // a shear strain below 1e-3 of the turn
      ++along;
    } else if (std::abs(d.x()) > 0.999 * d.norm()) {
      ASSERT_LT(bd.mb.norm() + std::abs(bd.mt), 1e-6 * tp.kn * I * d.norm() / rho) << "bond across the rib";
      ++across;
    }
  }
  EXPECT_GT(along, 1000);
  EXPECT_GT(across, 500);
}

TEST(ConformToFeGrid, RibSectionsStayNormalToTheCurvedCentreLine) {
  // nodes on a wave z = a sin(k y) turned to its slope (about x) and twisted a little
  // about y: the sections' rotation R(xi) takes the laid rib direction e0 = y onto the
  // mapped centre line's tangent (central differences of map along the rib), also where
  // the slope varies along an element (the slerp of the nodes' turns alone would not)
  ConformFixture f;
  const double a = 2e-3, k = 2 * kPi / 0.25;
  const FeGridShape s = f.shape([&](const Vec3& X) {
    const double slope = a * k * std::cos(k * X.y());
    return std::pair{Vec3(X.x(), X.y(), X.z() + a * std::sin(k * X.y())),
                     (Eigen::AngleAxisd(std::atan(slope), Vec3::UnitX()) * Eigen::AngleAxisd(0.01 * std::sin(k * X.y()),
                                                                                           Vec3::UnitY()))
                         .toRotationMatrix()};
  });
  int checked = 0;
  double worst = 0.0;
  for (const auto& n : f.laid.nodes) {
    if (!f.on_ld_rib(n.x) || f.in_junction(n.x)) continue;
    for (double dy : {4e-3, 7e-3}) {  // points along the rib between the nodes
      const Vec3 X = n.x + Vec3(0, dy, 0);
      if (f.in_junction(X) || X.y() > 0.55) continue;
      const double h = 1e-6;
      const Vec3 tangent = (s.map(X + Vec3(0, h, 0)) - s.map(X - Vec3(0, h, 0))).normalized();
      worst = std::max(worst, ((s.rotation(X) * Vec3::UnitY()) - tangent).norm());
      ++checked;
    }
  }
  EXPECT_GT(checked, 50);
  EXPECT_LT(worst, 1e-6);
}
