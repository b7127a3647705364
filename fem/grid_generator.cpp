#include "grid_generator.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace bg::fem {

double connector_penalty(const Product& p, double element_length) {
  double ea = 0.0;
  for (const RibProfile* r : {&p.longitudinal, &p.transverse})
    for (const SectionProperties* s : {&r->mid, &r->end}) ea = std::max(ea, s->area);
  return 1e3 * p.rib_material.youngs_modulus * ea / element_length;
}

namespace {
double rotation_penalty(const Product& p, double element_length) {
  double ei = 0.0;
  for (const RibProfile* r : {&p.longitudinal, &p.transverse})
    for (const SectionProperties* s : {&r->mid, &r->end})
      ei = std::max({ei, s->iy, s->iz, s->torsion});
  return 1e3 * p.rib_material.youngs_modulus * ei / element_length;
}
}  // namespace

std::vector<SectionProperties> product_sections(const Product& p) {
  return {p.longitudinal.mid, p.longitudinal.end, p.transverse.mid, p.transverse.end,
          rectangle_section(p.junction_size, p.junction_thickness)};
}

int add_rib_elements(GridDescription& g, SpecimenLabels& lab, const Product& p, int first,
                     const Vec3& end, bool longitudinal, int n_el, bool thick_far_end) {
  const Vec3 pa = g.nodes[first].x;
  const Vec3 across = Vec3::UnitZ().cross((end - pa).normalized());
  const RibProfile& prof = longitudinal ? p.longitudinal : p.transverse;
  const int sec_mid = longitudinal ? 0 : 2, sec_end = sec_mid + 1;
  int prev = first;
  for (int k = 0; k < n_el; ++k) {
    g.nodes.push_back({pa + (end - pa) * (double(k + 1) / n_el), ""});
    const int next = static_cast<int>(g.nodes.size()) - 1;
    const double mid = (k + 0.5) / n_el;
    const bool thick = mid < prof.end_fraction || (thick_far_end && mid > 1.0 - prof.end_fraction);
    lab.rib_elements.push_back(static_cast<int>(g.elements.size()));
    g.elements.push_back({prev, next, thick ? sec_end : sec_mid, across, 0, 0});
    prev = next;
  }
  return prev;
}

int add_rib(GridDescription& g, SpecimenLabels& lab, const Product& p, int ja, int jb,
            const Vec3& xb, bool longitudinal, int n_el) {
  constexpr int sec_junction = 4;
  const double half = 0.5 * p.junction_size;
  const Vec3 xa = g.nodes[ja].x;
  const Vec3 t = (xb - xa).normalized();
  const Vec3 across = Vec3::UnitZ().cross(t);
  const Vec3 pa = xa + half * t, pb = jb >= 0 ? Vec3(xb - half * t) : xb;
  auto add_node = [&](const Vec3& x) {
    g.nodes.push_back({x, ""});
    return static_cast<int>(g.nodes.size()) - 1;
  };
  // the arm from the near junction centre, the rib, the arm to the far junction
  const int arm_a = add_node(pa);
  lab.junction_elements.push_back(static_cast<int>(g.elements.size()));
  g.elements.push_back({ja, arm_a, sec_junction, across, 1, 1});
  const int first = add_node(pa);
  const int last = add_rib_elements(g, lab, p, first, pb, longitudinal, n_el, jb >= 0);
  const double le = (pb - pa).norm() / n_el;
  const double kp = connector_penalty(p, le), kpr = rotation_penalty(p, le);
  g.connectors.push_back({first, arm_a, Vec3::UnitZ(), p.junction_rotation_stiffness, kp, kpr, p.junction_rotation_yield});
  if (jb >= 0) {
    const int arm_b = add_node(pb);
    lab.junction_elements.push_back(static_cast<int>(g.elements.size()));
    g.elements.push_back({arm_b, jb, sec_junction, across, 1, 1});
    g.connectors.push_back({last, arm_b, Vec3::UnitZ(), p.junction_rotation_stiffness, kp, kpr, p.junction_rotation_yield});
  }
  return last;
}

