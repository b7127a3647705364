// The geogrid as a finite-element beam mesh: a deal.II Triangulation<1,3> of rib
// elements (FE_Q<1,3>(1)^6: three displacements and three rotations per node),
// with co-rotational beam elements (corotational_beam.hpp), junction connectors and
// supports; a static Newton solver with load or displacement control, backtracking line
// search and load-step cutting, its tangent factorised by Eigen's sparse LU (no MPI or
// PETSc: separate models solve on separate threads at once).
//
// Junction connector between two nodes a, b at the same place (a rib end and its
// junction node): the relative displacement and the out-of-plane relative rotation are
// tied by penalty springs k_pen, k_pen_rot (stiff against the ribs), the relative
// rotation about the junction normal n by the in-plane spring k_rot (the paper's
// junction rotation stiffness):
//   W = 1/2 k_pen |u_a - u_b|^2 + 1/2 k_pen_rot |phi_t|^2 + 1/2 k_rot phi_n^2,
// phi = log(R_a R_b^T) (small), phi_n = phi . n, phi_t = phi - phi_n n; n is carried
// by R_b (n = R_b n0).
//
// This header keeps deal.II out (pimpl); beam_model.cpp holds the deal.II parts.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "beam_material.hpp"
#include "beam_section.hpp"
#include "corotational_beam.hpp"
#include "junction_rotation_yield.hpp"

namespace bg::fem {

struct BeamNode {
  Vec3 x;
  std::string tag;  ///< e.g. "clamp", "A".."E", "junction" (free text for output)
};
struct BeamElementSpec {
  int n1 = -1, n2 = -1;
  int section = 0;   ///< index into GridDescription::sections
  Vec3 across = Vec3::UnitY();  ///< in-plane direction across the rib (builds E0)
  int kind = 0;      ///< 0 rib, 1 junction (output only)
  int material = 0;  ///< index into the model's materials
};
struct ConnectorSpec {
  int a = -1, b = -1;
  Vec3 normal = Vec3::UnitZ();  ///< junction normal (initial)
  double k_rot = 0.0;           ///< in-plane rotation stiffness [N m/rad]
  double k_pen = 0.0;           ///< penalty on the relative displacement [N/m]
  double k_pen_rot = 0.0;       ///< penalty on the out-of-plane relative rotation
                                ///< [N m/rad]; 0: k_pen
  RotationYieldParameters rotation_yield;  ///< the in-plane spring's yield (default: none)
};
struct GridDescription {
  std::vector<BeamNode> nodes;
  std::vector<BeamElementSpec> elements;
  std::vector<SectionProperties> sections;
  std::vector<ConnectorSpec> connectors;
};

/// One prescribed degree of freedom: node, component (0-2 displacement, 3-5 rotation
/// about the global axes, as a spin), value at load factor 1 (scaled by the factor).
struct PrescribedDof {
  int node, component;
  double value;
};
struct NodalLoad {
  int node, component;  ///< 0-2 force [N], 3-5 moment [N m]
  double value;         ///< at load factor 1
};

struct SolverSettings {
  /// Residual norm / reference force [-].
  double tolerance = 1e-6;
  int max_iterations = 25;
  int max_cuts = 12;         ///< halvings of a load increment before giving up
  bool line_search = true;
};

struct StepReport {
  double load_factor = 0.0;
  int iterations = 0;
  bool converged = false;
  std::vector<int> ruptured;  ///< elements that ruptured at this step
};

/// A ParaView collection (.pvd) of VTU snapshots: (time or load factor, file name
/// relative to the .pvd's folder). Written to a temporary name and renamed.
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& snapshots);

class BeamModel {
 public:
  BeamModel(const GridDescription& grid, std::shared_ptr<const BeamMaterial> material);
  /// One material per BeamElementSpec::material index.
  BeamModel(const GridDescription& grid,
            std::vector<std::shared_ptr<const BeamMaterial>> materials);
  ~BeamModel();
  BeamModel(const BeamModel&) = delete;
  BeamModel& operator=(const BeamModel&) = delete;

  std::size_t n_nodes() const;
  std::size_t n_elements() const;
  std::size_t n_dofs() const;
  std::size_t n_connectors() const;

  void set_prescribed(const std::vector<PrescribedDof>& p);
  void set_loads(const std::vector<NodalLoad>& l);

  /// Advances the load factor from its current value to `target` in increments of at
  /// most `increment` (cut on failure). Ruptures are checked after each converged
  /// increment; the increment is then re-equilibrated at the same factor. Returns one
  /// report per converged increment; stops early (last report not converged) when an
  /// increment cannot be converged even after the cuts (e.g. the grid fell apart).
  std::vector<StepReport> solve_to(double target, double increment,
                                   const SolverSettings& settings = {});

