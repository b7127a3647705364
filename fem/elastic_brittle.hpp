// The paper's elastic-brittle polypropylene for ribs and junctions: linear elastic
// (E, nu; G = E / (2 (1 + nu))) until the largest fibre strain
//   eps_max = u/L0 + |theta2y - theta1y| h / (2 L0) + |theta2z - theta1z| b / (2 L0)
// (axial strain plus the bending strain of the outer fibre from the mean curvature)
// reaches the rupture strain, or the axial force reaches the rupture force; from then
// on the element carries nothing (Chen, McDowell & Thom 2013, sec. 3.2: brittle rib and
// junction failure in the calibration tests).
#pragma once
#include "beam_material.hpp"

namespace bg::fem {

struct ElasticBrittleParameters {
  double youngs_modulus = 3e9;  ///< E [Pa]
  double poisson_ratio = 0.4;   ///< nu [-]
  double density = 900.0;       ///< [kg/m^3]
  double rupture_strain = 1e300;  ///< largest fibre strain at rupture [-]
  double rupture_force = 1e300;   ///< axial force at rupture [N]
};

class ElasticBrittle final : public BeamMaterial {
 public:
  explicit ElasticBrittle(const ElasticBrittleParameters& p);
  std::string name() const override { return "elastic-brittle"; }
  double density() const override { return p_.density; }
  bool linear_while_intact() const override { return true; }
  BeamStiffness stiffness(const SectionProperties& s) const override;
  void response(const Vec7& d, const SectionProperties& s, double L0,
                const ElementMaterialState& state, Vec7& f, Mat7& K) const override;
  bool update(const Vec7& d, const SectionProperties& s, double L0,
              ElementMaterialState& state) const override;
  const ElasticBrittleParameters& parameters() const { return p_; }
  /// The fibre strain measure used for rupture.
  static double fibre_strain(const Vec7& d, const SectionProperties& s, double L0);

 private:
  ElasticBrittleParameters p_;
};

}  // namespace bg::fem
