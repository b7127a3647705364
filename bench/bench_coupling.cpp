// Cost of the sphere-rib contact layer against the DEM step it rides on: the SSLA20 FE
// specimen (0.7 x 0.4 m) under a lattice of 3024 spheres of the paper's clump-ball radius
// (16.8 mm, a layer resting on the grid), timed per call:
//   - RibContact::compute with its own broad phase,
//   - one DEM step's worth of grid sub-steps (one broad phase, N narrow phases), and the
//     same with the candidate list kept from an earlier step (GridCoupling keeps it
//     Verlet-style while nothing moved more than its margin),
//   - dem::System::step for the same spheres (the reference).
//   bench_coupling [substeps=8] [repeats=200]
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "coupling/rib_contact.hpp"
#include "dem/linear_contact.hpp"
#include "fem/grid_generator.hpp"
#include "fem/product_file.hpp"

using namespace bg;
using Clock = std::chrono::steady_clock;
using dem::Vec3;

int main(int argc, char** argv) {
  const int substeps = argc > 1 ? std::atoi(argv[1]) : 8;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 200;
  const fem::Product p = fem::read_product(std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm");
  fem::SpecimenLabels lab;
  const fem::GridDescription g = fem::generate_specimen(p, fem::SpecimenSize{}, lab);
  const double z0 = 0.2;
  std::vector<coupling::RibElement> els;
  for (const auto& e : g.elements) {
    coupling::RibElement r;
    r.n1 = e.n1;
    r.n2 = e.n2;
    r.x1 = g.nodes[e.n1].x + Vec3(0, 0, z0);
    r.x2 = g.nodes[e.n2].x + Vec3(0, 0, z0);
    r.across = e.across;
    r.width = g.sections[e.section].width;
    r.depth = g.sections[e.section].depth;
    els.push_back(r);
  }
  dem::LinearContactParameters lp;
  lp.kn = lp.ks = 1e8;
  lp.friction = 0.6;
  dem::SystemSettings st;
  st.dt = 2e-6;
  dem::System sys(st);
  sys.add_contact_model(std::make_unique<dem::LinearContact>(lp));
  const double r = 0.0168, gap = 2 * r;
  for (int i = 0; i < 21; ++i)
    for (int j = 0; j < 12; ++j)
      for (int k = 0; k < 12; ++k)  // layer k = 6 rests on the grid top (1 mm above z0)
        sys.add_sphere(Vec3(r + i * gap, r + j * gap, z0 + 0.0009 + r + (k - 6) * gap), r, 2600.0);
  coupling::RibContact contact(std::make_unique<dem::LinearContact>(lp));
  std::vector<Vec3> f(sys.n_spheres()), t(sys.n_spheres()), nf, nm;
  const int nn = static_cast<int>(g.nodes.size());
  auto time = [&](auto&& body) {
    const auto t0 = Clock::now();
    for (int k = 0; k < repeats; ++k) body();
    return std::chrono::duration<double>(Clock::now() - t0).count() / repeats;
  };
  const double full = time([&] { contact.compute(sys, els, nn, st.dt, f, t, nf, nm); });
  const std::size_t touching = contact.contacts().size();
  const double step = time([&] {
    contact.find_candidates(sys, els, 1e-4);
    contact.keep_candidates(true);
    for (int k = 0; k < substeps; ++k) contact.compute(sys, els, nn, st.dt / substeps, f, t, nf, nm);
    contact.keep_candidates(false);
  });
  contact.find_candidates(sys, els, 1e-4);
  contact.keep_candidates(true);
  const double kept = time([&] {
    for (int k = 0; k < substeps; ++k) contact.compute(sys, els, nn, st.dt / substeps, f, t, nf, nm);
  });
  contact.keep_candidates(false);
  sys.step();
  const double dem = time([&] { sys.step(); });
  std::printf("bench_coupling: %zu spheres, %zu elements, %zu sphere-rib contacts\n", sys.n_spheres(), els.size(),
              touching);
  std::printf("  RibContact::compute with its broad phase:    %8.1f us\n", 1e6 * full);
  std::printf("  one DEM step of grid contact (%d sub-steps): %8.1f us\n", substeps, 1e6 * step);
  std::printf("  the same with the candidate list kept:       %8.1f us\n", 1e6 * kept);
  std::printf("  dem::System::step (reference):               %8.1f us\n", 1e6 * dem);
  std::printf("  contact layer / DEM step: %.2f (list rebuilt), %.2f (list kept)\n", step / dem, kept / dem);
  return 0;
}
