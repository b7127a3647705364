// Rib and junction materials for the co-rotational beam (plain C++ + Eigen).
//
// A material turns an element's local deformations d = (u, theta1, theta2) into local
// forces f_l and their tangent K_l, keeps per-element state, and says when the element
// ruptures. Laws: elastic_brittle.hpp (the paper's); the mismatch-diagnosis issue adds
// elasto-plastic and rate-dependent laws behind the same interface.
#pragma once
#include <memory>
#include <string>

#include "beam_section.hpp"
#include "corotational_beam.hpp"

namespace bg::fem {

struct ElementMaterialState {
  bool broken = false;
  double max_fibre_strain = 0.0;  ///< largest seen [-]
  double plastic_strain = 0.0;    ///< axial plastic strain (elasto_plastic.hpp) [-]
  double hardening = 0.0;         ///< accumulated |plastic strain| (elasto_plastic.hpp) [-]
};

class BeamMaterial {
 public:
  virtual ~BeamMaterial() = default;
  virtual std::string name() const = 0;
  virtual double density() const = 0;  ///< [kg/m^3]
  /// Stiffness resultants of a section in this material (elastic).
  virtual BeamStiffness stiffness(const SectionProperties& s) const = 0;
  /// Local forces and tangent for local deformations d of an element of length L0.
  virtual void response(const Vec7& d, const SectionProperties& s, double L0,
                        const ElementMaterialState& state, Vec7& f, Mat7& K) const = 0;
  /// Updates the state after a converged step; returns true when the element ruptured
  /// in this step.
  virtual bool update(const Vec7& d, const SectionProperties& s, double L0,
                      ElementMaterialState& state) const = 0;
  /// True if the law has a history besides rupture (a plastic strain) that every step
  /// must commit; then the explicit loop calls commit_history() after each step in which
  /// ruptures are not checked (update() commits it when they are).
  virtual bool has_history() const { return false; }
  /// Commits the history of the step that ends at d, without a rupture check.
  virtual void commit_history(const Vec7& /*d*/, const SectionProperties& /*s*/, double /*L0*/,
                              ElementMaterialState& /*state*/) const {}
  /// True if an intact element's response is f = K d with K independent of d and of the
  /// state (then the explicit loop keeps K per element instead of calling response()).
  virtual bool linear_while_intact() const { return false; }
};

}  // namespace bg::fem
