// Neighbour lists, contact detection between rebuilds, bitwise restarts and body
// removal, each against an independent reference:
//  - the cell-list build against an O(N^2) loop written here (and the engine's own
//    brute_force_pairs), exact set equality;
//  - the touching contacts after every step of a dense gas against an O(N^2) search
//    on the positions the forces were computed from;
//  - a run restarted from an HDF5 checkpoint against the uninterrupted run, bitwise;
//  - a run with far-away bodies removed against the same run without the removal,
//    bitwise for the bodies left (their contact history must survive the removal).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "dem/checkpoint.hpp"
#include "dem/linear_contact.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/system.hpp"

using namespace bg::dem;

namespace {
constexpr double kPi = 3.14159265358979323846;

struct SphereSet {
  std::vector<Vec3> x;
  std::vector<double> r;
  std::vector<int> body;
};

// Random spheres in a cube of side `size`: lone spheres with radii in [0.5, 1.5] r0 and
// (every third body) clumps of 2-3 spheres overlapping each other, so intra-body
// pairs, which must not be listed, are plentiful. One large sphere (4 r0) sets the
// cell size for all. With `mono`, every sphere has radius r0 and there is no large
// one: then many pairs have the largest possible cut-off 2 rmax + skin (the case a
// cell size that forgot the skin would get wrong).
SphereSet random_spheres(unsigned seed, int nbodies, double size, double r0,
                         bool mono = false) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SphereSet s;
  for (int b = 0; b < nbodies; ++b) {
    const Vec3 c(size * u(rng), size * u(rng), size * u(rng));
    if (mono && b % 3 != 0) {
      s.x.push_back(c);
      s.r.push_back(r0);
      s.body.push_back(b);
    } else if (mono) {
      for (int k = 0; k < 2; ++k) {
        s.x.push_back(c + r0 * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
        s.r.push_back(r0);
        s.body.push_back(b);
      }
    } else if (b == nbodies / 2) {
      s.x.push_back(c);
      s.r.push_back(4 * r0);
      s.body.push_back(b);
    } else if (b % 3 == 0) {
      const int n = 2 + static_cast<int>(u(rng) * 2);
      for (int k = 0; k < n; ++k) {
        s.x.push_back(c + r0 * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
        s.r.push_back(r0 * (0.6 + 0.6 * u(rng)));
        s.body.push_back(b);
      }
    } else {
      s.x.push_back(c);
      s.r.push_back(r0 * (0.5 + u(rng)));
      s.body.push_back(b);
    }
  }
  return s;
}

// Pairs of different bodies with gap = |xj - xi| - ri - rj < skin; `margin` returns
// min |gap - skin| over all pairs.
std::vector<std::pair<int, int>> reference_pairs(const SphereSet& s, double skin,
                                                 double& margin) {
  std::vector<std::pair<int, int>> out;
  margin = 1e300;
  for (std::size_t i = 0; i < s.x.size(); ++i)
    for (std::size_t j = i + 1; j < s.x.size(); ++j) {
      if (s.body[i] == s.body[j]) continue;
      const double gap = (s.x[j] - s.x[i]).norm() - s.r[i] - s.r[j];
      margin = std::min(margin, std::abs(gap - skin));
      if (gap < skin) out.emplace_back(static_cast<int>(i), static_cast<int>(j));
    }
  return out;
}
}  // namespace

// Exact equality of the pair lists, in order ((i, j) sorted, i < j, different bodies),
// for several seeds, packing densities (dense to dilute), skins and thread counts. The
// reference tests gap = |xj - xi| - ri - rj < skin, which can differ from the engine's
// squared-distance test only for a pair within round-off of the cut; the test checks
// none of the configurations has such a pair (so the comparison is meaningful).
TEST(NeighborList, MatchesBruteForceExactly) {
  for (unsigned seed : {1u, 2u, 3u, 4u}) {
    for (double size : {0.08, 0.2, 1.0}) {
      const SphereSet s = random_spheres(seed, 300, size, 0.005, seed == 4);
      for (double skin : {0.0, 0.0005, 0.003}) {
        double margin = 0.0;
        const auto ref = reference_pairs(s, skin, margin);
        ASSERT_GT(margin, 1e-12);  // no pair within round-off of the cut
        const auto bf = brute_force_pairs(s.x, s.r, s.body, skin);
        EXPECT_EQ(bf, ref) << "seed " << seed << " size " << size << " skin " << skin;
        for (int threads : {1, 2}) {
          const std::vector<Wall> walls;
          NeighborList nl;
          build_neighbor_list({&s.x, &s.r, &s.body, &walls, skin, threads}, nl);
          std::vector<std::pair<int, int>> got;
          for (std::size_t p = 0; p < nl.pi.size(); ++p) got.emplace_back(nl.pi[p], nl.pj[p]);
          EXPECT_EQ(got, ref) << "seed " << seed << " size " << size << " skin " << skin
                              << " threads " << threads;
          EXPECT_TRUE(nl.ws.empty());
          EXPECT_EQ(nl.ph.size(), nl.pi.size());
        }
        if (size == 0.08) {
          // Dense: hundreds of candidates (and many intra-clump overlaps excluded).
          EXPECT_GT(ref.size(), 500u);
        }
      }
    }
  }
}

// Sphere-wall candidates against a loop over all (sphere, wall): distance < r + skin.
// Skin shares by radius (skin radius ratio c): a pair is listed when its gap is below
// h_i + h_j, h = min(skin / 2, c r), computed here independently; exact equality with
// the cell-list build and brute_force_pairs, and the shares list fewer pairs than the
// equal split of the same skin.
TEST(NeighborList, SkinSharesByRadiusMatchBruteForce) {
  for (unsigned seed : {5u, 6u}) {
    const SphereSet s = random_spheres(seed, 300, 0.08, 0.005);
    const double skin = 0.003, ratio = 0.2;  // shares 0.5 .. 1.5 mm (the 20 mm sphere: 1.5)
    std::vector<std::pair<int, int>> ref;
    double margin = 1e300;
    for (std::size_t i = 0; i < s.x.size(); ++i)
      for (std::size_t j = i + 1; j < s.x.size(); ++j) {
        if (s.body[i] == s.body[j]) continue;
        const double cut = std::min(0.5 * skin, ratio * s.r[i]) + std::min(0.5 * skin, ratio * s.r[j]);
        const double gap = (s.x[j] - s.x[i]).norm() - s.r[i] - s.r[j];
        margin = std::min(margin, std::abs(gap - cut));
        if (gap < cut) ref.emplace_back(static_cast<int>(i), static_cast<int>(j));
      }
    ASSERT_GT(margin, 1e-12);
    EXPECT_EQ(brute_force_pairs(s.x, s.r, s.body, skin, ratio), ref);
    for (int threads : {1, 2}) {
      const std::vector<Wall> walls;
      NeighborList nl;
      build_neighbor_list({&s.x, &s.r, &s.body, &walls, skin, threads, ratio}, nl);
      std::vector<std::pair<int, int>> got;
      for (std::size_t p = 0; p < nl.pi.size(); ++p) got.emplace_back(nl.pi[p], nl.pj[p]);
      EXPECT_EQ(got, ref) << "seed " << seed << " threads " << threads;
    }
    EXPECT_LT(ref.size(), brute_force_pairs(s.x, s.r, s.body, skin).size());
    EXPECT_GT(ref.size(), 300u);
  }
}

// Two radius classes (the bonded pull-out box: chains of ~1 mm grid balls in a plane
// among 17 mm ballast balls), so the build bins the small balls in their own fine cells
// and the large ones in ballast-sized cells: exactly the brute-force list, for both
// skin rules and thread counts, the small-small, small-large and large-large pairs all
// present.
TEST(NeighborList, SmallBallsAmongLargeOnesMatchBruteForce) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  SphereSet s;
  int body = 0;
  for (int k = 0; k < 120; ++k) {  // large balls, some two-ball clumps, around z = 0.05
    const Vec3 c(0.2 * u(rng), 0.2 * u(rng), 0.1 * u(rng));
    const int nb = k % 2 ? 2 : 1;
    for (int q = 0; q < nb; ++q) {
      s.x.push_back(c + Vec3(0.0168 * q, 0, 0));
      s.r.push_back(0.0168);
      s.body.push_back(body);
    }
    ++body;
  }
  for (int rib = 0; rib < 12; ++rib)  // ribs along x at 15 mm spacing, 2 rows x 2 layers
    for (int a = 0; a < 120; ++a)
      for (int row = 0; row < 2; ++row)
        for (int layer = 0; layer < 2; ++layer) {
          const double rr = a % 10 == 0 ? 0.001 : 0.0008;
          s.x.push_back(Vec3(0.0016 * a + 1e-5 * u(rng), 0.015 * rib + 0.0016 * row, 0.05 + 0.0016 * layer));
          s.r.push_back(rr);
          s.body.push_back(body++);
        }
  const std::vector<Wall> walls;
  for (double ratio : {0.0, 0.5}) {
    const double skin = 0.004;
    const auto ref = brute_force_pairs(s.x, s.r, s.body, skin, ratio);
    int ss = 0, sl = 0, ll = 0;
    for (const auto& [i, j] : ref) (s.r[i] < 0.002 && s.r[j] < 0.002 ? ss : (s.r[i] < 0.002 || s.r[j] < 0.002) ? sl : ll)++;
    EXPECT_GT(ss, 5000) << ratio;
    EXPECT_GT(sl, 100) << ratio;
    EXPECT_GT(ll, 50) << ratio;
    for (int threads : {1, 2}) {
      NeighborList nl;
      build_neighbor_list({&s.x, &s.r, &s.body, &walls, skin, threads, ratio}, nl);
      std::vector<std::pair<int, int>> got;
      for (std::size_t p = 0; p < nl.pi.size(); ++p) got.emplace_back(nl.pi[p], nl.pj[p]);
      EXPECT_EQ(got, ref) << "ratio " << ratio << " threads " << threads;
    }
  }
}