  double load_factor() const;
  const Vec3& position(int node) const;
  const Mat3& rotation(int node) const;
  Vec3 displacement(int node) const;
  /// Reaction (internal force at a prescribed dof), [N] or [N m].
  double reaction(int node, int component) const;
  /// Axial force [N] and the fibre strain of an element at the current state.
  double axial_force(int element) const;
  double fibre_strain(int element) const;
  bool broken(int element) const;
  /// Element material state (broken flag, largest fibre strain seen), for checkpoints.
  double max_fibre_strain_seen(int element) const;
  void set_material_state(int element, bool broken, double max_fibre_strain);
  /// The whole state of an element's law (with a plastic law's strain and hardening) and
  /// of a connector's in-plane spring (a yielding junction's plastic angle), for
  /// checkpoints.
  const ElementMaterialState& material_state(int element) const;
  void set_material_state(int element, const ElementMaterialState& s);
  const RotationYieldState& connector_state(int connector) const;
  /// Angle of a connector's in-plane spring now, phi . n with phi = log(R_a R_b^T) [rad]
  /// (signed): the rib end turned against its junction about the junction normal, the
  /// angle of the paper's in-plane rotation test.
  double connector_rotation(int connector) const;
  void set_connector_state(int connector, const RotationYieldState& s);
  Vec7 local_deformation(int element) const;

  // ---- for the explicit dynamics (explicit_dynamics.hpp) and the coupling -------------
  /// Internal force and moment at every node at the current state (elements and
  /// connectors), [N] and [N m]; ruptures are not checked here.
  void nodal_internal_forces(std::vector<Vec3>& force, std::vector<Vec3>& moment) const;
  /// The same for the explicit dynamics, in one pass over the elements (frame and local
  /// deformations once) on `threads` threads, deterministic (summed in element order).
  /// With `ruptured`, the elements are also checked for rupture at this state (as
  /// check_ruptures()) and those that ruptured now are appended.
  /// With `damping` (beta > 0), stiffness-proportional damping: each element adds
  /// beta K_l d' to its local forces (K_l its local tangent, d' the rate of its local
  /// deformations from the nodal velocities v, w) and each connector beta times its
  /// springs on the nodes' relative velocity and spin; it acts on deformation only.
  struct RateDamping {
    double beta = 0;                      ///< [s]
    const std::vector<Vec3>* v = nullptr;  ///< nodal velocities [m/s]
    const std::vector<Vec3>* w = nullptr;  ///< nodal angular velocities (world) [rad/s]
  };
  void explicit_internal_forces(std::vector<Vec3>& force, std::vector<Vec3>& moment, int threads,
                                std::vector<int>* ruptured, const RateDamping* damping = nullptr);
  /// explicit_internal_forces in three parts, for a caller that runs its own OpenMP team:
  /// the set-up (serial, before the team; throws on bad input), the loops (called by
  /// every thread of the team, ending with a barrier) and the ruptures found (serial, after).
  void begin_internal_forces(std::vector<Vec3>& force, std::vector<Vec3>& moment, const RateDamping* damping);
  void internal_forces_in_team(std::vector<Vec3>& force, std::vector<Vec3>& moment, bool check_ruptures,
                               const RateDamping* damping);
  void end_internal_forces(std::vector<int>* ruptured) const;
  /// Elastic energy of the elements' local springs and the connectors [J].
  double strain_energy() const;
  /// Moves a node (position and total rotation).
  void set_node_state(int node, const Vec3& x, const Mat3& R);
  /// Lumped nodal masses [kg] and rotary inertias [kg m^2] (each element gives half its
  /// mass rho A L to each node, and half of rho L (I_y + I_z) plus the translational
  /// mass times L^2/12 about the axes normal to it, as an isotropic rotary inertia:
  /// Hinton, Rock & Zienkiewicz 1976's lumping with the bending term kept).
  void lumped_masses(std::vector<double>& mass, std::vector<double>& rotary) const;
  /// Largest stable explicit step: 2 / max over elements of the element's highest
  /// frequency (tangent at the current state, lumped masses) - an upper bound on the
  /// mesh's highest frequency (Irons & Treharne 1971), so the step is safe.
  double element_stable_time_step() const { return element_stable_time_step(true); }
  /// The same; with `connector_penalties` false the connectors' penalty springs are left
  /// out (their dofs moved as one by ExplicitBeamDynamics' rigid connectors), only their
  /// in-plane rotation springs counted.
  double element_stable_time_step(bool connector_penalties) const;
  const std::vector<ConnectorSpec>& connectors() const;
  /// Checks every element for rupture at the current state (as after a converged
  /// static step); returns the elements that ruptured now.
  std::vector<int> check_ruptures();

  /// VTU of the deformed grid: displacement, rotation vector, axial force, fibre
  /// strain, bending moments, broken flag (written to a temporary name, then renamed).
  void write_vtu(const std::string& path) const;
  /// CSV of the reactions at the prescribed dofs: node, tag, component, prescribed
  /// value at the current load factor, reaction [N or N m] (temporary name, renamed).
  void write_reactions_csv(const std::string& path) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bg::fem
