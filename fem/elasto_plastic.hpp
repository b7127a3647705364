// Elasto-plastic polypropylene for ribs and junctions: the rib's axial force follows a
// bilinear law with linear isotropic hardening (1D return mapping, Simo & Hughes 1998,
// "Computational Inelasticity", sec. 1.4):
//   sigma_trial = E (eps - eps_p),  f = |sigma_trial| - (sigma_y + H alpha),
//   f > 0:  d_gamma = f / (E + H),  sigma = sigma_trial - E d_gamma sign(sigma_trial),
//           eps_p += d_gamma sign,  alpha += d_gamma,  tangent E_t = E H / (E + H),
// with eps = u / L0 the element's axial strain, sigma_y = E eps_y, and the post-yield
// stiffness ratio r = E_t / E (H = E r / (1 - r)). Bending, torsion and shear stay
// elastic. Rupture as elastic_brittle.hpp: the largest fibre strain (total, axial plus
// outer-fibre bending) reaches the rupture strain, or the axial force the rupture force.
// Drawn polypropylene geogrid ribs soften from a few per cent strain (their tensile
// curves are concave well before rupture); the paper's model is linear to rupture. This
// law is the "rib material nonlinearity" candidate of the mismatch diagnosis.
#pragma once
#include <memory>

#include "beam_material.hpp"
#include "elastic_brittle.hpp"

namespace bg::fem {

struct YieldParameters {
  double yield_strain = 1e300;     ///< eps_y [-] (>= 1e30: no yield, elastic-brittle)
  double post_yield_ratio = 1.0;   ///< r = E_t / E, in (0, 1] [-]
  bool yields() const { return yield_strain < 1e30; }
};

class ElastoPlastic final : public BeamMaterial {
 public:
  ElastoPlastic(const ElasticBrittleParameters& elastic, const YieldParameters& y);
  std::string name() const override { return "elasto-plastic"; }
  double density() const override { return elastic_.density; }
  BeamStiffness stiffness(const SectionProperties& s) const override { return brittle_.stiffness(s); }
  void response(const Vec7& d, const SectionProperties& s, double L0,
                const ElementMaterialState& state, Vec7& f, Mat7& K) const override;
  bool update(const Vec7& d, const SectionProperties& s, double L0,
              ElementMaterialState& state) const override;
  bool has_history() const override { return true; }
  void commit_history(const Vec7& d, const SectionProperties& s, double L0,
                      ElementMaterialState& state) const override;

 private:
  /// Axial stress, algorithmic tangent modulus and plastic increment (signed) at strain
  /// eps from the converged state.
  void return_map(double eps, const ElementMaterialState& st, double& sigma, double& Et,
                  double& dgamma_signed) const;
  /// The return map at d committed to the state; the axial stress.
  double commit(const Vec7& d, double L0, ElementMaterialState& state) const;
  ElasticBrittleParameters elastic_;
  YieldParameters y_;
  ElasticBrittle brittle_;
  double H_ = 0.0;
};

/// The material for `elastic` and `y`: ElasticBrittle when y does not yield, else
/// ElastoPlastic.
std::shared_ptr<const BeamMaterial> make_beam_material(const ElasticBrittleParameters& elastic,
                                                       const YieldParameters& y);

}  // namespace bg::fem
