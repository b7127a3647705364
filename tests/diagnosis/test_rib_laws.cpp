// The candidate physics' models against closed forms:
// - elasto-plastic rib (1D return mapping with linear isotropic hardening): the axial
//   force follows E A eps to the yield strain and A (sigma_y + E_t (eps - eps_y)) after
//   it; unloading is elastic (slope E A); reloading yields again at the largest stress
//   reached; the tangent is the derivative of the force (finite differences);
// - strain stiffening: N = E A eps (1 + c eps) and its tangent;
// - grip slack: the single-rib curve with a slack s is the curve without it shifted by
//   s / rib length, with zero force before;
// - junction yield in rotation: M = k phi to the yield angle, k phi_y + r k (phi - phi_y)
//   after it; unloading at slope k, reverse yield at the largest moment reached;
// - the product file takes the plasticity and rotation-yield entries, and write_product_with adds an entry
//   the file leaves at its default, and writes nothing when an entry is no product entry.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "diagnosis/residual_analysis.hpp"
#include "fem/calibration_tests.hpp"
#include "fem/elasto_plastic.hpp"
#include "fem/junction_rotation_yield.hpp"
#include "fem/product_file.hpp"
#include "fem/strain_stiffening.hpp"

using namespace bg::fem;

namespace {
SectionProperties section() {
  SectionProperties s;
  s.width = 3e-3;
  s.depth = 1.5e-3;
  s.area = s.width * s.depth;
  s.iy = s.width * std::pow(s.depth, 3) / 12;
  s.iz = s.depth * std::pow(s.width, 3) / 12;
  s.torsion = 1e-12;
  return s;
}
Vec7 axial(double u) {
  Vec7 d = Vec7::Zero();
  d[0] = u;
  return d;
}
}  // namespace

TEST(ElastoPlastic, BilinearLoadingElasticUnloadingAndReyield) {
  ElasticBrittleParameters e;
  e.youngs_modulus = 3e9;
  YieldParameters y{0.02, 0.25};
  const ElastoPlastic m(e, y);
  const SectionProperties s = section();
  const double L = 0.01, E = 3e9, A = s.area, Et = 0.25 * E, sy = 0.02 * E;
  ElementMaterialState st;
  Vec7 f;
  Mat7 K;
  double smax = 0;
  for (int k = 1; k <= 60; ++k) {  // load to 6 %
    const double eps = 0.001 * k;
    m.response(axial(eps * L), s, L, st, f, K);
    const double want = eps <= 0.02 ? E * eps * A : A * (sy + Et * (eps - 0.02));
    EXPECT_NEAR(f[0], want, 1e-9 * want) << eps;
    // tangent = derivative of the force at this state
    Vec7 f2;
    Mat7 K2;
    m.response(axial((eps + 1e-7) * L), s, L, st, f2, K2);
    if (k != 20) {  // at the yield point itself the two sides differ
      EXPECT_NEAR(K(0, 0), (f2[0] - f[0]) / (1e-7 * L), 1e-4 * K(0, 0)) << eps;
    }
    m.update(axial(eps * L), s, L, st);
    smax = f[0] / A;
  }
  EXPECT_NEAR(st.plastic_strain, 0.06 - smax / E, 1e-12);
  // unload to 4 %: elastic
  m.response(axial(0.04 * L), s, L, st, f, K);
  EXPECT_NEAR(f[0], A * (smax - E * 0.02), 1e-9 * A * smax);
  EXPECT_NEAR(K(0, 0), E * A / L, 1e-9 * E * A / L);
  m.update(axial(0.04 * L), s, L, st);
  // reload: elastic up to the largest stress, then on the hardening line again
  const double back = 0.04 + smax / E - (smax - E * 0.02) / E;  // = 0.06
  m.response(axial((back - 1e-4) * L), s, L, st, f, K);
  EXPECT_NEAR(K(0, 0), E * A / L, 1e-9 * E * A / L);
  m.response(axial(0.07 * L), s, L, st, f, K);
  EXPECT_NEAR(f[0], A * (sy + Et * (0.07 - 0.02)), 1e-9 * A * smax);
}

