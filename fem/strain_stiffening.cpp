#include "strain_stiffening.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace bg::fem {

StrainStiffening::StrainStiffening(const ElasticBrittleParameters& elastic, double c)
    : elastic_(elastic), brittle_(elastic), c_(c) {
  if (!(c >= 0)) throw std::invalid_argument("material: stiffening coefficient = " + std::to_string(c) + " must be >= 0");
}

void StrainStiffening::response(const Vec7& d, const SectionProperties& s, double L0,
                                const ElementMaterialState& state, Vec7& f, Mat7& K) const {
  brittle_.response(d, s, L0, state, f, K);  // elastic bending, torsion and shear
  if (state.broken) return;
  const double eps = d[0] / L0, EA = elastic_.youngs_modulus * s.area;
  f[0] = EA * eps * (1 + c_ * eps);
  K(0, 0) = EA * (1 + 2 * c_ * eps) / L0;
}

bool StrainStiffening::update(const Vec7& d, const SectionProperties& s, double L0,
                              ElementMaterialState& state) const {
  if (state.broken) return false;
  const double eps = ElasticBrittle::fibre_strain(d, s, L0);
  state.max_fibre_strain = std::max(state.max_fibre_strain, eps);
  const double ea = d[0] / L0;
  if (eps >= elastic_.rupture_strain ||
      elastic_.youngs_modulus * s.area * ea * (1 + c_ * ea) >= elastic_.rupture_force) {
    state.broken = true;
    return true;
  }
  return false;
}

}  // namespace bg::fem
