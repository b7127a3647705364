// The DEM system: rigid bodies (clumps of spheres, a lone sphere being a one-sphere
// clump), walls, contact models, and the explicit time-step loop.
//
// Time integration (PFC-style central differences / leapfrog, Itasca PFC3D manual):
//   V(n+1/2) = V(n-1/2) + dt (F(n) + Fd) / m,      X(n+1) = X(n) + dt V(n+1/2)
//   L(n+1/2) = L(n-1/2) + dt (T(n) + Td)           (angular momentum, world frame)
//   q(n+1)   = exp(dt w(n+1/2)) q(n),  w = R I^-1 R^T L evaluated at the mid-step
//              orientation (implicit midpoint, two fixed-point passes), so a body with
//              non-spherical inertia precesses by Euler's equations and, torque-free,
//              conserves L exactly and energy to O(dt^2) without drift.
// Local non-viscous damping (Cundall): Fd_k = -alpha |F_k| sign(V_k), Td_k likewise.
//
// Contact forces are computed per pair over a static share of the contact list per
// thread, each thread adding into its own per-sphere buffers; the buffers are summed in
// thread order per sphere, and per body over its spheres in order. So the same input
// and thread count give bitwise the same result; a checkpoint restores the neighbour
// list and its rebuild reference exactly, so a restart continues bit for bit.
#pragma once
#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "clump_template.hpp"
#include "contact_model.hpp"
#include "gravity.hpp"
#include "neighbor_list.hpp"
#include "parallel_bond.hpp"
#include "types.hpp"
#include "wall.hpp"

namespace bg::dem {
class LinearContact;

struct SystemSettings {
  double dt = 1e-5;                ///< time step [s]
  bool allow_dt_above_critical = false;  ///< explicit override, logged
  double local_damping = 0.0;      ///< alpha [-]
  double skin = 0.004;             ///< Verlet skin [m]
  /// > 0: a sphere's share of the skin is at most this times its radius (neighbor_list.hpp);
  /// 0: every sphere has skin / 2 [-]
  double skin_radius_ratio = 0.0;
  int threads = 1;  ///< at most this many; one per 1000 spheres (see threads_in_use)
  /// Re-sort bodies into spatial (cell) order every this many steps (0: never), with a
  /// neighbour-list rebuild (contact history carried). Neighbouring bodies then sit close in memory, and each
  /// thread's share of bodies and contacts is one region of space: far fewer cache
  /// lines move between cores. Body indices change; body_id() stays.
  long sort_interval = 0;
};

class System;

/// Forces from outside the particle system (e.g. the FE grid's ribs, coupling/), added
/// once per step after the contact and bond forces and before the integration, from the
/// state the contacts saw.
class ExternalForces {
 public:
  virtual ~ExternalForces() = default;
  /// Called at the start of every System::step(), after any re-sort and neighbour-list
  /// rebuild, before the forces (e.g. the FE grid takes its sub-steps over this step).
  virtual void before_forces(const System& /*sys*/) {}
  /// Adds to f[s] (force at the centre of sphere s) and t[s] (moment about it).
  virtual void add(const System& sys, std::vector<Vec3>& f, std::vector<Vec3>& t) = 0;
  /// Largest contact stiffness it presents to a sphere [N/m] (for the critical step).
  virtual double max_stiffness() const { return 0.0; }
  /// Its touching contacts as springs to ground (sphere, contact point, unit normal,
  /// tangent kn and ks [N/m]), for the network's stable step (System::stable_time_step).
  struct GroundSpring {
    int sphere;
    Vec3 point, normal;
    double kn, ks;
  };
  virtual void ground_springs(std::vector<GroundSpring>& out) const { out.clear(); }
};

/// A template registered with the system: spheres in the principal frame.
struct BodyTemplate {
  std::vector<Vec3> local;     ///< sphere centres relative to the COM, principal frame
  std::vector<double> radius;
  double mass = 0.0, volume = 0.0;
  Vec3 inertia = Vec3::Zero();   ///< principal moments
  Quat principal = Quat::Identity();  ///< rotation principal frame -> template frame
  Vec3 com = Vec3::Zero();       ///< COM in the template frame
  double density = 0.0;
};

class System {
 public:
  explicit System(const SystemSettings& s = {});

