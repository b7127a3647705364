#include "pullout_box.hpp"
#include "dem/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace bg::coupling {

namespace {
std::string num(double v) { return dem::number_text(v, 6); }

// A vertical wall's half-height and which in-plane axis is vertical.
double& half_height(dem::Wall& w) { return std::abs(w.e1.z()) > 0.99 ? w.half_a : w.half_b; }
double top_of(const dem::Wall& w) {
  return w.center.z() + (std::abs(w.e1.z()) > 0.99 ? w.half_a : std::abs(w.e2.z()) > 0.99 ? w.half_b : 0.0);
}
}  // namespace

void open_slot(dem::System& sys, const PulloutBox& box, double z_slot, int model) {
  auto& walls = sys.walls();
  int front = -1;
  for (std::size_t k = 0; k < walls.size(); ++k)
    if (walls[k].name == "ymax") front = static_cast<int>(k);
  if (front < 0) throw std::invalid_argument("pull-out box: no front wall 'ymax' to cut the slot in");
  dem::Wall below = walls[front];
  if (std::abs(below.e1.z()) < 0.99 && std::abs(below.e2.z()) < 0.99)
    throw std::invalid_argument("pull-out box: the front wall is not vertical");
  dem::Wall above = below;
  const double h = half_height(below);
  const double bottom = below.center.z() - h, top = below.center.z() + h;
  const double lo = z_slot - 0.5 * box.slot_height, hi = z_slot + 0.5 * box.slot_height;
  if (!(box.slot_height > 0) || lo <= bottom || hi >= top)
    throw std::invalid_argument("pull-out box: slot from z = " + num(lo) + " to " + num(hi) +
                                " m is not inside the front wall (z = " + num(bottom) + " to " +
                                num(top) + " m)");
  below.name = "slot_below";
  half_height(below) = 0.5 * (lo - bottom);
  below.center.z() = 0.5 * (lo + bottom);
  above.name = "slot_above";
  half_height(above) = 0.5 * (top - hi);
  above.center.z() = 0.5 * (top + hi);
  below.model = above.model = model;
  walls[front] = below;
  sys.add_wall(above);
}

bool is_slot_wall(const dem::Wall& w) { return w.name == "slot_below" || w.name == "slot_above"; }

int add_surcharge_block(dem::System& sys, const SurchargeBlock& b, const PulloutBox& box, double g) {
  if (!(b.force > 0)) throw std::invalid_argument("surcharge block: force = " + num(b.force) + " N must be > 0");
  if (!(b.ball_radius > 0))
    throw std::invalid_argument("surcharge block: ball radius = " + num(b.ball_radius) + " m must be > 0");
  if (!(g > 0)) throw std::invalid_argument("surcharge block: gravity must be > 0 to give it weight");
  const double wx = box.hi.x() - box.lo.x() - 2 * b.side_margin;
  const double wy = box.hi.y() - box.lo.y() - 2 * b.side_margin;
  const int nx = static_cast<int>(std::floor(wx / (2 * b.ball_radius) + 1e-9));
  const int ny = static_cast<int>(std::floor(wy / (2 * b.ball_radius) + 1e-9));
  if (nx < 1 || ny < 1)
    throw std::invalid_argument("surcharge block: balls of radius " + num(b.ball_radius) +
                                " m do not fit in the box with side margin " + num(b.side_margin) + " m");
  double top = box.lo.z();
  for (std::size_t s = 0; s < sys.n_spheres(); ++s)
    top = std::max(top, sys.sphere_position()[s].z() + sys.sphere_radius()[s]);
  double bottom = b.bottom;
  if (bottom < 0) bottom = top + b.clearance;
  else if (bottom < top)
    throw std::invalid_argument("surcharge block: bottom = " + num(bottom) +
                                " m overlaps the particles (their highest point is at z = " + num(top) +
                                " m); allowed: at least that, or -1 to place it automatically");
  const double r = b.ball_radius;
  const double zc = bottom + r;
  // the side walls must hold it
  for (const auto& w : sys.walls())
    if ((w.name == "xmin" || w.name == "xmax" || w.name == "ymin") && top_of(w) < zc + r)
      throw std::invalid_argument("surcharge block: its top at z = " + num(zc + r) +
                                  " m is above the side walls (" + num(top_of(w)) + " m)");
  dem::ClumpTemplate t;
  const double x0 = -0.5 * (nx - 1) * 2 * r, y0 = -0.5 * (ny - 1) * 2 * r;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      t.centers.push_back(Vec3(x0 + 2 * r * i, y0 + 2 * r * j, 0.0));
      t.radii.push_back(r);
    }
  const double volume = t.centers.size() * 4.0 / 3.0 * 3.14159265358979323846 * r * r * r;
  const int id = sys.add_template(t, b.force / (g * volume));
  const Vec3 centre(0.5 * (box.lo.x() + box.hi.x()), 0.5 * (box.lo.y() + box.hi.y()), zc);
  return sys.add_body(id, centre);
}

