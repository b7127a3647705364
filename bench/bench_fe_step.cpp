// Cost of the FE grid's explicit step in the pull-out box: the paper-size SSLA30
// specimen as coupled_pullout lays it (coupling::FePulloutGrid::lay, 4 elements per
// rib), rigid junction connectors, density scale 100, a small random velocity field so
// every element is deformed; timed per ExplicitBeamDynamics::step (internal forces of
// every element, the nodal update) with 1 and 2 threads, undamped and with the stiffness
// damping beta = 1e-5 s (its deformation rates and damping forces per element).
//   bench_fe_step [steps=4000] [max threads=2]
#include <deal.II/base/multithread_info.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <random>

#include "coupling/fe_pullout_grid.hpp"
#include "dem/linear_contact.hpp"
#include "dem/system.hpp"
#include "fem/elastic_brittle.hpp"
#include "fem/explicit_dynamics.hpp"
#include "fem/product_file.hpp"

using namespace bg;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  dealii::MultithreadInfo::set_thread_limit(1);  // deal.II's own task threads off (ours are explicit)
  const int steps = argc > 1 ? std::atoi(argv[1]) : 4000;
  const int max_threads = argc > 2 ? std::atoi(argv[2]) : 2;
  const fem::Product p = fem::read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA30.prm");
  coupling::PulloutBox box;
  coupling::FeGridSettings s;
  s.density_scale = 100;  // coupled_pullout's default
  fem::SpecimenLabels lab;
  const fem::GridDescription g = coupling::FePulloutGrid::lay(p, box, s, 0.2, lab);
  fem::ElasticBrittleParameters r = p.rib_material, j = p.junction_material;
  r.density *= 100;
  j.density *= 100;
  fem::BeamModel model(g, {std::make_shared<fem::ElasticBrittle>(r), std::make_shared<fem::ElasticBrittle>(j)});
  std::printf("bench_fe_step: %s, %zu nodes, %zu elements, %zu connectors\n", p.name.c_str(), g.nodes.size(),
              g.elements.size(), g.connectors.size());
  {  // what bounds the FE sub-step in the box (the ballast's kn = 1e8 N/m on the ribs)
    dem::System sys(dem::SystemSettings{});
    coupling::FePulloutGrid fe(sys, p, box, s, 0.2, dem::LinearContactParameters{1e8, 1e8, 0.6});
    std::printf("  grid in the box: %s\n", fe.summary_line().c_str());
    const auto& l = fe.coupling().substep_limits();
    std::printf("  sub-step bounds: elements %.3g s, node on a contact %.3g s, node turning on a contact %.3g s\n",
                l.elements, l.contact_translation, l.contact_rotation);
  }
  for (int threads = 1; threads <= max_threads; ++threads)
    for (double beta : {0.0, 1e-5}) {
      fem::ExplicitBeamDynamics dyn(model, 20.0, true);
      dyn.set_threads(threads);
      dyn.set_stiffness_damping(beta);
      const double dt = 0.5 * dyn.stable_time_step();
      std::mt19937 rng(7);
      std::normal_distribution<double> n(0.0, 1e-3);
      for (std::size_t k = 0; k < g.nodes.size(); ++k)
        dyn.set_velocity(static_cast<int>(k), fem::Vec3(n(rng), n(rng), n(rng)), fem::Vec3(n(rng), n(rng), n(rng)));
      for (int k = 0; k < 100; ++k) dyn.step(dt);  // warm-up
      const auto t0 = Clock::now();
      for (int k = 0; k < steps; ++k) dyn.step(dt);
      const double us = 1e6 * std::chrono::duration<double>(Clock::now() - t0).count() / steps;
      std::vector<fem::Vec3> f, m;
      const auto t1 = Clock::now();
      for (int k = 0; k < steps; ++k) model.explicit_internal_forces(f, m, threads, nullptr);
      const double us_f = 1e6 * std::chrono::duration<double>(Clock::now() - t1).count() / steps;
      std::printf("  %d thread%s, stiffness damping %5.0e s: step %7.1f us, internal forces alone (undamped) %7.1f us "
                  "(%.3f us per element); stable step %.3g s\n",
                  threads, threads > 1 ? "s" : " ", beta, us, us_f, us_f / g.elements.size(), dyn.stable_time_step());
    }
  return 0;
}