TEST(NeighborList, WallCandidatesMatchBruteForce) {
  const SphereSet s = random_spheres(7, 300, 0.1, 0.005);
  std::vector<Wall> walls;
  make_box_walls(Vec3::Constant(0.01), Vec3::Constant(0.09), true, 0, walls);
  for (double skin : {0.0, 0.002}) {
    std::vector<std::pair<int, int>> ref;
    for (std::size_t i = 0; i < s.x.size(); ++i)
      for (std::size_t w = 0; w < walls.size(); ++w)
        if (walls[w].distance(s.x[i]) < s.r[i] + skin) ref.emplace_back(int(i), int(w));
    ASSERT_GT(ref.size(), 50u);
    for (int threads : {1, 2}) {
      NeighborList nl;
      build_neighbor_list({&s.x, &s.r, &s.body, &walls, skin, threads}, nl);
      std::vector<std::pair<int, int>> got;
      for (std::size_t c = 0; c < nl.ws.size(); ++c) got.emplace_back(nl.ws[c], nl.ww[c]);
      EXPECT_EQ(got, ref) << "skin " << skin << " threads " << threads;
    }
  }
}

// ---- no contact missed between rebuilds --------------------------------------------
namespace {
// A dense, agitated gas of spheres and two-ball clumps in a closed box, no gravity,
// undamped with friction (so it stays agitated for the whole run).
void fill_gas(System& sys, unsigned seed, int nbodies, double box, double speed) {
  LinearContactParameters p;
  p.kn = 1e6;
  p.ks = 1e6;
  p.friction = 0.3;
  sys.add_contact_model(std::make_unique<LinearContact>(p));
  sys.gravity() = GravitySchedule::constant(0.0);
  std::vector<Wall> walls;
  make_box_walls(Vec3::Zero(), Vec3::Constant(box), true, 0, walls);
  for (const auto& w : walls) sys.add_wall(w);
  const int tid = sys.add_template(ClumpTemplate::two_ball(0.004, 0.004), 2600.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Lattice of 13.5 mm cells, bodies at most 13 mm across: no initial overlaps; with
  // 500 bodies in the 0.11 m box the solid fraction is ~0.25.
  const double cell = 0.0135;
  const int n = static_cast<int>(box / cell);
  int placed = 0;
  for (int i = 0; i < n && placed < nbodies; ++i)
    for (int j = 0; j < n && placed < nbodies; ++j)
      for (int k = 0; k < n && placed < nbodies; ++k, ++placed) {
        const Vec3 c = cell * Vec3(i + 0.5, j + 0.5, k + 0.5);
        const Vec3 v = speed * Vec3(u(rng), u(rng), u(rng));
        if (placed % 3 == 0) {
          const Quat q = Quat(u(rng), u(rng), u(rng), u(rng)).normalized();
          const int b = sys.add_body(tid, c, q, v);
          sys.set_body_velocity(b, v, 200.0 * Vec3(u(rng), u(rng), u(rng)));
        } else {
          sys.add_sphere(c, 0.006 + 0.0005 * u(rng), 2600.0, v);
        }
      }
}
}  // namespace

// After each step, sys.contacts() lists the pairs found touching when the forces of that
// step were computed, i.e. at the positions before its integration. The reference is an
// O(N^2) search over those saved positions with the same arithmetic as the force loop
// (d = xj - xi, touching iff d.d < (ri + rj)^2), so the comparison is exact: any pair
// missing from the Verlet list would show up. Likewise the wall contacts (Wall::touch).
// Skin 0.3 mm against speeds up to ~5 m/s (0.026 mm per step: skin/2 is crossed in 6
// steps) and clumps spinning at up to 350 rad/s, so the list is rebuilt every few steps
// while the contacts change between rebuilds; every step is checked. (Fewer
// steps with 2 threads: on a loaded 2-core machine OpenMP barriers can make those
// steps ~100x slower; see the report.)
TEST(NeighborList, NoContactMissedBetweenRebuilds) {
  for (int run = 0; run < 4; ++run) {
    // equal shares on 1 and 2 threads, then shares by radius (2.5 % of it: 0.1 mm for
    // the clumps' 4 mm balls, 0.15 mm for the 6 mm spheres, against 0.15 mm for all),
    // then with a moving wall
    const int threads = run == 1 ? 2 : 1;
    SystemSettings st;
    st.dt = 5e-6;
    st.skin = 0.0003;
    st.skin_radius_ratio = run >= 2 ? 0.025 : 0.0;
    st.threads = threads;
    System sys(st);
    fill_gas(sys, 11 + threads, 500, 0.11, 3.0);
    ASSERT_EQ(sys.n_bodies(), 500u);
    ASSERT_LT(st.dt, sys.critical_time_step());
    if (run == 3) {
      // the top wall pushed in at 2 m/s (0.01 mm per step, skin/2 in 15 steps): a sphere
      // far from it may wait for its gap to the wall, one near it may not
      int top = 0;
      for (std::size_t k = 0; k < sys.walls().size(); ++k)
        if (sys.walls()[k].center.z() > sys.walls()[top].center.z()) top = static_cast<int>(k);
      sys.walls()[top].velocity = Vec3(0, 0, -2.0);
    }
    long total = 0, total_wall = 0;
    const int nsteps = run == 0 ? 2500 : run == 1 ? 400 : 1500;
    for (int step = 0; step < nsteps; ++step) {
      const std::vector<Vec3> x = sys.sphere_position();
      const std::vector<double>& r = sys.sphere_radius();
      const std::vector<int>& body = sys.sphere_body();
      const std::vector<Wall> walls = sys.walls();  // where the step met them (a wall moves after)
      sys.step();
      std::set<std::pair<int, int>> ref;
      for (std::size_t i = 0; i < x.size(); ++i)
        for (std::size_t j = i + 1; j < x.size(); ++j) {
          if (body[i] == body[j]) continue;
          const Vec3 d = x[j] - x[i];
          const double rs = r[i] + r[j];
          if (d.squaredNorm() < rs * rs) ref.emplace(int(i), int(j));
        }
      std::set<std::pair<int, int>> got;
      for (const auto& c : sys.contacts()) got.emplace(c.i, c.j);
      ASSERT_EQ(got, ref) << "step " << step << " threads " << threads << " ratio " << st.skin_radius_ratio;
      ASSERT_EQ(sys.n_contacts(), ref.size());
      std::size_t wref = 0;
      for (std::size_t i = 0; i < x.size(); ++i)
        for (const Wall& w : walls) {
          Vec3 n;
          double ov;
          if (w.touch(x[i], r[i], n, ov)) ++wref;
        }
      ASSERT_EQ(sys.n_wall_contacts(), wref) << "step " << step;
      total += static_cast<long>(ref.size());
      total_wall += static_cast<long>(wref);
    }
    // The gas is dense enough for this to mean something.
    EXPECT_GT(total, nsteps * 10L);  // ~20 contacts open at any time
    EXPECT_GT(total_wall, nsteps * 5L);
  }
}

// Shares by radius change which non-touching pairs are listed and when the list is
// rebuilt, never a contact: on one thread (the contacts met in the same (i, j) order)
// a polydisperse gas runs bitwise as with equal shares, on a shorter list.
TEST(NeighborList, SkinSharesLeaveTheRunBitwiseUnchanged) {
  auto run = [](double ratio, std::size_t& candidates, long& builds) {
    SystemSettings st;
    st.dt = 5e-6;
    st.skin = 0.002;
    st.skin_radius_ratio = ratio;
    System sys(st);
    fill_gas(sys, 21, 500, 0.11, 3.0);
    candidates = 0;
    for (int k = 0; k < 1500; ++k) {
      sys.step();
      candidates += sys.n_pair_candidates();
    }
    builds = sys.neighbor_list_builds();
    return std::make_pair(sys.body_position(), sys.body_omega());
  };
  std::size_t c_equal, c_share;
  long b_equal, b_share;
  const auto equal = run(0.0, c_equal, b_equal);
  const auto share = run(0.1, c_share, b_share);  // 0.4 and 0.6 mm against 1 mm
  ASSERT_EQ(equal.first.size(), share.first.size());
  for (std::size_t b = 0; b < equal.first.size(); ++b) {
    ASSERT_EQ(equal.first[b], share.first[b]) << b;
    ASSERT_EQ(equal.second[b], share.second[b]) << b;
  }
  std::printf("[ info ] listed pairs per step %.0f (shares) vs %.0f (equal), builds %ld vs %ld\n",
              c_share / 1500.0, c_equal / 1500.0, b_share, b_equal);
  EXPECT_LT(c_share, 0.8 * c_equal);
  EXPECT_GT(b_share, b_equal);  // the price: more rebuilds
}

// ---- bitwise restart -----------------------------------------------------------------
namespace {
SystemSettings settling_settings(int threads) {
  SystemSettings s;
  s.dt = 5e-6;
  s.skin = 0.0002;
  s.local_damping = 0.7;
  s.threads = threads;
  return s;
}
void add_settling_models(System& sys) {
  LinearContactParameters p;
  p.kn = 1e7;
  p.ks = 1e7;
  p.friction = 0.6;
  sys.add_contact_model(std::make_unique<LinearContact>(p));  // particles
  LinearContactParameters pw = p;
  pw.friction = 0.5;
  sys.add_contact_model(std::make_unique<LinearContact>(pw));  // walls
}
// 300 two-ball clumps (r = 8 mm, centres 8 mm apart: 24 mm long) lying flat with random
// yaw on a 7 x 7 lattice of 26.5 mm cells in a 0.2 m x 0.2 m box, layers 2r apart (so
// no two overlap), random horizontal velocities up to 0.1 m/s: the stack collapses
// under gravity into a settling pile (~150 sphere-sphere contacts after 8000 steps).
void build_settling(System& sys) {
  add_settling_models(sys);
  sys.set_particle_model(0);
  std::vector<Wall> walls;
  make_box_walls(Vec3::Zero(), Vec3(0.2, 0.2, 0.6), false, 1, walls);
  for (const auto& w : walls) sys.add_wall(w);
  const int tid = sys.add_template(ClumpTemplate::two_ball(0.008, 0.008), 2600.0);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int b = 0; b < 300; ++b) {
    const int i = b % 7, j = (b / 7) % 7, k = b / 49;
    const Vec3 c(0.0205 + 0.0265 * i, 0.0205 + 0.0265 * j, 0.008 + 0.016 * k);
    const Quat q(Eigen::AngleAxisd(kPi * u(rng), Vec3::UnitZ()));
    sys.add_body(tid, c, q, 0.1 * Vec3(u(rng), u(rng), 0.0));
  }
}
// The warm-up to a pile with contacts runs on one thread (cheap), the part under test
// on two (see the report on OpenMP barriers under load).
constexpr long kWarmup = 8000;

template <class T>
bool bitwise_equal(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

void expect_same_state(const System& a, const System& b, const char* what) {
  EXPECT_EQ(a.step_count(), b.step_count()) << what;
  EXPECT_EQ(a.time(), b.time()) << what;
  ASSERT_EQ(a.n_bodies(), b.n_bodies()) << what;
  EXPECT_TRUE(bitwise_equal(a.body_position(), b.body_position())) << what << ": positions";
  EXPECT_TRUE(bitwise_equal(a.body_velocity(), b.body_velocity())) << what << ": velocities";
  EXPECT_TRUE(bitwise_equal(a.body_angular_momentum(), b.body_angular_momentum()))
      << what << ": angular momenta";
  EXPECT_TRUE(bitwise_equal(a.body_omega(), b.body_omega())) << what << ": omegas";
  EXPECT_TRUE(bitwise_equal(a.body_orientation(), b.body_orientation()))
      << what << ": quaternions";
  EXPECT_TRUE(bitwise_equal(a.sphere_position(), b.sphere_position())) << what << ": spheres";
  const auto ca = a.contacts(), cb = b.contacts();
  ASSERT_EQ(ca.size(), cb.size()) << what << ": contact count";
  for (std::size_t k = 0; k < ca.size(); ++k) {
    EXPECT_EQ(ca[k].i, cb[k].i) << what;
    EXPECT_EQ(ca[k].j, cb[k].j) << what;
    EXPECT_EQ(std::memcmp(ca[k].force.data(), cb[k].force.data(), sizeof(Vec3)), 0)
        << what << ": contact force " << k;
  }
  EXPECT_EQ(a.n_wall_contacts(), b.n_wall_contacts()) << what;
}

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "bg_" + std::to_string(getpid()) + "_" + name;
}
}  // namespace

