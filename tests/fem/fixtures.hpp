// Small FE meshes shared by the FE and coupling tests.
#pragma once
#include <vector>

#include "fem/beam_model.hpp"

namespace bg::fem {

/// n elements along x from the origin to (L, 0, 0), one section, across = y.
inline GridDescription straight_rib(int n, double L, const SectionProperties& sec) {
  GridDescription g;
  for (int k = 0; k <= n; ++k) g.nodes.push_back({Vec3(L * k / n, 0, 0), ""});
  for (int k = 0; k < n; ++k) g.elements.push_back({k, k + 1, 0, Vec3::UnitY(), 0});
  g.sections.push_back(sec);
  return g;
}

/// All six dofs of `node` held at zero.
inline std::vector<PrescribedDof> clamp(int node) {
  std::vector<PrescribedDof> p;
  for (int c = 0; c < 6; ++c) p.push_back({node, c, 0.0});
  return p;
}

}  // namespace bg::fem
