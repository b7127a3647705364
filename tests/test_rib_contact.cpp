// Sphere - FE rib contact (coupling/rib_contact): the box geometry of an element against
// closed forms, one plate's force where elements meet, exact action = - reaction, the
// friction spring carried from element to element, broken elements.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "coupling/rib_contact.hpp"
#include "dem/clump_template.hpp"
#include "dem/linear_contact.hpp"

using namespace bg;
using namespace bg::coupling;

namespace {
RibElement element(const Vec3& a, const Vec3& b, double width, double depth, int n1, int n2, int surface = 0) {
  RibElement e;
  e.x1 = a;
  e.x2 = b;
  e.n1 = n1;
  e.n2 = n2;
  e.width = width;
  e.depth = depth;
  e.surface = surface;
  e.across = Vec3::UnitZ().cross(b - a);
  return e;
}
std::unique_ptr<dem::ContactModel> law(double kn = 1e5, double ks = 5e4, double mu = 0.6) {
  dem::LinearContactParameters p;
  p.kn = kn;
  p.ks = ks;
  p.friction = mu;
  return std::make_unique<dem::LinearContact>(p);
}
struct Result {
  std::vector<Vec3> f, t, nf, nm;
};
Result compute(RibContact& c, const dem::System& sys, const std::vector<RibElement>& els, int nodes, double dt = 1e-6) {
  Result r;
  r.f.assign(sys.n_spheres(), Vec3::Zero());
  r.t.assign(sys.n_spheres(), Vec3::Zero());
  c.compute(sys, els, nodes, dt, r.f, r.t, r.nf, r.nm);
  return r;
}
}  // namespace

// Overlap, normal and contact point of a 10 x 4 x 2 mm box against the closed forms: on
// the top face, on a long edge (distance a sqrt 2), at a corner (a sqrt 3), centre inside
// (r + depth below the face); and the same after a rigid rotation of everything.
TEST(RibContact, BoxGeometryClosedForms) {
  const double r = 0.003, a = 0.001;
  const RibElement e = element(Vec3::Zero(), Vec3(0.01, 0, 0), 0.004, 0.002, 0, 1);
  struct Case { Vec3 x; double overlap; Vec3 normal; Vec3 point; };
  const std::vector<Case> cases = {
      {Vec3(0.005, 0.0005, 0.001 + r - 2e-4), 2e-4, Vec3::UnitZ(), Vec3(0.005, 0.0005, 0.001)},
      {Vec3(0.005, 0.002 + a, 0.001 + a), r - a * std::sqrt(2.0), Vec3(0, 1, 1).normalized(), Vec3(0.005, 0.002, 0.001)},
      {Vec3(0.01 + a, 0.002 + a, 0.001 + a), r - a * std::sqrt(3.0), Vec3(1, 1, 1).normalized(), Vec3(0.01, 0.002, 0.001)},
      {Vec3(0.005, 0.0, 0.0008), r + 2e-4, Vec3::UnitZ(), Vec3(0.005, 0.0, 0.001)},
  };
  const Eigen::Matrix3d Q = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 shift(0.3, -0.2, 0.1);
  RibElement er = e;
  er.x1 = Q * e.x1 + shift;
  er.x2 = Q * e.x2 + shift;
  er.across = Q * e.across;
  for (const Case& c : cases) {
    Vec3 n, p;
    double xi;
    EXPECT_NEAR(element_overlap(e, c.x, r, n, p, xi), c.overlap, 1e-15);
    EXPECT_LT((n - c.normal).norm(), 1e-12);
    EXPECT_LT((p - c.point).norm(), 1e-15);
    EXPECT_NEAR(xi, std::clamp(c.point.x() / 0.01, 0.0, 1.0), 1e-12);
    EXPECT_NEAR(element_overlap(er, Q * c.x + shift, r, n, p, xi), c.overlap, 1e-15);
    EXPECT_LT((n - Q * c.normal).norm(), 1e-12);
    EXPECT_LT((p - (Q * c.point + shift)).norm(), 1e-14);
  }
  Vec3 n, p;
  double xi;
  EXPECT_LT(element_overlap(e, Vec3(0.005, 0, 0.001 + r + 1e-6), r, n, p, xi), 0.0);  // just clear
}

