// Contact between DEM spheres and the FE grid's ribs and junctions (DESIGN.md §3).
//
// Geometry. For contact each beam element is the solid its section sweeps along the
// deformed element's chord: an oriented box of length L (node to node), width b (across
// the rib, in the grid plane) and depth h, in the element's current frame (e1 along the
// chord, e2 the current "across" direction made orthogonal to it, e3 = e1 x e2). A
// sphere of radius r touches it when its centre is within r of the box: overlap
// delta = r - distance (centre inside the box: r + its depth below the nearest face),
// normal from the box's closest point to the centre, contact point x_c that closest
// point on the box's surface.
//
// Law. Any dem::ContactModel (the paper's linear law: kn, ks, mu = 0.6), the rib side
// taken as rigid and infinitely heavy for the law's damping; its shear history is kept
// per (sphere, contact surface), a surface being a straight line of elements (a rib with
// the junction arms in line with it), so a contact sliding onto the next element keeps
// its spring; the sphere is named by its body's id and its place in the body (stable
// when other bodies are deleted), so the two balls of a clump on one rib have a spring
// each. Broken elements carry no contact.
//
// Where elements meet (at a node, at a junction) a sphere sees several boxes. Its
// candidate contacts whose normals are within `merge_angle_deg` of each other and whose
// contact points are less than its radius apart are one contact, the deepest; a sphere
// on a flat plate made of several elements so feels one plate's force ("no double push").
// Contacts at a concave corner (normals far apart) stay separate, as they should.
//
// Reaction. -F at x_c goes to the element's two nodes by the linear shape functions at
// the axis point a = x1 + xi (x2 - x1) nearest x_c: forces N_i (-F) and moments
// N_i ((x_c - a) x (-F) - M). Since sum N_i x_i = a, the nodal loads have exactly the
// contact's total force and moment about any point: action = - reaction.
#pragma once
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "dem/contact_model.hpp"
#include "dem/system.hpp"

namespace bg::coupling {

using dem::Vec3;

/// The current state of one FE element, for contact.
struct RibElement {
  int n1 = -1, n2 = -1;       ///< node indices
  Vec3 x1, x2;                ///< node positions [m]
  Vec3 v1 = Vec3::Zero(), v2 = Vec3::Zero();  ///< node velocities [m/s]
  Vec3 w1 = Vec3::Zero(), w2 = Vec3::Zero();  ///< node angular velocities [rad/s]
  Vec3 across = Vec3::UnitY();  ///< current across direction (need not be unit or orthogonal)
  double width = 0.0, depth = 0.0;  ///< section extents [m]
  int surface = 0;            ///< contact surface (friction history follows it)
  bool active = true;         ///< false: broken, carries no contact
};

struct RibContactSettings {
  double merge_angle_deg = 30.0;  ///< candidates closer in normal are one contact [degree]
};

/// One touching sphere-element contact of the last compute().
struct RibContactRecord {
  int sphere = -1, element = -1;
  Vec3 point, normal;   ///< contact point; normal from the element towards the sphere
  Vec3 force;           ///< on the sphere [N]
  double overlap = 0.0;
};

/// Closest point of the element's box to x: returns the overlap r - distance (centre
/// inside: r + depth below the nearest face) and sets the unit normal (box -> x), the
/// contact point on the box surface and xi in [0, 1] along the chord.
double element_overlap(const RibElement& e, const Vec3& x, double r, Vec3& normal, Vec3& point, double& xi);

/// The shear histories of the touching sphere-surface contacts, by key (body id << 32 |
/// sphere in the body << 24 | surface), in key order: a flat sorted array (looked up by
/// bisection from the contact threads, rebuilt each step without an allocation per
/// contact, saved in its own order).
class RibHistory {
 public:
  using Item = std::pair<std::uint64_t, dem::ContactHistory>;
  /// (body id >= 0, sphere in body < 256, surface in [0, 2^24): RibContact checks them
  /// when it lists the candidates)
  static std::uint64_t key(int body_id, int sphere_in_body, int surface);
  /// The history of `key`, or nullptr.
  const dem::ContactHistory* find(std::uint64_t key) const;
  /// Sets `key`'s history (inserted in order if new).
  void set(std::uint64_t key, const dem::ContactHistory& h);
  void clear() { items_.clear(); }
  bool empty() const { return items_.empty(); }
  std::size_t size() const { return items_.size(); }
  std::vector<Item>::const_iterator begin() const { return items_.begin(); }
  std::vector<Item>::const_iterator end() const { return items_.end(); }
  /// Rebuilt from (key, history) items in any order; of equal keys the last one stays.
  void assign_unsorted(std::vector<Item>& items);
  void swap(RibHistory& o) { items_.swap(o.items_); }

 private:
  std::vector<Item> items_;
};

class RibContact {
 public:
  RibContact(std::unique_ptr<dem::ContactModel> law, const RibContactSettings& s = {});

  /// All sphere-element contacts for the current state: adds the forces on the spheres
  /// into f (at the sphere centres) and t (moments about them), and the reactions into
  /// node_f and node_m (indexed by node; resized to n_nodes and zeroed first). Updates
  /// the shear histories (contacts that opened lose theirs).
  void compute(const dem::System& sys, const std::vector<RibElement>& elements, int n_nodes, double dt,
               std::vector<Vec3>& f, std::vector<Vec3>& t, std::vector<Vec3>& node_f, std::vector<Vec3>& node_m);

  /// Broad phase: for each sphere, the elements within its radius + `margin` of it. compute() finds them itself (margin 0) unless
  /// keep_candidates() is on, when the list found here serves until the next call
  /// (valid while no element moves more than margin; the spheres must not move).
  void find_candidates(const dem::System& sys, const std::vector<RibElement>& elements, double margin);
  void keep_candidates(bool keep) { keep_candidates_ = keep; }

  const std::vector<RibContactRecord>& contacts() const { return contacts_; }
  const dem::ContactModel& law() const { return *law_; }

  /// Shear histories (see RibHistory), for checkpoints.
  RibHistory& history() { return history_; }
  const RibHistory& history() const { return history_; }

 private:
  std::unique_ptr<dem::ContactModel> law_;
  RibContactSettings settings_;
  RibHistory history_;
  std::vector<RibHistory::Item> next_history_;
  std::vector<RibContactRecord> contacts_;
  // broad phase: a uniform grid of the elements' inflated bounding boxes (CSR), and
  // the candidate elements of each sphere (CSR)
  std::vector<int> cell_start_, cell_items_, cand_start_, cand_items_;
  // compute()'s scratch: the spheres with candidates, and per thread its contacts
  struct Hit {
    std::uint64_t key = 0;
    dem::ContactHistory hist;
    RibContactRecord record;
    Vec3 torque;            ///< on the sphere, about its centre
    int n1 = -1, n2 = -1;   ///< the element's nodes and their loads
    Vec3 f1, f2, m1, m2;
  };
  std::vector<int> touched_;
  std::vector<std::vector<Hit>> hits_;
  bool candidates_ready_ = false;
  bool keep_candidates_ = false;
};

}  // namespace bg::coupling
