#include "elasto_plastic.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace bg::fem {

ElastoPlastic::ElastoPlastic(const ElasticBrittleParameters& elastic, const YieldParameters& y)
    : elastic_(elastic), y_(y), brittle_(elastic) {
  if (!(y.yield_strain > 0))
    throw std::invalid_argument("material: yield strain = " + std::to_string(y.yield_strain) + " must be > 0");
  if (!(y.post_yield_ratio > 0 && y.post_yield_ratio <= 1))
    throw std::invalid_argument("material: post-yield stiffness ratio = " + std::to_string(y.post_yield_ratio) +
                                " must be in (0, 1]");
  const double E = elastic.youngs_modulus, r = y.post_yield_ratio;
  H_ = r < 1 ? E * r / (1 - r) : 1e300;
}

void ElastoPlastic::return_map(double eps, const ElementMaterialState& st, double& sigma, double& Et,
                               double& dg) const {
  const double E = elastic_.youngs_modulus;
  const double trial = E * (eps - st.plastic_strain);
  const double radius = E * y_.yield_strain + (H_ < 1e299 ? H_ * st.hardening : 0.0);
  const double f = std::abs(trial) - radius;
  if (f <= 0 || H_ >= 1e299) {
    sigma = trial;
    Et = E;
    dg = 0.0;
    return;
  }
  const double gamma = f / (E + H_), sgn = trial >= 0 ? 1.0 : -1.0;
  sigma = trial - E * gamma * sgn;
  Et = E * H_ / (E + H_);
  dg = gamma * sgn;
}

void ElastoPlastic::response(const Vec7& d, const SectionProperties& s, double L0,
                             const ElementMaterialState& state, Vec7& f, Mat7& K) const {
  brittle_.response(d, s, L0, state, f, K);  // elastic bending, torsion and shear
  if (state.broken) return;
  double sigma, Et, dg;
  return_map(d[0] / L0, state, sigma, Et, dg);
  f[0] = sigma * s.area;
  K(0, 0) = Et * s.area / L0;
}

double ElastoPlastic::commit(const Vec7& d, double L0, ElementMaterialState& state) const {
  double sigma, Et, dg;
  return_map(d[0] / L0, state, sigma, Et, dg);
  state.plastic_strain += dg;
  state.hardening += std::abs(dg);
  return sigma;
}

bool ElastoPlastic::update(const Vec7& d, const SectionProperties& s, double L0,
                           ElementMaterialState& state) const {
  if (state.broken) return false;
  const double sigma = commit(d, L0, state);
  const double eps = ElasticBrittle::fibre_strain(d, s, L0);
  state.max_fibre_strain = std::max(state.max_fibre_strain, eps);
  if (eps >= elastic_.rupture_strain || sigma * s.area >= elastic_.rupture_force) {
    state.broken = true;
    return true;
  }
  return false;
}

void ElastoPlastic::commit_history(const Vec7& d, const SectionProperties& /*s*/, double L0,
                                  ElementMaterialState& state) const {
  if (!state.broken) commit(d, L0, state);
}

std::shared_ptr<const BeamMaterial> make_beam_material(const ElasticBrittleParameters& elastic,
                                                       const YieldParameters& y) {
  if (!y.yields()) return std::make_shared<ElasticBrittle>(elastic);
  return std::make_shared<ElastoPlastic>(elastic, y);
}

}  // namespace bg::fem