  // ---- set-up ------------------------------------------------------------------
  int add_contact_model(std::unique_ptr<ContactModel> m);  ///< returns model index
  /// Model `model` becomes `m` from the next step on (every pair, wall and group that
  /// uses that index); the contacts' histories are kept (a test phase after the
  /// preparation: other dashpots on the same contacts).
  void replace_contact_model(int model, std::unique_ptr<ContactModel> m);
  void set_particle_model(int model) { particle_model_ = model; }
  /// Contact law per pair of body groups (e.g. ballast-ballast, ballast-grid ball,
  /// grid ball-grid ball): sphere-sphere contacts between a body of group ga and one of
  /// group gb use `model` (both orders). Pairs not set use the particle model.
  void set_pair_model(int ga, int gb, int model);
  /// The group of a body (0 unless set): selects the pair's contact law.
  void set_body_group(int body, int group);
  const std::vector<int>& body_group() const { return body_group_; }
  /// Gravity on bodies of `group` scaled by `factor` (e.g. 1/s for a grid whose density
  /// is scaled by s for its time step: it then weighs what the real grid weighs). Set-up,
  /// not checkpointed.
  void set_group_gravity(int group, double factor);
  /// Bodies of `group` get their own damping instead of settings().local_damping: Cundall
  /// local damping `local` and mass-proportional damping at `rate` (force -rate m v,
  /// torque -rate L) [1/s]. Set-up, not checkpointed.
  void set_group_damping(int group, double local, double rate);
  /// The contact law index between bodies a and b.
  int pair_model(int a, int b) const {
    if (n_groups_ == 0) return particle_model_;
    return group_pair_model(body_group_[a], body_group_[b]);
  }
  /// The law between groups ga and gb.
  int group_pair_model(int ga, int gb) const {
    if (ga >= n_groups_ || gb >= n_groups_) return particle_model_;
    const int m = pair_models_[ga * n_groups_ + gb];
    return m < 0 ? particle_model_ : m;
  }
  /// Spheres of bodies in `group` meet every wall with `model` instead of the wall's own
  /// (e.g. a bonded grid's soft balls against the slot walls).
  void set_group_wall_model(int group, int model);
  /// The law between wall w and a sphere of body b.
  int wall_model(const Wall& w, int b) const {
    const int g = body_group_[b];
    return g < static_cast<int>(group_wall_models_.size()) && group_wall_models_[g] >= 0 ? group_wall_models_[g]
                                                                                          : w.model;
  }
  const ContactModel& contact_model(int m) const { return *models_[m]; }
  int add_template(const ClumpTemplate& t, double density,
                   const MassPropertiesOptions& opt = {});
  /// A copy of template `id` enlarged by `scale` (> 0) about its template-frame origin:
  /// sphere positions and radii times scale, mass and volume times scale^3, principal
  /// moments times scale^5, principal axes the same (exact, no new integration).
  int add_scaled_template(int id, double scale);
  /// Adds a body whose template frame sits at `origin` with orientation `q`.
  int add_body(int template_id, const Vec3& origin, const Quat& q = Quat::Identity(),
               const Vec3& velocity = Vec3::Zero(), const Vec3& omega = Vec3::Zero());
  /// A lone sphere (its own one-sphere template).
  int add_sphere(const Vec3& x, double r, double density, const Vec3& v = Vec3::Zero());
  int add_wall(const Wall& w);
  /// A parallel-bond parameter set (e.g. the grid's LD, TD and Z bonds); returns its type.
  int add_bond_type(const ParallelBondParameters& p);
  /// Replaces the parameters of bond type `type`: its bonds keep their forces and
  /// moments, their radius follows the new radius rule, and from the next step on they
  /// respond with the new stiffnesses and break at the new strengths (a prepared grid
  /// given another material).
  void set_bond_type(int type, const ParallelBondParameters& p);
  /// Bonds spheres i and j (different bodies) with a bond of `type`, in its reference
  /// state (no force) at the current configuration. Returns the bond index.
  int add_bond(int sphere_i, int sphere_j, int type);
  /// Removes bodies (flag per body); keeps order and the contact history of the rest.
  void remove_bodies(const std::vector<char>& remove);
  /// Scales the radius of a lone-sphere body (mass and inertia follow).
  void set_sphere_radius(int body, double r);
  /// Multiplies a body's mass and inertia by `factor` (> 0), its velocity and spin kept
  /// (a mass scaling changed on a prepared sample).
  void scale_body_mass(int body, double factor);
  /// Reorders the bodies (and their spheres): order[new index] = old index. Contact
  /// history, ids and all state follow; the neighbour list is rebuilt at the next step.
  void reorder_bodies(const std::vector<int>& order);
  /// Reorders the bodies by the cell (z, then y, then x; cells of two sphere
  /// diameters) of their centre of mass, keeping the current order within a cell.
  void sort_bodies_spatially();
  /// Installs (nullptr: removes) a source of external forces; not owned, not checkpointed
  /// (its own state is its owner's to save).
  void set_external_forces(ExternalForces* e) { external_ = e; }
  /// A force applied at the centre of mass of the body with id `body_id` (its
  /// System::body_id, which survives re-sorting), added to its contact forces and
  /// weight in every step until changed or cleared (e.g. a loading frame on a
  /// surcharge block). Set-up, not checkpointed: the caller sets it again after a restart.
  void set_applied_force(int body_id, const Vec3& F);
  void clear_applied_forces() { applied_.clear(); }
  /// Fixes a body: it keeps its velocity and ignores forces (e.g. a clamp).
  void set_fixed(int body, bool fixed) { body_fixed_[body] = fixed ? 1 : 0; }
  bool fixed(int body) const { return body_fixed_[body] != 0; }
  /// Bonds break at their strength (default) or not at all (e.g. while a bonded grid is
  /// installed and the sample made around it). Set-up, not checkpointed.
  void set_bond_rupture(bool on) { bond_rupture_ = on; }
  bool bond_rupture() const { return bond_rupture_; }