double installation_height(const dem::System& sys, const std::vector<FlatRib>& ribs, double clearance,
                           double floor) {
  const auto& x = sys.sphere_position();
  const auto& rad = sys.sphere_radius();
  double z = floor;
  for (const FlatRib& rib : ribs) {
    const Eigen::Vector2d a(rib.a.x(), rib.a.y()), d = Eigen::Vector2d(rib.b.x(), rib.b.y()) - a;
    const double L2 = d.squaredNorm();
    const double lox = std::min(rib.a.x(), rib.b.x()) - rib.half_width, hix = std::max(rib.a.x(), rib.b.x()) + rib.half_width;
    const double loy = std::min(rib.a.y(), rib.b.y()) - rib.half_width, hiy = std::max(rib.a.y(), rib.b.y()) + rib.half_width;
    for (std::size_t s = 0; s < x.size(); ++s) {
      const double r = rad[s];
      if (x[s].x() < lox - r || x[s].x() > hix + r || x[s].y() < loy - r || x[s].y() > hiy + r) continue;
      const Eigen::Vector2d p(x[s].x(), x[s].y());
      const double t = L2 > 0 ? std::clamp((p - a).dot(d) / L2, 0.0, 1.0) : 0.0;
      // distance in plan from the centre to the rib's footprint (the segment widened by
      // half_width: a stadium, slightly larger than the rectangle at the ends)
      const double dh = std::max(0.0, (a + t * d - p).norm() - rib.half_width);
      if (dh >= r) continue;
      z = std::max(z, x[s].z() + std::sqrt(r * r - dh * dh) + rib.half_depth + clearance);
    }
  }
  return z;
}

GridLayout lay_specimen(const fem::Product& p, const PulloutBox& box, const GridPlacement& s, double z,
                        int elements_per_rib) {
  const double row = p.aperture == fem::Aperture::square ? p.pitch_x : p.pitch_x * std::sqrt(3.0) / 2.0;
  const double y_clamp = box.hi.y() + s.clamp_outside;
  const double room = y_clamp - box.lo.y() - s.back_gap;
  const int rows = static_cast<int>(std::floor(room / row + 1e-9));
  const double width = box.hi.x() - box.lo.x() - 2 * s.side_gap;
  if (rows < 2 || width < std::min(p.pitch_y, p.pitch_x))
    throw std::invalid_argument("geogrid " + p.name + " does not fit the box: " + std::to_string(rows) +
                                " junction rows of " + num(row) + " m along the box (at least 2 needed) and " +
                                num(width) + " m across for a pitch of " + num(p.pitch_y) + " m");
  GridLayout l;
  l.size.length = rows * row + 1e-9;
  l.size.width = width;
  l.size.box_length = box.hi.y() - (y_clamp - rows * row);
  l.size.elements_per_rib = elements_per_rib;
  fem::SpecimenLabels labels;
  const fem::GridDescription g = fem::generate_specimen(p, l.size, labels);
  double ymin = 1e300, ymax = -1e300;
  for (const auto& n : g.nodes) {
    ymin = std::min(ymin, n.x.y());
    ymax = std::max(ymax, n.x.y());
  }
  l.R << 0, -1, 0, 1, 0, 0, 0, 0, 1;  // grid x -> box y, grid y -> box -x
  const double cx = 0.5 * (box.lo.x() + box.hi.x());
  l.t = fem::Vec3(cx + 0.5 * (ymin + ymax), y_clamp - rows * row, z);
  return l;
}

}  // namespace bg::coupling
