// Finite rectangular walls: a rectangle with centre c, orthonormal in-plane axes e1, e2,
// half-lengths a (along e1) and b (along e2) and normal n = e1 x e2. A sphere touches the
// wall at the closest point of the rectangle (so edges and corners are handled); a
// one-sided wall also pushes back a sphere whose centre has crossed its plane inside the
// rectangle after touching its face (normal n, overlap r - (x - c).n), as PFC's walls do.
// Motion: a prescribed translational velocity, or a servo along n holding a target
// normal load (PFC's servo: v = G (P_target - P), |v| <= v_max, P = -F_wall . n, with
// the gain G = a / (k N_c dt) from the wall stiffness k and its contact count N_c, so
// that one step corrects a fraction a of the load error).
#pragma once
#include <string>
#include <vector>

#include "types.hpp"

namespace bg::dem {

struct WallServo {
  bool enabled = false;
  double target_force = 0.0;  ///< target normal load P on the wall [N]
  double relaxation = 0.5;    ///< a in G = a / (k N_c dt) [-], 0 < a <= 1
  double max_speed = 0.0;     ///< v_max [m/s]
};

struct Wall {
  std::string name;
  Vec3 center = Vec3::Zero();
  Vec3 e1 = Vec3::UnitX();
  Vec3 e2 = Vec3::UnitY();
  double half_a = 0.0;  ///< [m]
  double half_b = 0.0;  ///< [m]
  bool one_sided = true;
  int model = 0;        ///< index of the contact model used against this wall
  Vec3 velocity = Vec3::Zero();  ///< prescribed velocity [m/s] (servo overrides the n part)
  WallServo servo;
  Vec3 force = Vec3::Zero();     ///< force exerted on the wall by the particles [N]
  int contacts = 0;              ///< touching spheres this step
  Vec3 displacement_since_build = Vec3::Zero();  ///< for the neighbour-list criterion

  Vec3 normal() const { return e1.cross(e2); }
  double area() const { return 4.0 * half_a * half_b; }
  /// Normal load P = -F . n [N] (positive when particles press on the wall's face).
  double normal_load() const { return -force.dot(normal()); }

  /// Contact test of a sphere. Returns true if touching and fills the unit normal
  /// (from the sphere towards the wall) and the overlap. A centre behind a one-sided
  /// wall counts only for a contact that was already touching (`was_touching`): a
  /// sphere that pushed in from the front is pushed back, one that comes from behind
  /// passes (otherwise it would meet an overlap of 2r at once).
  bool touch(const Vec3& x, double r, Vec3& n_out, double& overlap,
             bool was_touching = true) const;
  /// Distance from x to the rectangle (for neighbour lists).
  double distance(const Vec3& x) const;
};

/// The six faces of an axis-aligned box [lo, hi] with inward normals. Names: xmin,
/// xmax, ymin, ymax, zmin, zmax. `with_top = false` leaves out zmax.
void make_box_walls(const Vec3& lo, const Vec3& hi, bool with_top, int model,
                    std::vector<Wall>& out);

}  // namespace bg::dem