  // ---- running -----------------------------------------------------------------
  /// Critical time step: min over bodies of sqrt(m/k) and, per principal axis,
  /// sqrt(I_k / (k l_k^2)) with l_k the largest lever arm about that axis
  /// (PFC3D's estimate; k = the largest contact stiffness in use, external forces'
  /// included).
  double critical_time_step() const;
  /// Stable time step of the current contact network: the largest eigenfrequency of
  /// the linearised touching network (Lanczos, `iterations` steps), with the bounds of
  /// viscous and local damping (see stable_time_step.cpp). Several times smaller than
  /// critical_time_step() in a dense bed. Without contacts: critical_time_step().
  double stable_time_step(int iterations = 60) const;
  /// Throws std::invalid_argument naming dt if it exceeds the critical step and no
  /// override is set; logs the override otherwise.
  void check_time_step() const;
  void step();
  void run(long nsteps);
  /// Threads the loops use: settings().threads, but at most one per 1000 spheres.
  int threads_in_use() const;

  // ---- state (read access for output/diagnostics) -------------------------------
  std::size_t n_bodies() const { return body_m_.size(); }
  std::size_t n_spheres() const { return sph_r_.size(); }
  double time() const { return time_; }
  long step_count() const { return step_; }
  /// Mutable settings: after changing the skin, call invalidate_neighbor_list().
  SystemSettings& settings() { return settings_; }
  /// The neighbour list is rebuilt at the next step (contact history carried).
  void invalidate_neighbor_list() { nl_valid_ = false; }
  /// Sphere-sphere pairs in the Verlet list (touching or not), and list builds so far.
  std::size_t n_pair_candidates() const { return nl_.pi.size(); }
  long neighbor_list_builds() const { return nl_builds_; }
  const SystemSettings& settings() const { return settings_; }
  GravitySchedule& gravity() { return gravity_; }
  std::vector<Wall>& walls() { return walls_; }
  const std::vector<Wall>& walls() const { return walls_; }
  const std::vector<BondState>& bonds() const { return bonds_; }
  /// A bond's state, to put it into a given one (a bonded grid put into another model's
  /// deformed shape: load_bond_by_motion); the next step goes on from it.
  BondState& bond_state(std::size_t k) { return bonds_.at(k); }
  const std::vector<ParallelBondParameters>& bond_types() const { return bond_types_; }
  std::size_t n_intact_bonds() const;
  /// Bonds that broke so far, in the order they broke.
  std::vector<int> broken_bonds() const;
  std::mt19937_64& rng() { return rng_; }
  const std::vector<BodyTemplate>& templates() const { return templates_; }