// Settle to a pile, run N steps on 2 threads, save, run M more; load the file into a
// new System (same models added in the same order, 2 threads) and run M steps: every
// body's position, velocity, angular momentum, angular velocity, orientation, and every
// contact force must be identical to the bit. The checkpoint holds over 200 touching
// contacts with shear history (147 sphere-sphere and 72 sphere-wall); the M steps
// must cross at least one neighbour-list rebuild (some sphere moves more than the
// skin - checked).
TEST(Restart, CheckpointContinuesBitwise) {
  const long N = 200, M = 500;
  System ref(settling_settings(1));
  build_settling(ref);
  ASSERT_LT(ref.settings().dt, ref.critical_time_step());
  ref.run(kWarmup);
  ref.settings().threads = 2;
  ref.run(N);
  ASSERT_GT(ref.n_contacts() + ref.n_wall_contacts(), 200u);
  const std::string path = temp_path("restart.h5");
  Checkpoint::save(ref, path);
  const std::vector<Vec3> x_saved = ref.sphere_position();
  ref.run(M);

  System res(settling_settings(2));
  add_settling_models(res);
  Checkpoint::load(res, path);
  EXPECT_EQ(res.step_count(), kWarmup + N);
  EXPECT_EQ(res.settings().threads, 2);
  res.run(M);
  std::remove(path.c_str());
  expect_same_state(ref, res, "restart");
  double dmax = 0.0;
  for (std::size_t s = 0; s < x_saved.size(); ++s)
    dmax = std::max(dmax, (ref.sphere_position()[s] - x_saved[s]).norm());
  EXPECT_GT(dmax, ref.settings().skin);  // so the list was rebuilt after the restart
}