GridDescription generate_specimen(const Product& p, const SpecimenSize& s, SpecimenLabels& lab) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("geogrid specimen: " + what);
  };
  require(p.pitch_x > 0 && p.pitch_y > 0, "pitch must be > 0");
  require(s.length >= p.pitch_x && s.width >= p.pitch_y, "specimen smaller than one aperture");
  require(s.elements_per_rib >= 1, "elements per rib must be >= 1");
  require(p.junction_size > 0 && p.junction_thickness > 0, "junction size and thickness must be > 0");
  require(p.junction_size < 0.5 * std::min(p.pitch_x, p.pitch_y), "junction larger than half the pitch");
  require(s.observation_step >= 1, "observation step must be >= 1");

  GridDescription g;
  lab = SpecimenLabels{};
  g.sections = product_sections(p);

  // ---- junction lattice -------------------------------------------------------------
  struct J { double x, y; int row, col; };
  std::vector<J> junctions;
  std::map<std::pair<int, int>, int> at;  // (row, col) -> junction
  const double eps = 1e-9;
  if (p.aperture == Aperture::square) {
    const int nx = static_cast<int>(std::floor(s.length / p.pitch_x + eps));
    const int ny = static_cast<int>(std::floor(s.width / p.pitch_y + eps));
    for (int i = 0; i <= nx; ++i)
      for (int j = 0; j <= ny; ++j) {
        at[{i, j}] = static_cast<int>(junctions.size());
        junctions.push_back({i * p.pitch_x, j * p.pitch_y, i, j});
      }
  } else {
    const double h = p.pitch_x * std::sqrt(3.0) / 2.0;
    const int nx = static_cast<int>(std::floor(s.length / h + eps));
    for (int i = 0; i <= nx; ++i) {
      const double off = (i % 2) ? 0.5 * p.pitch_x : 0.0;
      for (int j = 0; off + j * p.pitch_x <= s.width + eps; ++j) {
        at[{i, j}] = static_cast<int>(junctions.size());
        junctions.push_back({i * h, off + j * p.pitch_x, i, j});
      }
    }
  }
  for (const J& j : junctions) {
    lab.junction_nodes.push_back(static_cast<int>(g.nodes.size()));
    g.nodes.push_back({Vec3(j.x, j.y, 0.0), "junction"});
  }

  // ---- ribs ---------------------------------------------------------------------------
  struct Rib { int a, b; bool longitudinal; };
  std::vector<Rib> ribs;
  auto link = [&](int a, int r, int c, bool lon) {
    auto it = at.find({r, c});
    if (it != at.end()) ribs.push_back({a, it->second, lon});
  };
  for (std::size_t k = 0; k < junctions.size(); ++k) {
    const J& j = junctions[k];
    const int a = static_cast<int>(k);
    if (p.aperture == Aperture::square) {
      link(a, j.row + 1, j.col, true);
      link(a, j.row, j.col + 1, false);
    } else {
      link(a, j.row, j.col + 1, false);  // transverse
      if (j.row % 2 == 0) {
        link(a, j.row + 1, j.col, true);
        link(a, j.row + 1, j.col - 1, true);
      } else {
        link(a, j.row + 1, j.col, true);
        link(a, j.row + 1, j.col + 1, true);
      }
    }
  }
  for (const Rib& r : ribs)
    add_rib(g, lab, p, lab.junction_nodes[r.a], lab.junction_nodes[r.b],
            g.nodes[lab.junction_nodes[r.b]].x, r.longitudinal, s.elements_per_rib);

  // ---- labels -------------------------------------------------------------------------
  int front = 0;
  for (const J& j : junctions) front = std::max(front, j.row);
  for (std::size_t k = 0; k < junctions.size(); ++k)
    if (junctions[k].row == front) {
      lab.clamp_nodes.push_back(lab.junction_nodes[k]);
      g.nodes[lab.junction_nodes[k]].tag = "clamp";
    }
  // Observation points: the junction line nearest y = width/2; rows of the same y are
  // every row (square) or every other row (triangular).
  const int row_step = (p.aperture == Aperture::square ? 1 : 2) * s.observation_step;
  double best = 1e300;
  int best_k = -1;
  for (std::size_t k = 0; k < junctions.size(); ++k) {
    const J& j = junctions[k];
    if (j.x > s.box_length + eps) continue;
    const double score = std::abs(j.y - 0.5 * s.width) * 1e3 - j.x;  // centre first, then front
    if (score < best) {
      best = score;
      best_k = static_cast<int>(k);
    }
  }
  require(best_k >= 0, "no junction inside the box");
  // The junction `q` observation steps behind A: on A's line (same column), or, for a
  // triangular lattice too short for five points every other row, a row at a time along
  // the diagonal ribs (the junction of that row nearest to A's y: a zig-zag of connected
  // ribs, half a pitch to either side).
  auto point = [&](int q, int step) -> int {
    const J& a = junctions[best_k];
    const int row = a.row - q * step;
    if (p.aperture == Aperture::square || step % 2 == 0) {
      const auto it = at.find({row, a.col});
      return it == at.end() ? -1 : it->second;
    }
    int found = -1;
    double dy = 1e300;
    for (std::size_t k = 0; k < junctions.size(); ++k)
      if (junctions[k].row == row && std::abs(junctions[k].y - a.y) < dy - eps) {
        dy = std::abs(junctions[k].y - a.y);
        found = static_cast<int>(k);
      }
    return dy <= 0.5 * p.pitch_x + eps ? found : -1;
  };
  auto fits = [&](int step) {
    for (int q = 0; q < 5; ++q)
      if (point(q, step) < 0) return false;
    return true;
  };
  int step = row_step;
  if (!fits(step) && p.aperture != Aperture::square) step = s.observation_step;
  require(fits(step), "specimen too short for the observation points A..E");
  const char* names[5] = {"A", "B", "C", "D", "E"};
  for (int q = 0; q < 5; ++q) {
    lab.observation[q] = lab.junction_nodes[point(q, step)];
    g.nodes[lab.observation[q]].tag = names[q];
  }
  return g;
}

void transform_grid(GridDescription& g, const Mat3& R, const Vec3& t) {
  for (auto& n : g.nodes) n.x = R * n.x + t;
  for (auto& e : g.elements) e.across = R * e.across;
  for (auto& c : g.connectors) c.normal = R * c.normal;
}

}  // namespace bg::fem
