// Throughput benchmark of the DEM engine on the paper's ballast bed, the same work as
// bench/liggghts/in.ballast_bench: 1605 two-ball clumps (r = 16.8 mm, centres 16.8 mm
// apart, 2600 kg/m^3) inserted without overlap at random positions and orientations in
// 0.4 x 0.6 x 0.8 m, box walls (floor and four sides), kn = ks = 1e8 N/m, mu = 0.6,
// viscous damping ratio 0.3 (c = 1252 N s/m for two clumps, as LIGGGHTS' absolute
// damping), no local damping, g = 9.81 m/s^2, dt = 1e-5 s, skin 4 mm.
// Phases: "settle" (timed, from the loose fill), untimed settling, "dense" (timed).
//   bench_dem [--threads N] [--steps N] [--settle-steps M] [--skin S] [--sort N] [--quick]
//             [--dense-only BED.h5]
// --sort N: spatial re-sort of the clumps every N steps (default 1000, as LIGGGHTS'
// atom_modify sort default; 0: never).
// --dense-only times only the dense phase, starting from BED.h5 (written there by a
// first run when missing): for profiling (perf, callgrind) without the settling.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <unordered_map>

#include "dem/checkpoint.hpp"
#include "dem/linear_contact.hpp"
#include "dem/random.hpp"
#include "dem/system.hpp"

using namespace bg::dem;

namespace {
// FNV-1a over the bodies' positions, orientations and angular momenta, in body-id order.
unsigned long long state_checksum(const System& sys) {
  std::vector<int> order(sys.n_bodies());
  for (std::size_t b = 0; b < order.size(); ++b) order[b] = static_cast<int>(b);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return sys.body_id()[a] < sys.body_id()[b]; });
  unsigned long long h = 1469598103934665603ull;
  auto add = [&h](const double* p, int n) {
    const auto* c = reinterpret_cast<const unsigned char*>(p);
    for (int k = 0; k < n * 8; ++k) h = (h ^ c[k]) * 1099511628211ull;
  };
  for (int b : order) {
    add(sys.body_position()[b].data(), 3);
    add(sys.body_orientation()[b].coeffs().data(), 4);
    add(sys.body_angular_momentum()[b].data(), 3);
  }
  return h;
}
double u01(std::mt19937_64& g) { return uniform01(g); }

/// Random sequential insertion of clumps: sphere-wise overlap check on a hash grid.
int insert_clumps(System& sys, int tid, int n, const Vec3& lo, const Vec3& hi, std::mt19937_64& g) {
  const auto& t = sys.templates()[tid];
  double bound = 0;
  for (std::size_t k = 0; k < t.local.size(); ++k) bound = std::max(bound, t.local[k].norm() + t.radius[k]);
  const double cell = 2 * t.radius[0];
  std::unordered_map<long long, std::vector<Vec3>> grid;
  auto key = [](int i, int j, int k) { return (static_cast<long long>(i) * 4099 + j) * 4099 + k; };
  int placed = 0;
  for (long attempt = 0; attempt < 200L * n && placed < n; ++attempt) {
    const Vec3 c(lo.x() + bound + (hi.x() - lo.x() - 2 * bound) * u01(g),
                 lo.y() + bound + (hi.y() - lo.y() - 2 * bound) * u01(g),
                 lo.z() + bound + (hi.z() - lo.z() - 2 * bound) * u01(g));
    const Quat q = random_rotation(g);
    const Mat3 R = (q * t.principal).toRotationMatrix();
    std::vector<Vec3> sp;
    for (const auto& l : t.local) sp.push_back(c + R * l);
    bool ok = true;
    for (const Vec3& s : sp) {
      const int ci = int(std::floor(s.x() / cell)), cj = int(std::floor(s.y() / cell)), ck = int(std::floor(s.z() / cell));
      for (int x = -1; x <= 1 && ok; ++x)
        for (int y = -1; y <= 1 && ok; ++y)
          for (int z = -1; z <= 1 && ok; ++z) {
            auto it = grid.find(key(ci + x, cj + y, ck + z));
            if (it == grid.end()) continue;
            for (const Vec3& o : it->second)
              if ((o - s).squaredNorm() < cell * cell) { ok = false; break; }
          }
      if (!ok) break;
    }
    if (!ok) continue;
    for (const Vec3& s : sp)
      grid[key(int(std::floor(s.x() / cell)), int(std::floor(s.y() / cell)), int(std::floor(s.z() / cell)))].push_back(s);
    sys.add_body(tid, c - q * t.com, q);
    ++placed;
  }
  return placed;
}