TEST(JunctionRotationYield, BilinearLoadingElasticUnloadingAndReverseYield) {
  const double k = 45.0, py = 0.02, r = 0.25;
  const RotationYieldParameters y{py, r};
  RotationYieldState st;
  double mmax = 0;
  for (int i = 1; i <= 60; ++i) {  // to 3 phi_y in steps of phi_y / 20
    const double phi = py * i / 20;
    const double M = rotation_yield_moment(k, y, st, phi);
    const double want = phi <= py ? k * phi : k * py + r * k * (phi - py);
    EXPECT_NEAR(M, want, 1e-12 * k * py) << phi;
    rotation_yield_update(k, y, st, phi);
    mmax = M;
  }
  EXPECT_NEAR(st.plastic_angle, 3 * py - mmax / k, 1e-14);
  // unload: slope k, elastic until the moment reaches -mmax (isotropic hardening)
  const double back = 3 * py - 2 * mmax / k;  // the angle where M = -mmax
  EXPECT_NEAR(rotation_yield_moment(k, y, st, 2 * py), mmax - k * py, 1e-12 * mmax);
  EXPECT_NEAR(rotation_yield_moment(k, y, st, back + 1e-6), -mmax + k * 1e-6, 1e-9 * mmax);
  EXPECT_NEAR(rotation_yield_moment(k, y, st, back - py), -mmax - r * k * py, 1e-9 * mmax);
  // no yield: linear
  EXPECT_DOUBLE_EQ(rotation_yield_moment(k, RotationYieldParameters{}, RotationYieldState{}, 0.3), k * 0.3);
  EXPECT_THROW(check_rotation_yield({-0.01, 0.5}), std::invalid_argument);
  EXPECT_THROW(check_rotation_yield({0.01, 0.0}), std::invalid_argument);
  EXPECT_THROW(check_rotation_yield({0.01, 1.2}), std::invalid_argument);
  EXPECT_NO_THROW(check_rotation_yield({0.01, 1.0}));
}

TEST(StrainStiffening, ForceAndTangent) {
  ElasticBrittleParameters e;
  e.youngs_modulus = 2e9;
  const StrainStiffening m(e, 8.0);
  const SectionProperties s = section();
  ElementMaterialState st;
  Vec7 f;
  Mat7 K;
  const double L = 0.02;
  for (double eps : {0.01, 0.05, 0.1}) {
    m.response(axial(eps * L), s, L, st, f, K);
    EXPECT_NEAR(f[0], 2e9 * s.area * eps * (1 + 8 * eps), 1e-9 * f[0]);
    EXPECT_NEAR(K(0, 0), 2e9 * s.area * (1 + 16 * eps) / L, 1e-9 * K(0, 0));
  }
}

TEST(GripSlack, ShiftsTheCurve) {
  const Product p = read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm");
  CalibrationSettings s;
  s.allow_rupture = false;
  s.max_strain = 0.08;
  s.increments = 40;
  const CalibrationCurve c0 = run_calibration_test(CalibrationTest::single_rib, p, s);
  s.grip_slack = 1e-3;
  const CalibrationCurve c1 = run_calibration_test(CalibrationTest::single_rib, p, s);
  const double shift = 1e-3 / (p.pitch_x - p.junction_size);
  EXPECT_NEAR(c1.gauge, p.pitch_x - p.junction_size, 1e-15);
  for (std::size_t i = 0; i < c1.x.size(); ++i) {
    if (c1.x[i] <= shift) {
      EXPECT_EQ(c1.y[i], 0.0);
      continue;
    }
    const double want = bg::diagnosis::interpolate(c0.x, c0.y, c1.x[i] - shift);
    EXPECT_NEAR(c1.y[i], want, 2e-3 * c0.peak) << c1.x[i];  // the linear interpolation of c0
  }
  EXPECT_NEAR(c1.x.back(), 0.08, 1e-9);
}

TEST(ProductFile, PlasticityEntriesAddedAndChecked) {
  const std::string src = std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm";
  const std::string out = ::testing::TempDir() + "/bg_plastic_SSLA20.prm";
  write_product_with(src, out, {{"Rib material/yield strain", "0.03"}, {"Rib material/post-yield stiffness ratio", "0.4"}},
                     "test");
  const Product p = read_product(out);
  EXPECT_DOUBLE_EQ(p.rib_yield.yield_strain, 0.03);
  EXPECT_DOUBLE_EQ(p.rib_yield.post_yield_ratio, 0.4);
  EXPECT_FALSE(p.junction_yield.yields());
  const Product q = read_product(src);
  EXPECT_FALSE(q.rib_yield.yields());
  EXPECT_FALSE(q.junction_rotation_yield.yields());
  const std::string rot = ::testing::TempDir() + "/bg_rotyield_SSLA20.prm";
  write_product_with(src, rot, {{"Junction/rotation yield angle", "2"}, {"Junction/rotation post-yield ratio", "0.4"}},
                     "test");
  const Product pr = read_product(rot);
  EXPECT_NEAR(pr.junction_rotation_yield.yield_angle, 2 * 3.14159265358979323846 / 180, 1e-15);
  EXPECT_DOUBLE_EQ(pr.junction_rotation_yield.post_yield_ratio, 0.4);
  const std::string rot_bad = ::testing::TempDir() + "/bg_rotyield_bad.prm";
  EXPECT_THROW(write_product_with(src, rot_bad, {{"Junction/rotation post-yield ratio", "1.4"}}, "test"),
               std::invalid_argument);
  EXPECT_THROW(write_product_with(src, rot_bad, {{"Junction/rotation yield angle", "-1"}}, "test"),
               std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(rot_bad));
  const std::string bad = ::testing::TempDir() + "/bg_plastic_bad.prm";
  EXPECT_THROW(write_product_with(src, bad, {{"Rib material/colour", "red"}}, "test"), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(bad));
  EXPECT_FALSE(std::filesystem::exists(::testing::TempDir() + "/bg_plastic_bad.part.prm"));
}
