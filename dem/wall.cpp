#include "wall.hpp"

#include <algorithm>
#include <cmath>

namespace bg::dem {

namespace {
Vec3 closest_point(const Wall& w, const Vec3& x, double& s, double& t, double& h) {
  const Vec3 d = x - w.center;
  s = d.dot(w.e1);
  t = d.dot(w.e2);
  h = d.dot(w.normal());
  const double sc = std::clamp(s, -w.half_a, w.half_a);
  const double tc = std::clamp(t, -w.half_b, w.half_b);
  return w.center + sc * w.e1 + tc * w.e2;
}
}  // namespace

double Wall::distance(const Vec3& x) const {
  double s, t, h;
  return (x - closest_point(*this, x, s, t, h)).norm();
}

bool Wall::touch(const Vec3& x, double r, Vec3& n_out, double& overlap,
                 bool was_touching) const {
  double s, t, h;
  const Vec3 p = closest_point(*this, x, s, t, h);
  const bool inside = std::abs(s) <= half_a && std::abs(t) <= half_b;
  if (one_sided && inside) {
    // Front face only: a centre behind the plane (h < 0) is still pushed back out.
    if (h >= r || h < -r || (h < 0 && !was_touching)) return false;
    n_out = -normal();
    overlap = r - h;
    return true;
  }
  const Vec3 d = p - x;
  const double dist = d.norm();
  if (dist >= r || dist == 0.0) return false;
  if (one_sided && h < 0) return false;  // behind a one-sided wall, outside its face
  n_out = d / dist;
  overlap = r - dist;
  return true;
}

void make_box_walls(const Vec3& lo, const Vec3& hi, bool with_top, int model,
                    std::vector<Wall>& out) {
  const Vec3 c = 0.5 * (lo + hi);
  const Vec3 h = 0.5 * (hi - lo);
  auto add = [&](const char* name, const Vec3& center, const Vec3& e1, const Vec3& e2,
                 double a, double b) {
    Wall w;
    w.name = name;
    w.center = center;
    w.e1 = e1;
    w.e2 = e2;
    w.half_a = a;
    w.half_b = b;
    w.model = model;
    out.push_back(w);
  };
  const Vec3 X = Vec3::UnitX(), Y = Vec3::UnitY(), Z = Vec3::UnitZ();
  // e1 x e2 must point into the box.
  add("xmin", {lo.x(), c.y(), c.z()}, Y, Z, h.y(), h.z());
  add("xmax", {hi.x(), c.y(), c.z()}, Z, Y, h.z(), h.y());
  add("ymin", {c.x(), lo.y(), c.z()}, Z, X, h.z(), h.x());
  add("ymax", {c.x(), hi.y(), c.z()}, X, Z, h.x(), h.z());
  add("zmin", {c.x(), c.y(), lo.z()}, X, Y, h.x(), h.y());
  if (with_top) add("zmax", {c.x(), c.y(), hi.z()}, Y, X, h.y(), h.x());
}

}  // namespace bg::dem