double timed_run(System& sys, long steps) {
  const auto t0 = std::chrono::steady_clock::now();
  sys.run(steps);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

int main(int argc, char** argv) {
  int threads = 1;
  long steps = 20000, settle = -1;
  std::string bed_file;
  double skin = 0.004;
  long sort = 1000;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> long {
      if (k + 1 >= argc) { std::fprintf(stderr, "error: %s needs a value\n", a.c_str()); std::exit(2); }
      return std::atol(argv[++k]);
    };
    if (a == "--threads") threads = static_cast<int>(next());
    else if (a == "--steps") steps = next();
    else if (a == "--settle-steps") settle = next();
    else if (a == "--quick") { steps = 1000; settle = 1000; }
    else if (a == "--dense-only" && k + 1 < argc) bed_file = argv[++k];
    else if (a == "--skin" && k + 1 < argc) skin = std::atof(argv[++k]);
    else if (a == "--sort") sort = next();
    else { std::fprintf(stderr, "error: unknown option '%s'\n", a.c_str()); return 2; }
  }
  if (settle < 0) settle = std::max(0L, 50000 - steps);
  SystemSettings s;
  s.dt = 1e-5;
  s.skin = skin;
  s.threads = threads;
  s.sort_interval = sort;
  System sys(s);
  LinearContactParameters p;
  p.kn = p.ks = 1e8;
  p.friction = 0.6;
  p.damping_normal = p.damping_shear = 0.3;
  sys.set_particle_model(sys.add_contact_model(std::make_unique<LinearContact>(p)));
  std::vector<Wall> walls;
  make_box_walls(Vec3::Zero(), Vec3(0.4, 0.6, 0.85), false, 0, walls);
  for (auto& w : walls) sys.add_wall(w);
  sys.gravity() = GravitySchedule::constant(9.81);
  const int tid = sys.add_template(ClumpTemplate::two_ball(0.0168, 0.0168), 2600);
  if (!bed_file.empty() && std::ifstream(bed_file).good()) {
    Checkpoint::load(sys, bed_file);
    sys.settings().threads = threads;
    sys.settings().skin = skin;
    sys.settings().sort_interval = sort;
    const double t2 = timed_run(sys, steps);
    std::printf("ballastgrid phase=dense  threads=%d steps=%ld spheres=%zu seconds=%.3f sphere_steps_per_s=%.3e\n",
                threads, steps, sys.n_spheres(), t2, double(sys.n_spheres()) * steps / t2);
    std::printf("# ballastgrid state checksum %016llx (bit-for-bit check of optimisations)\n", state_checksum(sys));
    std::printf("# ballastgrid neighbour lists built: %ld (skin %.4g m), candidate pairs at the end: %zu, contacts: %zu\n",
                sys.neighbor_list_builds(), skin, sys.n_pair_candidates(), sys.n_contacts());
    return 0;
  }
  std::mt19937_64 g(15485863);
  const int placed = insert_clumps(sys, tid, 1605, Vec3::Zero(), Vec3(0.4, 0.6, 0.8), g);
  if (placed != 1605) { std::fprintf(stderr, "error: inserted only %d clumps\n", placed); return 3; }
  sys.check_time_step();
  const double n = static_cast<double>(sys.n_spheres());
  const double t1 = timed_run(sys, steps);
  std::printf("ballastgrid phase=settle threads=%d steps=%ld spheres=%zu seconds=%.3f sphere_steps_per_s=%.3e\n",
              threads, steps, sys.n_spheres(), t1, n * steps / t1);
  sys.run(settle);
  if (!bed_file.empty()) Checkpoint::save(sys, bed_file);
  const double t2 = timed_run(sys, steps);
  double zmax = 0;
  for (const auto& x : sys.sphere_position()) zmax = std::max(zmax, x.z() + 0.0168);
  std::printf("ballastgrid phase=dense  threads=%d steps=%ld spheres=%zu seconds=%.3f sphere_steps_per_s=%.3e\n",
              threads, steps, sys.n_spheres(), t2, n * steps / t2);
  std::printf("# ballastgrid bed: t=%.5f ke=%.5g bed_top=%.5f contacts=%zu\n", sys.time(), sys.kinetic_energy(), zmax, sys.n_contacts());
  std::printf("# ballastgrid time step: dt=%.3g s, single-contact estimate %.3g s, stable step of the dense bed's network %.3g s\n",
              s.dt, sys.critical_time_step(), sys.stable_time_step());
  return 0;
}