  const std::vector<Vec3>& sphere_position() const { return sph_x_; }
  const std::vector<Vec3>& sphere_velocity() const { return sph_v_; }
  const std::vector<double>& sphere_radius() const { return sph_r_; }
  const std::vector<int>& sphere_body() const { return sph_body_; }
  const std::vector<Vec3>& body_position() const { return body_x_; }
  const std::vector<Vec3>& body_velocity() const { return body_v_; }
  const std::vector<Vec3>& body_omega() const { return body_w_; }
  const std::vector<Vec3>& body_angular_momentum() const { return body_l_; }
  const std::vector<Quat>& body_orientation() const { return body_q_; }
  const std::vector<double>& body_mass() const { return body_m_; }
  const std::vector<Vec3>& body_inertia() const { return body_i_; }
  const std::vector<int>& body_first_sphere() const { return body_first_; }
  const std::vector<int>& body_sphere_count() const { return body_count_; }
  const std::vector<Vec3>& body_force() const { return body_f_; }
  /// Torque about each body's centre of mass (contacts, bonds) of the last step [N m].
  const std::vector<Vec3>& body_torque() const { return body_t_; }
  const std::vector<int>& body_template() const { return body_template_; }  ///< -1: lone sphere
  /// Persistent id of each body: its index when it was added. Indices change when
  /// bodies are removed or re-sorted; ids never do.
  const std::vector<int>& body_id() const { return body_id_; }
  /// Current index of the body with this id, or -1 (removed).
  int index_of_body(int id) const;

  /// Sets the motion of a body (velocity at the half step, world angular velocity).
  void set_body_velocity(int b, const Vec3& v, const Vec3& w);
  /// Moves a body rigidly (position of COM, orientation of its principal frame).
  void set_body_pose(int b, const Vec3& x, const Quat& q);

  // ---- diagnostics -------------------------------------------------------------
  double kinetic_energy() const;              ///< translational + rotational [J]
  /// The first body whose position is not finite (an instability), -1 if none.
  int first_non_finite_body() const;
  double gravitational_potential() const;     ///< sum m |g(t)| h along -direction [J]
  double elastic_energy() const;              ///< contact springs (normal + shear) [J]
  /// Largest particle-particle overlap over the smaller radius of the pair [-].
  double max_overlap_ratio() const;
  /// Mean |unbalanced force| over free bodies / mean contact normal force (PFC ratio);
  /// infinite while nothing touches. With group >= 0, over that group's free bodies
  /// and the contacts (sphere and wall) that involve one of its bodies: the ballast's
  /// equilibrium (group 0) not averaged with 19 k light grid balls' tiny forces.
  double mean_unbalanced_force_ratio(int group = -1) const;
  std::size_t n_contacts() const;             ///< touching sphere-sphere contacts
  std::size_t n_wall_contacts() const;
  /// Touching sphere-wall contacts: (sphere, wall, force on the sphere).
  struct WallContactRecord { int sphere, wall; Vec3 force; };
  std::vector<WallContactRecord> wall_contacts() const;
  /// Touching sphere-sphere contacts: (i, j, force on i).
  struct ContactRecord { int i, j; Vec3 force; Vec3 point; };
  std::vector<ContactRecord> contacts() const;

  // ---- checkpoint support: full access to the state ------------------------------
  friend class Checkpoint;