// Same input, same thread count: bitwise the same result (fixed static share of the
// contacts per thread, buffers summed in thread order).
TEST(Restart, SameInputSameThreadsIsBitwiseRepeatable) {
  System a(settling_settings(1)), b(settling_settings(1));
  build_settling(a);
  build_settling(b);
  a.run(kWarmup);
  b.run(kWarmup);
  expect_same_state(a, b, "repeat, 1 thread");
  a.settings().threads = 2;
  b.settings().threads = 2;
  a.run(500);
  b.run(500);
  expect_same_state(a, b, "repeat, 2 threads");
}

// ---- removing bodies keeps the others' contact history -------------------------------
namespace {
// A sphere A resting in a nest of three fixed spheres under gravity tilted 5 degrees:
// friction holds it off-centre, so its three contacts carry shear forces (history).
// Far-away free spheres and clumps (1 m off, falling) are added before and after the
// nest, so that removing them renumbers the nest's spheres.
struct Nest {
  int a = -1;  // body index of A
};
Nest build_nest(System& sys) {
  LinearContactParameters p;
  p.kn = 1e6;
  p.ks = 1e6;
  p.friction = 0.5;
  sys.add_contact_model(std::make_unique<LinearContact>(p));
  const double th = 5.0 * kPi / 180.0;
  sys.gravity() = GravitySchedule::constant(9.81);
  sys.gravity().direction = Vec3(std::sin(th), 0.0, -std::cos(th));
  const int tid = sys.add_template(ClumpTemplate::two_ball(0.006, 0.006), 2600.0);
  const double r = 0.01;
  for (int k = 0; k < 4; ++k) sys.add_sphere(Vec3(1.0 + 0.05 * k, 0.5, 0.0), 0.008, 2600.0);
  sys.add_body(tid, Vec3(1.0, -0.5, 0.0));
  const double s = 2.2 * r, rho = s / std::sqrt(3.0);
  for (int k = 0; k < 3; ++k) {
    const double ang = 2 * kPi * k / 3;
    const int b = sys.add_sphere(Vec3(rho * std::cos(ang), rho * std::sin(ang), 0.0), r, 2600.0);
    sys.set_fixed(b, true);
  }
  const double h = std::sqrt(4 * r * r - rho * rho);
  Nest n;
  n.a = sys.add_sphere(Vec3(0, 0, h + 0.0005), r, 2600.0);
  for (int k = 0; k < 3; ++k) sys.add_sphere(Vec3(-1.0 - 0.05 * k, 0.3, 0.0), 0.008, 2600.0);
  sys.add_body(tid, Vec3(-1.0, -0.3, 0.0));
  return n;
}
}  // namespace

