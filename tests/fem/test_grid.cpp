// Tests of the product files (meshes/) and the specimen generator.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <memory>
#include <set>
#include <string>

#include "fem/beam_model.hpp"
#include "fem/grid_generator.hpp"
#include "fem/product_file.hpp"

using namespace bg::fem;

namespace {
std::string mesh(const std::string& name) {
  return std::string(BG_SOURCE_DIR) + "/meshes/" + name + ".prm";
}
const char* kProducts[] = {"SS40", "SSLA20", "SSLA30", "TX130", "TX160", "TG1"};
}  // namespace

// Every product reads; horizontal-rectangle products have b > h (I_y < I_z), the
// vertical concave ones (TX160, TG1) h > b (I_y > I_z): Table 1 of the paper.
TEST(Products, AllSixReadWithTheirSectionShapes) {
  for (const char* n : kProducts) {
    const Product p = read_product(mesh(n));
    EXPECT_EQ(p.name, n);
    const bool vertical = std::string(n) == "TX160" || std::string(n) == "TG1";
    EXPECT_EQ(p.longitudinal.mid.iy > p.longitudinal.mid.iz, vertical) << n;
    EXPECT_EQ(p.aperture == Aperture::triangular,
              std::string(n).rfind("T", 0) == 0) << n;
    EXPECT_GT(p.rib_material.youngs_modulus, 2e9);
    EXPECT_LT(p.rib_material.youngs_modulus, 5e9);
  }
  // SSLA30 has thicker ribs than SSLA20 (same aperture).
  EXPECT_GT(read_product(mesh("SSLA30")).longitudinal.mid.area,
            read_product(mesh("SSLA20")).longitudinal.mid.area);
}