// No double push: a sphere pressed by delta onto a flat top made of several elements
// feels one plate's force, kn delta along the normal, at every position: on one 20 mm
// element, over the joint of two 10 mm ones, and on the node where four arms of a
// junction meet (a cross). At a concave corner (a thick junction block beside a thin
// rib) the sphere touching the block's side and the rib's top has two contacts.
TEST(RibContact, OnePlateForceWhereElementsMeet) {
  const double r = 0.005, delta = 1e-4, kn = 1e5, top = 0.001;
  dem::System sys;
  sys.add_contact_model(law(kn));
  const int body = sys.add_sphere(Vec3(0, 0, top + r - delta), r, 2600.0);
  const std::vector<RibElement> one = {element(Vec3(-0.01, 0, 0), Vec3(0.01, 0, 0), 0.004, 2 * top, 0, 1)};
  const std::vector<RibElement> two = {element(Vec3(-0.01, 0, 0), Vec3(0, 0, 0), 0.004, 2 * top, 0, 1),
                                       element(Vec3(0, 0, 0), Vec3(0.01, 0, 0), 0.004, 2 * top, 1, 2)};
  std::vector<RibElement> cross;
  for (int k = 0; k < 4; ++k) {
    const double ang = k * 3.14159265358979 / 2;
    cross.push_back(element(Vec3::Zero(), 0.01 * Vec3(std::cos(ang), std::sin(ang), 0), 0.004, 2 * top, 0, k + 1, k % 2));
  }
  for (double x : {-0.004, -0.001, 0.0, 0.0005, 0.003}) {
    SCOPED_TRACE(x);
    sys.set_body_pose(body, Vec3(x, 0.0003, top + r - delta), dem::Quat::Identity());
    for (const std::vector<RibElement>* els : {&one, &two, static_cast<const std::vector<RibElement>*>(&cross)}) {
      RibContact c(law(kn));
      const Result res = compute(c, sys, *els, 5);
      ASSERT_EQ(c.contacts().size(), 1u);
      EXPECT_NEAR(res.f[0].z(), kn * delta, 1e-9 * kn * delta);
      EXPECT_NEAR(res.f[0].head<2>().norm(), 0.0, 1e-12);
    }
  }
  // concave corner: a 14 mm deep block ending at x = 0, a 2 mm deep rib beyond it
  const std::vector<RibElement> corner = {element(Vec3(-0.01, 0, 0), Vec3(0, 0, 0), 0.01, 0.014, 0, 1),
                                          element(Vec3(0, 0, 0), Vec3(0.02, 0, 0), 0.004, 2 * top, 1, 2, 1)};
  sys.set_body_pose(body, Vec3(r - delta, 0, top + r - delta), dem::Quat::Identity());
  RibContact c(law(kn));
  const Result res = compute(c, sys, corner, 3);
  ASSERT_EQ(c.contacts().size(), 2u);
  EXPECT_NEAR(res.f[0].x(), kn * delta, 1e-9 * kn * delta);
  EXPECT_NEAR(res.f[0].z(), kn * delta, 1e-9 * kn * delta);
}

// Action = - reaction: spheres scattered over a kinked rib of three elements (tilted,
// with node velocities and spins, so shear and the moment arms of edges and faces all
// enter): the total force on the spheres plus that on the nodes is zero, and so is the
// total moment about the origin (sphere torques about their centres + x_s x f_s, node
// moments + x_n x f_n), to round-off, step after step with friction history.
TEST(RibContact, ActionEqualsMinusReaction) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  dem::System sys;
  sys.add_contact_model(law());
  const Vec3 nodes[4] = {Vec3(0, 0, 0), Vec3(0.02, 0.002, 0.001), Vec3(0.04, 0.0, -0.002), Vec3(0.06, 0.004, 0.0)};
  std::vector<RibElement> els;
  for (int k = 0; k < 3; ++k) {
    RibElement e = element(nodes[k], nodes[k + 1], 0.005, 0.003, k, k + 1, 0);
    e.across = Vec3(u(rng), 1.0, 0.3 * u(rng));
    e.v1 = 0.01 * Vec3(u(rng), u(rng), u(rng));
    e.v2 = 0.01 * Vec3(u(rng), u(rng), u(rng));
    e.w1 = Vec3(u(rng), u(rng), u(rng));
    e.w2 = Vec3(u(rng), u(rng), u(rng));
    els.push_back(e);
  }
  for (int s = 0; s < 60; ++s) {
    const double t = 0.5 + 0.5 * u(rng);
    const Vec3 on = nodes[0] + t * (nodes[3] - nodes[0]);
    sys.add_sphere(on + 0.004 * Vec3(0.3 * u(rng), u(rng), u(rng)), 0.003 + 0.001 * u(rng), 2600.0,
                   0.05 * Vec3(u(rng), u(rng), u(rng)));
  }
  RibContact c(law());
  for (int step = 0; step < 3; ++step) {
    const Result r = compute(c, sys, els, 4);
    ASSERT_GT(c.contacts().size(), 20u);
    Vec3 F = Vec3::Zero(), M = Vec3::Zero();
    double scale = 0.0;
    for (std::size_t s = 0; s < sys.n_spheres(); ++s) {
      F += r.f[s];
      M += sys.sphere_position()[s].cross(r.f[s]) + r.t[s];
      scale += r.f[s].norm();
    }
    for (int n = 0; n < 4; ++n) {
      F += r.nf[n];
      M += nodes[n].cross(r.nf[n]) + r.nm[n];
    }
    EXPECT_LT(F.norm(), 1e-12 * scale);
    EXPECT_LT(M.norm(), 1e-12 * scale * 0.06);
  }
}