 private:
  void rebuild_neighbors();
  bool needs_rebuild() const;
  // A step's two parallel parts, each a serial set-up and a body run by every thread of
  // an OpenMP team (or by the one thread): compute_forces() and integrate() run them in a
  // team each; step() without external forces runs both in one team.
  struct ForcePass { int threads = 1; bool rolling = false; bool zeroed = false; };
  struct IntegratePass { Vec3 g; };
  // appends a template and its AxisymmetricTemplate entry; returns its id
  int push_template(const BodyTemplate& t);
  ForcePass begin_forces();
  void forces_in_team(const ForcePass& fp);
  void end_forces();  // the external forces and the wall reactions (serial)
  IntegratePass begin_integrate();
  void integrate_in_team(const IntegratePass& ip);
  void compute_forces();
  template <class Law>
  void pair_forces(const Law& law, bool rolling, Vec3* f, Vec3* t);
  void integrate();
  void update_walls();
  void update_spheres_of_body(int b);
  void append_body_spheres(int b, int template_id);

  SystemSettings settings_;
  double time_ = 0.0;
  long step_ = 0;
  GravitySchedule gravity_;
  std::mt19937_64 rng_{12345};

  std::vector<std::unique_ptr<ContactModel>> models_;
  std::vector<const LinearContact*> linear_;  // per model: the linear law, or nullptr
  ExternalForces* external_ = nullptr;
  std::vector<std::pair<int, Vec3>> applied_;  // (body id, force), see set_applied_force
  int particle_model_ = 0;
  std::vector<int> pair_models_;  // n_groups_ x n_groups_, model per pair of body groups
  int n_groups_ = 0;
  bool bond_rupture_ = true;
  std::vector<double> group_gravity_;  // per group (missing: 1)
  std::vector<int> group_wall_models_;  // per group (missing or -1: the wall's own)
  struct GroupDamping { bool set = false; double local = 0.0, rate = 0.0; };
  std::vector<GroupDamping> group_damping_;
  std::vector<BodyTemplate> templates_;
  std::vector<Wall> walls_;
  std::vector<ParallelBondParameters> bond_types_;
  std::vector<BondState> bonds_;
  void remap_bonds(const std::vector<int>& new_sphere);

  // bodies (structure of arrays)
  std::vector<Vec3> body_x_, body_v_, body_l_, body_w_, body_f_, body_t_;
  std::vector<Quat> body_q_;
  std::vector<double> body_m_;
  std::vector<Vec3> body_i_;   // principal moments
  std::vector<int> body_first_, body_count_, body_template_, body_id_;
  int next_body_id_ = 0;
  long last_sort_step_ = 0;
  std::vector<char> body_fixed_;
  std::vector<int> body_group_;

  // spheres (structure of arrays)
  std::vector<Vec3> sph_x_, sph_v_, sph_local_, sph_x_ref_;
  std::vector<double> sph_r_;
  std::vector<int> sph_body_;

  NeighborList nl_;
  long nl_builds_ = 0;  // a diagnostic, not part of the state
  bool nl_valid_ = false;
  std::vector<std::vector<Vec3>> thread_force_, thread_torque_;  // per-thread scatter
  int force_threads_ = 1;  // threads that filled them this step
  bool buffers_zeroed_ = false;  // integrate() consumed them and left them zero
  std::vector<double> body_minv_;  // inverse masses, refreshed each step
  // 1: fixed and at rest this step (no velocity, no spin): a pair or bond of two such
  // bodies has no relative motion, its force cannot change and moves nothing (a held
  // grid), so it is skipped
  std::vector<unsigned char> body_still_;
  // Per template, set by push_template(): its symmetry axis when every sphere lies on it
  // (a two-ball clump; -1 otherwise) and the inverse moments about and across it.
  struct AxisymmetricTemplate { int axis = -1; double ia_inv = 0.0, ip_inv = 0.0; };
  std::vector<AxisymmetricTemplate> template_axis_;
  // Per thread: the pairs of its share that touch this step, in pair order.
  std::vector<std::vector<int>> thread_touching_;
  // Per thread: the unit normal and overlap of each of those pairs.
  struct PairGeometry { Vec3 n; double overlap; };
  std::vector<std::vector<PairGeometry>> thread_geometry_;
};

}  // namespace bg::dem