// Settle A (local damping 0.7, 0.2 s), then in one of two identical systems remove all
// the far bodies (with threads = 1 the force sums of A do not depend on the other
// bodies: its contacts keep their relative order under the monotone renumbering).
// The nest's state and A's contact forces must then stay bitwise equal to the system
// without the removal; a lost shear history would show as a jump of A's tangential
// contact forces (the smallest carries 7 % of the largest normal force here) and a
// different motion.
TEST(RemoveBodies, KeepsContactHistoryOfOthers) {
  SystemSettings st;
  st.dt = 1e-5;
  st.skin = 0.001;
  st.local_damping = 0.7;
  st.threads = 1;
  System ref(st), cut(st);
  const Nest nr = build_nest(ref);
  const Nest nc = build_nest(cut);
  ref.run(20000);
  cut.run(20000);
  // The nest contacts carry shear force.
  const auto before = ref.contacts();
  ASSERT_EQ(before.size(), 3u);
  double ft_min = 1e300, fn_max = 0.0;
  for (const auto& c : before) {
    const Vec3 n = (ref.sphere_position()[c.j] - ref.sphere_position()[c.i]).normalized();
    const double fn = std::abs(c.force.dot(n));
    ft_min = std::min(ft_min, (c.force - c.force.dot(n) * n).norm());
    fn_max = std::max(fn_max, fn);
  }
  EXPECT_GT(ft_min, 0.02 * fn_max);

  // Keep the three fixed spheres and A (bodies a-3 .. a); remove everything else.
  std::vector<char> remove(cut.n_bodies(), 1);
  for (int b = nc.a - 3; b <= nc.a; ++b) remove[b] = 0;
  cut.remove_bodies(remove);
  ASSERT_EQ(cut.n_bodies(), 4u);
  const int a_cut = 3;
  for (int k = 0; k < 3000; ++k) {
    ref.step();
    cut.step();
    const auto cr = ref.contacts(), cc = cut.contacts();
    ASSERT_EQ(cr.size(), cc.size()) << "step " << k;
    for (std::size_t q = 0; q < cr.size(); ++q)
      ASSERT_EQ(std::memcmp(cr[q].force.data(), cc[q].force.data(), sizeof(Vec3)), 0)
          << "contact " << q << " step " << k << ": " << cr[q].force.transpose() << " vs "
          << cc[q].force.transpose();
  }
  EXPECT_EQ(std::memcmp(ref.body_position()[nr.a].data(), cut.body_position()[a_cut].data(),
                        sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(ref.body_velocity()[nr.a].data(), cut.body_velocity()[a_cut].data(),
                        sizeof(Vec3)), 0);
  EXPECT_EQ(std::memcmp(ref.body_angular_momentum()[nr.a].data(),
                        cut.body_angular_momentum()[a_cut].data(), sizeof(Vec3)), 0);
  // A is still held by friction (it did not roll out of the nest).
  EXPECT_LT(ref.body_velocity()[nr.a].norm(), 1e-3);
}

// ---- re-sorting bodies keeps the physics ------------------------------------------
// The settling pile (300 clumps, ~150 sphere-sphere and ~70 wall contacts with shear
// history) in two identical systems; one has its bodies put in reverse order, so every
// pair's i and j trade places and its stored shear force must be negated (it is kept as
// the force on i). The reversed system computes each contact from the other side, so
// the two agree to round-off, not to the bit: over 300 steps every body (matched by id)
// must stay within 1e-9 m and every contact force within 1e-6 of the largest; a lost
// or un-negated shear history shifts forces by several per cent of the normal force.
TEST(ReorderBodies, ReversedOrderKeepsContactHistory) {
  System a(settling_settings(1)), b(settling_settings(1));
  build_settling(a);
  build_settling(b);
  a.run(kWarmup);
  b.run(kWarmup);
  ASSERT_GT(a.n_contacts(), 100u);
  const int nb = static_cast<int>(b.n_bodies());
  std::vector<int> order(nb);
  for (int k = 0; k < nb; ++k) order[k] = nb - 1 - k;
  b.reorder_bodies(order);
  for (int k = 0; k < nb; ++k) {
    ASSERT_EQ(b.body_id()[k], nb - 1 - k);
    ASSERT_EQ(b.index_of_body(nb - 1 - k), k);
    ASSERT_EQ(std::memcmp(b.body_position()[k].data(), a.body_position()[nb - 1 - k].data(),
                          sizeof(Vec3)), 0);
  }
  // Sphere s of body k in b is sphere (count - 1 - ...) of body nb-1-k in a: map by body
  // id and the sphere's rank within its body.
  auto sphere_key = [](const System& s, int sph) {
    const int body = s.sphere_body()[sph];
    return std::make_pair(s.body_id()[body], sph - s.body_first_sphere()[body]);
  };
  double fmax = 0.0;
  for (int step = 0; step < 300; ++step) {
    a.step();
    b.step();
    std::map<std::pair<std::pair<int, int>, std::pair<int, int>>, Vec3> fa;
    for (const auto& c : a.contacts()) {
      fa[{sphere_key(a, c.i), sphere_key(a, c.j)}] = c.force;
      fmax = std::max(fmax, c.force.norm());
    }
    const auto cb = b.contacts();
    ASSERT_EQ(cb.size(), fa.size()) << "step " << step;
    for (const auto& c : cb) {
      auto it = fa.find({sphere_key(b, c.j), sphere_key(b, c.i)});  // i and j traded
      ASSERT_NE(it, fa.end()) << "step " << step;
      ASSERT_LT((it->second + c.force).norm(), 1e-6 * fmax)
          << "step " << step << ": " << it->second.transpose() << " vs " << -c.force.transpose();
    }
  }
  for (int k = 0; k < nb; ++k)
    ASSERT_LT((b.body_position()[k] - a.body_position()[nb - 1 - k]).norm(), 1e-9);
}

// A spatial sort leaves every body's state (by id) untouched and puts the bodies in
// cell order; with automatic sorting on, a restart still continues bit for bit.
TEST(ReorderBodies, SpatialSortAndRestartWithSorting) {
  SystemSettings st = settling_settings(1);
  System a(st);
  build_settling(a);
  a.run(2000);
  const std::vector<Vec3> x = a.body_position();
  a.sort_bodies_spatially();
  double zprev = -1e300;
  for (std::size_t k = 0; k < a.n_bodies(); ++k) {
    const int id = a.body_id()[k];
    ASSERT_EQ(std::memcmp(a.body_position()[k].data(), x[id].data(), sizeof(Vec3)), 0);
    // cells are 4 r = 32 mm high: z never drops by more than a cell along the order
    ASSERT_GT(a.body_position()[k].z(), zprev - 0.032 - 1e-12);
    zprev = std::max(zprev, a.body_position()[k].z());
  }

  st.sort_interval = 300;
  System ref(st);
  build_settling(ref);
  ref.run(kWarmup);
  ref.settings().threads = 2;
  ref.run(200);
  const std::string path = temp_path("restart_sorted.h5");
  Checkpoint::save(ref, path);
  std::vector<int> ids_saved = ref.body_id();
  ref.run(800);
  EXPECT_NE(ref.body_id(), ids_saved);  // a sort happened after the save
  System res(st);
  add_settling_models(res);
  Checkpoint::load(res, path);
  res.settings().threads = 2;
  EXPECT_EQ(res.body_id(), ids_saved);
  res.run(800);
  std::remove(path.c_str());
  EXPECT_EQ(res.body_id(), ref.body_id());
  expect_same_state(ref, res, "restart with sorting");
}
