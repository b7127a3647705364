// settle_bed BED.h5 MU ALPHA DT STEPS [DAMPING_RATIO [WALL_MU]]: loads a saved bed (a
// checkpoint of dem/ only, e.g. coupled_pullout's lower_half.h5), gives every contact law
// friction MU (walls WALL_MU) and the viscous ratio, Cundall damping ALPHA and step DT, and
// steps it STEPS times on one thread, printing the mean unbalanced-force ratio, the kinetic
// energy and the fastest body 20 times: does the bed reach static equilibrium on its own?
// (README, "Equilibrium around the grid": the lower half falls to a ratio of ~2e-9.)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include "dem/checkpoint.hpp"
#include "dem/linear_contact.hpp"
#include "dem/system.hpp"
using namespace bg::dem;
int main(int argc, char** argv) {
  if (argc < 6) {
    std::fprintf(stderr, "usage: settle_bed BED.h5 MU ALPHA DT STEPS [DAMPING_RATIO [WALL_MU]]\n");
    return 2;
  }
  std::string file = argv[1];
  double mu = std::atof(argv[2]), alpha = std::atof(argv[3]), dt = std::atof(argv[4]);
  long steps = std::atol(argv[5]);
  double damp = argc > 6 ? std::atof(argv[6]) : 0.0;
  double wmu = argc > 7 ? std::atof(argv[7]) : mu;
  SystemSettings s; s.dt = dt; s.local_damping = alpha; s.skin = 0.004; s.threads = 1;
  System sys(s);
  LinearContactParameters p; p.kn = p.ks = 1e8; p.friction = mu; p.damping_normal = p.damping_shear = damp;
  LinearContactParameters w = p; w.friction = wmu;
  for (int k = 0; k < 8; ++k) sys.add_contact_model(std::make_unique<LinearContact>(k % 2 ? w : p));
  CheckpointExtras ex;
  Checkpoint::load(sys, file, &ex);
  sys.settings().dt = dt; sys.settings().local_damping = alpha; sys.settings().threads = 1;
  sys.set_particle_model(0);
  std::printf("bodies %zu spheres %zu walls %zu t0 %.4f\n", sys.n_bodies(), sys.sphere_position().size(), sys.walls().size(), sys.time());
  for (long k = 0; k <= steps; ++k) {
    if (k % std::max(1L, steps / 20) == 0) {
      double vmax = 0;
      for (std::size_t b = 0; b < sys.n_bodies(); ++b) vmax = std::max(vmax, sys.body_velocity()[b].norm());
      std::printf("step %7ld t %.4f ratio %.3e KE %.3e vmax %.3e\n", k, sys.time(), sys.mean_unbalanced_force_ratio(0), sys.kinetic_energy(), vmax);
      std::fflush(stdout);
    }
    sys.step();
  }
}