// The friction spring follows the sphere from element to element: a sphere pressed onto
// a rib and dragged along it across two joints builds its shear force as ks u up to
// mu kn delta and keeps it; the force history is the same, step by step, as on one long
// element (to round-off), where no joint exists. A broken element carries nothing.
TEST(RibContact, FrictionSpringCarriedAcrossElements) {
  const double r = 0.005, delta = 1e-4, kn = 1e5, ks = 5e4, mu = 0.6, top = 0.001, v = 0.01, dt = 1e-4;
  dem::System sys;
  sys.add_contact_model(law(kn, ks, mu));
  const int body = sys.add_sphere(Vec3(-0.012, 0, top + r - delta), r, 2600.0);
  const std::vector<RibElement> one = {element(Vec3(-0.02, 0, 0), Vec3(0.02, 0, 0), 0.004, 2 * top, 0, 1)};
  const std::vector<RibElement> three = {element(Vec3(-0.02, 0, 0), Vec3(-0.007, 0, 0), 0.004, 2 * top, 0, 1),
                                         element(Vec3(-0.007, 0, 0), Vec3(0.006, 0, 0), 0.004, 2 * top, 1, 2),
                                         element(Vec3(0.006, 0, 0), Vec3(0.02, 0, 0), 0.004, 2 * top, 2, 3)};
  RibContact c1(law(kn, ks, mu)), c3(law(kn, ks, mu));
  double x = -0.012;
  for (int step = 0; step < 240; ++step) {  // 24 mm: across both joints
    sys.set_body_pose(body, Vec3(x, 0, top + r - delta), dem::Quat::Identity());
    sys.set_body_velocity(body, Vec3(v, 0, 0), Vec3::Zero());
    const Result a = compute(c1, sys, one, 2, dt), b = compute(c3, sys, three, 4, dt);
    const double expected = -std::min(ks * v * dt * (step + 1), mu * kn * delta);
    EXPECT_NEAR(a.f[0].x(), expected, 1e-9 * mu * kn * delta) << step;
    EXPECT_NEAR(b.f[0].x(), a.f[0].x(), 1e-12 * mu * kn * delta) << step;
    x += v * dt;
  }
  std::vector<RibElement> broken = three;
  for (auto& e : broken) e.active = false;
  const Result z = compute(c3, sys, broken, 4, dt);
  EXPECT_TRUE(c3.contacts().empty());
  EXPECT_EQ(z.f[0].norm(), 0.0);
  EXPECT_TRUE(c3.history().empty());
}

// The two balls of a clump on one rib have a friction spring each: a clump of two
// unequal balls pressed onto a rib (overlaps 2e-4 and 1e-4 m) and dragged along it, each
// ball's shear force ks u until its own cap mu kn delta_i. (When the history was kept per
// body and surface, the second ball's capped spring was handed to the first.)
TEST(RibContact, EachBallOfAClumpHasItsOwnSpring) {
  const double kn = 1e5, ks = 5e4, mu = 0.6, top = 0.001, v = 0.01, dt = 1e-4;
  dem::System sys;
  sys.add_contact_model(law(kn, ks, mu));
  dem::ClumpTemplate t;
  t.centers = {Vec3(-0.004, 0, 0), Vec3(0.004, 0, 0)};
  t.radii = {0.005, 0.0049};
  const int body = sys.add_body(sys.add_template(t, 2600.0), Vec3(-0.01, 0, top + 0.005 - 2e-4));
  const dem::Quat q = sys.body_orientation()[body];
  ASSERT_EQ(sys.n_spheres(), 2u);
  const std::vector<RibElement> rib = {element(Vec3(-0.03, 0, 0), Vec3(0.03, 0, 0), 0.004, 2 * top, 0, 1)};
  RibContact c(law(kn, ks, mu));
  Vec3 xb = sys.body_position()[body];
  for (int step = 0; step < 300; ++step) {
    sys.set_body_pose(body, xb, q);
    sys.set_body_velocity(body, Vec3(v, 0, 0), Vec3::Zero());
    const Result r = compute(c, sys, rib, 2, dt);
    ASSERT_EQ(c.contacts().size(), 2u);
    for (int s = 0; s < 2; ++s) {
      const double delta = sys.sphere_radius()[s] - (sys.sphere_position()[s].z() - top);
      ASSERT_NEAR(delta, s == 0 ? 2e-4 : 1e-4, 1e-9);
      EXPECT_NEAR(r.f[s].x(), -std::min(ks * v * dt * (step + 1), mu * kn * delta), 1e-9 * mu * kn * delta)
          << "ball " << s << " step " << step;
    }
    xb.x() += v * dt;
  }
  EXPECT_EQ(c.history().size(), 2u);
}