TEST(Products, BadFilesGetOneClearError) {
  const std::string path = ::testing::TempDir() + "bg_bad_product.prm";
  auto expect_error = [&](const std::string& text, const std::string& what) {
    { std::ofstream(path) << text; }
    try {
      read_product(path);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error("set pitch along = -0.065\n", "pitch along");
  expect_error("subsection Transverse rib\n set mid width = -1e-3\nend\n", "mid width");
  expect_error("subsection Junction\n set thickness = 0\nend\n", "thickness");
  expect_error("set colour = red\n", "colour");
  expect_error("subsection Junction\n set size = abc\nend\n", "size");
  expect_error("subsection Longitudinal rib\n set shape = concave\n set concave bow = 0.01\nend\n",
               "concave bow");
  std::remove(path.c_str());
  EXPECT_THROW(read_product("/nonexistent/product.prm"), std::invalid_argument);
}

// Square SSLA20 specimen 0.7 x 0.4 m: junctions on a 65 mm lattice (11 x 7 = 77), 10 x 7
// longitudinal and 11 x 6 transverse ribs; every rib has its two arms and connectors.
// The clamp is the front row; A..E lie on the central line, A the frontmost in the box.
TEST(Specimen, SquareLatticeCountsAndLabels) {
  const Product p = read_product(mesh("SSLA20"));
  SpecimenSize s;
  SpecimenLabels lab;
  const GridDescription g = generate_specimen(p, s, lab);
  EXPECT_EQ(lab.junction_nodes.size(), 77u);
  const std::size_t ribs = 10 * 7 + 11 * 6;
  EXPECT_EQ(lab.rib_elements.size(), ribs * s.elements_per_rib);
  EXPECT_EQ(lab.junction_elements.size(), 2 * ribs);
  EXPECT_EQ(g.connectors.size(), 2 * ribs);
  EXPECT_EQ(lab.clamp_nodes.size(), 7u);
  for (int c : lab.clamp_nodes) EXPECT_NEAR(g.nodes[c].x.x(), 0.65, 1e-12);
  for (int q = 0; q < 5; ++q) {
    const Vec3& x = g.nodes[lab.observation[q]].x;
    EXPECT_NEAR(x.y(), 0.195, 1e-12);  // the line nearest y = 0.2
    EXPECT_NEAR(x.x(), 0.585 - 0.065 * q, 1e-12);
  }
}

// Triangular TX130: ribs in three directions (0 and +-60 degrees from the transverse
// direction y), every rib 75 mm between junction centres.
TEST(Specimen, TriangularLatticeHasThreeRibDirections) {
  const Product p = read_product(mesh("TX130"));
  SpecimenLabels lab;
  const GridDescription g = generate_specimen(p, SpecimenSize{}, lab);
  std::set<long> directions;
  for (int e : lab.rib_elements) {
    const Vec3 d = (g.nodes[g.elements[e].n2].x - g.nodes[g.elements[e].n1].x).normalized();
    const double ang = std::atan2(d.y(), d.x()) * 180 / 3.14159265358979;
    directions.insert(std::lround(std::fmod(ang + 360.0, 180.0)));
  }
  EXPECT_EQ(directions, (std::set<long>{30, 90, 150}));
  for (const auto& c : g.connectors) EXPECT_LT((g.nodes[c.a].x - g.nodes[c.b].x).norm(), 1e-15);
}

// A square specimen pulled uniformly at its clamp row, back row held (small strain):
// the transverse ribs stay unloaded and each longitudinal line is a series of rib
// segments (mid and end sections) and junction arms, so the total force is
// n_lines * u / sum(L_k / (E_k A_k)) (connector penalties add < 1e-3). Tolerance 2e-3.
TEST(Specimen, UniformPullMatchesTheSeriesStiffness) {
  const Product p = read_product(mesh("SSLA20"));
  SpecimenSize s;
  s.length = 0.26;  // 4 apertures
  s.width = 0.13;   // 3 longitudinal lines
  s.box_length = 0.26;
  SpecimenLabels lab;
  const GridDescription g = generate_specimen(p, s, lab);
  std::vector<std::shared_ptr<const BeamMaterial>> mats = {
      std::make_shared<ElasticBrittle>(p.rib_material),
      std::make_shared<ElasticBrittle>(p.junction_material)};
  BeamModel m(g, mats);
  const double u = 1e-5;
  std::vector<PrescribedDof> bc;
  for (std::size_t k = 0; k < lab.junction_nodes.size(); ++k) {
    const int n = lab.junction_nodes[k];
    const double x = g.nodes[n].x.x();
    if (x < 1e-9 || x > 0.26 - 1e-9)
      for (int c = 0; c < 6; ++c) bc.push_back({n, c, (c == 0 && x > 0.1) ? u : 0.0});
    else
      for (int c : {2, 3, 4}) bc.push_back({n, c, 0.0});  // keep it in plane
  }
  m.set_prescribed(bc);
  ASSERT_TRUE(m.solve_to(1.0, 1.0).back().converged);
  double force = 0.0;
  for (int n : lab.clamp_nodes) force += m.reaction(n, 0);
  // one line: 4 ribs, each 2 arms (junction section) + the rib (end/mid/mid/end)
  const double Er = p.rib_material.youngs_modulus, Ej = p.junction_material.youngs_modulus;
  const double arm = 0.5 * p.junction_size, lr = 0.065 - p.junction_size;
  const double Aj = p.junction_size * p.junction_thickness;
  const double per_rib = 2 * arm / (Ej * Aj) + 0.5 * lr / (Er * p.longitudinal.end.area) +
                         0.5 * lr / (Er * p.longitudinal.mid.area);
  const double expect = 3 * u / (4 * per_rib);
  EXPECT_NEAR(force, expect, 2e-3 * expect);
}

// ---- calibration tests in continuum form ----------------------------------------------
#include "fem/calibration_tests.hpp"

// Single rib (cut at the junction edges): elastic slope = rib length / (compliance of
// half end and half mid section) to 2e-3; with rupture, it fails in the rib at the
// strain where the rib's largest fibre strain reaches the rupture strain, and the force
// drops to ~0 after it.
TEST(Calibration, SingleRibSlopeAndRupture) {
  Product p = read_product(mesh("SSLA20"));
  CalibrationSettings s;
  s.allow_rupture = false;
  s.max_strain = 0.02;
  s.increments = 4;
  s.elements_per_rib = 4;  // end sections on the outer quarter: 2 of the 4 elements
  const CalibrationCurve c = run_calibration_test(CalibrationTest::single_rib, p, s);
  const double Er = p.rib_material.youngs_modulus;
  const double lr = p.pitch_x - p.junction_size;
  const double comp = 0.5 * lr / (Er * p.longitudinal.end.area) +
                      0.5 * lr / (Er * p.longitudinal.mid.area);
  EXPECT_NEAR(c.y.back() / c.x.back(), lr / comp, 2e-3 * lr / comp);
  EXPECT_FALSE(c.ruptured);

  s.allow_rupture = true;
  s.max_strain = 0.15;
  s.increments = 60;
  s.elements_per_rib = 6;
  const CalibrationCurve r = run_calibration_test(CalibrationTest::single_rib, p, s);
  ASSERT_TRUE(r.ruptured);
  EXPECT_EQ(r.failed_part, "rib");
  EXPECT_LT(r.y.back(), 0.02 * r.peak);
  double rib, junction;
  fibre_strains_at(CalibrationTest::single_rib, p, s, r.x_at_peak, rib, junction);
  EXPECT_LT(rib, p.rib_material.rupture_strain);                            // intact at the peak
  fibre_strains_at(CalibrationTest::single_rib, p, s, r.x_at_peak + 0.15 / 60, rib, junction);
  EXPECT_GE(rib, p.rib_material.rupture_strain);                            // broken one step on
}

// The single rib test of a transverse rib (transverse_rib_product, not in the paper):
// SSLA30's transverse section (3.8 x 1.3 mm mid, 4.3 x 1.5 mm end) and pitch_y, so the
// same closed form with the transverse areas, and rupture where the mid section's
// strain reaches the rib material's rupture strain: F = E A_mid eps_r, at the mean
// strain eps_r (1/2 + A_mid / (2 A_end)) (to the increment, 0.25 % of strain). The
// longitudinal rib of the same product is stiffer (its section is 3.5 x 1.7 mm).
TEST(Calibration, TransverseRibIsTheSingleRibTestOnTheTransverseSection) {
  const Product p = read_product(mesh("SSLA30"));
  const Product q = transverse_rib_product(p);
  EXPECT_DOUBLE_EQ(q.longitudinal.mid.area, p.transverse.mid.area);
  EXPECT_DOUBLE_EQ(q.pitch_x, p.pitch_y);
  CalibrationSettings s;
  s.allow_rupture = false;
  s.max_strain = 0.02;
  s.increments = 4;
  s.elements_per_rib = 4;
  const CalibrationCurve c = run_calibration_test(CalibrationTest::single_rib, q, s);
  const double Er = p.rib_material.youngs_modulus, lr = p.pitch_y - p.junction_size;
  const double comp = 0.5 * lr / (Er * p.transverse.end.area) + 0.5 * lr / (Er * p.transverse.mid.area);
  EXPECT_NEAR(c.y.back() / c.x.back(), lr / comp, 2e-3 * lr / comp);
  const CalibrationCurve l = run_calibration_test(CalibrationTest::single_rib, p, s);
  EXPECT_GT(l.y.back(), 1.2 * c.y.back());

  s.allow_rupture = true;
  s.max_strain = 0.15;
  s.increments = 60;
  s.elements_per_rib = 6;
  const CalibrationCurve r = run_calibration_test(CalibrationTest::single_rib, q, s);
  ASSERT_TRUE(r.ruptured);
  EXPECT_EQ(r.failed_part, "rib");
  const double eps_r = p.rib_material.rupture_strain, Fr = Er * p.transverse.mid.area * eps_r;
  const double at = eps_r * (0.5 + 0.5 * p.transverse.mid.area / p.transverse.end.area);
  EXPECT_NEAR(r.peak, Fr, 0.03 * Fr);
  EXPECT_NEAR(r.x_at_peak, at, 0.0025 + 1e-9);
}

// In-plane rotation against an independent planar model: each cut rib is a chain,
// clamped at the cut, of the junction arm (length junction_size/2, junction section),
// the connector's rotation spring k_rot, and the rib (end section on its first quarter,
// then mid section; the generator's rule for a cut rib with 6 elements: 2 of 6 end),
// assembled from the 4 x 4 planar Timoshenko stiffness (lateral deflection, rotation)
// and solved for the moment at the junction turned by theta with its translation held.
// The moment of the test is the sum over the ribs (4 on a square grid, 6 triangular);
// the 3D co-rotational model must agree at 0.1 degree to 2e-3.
namespace {
double planar_chain_moment(const std::vector<std::pair<double, double>>& segs_EI_L,
                           const std::vector<double>& kGA, int spring_after, double k_rot) {
  // nodes: 0 (junction, theta prescribed), then one per segment end; the spring splits
  // node `spring_after` into two rotation dofs.
  const int nseg = static_cast<int>(segs_EI_L.size());
  const int ndof = 2 * (nseg + 1) + 1;  // (v, theta) per node + one extra rotation
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(ndof, ndof);
  auto rot_dof = [&](int node, bool after) {
    return (node == spring_after && after) ? ndof - 1 : 2 * node + 1;
  };
  for (int e = 0; e < nseg; ++e) {
    const double EI = segs_EI_L[e].first, L = segs_EI_L[e].second;
    const double phi = 12 * EI / (kGA[e] * L * L);
    const double c = EI / (L * L * L * (1 + phi));
    Eigen::Matrix4d k;
    k << 12, 6 * L, -12, 6 * L, 6 * L, (4 + phi) * L * L, -6 * L, (2 - phi) * L * L, -12, -6 * L,
        12, -6 * L, 6 * L, (2 - phi) * L * L, -6 * L, (4 + phi) * L * L;
    k *= c;
    const int d[4] = {2 * e, rot_dof(e, true), 2 * (e + 1), rot_dof(e + 1, false)};
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) K(d[i], d[j]) += k(i, j);
  }
  const int a = 2 * spring_after + 1, b = ndof - 1;
  K(a, a) += k_rot; K(b, b) += k_rot; K(a, b) -= k_rot; K(b, a) -= k_rot;
  // prescribed: v0 = 0, theta0 = 1; clamped tip: v, theta of the last node = 0
  std::vector<int> fixed = {0, 1, 2 * nseg, 2 * nseg + 1};
  std::vector<int> freed;
  for (int i = 0; i < ndof; ++i)
    if (std::find(fixed.begin(), fixed.end(), i) == fixed.end()) freed.push_back(i);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(ndof);
  u[1] = 1.0;
  Eigen::MatrixXd Kff(freed.size(), freed.size());
  Eigen::VectorXd rhs(freed.size());
  for (std::size_t i = 0; i < freed.size(); ++i) {
    rhs[i] = -K(freed[i], 1);
    for (std::size_t j = 0; j < freed.size(); ++j) Kff(i, j) = K(freed[i], freed[j]);
  }
  const Eigen::VectorXd uf = Kff.lu().solve(rhs);
  for (std::size_t i = 0; i < freed.size(); ++i) u[freed[i]] = uf[i];
  return (K * u)[1];  // moment at the junction per radian
}
}  // namespace

TEST(Calibration, InPlaneRotationMatchesAPlanarBeamChain) {
  for (const char* name : {"SSLA20", "TX130"}) {
    const Product p = read_product(mesh(name));
    CalibrationSettings s;
    s.max_angle_deg = 0.1;
    s.increments = 1;
    const CalibrationCurve c = run_calibration_test(CalibrationTest::in_plane_rotation, p, s);
    const double Er = p.rib_material.youngs_modulus, Ej = p.junction_material.youngs_modulus;
    const double Gr = Er / (2 * (1 + p.rib_material.poisson_ratio));
    const double Gj = Ej / (2 * (1 + p.junction_material.poisson_ratio));
    const SectionProperties js = rectangle_section(p.junction_size, p.junction_thickness);
    double total = 0.0;
    auto chain = [&](const RibProfile& r, double half_pitch) {
      const double arm = 0.5 * p.junction_size, lr = half_pitch - arm, le = lr / 6;
      std::vector<std::pair<double, double>> segs = {{Ej * js.iz, arm}};
      std::vector<double> kga = {js.shear_factor_y * Gj * js.area};
      for (int k = 0; k < 6; ++k) {
        const SectionProperties& sec = (k + 0.5) / 6 < r.end_fraction ? r.end : r.mid;
        segs.push_back({Er * sec.iz, le});
        kga.push_back(sec.shear_factor_y * Gr * sec.area);
      }
      return planar_chain_moment(segs, kga, 1, p.junction_rotation_stiffness);
    };
    if (p.aperture == Aperture::square)
      total = 2 * chain(p.longitudinal, 0.5 * p.pitch_x) + 2 * chain(p.transverse, 0.5 * p.pitch_y);
    else
      total = 4 * chain(p.longitudinal, 0.5 * p.pitch_x) + 2 * chain(p.transverse, 0.5 * p.pitch_x);
    const double expect = total * 3.14159265358979 / 180.0;  // per degree
    EXPECT_NEAR(c.slope, expect, 2e-3 * expect) << name;
  }
}

// The deformed-grid VTU holds the displacement and rotation per node and the axial
// force, fibre strain, bending moments and broken flag per element; it is written to a
// temporary name and renamed (no partial file is left).
TEST(Specimen, VtuOfTheDeformedGrid) {
  const Product p = read_product(mesh("SSLA20"));
  SpecimenSize s;
  s.length = s.box_length = 0.33;  // five junctions along the line for A..E
  s.width = 0.13;
  SpecimenLabels lab;
  const GridDescription g = generate_specimen(p, s, lab);
  BeamModel m(g, std::vector<std::shared_ptr<const BeamMaterial>>{
                     std::make_shared<ElasticBrittle>(p.rib_material),
                     std::make_shared<ElasticBrittle>(p.junction_material)});
  const std::string path = ::testing::TempDir() + "bg_grid.vtu";
  m.write_vtu(path);
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string v = ss.str();
  for (const char* field : {"displacement", "rotation", "axial_force_N", "fibre_strain",
                            "bending_moment_y_Nm", "bending_moment_z_Nm", "broken"})
    EXPECT_NE(v.find(field), std::string::npos) << field;
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
  std::remove(path.c_str());
}
