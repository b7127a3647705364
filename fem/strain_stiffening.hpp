// A strain-stiffening rib: the axial force grows faster than linearly,
//   N = E A eps (1 + c eps),  dN/deps = E A (1 + 2 c eps),
// with eps = u / L0 and c >= 0 the stiffening coefficient (c = 10: 2 x the initial
// tangent at 5 % strain); bending, torsion and shear elastic; rupture as
// elastic_brittle.hpp. Such a convex curve comes from progressive alignment of the
// polymer chains or from a rib that straightens as it is loaded. It is NOT one of the
// mismatch diagnosis's candidates: the synthetic-recording generator uses it as the
// out-of-library effect, on which the diagnosis must not name a candidate with
// confidence.
#pragma once
#include "beam_material.hpp"
#include "elastic_brittle.hpp"

namespace bg::fem {

class StrainStiffening final : public BeamMaterial {
 public:
  StrainStiffening(const ElasticBrittleParameters& elastic, double c);
  std::string name() const override { return "strain-stiffening"; }
  double density() const override { return elastic_.density; }
  BeamStiffness stiffness(const SectionProperties& s) const override { return brittle_.stiffness(s); }
  void response(const Vec7& d, const SectionProperties& s, double L0,
                const ElementMaterialState& state, Vec7& f, Mat7& K) const override;
  bool update(const Vec7& d, const SectionProperties& s, double L0,
              ElementMaterialState& state) const override;

 private:
  ElasticBrittleParameters elastic_;
  ElasticBrittle brittle_;
  double c_;
};

}  // namespace bg::fem
