// The two-way coupling of the DEM particles and the FE grid, exchanged every DEM step
// (DESIGN.md §3). Per DEM step of length dt:
//  1. the grid advances over dt in N sub-steps h = dt / N (h below its stable step, that
//     of its elements and that of its lightest node on the stiffest contact spring),
//     the sphere-rib contacts (rib_contact.hpp) recomputed at every sub-step with the
//     particles where they are at the start of the step (they are far heavier than a rib
//     node: their own contact frequency is resolved by dt);
//  2. the particles take their DEM step with the mean of those sub-step forces, i.e. the
//     exact impulse the grid received, reversed (dem::ExternalForces).
// Exchanging the force only once per DEM step while the grid sub-cycles would hold it
// fixed while the light rib nodes move on the contact spring; the lag pumps energy into
// them (measured: a ball resting on a rib chatters and never settles).
//
// Contact surfaces: elements in a straight line (sharing a node, or joined through a
// junction connector, with tangents within 5 degrees) are one surface, so a contact's
// friction spring carries along a rib and through the junction arms in line with it.
#pragma once
#include <algorithm>
#include <memory>
#include <vector>

#include "dem/checkpoint.hpp"
#include "dem/system.hpp"
#include "fem/beam_model.hpp"
#include "fem/explicit_dynamics.hpp"
#include "rib_contact.hpp"

namespace bg::coupling {

/// Contact surface per element of `g` (see the header).
std::vector<int> contact_surfaces(const fem::GridDescription& g);

class GridCoupling : public dem::ExternalForces {
 public:
  /// `grid_safety`: the FE sub-step is at most this fraction of its stable step (that of
  /// its elements, and of each node on one contact spring: substep_limits()).
  GridCoupling(dem::System& sys, fem::BeamModel& model, fem::ExplicitBeamDynamics& dynamics,
               const fem::GridDescription& g, std::unique_ptr<dem::ContactModel> law,
               const RibContactSettings& s = {}, double grid_safety = 0.5);
  ~GridCoupling() override;
  GridCoupling(const GridCoupling&) = delete;
  GridCoupling& operator=(const GridCoupling&) = delete;

  /// One coupled step of dt = the DEM system's dt: the same as sys.step(), which calls
  /// before_forces() (the grid's sub-steps) and add() (their mean force on the spheres).
  void step();
  void before_forces(const dem::System& sys) override;
  /// A frozen grid stands still (its FE dynamics are not stepped) and is a fixed obstacle
  /// to the particles: one contact evaluation per DEM step, nothing passed to the nodes.
  void set_frozen(bool frozen) { frozen_ = frozen; }
  bool frozen() const { return frozen_; }
  void run(long steps);

  void add(const dem::System& sys, std::vector<Vec3>& f, std::vector<Vec3>& t) override;
  /// The sphere-rib law's stiffness: the DEM's critical step accounts for the grid.
  double max_stiffness() const override { return contact_.law().max_stiffness(); }
  /// The last step's sphere-rib contacts, for the DEM network's stable step.
  void ground_springs(std::vector<GroundSpring>& out) const override;

  const RibContact& contact() const { return contact_; }
  RibContact& contact() { return contact_; }
  const std::vector<Vec3>& grid_force() const { return node_f_; }    ///< on the nodes, last step [N]
  const std::vector<Vec3>& grid_moment() const { return node_m_; }   ///< [N m]
  int substeps() const { return substeps_; }  ///< of the last step (1 while frozen)
  /// Sub-steps per DEM step of the system's dt once the grid is free: ceil(dt / grid step).
  int substeps_when_free() const;
  /// What bounds the FE sub-step: the elements' stable step (2 / omega_max), and a node
  /// on one contact spring, the least over the nodes of 2 sqrt(m / k) and of
  /// 2 sqrt(J / (k a^2)), a the half diagonal of the sections meeting at the node (a
  /// contact at a corner turns it with a moment stiffness up to k a^2); a rigid junction
  /// pair counts as one node. The sub-step is `safety` times the least [s].
  struct SubstepLimits {
    double elements = 0.0, contact_translation = 0.0, contact_rotation = 0.0, safety = 1.0;
  };
  const SubstepLimits& substep_limits() const { return limits_; }
  double grid_time_step() const { return grid_dt_; }  ///< the largest sub-step [s]
  long candidate_list_builds() const { return list_builds_; }
  /// The grid's state (node positions, rotations, velocities, element material states,
  /// clock, ruptures) and the contacts' shear histories, into / from a DEM checkpoint's
  /// extras ("grid_*" and "rib_history_*" arrays): with the DEM state (dem::Checkpoint)
  /// a coupled run resumes bitwise.
  void save(dem::CheckpointExtras& ex) const;
  /// Throws std::runtime_error if the extras do not hold this grid's state.
  void load(const dem::CheckpointExtras& ex);

  /// The element states the contacts see (current positions, rotations, velocities).
  std::vector<RibElement> elements() const;

 private:
  dem::System& sys_;
  fem::BeamModel& model_;
  fem::ExplicitBeamDynamics& dyn_;
  std::vector<fem::BeamElementSpec> specs_;
  std::vector<fem::SectionProperties> sections_;
  std::vector<int> surface_;
  RibContact contact_;
  std::vector<Vec3> node_f_, node_m_;
  // the mean sub-step force and moment on each touched sphere, for the DEM step; with
  // its body id and place in its body (the DEM may re-sort its bodies in step())
  struct MeanForce {
    int sphere, id, local;
    Vec3 f, t;
  };
  std::vector<MeanForce> mean_;
  std::vector<Vec3> fs_, ts_;  // one sub-step's forces on the spheres
  std::vector<int> slot_;      // sphere -> its entry in mean_ (-1: none)
  std::vector<RibElement> els_;  // before_forces' element states
  void fill_elements(std::vector<RibElement>& out) const;
  void fill_elements_in_team(std::vector<RibElement>& out) const;
  // the elements, and the drifts since the candidate list (nodes returned, spheres into
  // sphere_drift when asked), in one team
  double refresh_elements(std::vector<RibElement>& els, bool spheres, double& sphere_drift);
  int threads() const { return std::max(1, sys_.settings().threads); }
  void build_candidates(const std::vector<RibElement>& els);
  double grid_dt_ = 0.0;
  SubstepLimits limits_;
  double min_section_ = 1e300;  ///< smallest section extent [m]
  // the contact candidate list's reference state (see step())
  std::vector<Vec3> list_x_, list_node_x_;
  std::vector<int> list_id_;
  double list_margin_ = 0.0;
  long list_builds_ = 0;
  int substeps_ = 1;
  bool frozen_ = false;
};

}  // namespace bg::coupling
