// Small FE meshes shared by the FE and coupling tests.
#pragma once
#include <algorithm>
#include <random>
#include <vector>

#include "fem/beam_model.hpp"
#include "fem/explicit_dynamics.hpp"

namespace bg::fem {

/// n elements along x from the origin to (L, 0, 0), one section, across = y.
inline GridDescription straight_rib(int n, double L, const SectionProperties& sec) {
  GridDescription g;
  for (int k = 0; k <= n; ++k) g.nodes.push_back({Vec3(L * k / n, 0, 0), ""});
  for (int k = 0; k < n; ++k) g.elements.push_back({k, k + 1, 0, Vec3::UnitY(), 0});
  g.sections.push_back(sec);
  return g;
}

/// Two ribs of 3 elements each, (0..L) and (L..2L) along x, joined at x = L by a junction
/// connector between nodes 3 and 4 (the connector is pushed by the caller).
inline GridDescription connector_chain(double L, const SectionProperties& sec) {
  GridDescription g;
  for (int i = 0; i <= 3; ++i) g.nodes.push_back({Vec3(L * i / 3, 0, 0), ""});
  for (int i = 0; i <= 3; ++i) g.nodes.push_back({Vec3(L + L * i / 3, 0, 0), ""});
  for (int i = 0; i < 3; ++i) {
    g.elements.push_back({i, i + 1, 0, Vec3::UnitY(), 0});
    g.elements.push_back({4 + i, 5 + i, 0, Vec3::UnitY(), 0});
  }
  g.sections.push_back(sec);
  return g;
}

/// A yielding junction spring's angle under a monotonic moment M (the bilinear closed
/// form): M / k below the yield moment k phi_y, phi_y + (M - k phi_y) / (r k) above it.
inline double bilinear_connector_angle(double M, double k, double phi_y, double r) {
  const double My = k * phi_y;
  return M <= My ? M / k : phi_y + (M - My) / (r * k);
}

/// All six dofs of `node` held at zero.
inline std::vector<PrescribedDof> clamp(int node) {
  std::vector<PrescribedDof> p;
  for (int c = 0; c < 6; ++c) p.push_back({node, c, 0.0});
  return p;
}

/// A cantilever of `n` elements (node 0 held) stirred by seeded random velocities
/// (1e-3 m/s, 1e-2 rad/s) and stepped freely at dt for up to 3000 steps, or until its
/// kinetic energy passes 1e6 times the start: the largest and the final kinetic energy
/// over the start's (the stable-step tests).
struct StirredEnergy {
  double peak, final;
};
inline StirredEnergy stir_and_step(ExplicitBeamDynamics& dyn, int n, double dt) {
  for (int c = 0; c < 6; ++c) dyn.prescribe_velocity(0, c, 0.0);
  std::mt19937_64 g(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 1; k <= n; ++k) dyn.set_velocity(k, 1e-3 * Vec3(u(g), u(g), u(g)), 1e-2 * Vec3(u(g), u(g), u(g)));
  const double e0 = dyn.kinetic_energy();
  double emax = e0;
  for (int k = 0; k < 3000 && emax < 1e6 * e0; ++k) {
    dyn.step(dt);
    emax = std::max(emax, dyn.kinetic_energy());
  }
  return {emax / e0, dyn.kinetic_energy() / e0};
}

}  // namespace bg::fem
