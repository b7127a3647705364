#include "bonded_grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bg::coupling {

using Eigen::Vector3d;

BondedGridOptions table2_options() {
  BondedGridOptions o;
  o.ld.radius = o.td.radius = o.z.radius = 1.0e-3;
  o.ld.kn = 4.2e11;
  o.ld.ks = 5e5;
  o.ld.tensile_strength = 1.53e8;
  o.ld.shear_strength = 1.2e7;
  o.td.kn = 4e9;
  o.td.ks = 5e5;
  o.td.tensile_strength = 1.57e7;
  o.td.shear_strength = 1e7;
  o.z = o.td;         // not in Table 2 (assumptions, see the header)
  o.junction = o.ld;
  return o;
}

const char* const kBondSets[4] = {"LD", "TD", "Z", "Junction"};

dem::ParallelBondParameters& bond_set(BondedGridOptions& o, int k) {
  return k == 0 ? o.ld : k == 1 ? o.td : k == 2 ? o.z : o.junction;
}
const dem::ParallelBondParameters& bond_set(const BondedGridOptions& o, int k) {
  return bond_set(const_cast<BondedGridOptions&>(o), k);
}

BondTypes add_bond_types(dem::System& sys, const BondedGridOptions& o) {
  BondTypes t;
  t.ld = sys.add_bond_type(o.ld);
  t.td = sys.add_bond_type(o.td);
  t.z = sys.add_bond_type(o.z);
  t.junction = sys.add_bond_type(o.junction);
  return t;
}

std::vector<double> rib_ball_radii(double L, const BondedGridOptions& o) {
  // Radii along the rib: linear from the end radius to the mid radius at the centre,
  // scaled so that touching balls span the rib exactly (centres of the end balls at its
  // ends); the ball count whose radius profile needs the least scaling.
  auto profile = [&](int n, std::vector<double>& r) {
    std::vector<double> s(n, 0.0);
    r.assign(n, 0.0);
    for (int k = 0; k < n; ++k) s[k] = L * k / (n - 1);
    double f = 1.0;
    for (int pass = 0; pass < 4; ++pass) {
      for (int k = 0; k < n; ++k)
        r[k] = o.end_radius + (o.mid_radius - o.end_radius) * (1.0 - std::abs(2.0 * s[k] / L - 1.0));
      double span = 0.0;
      for (int k = 0; k + 1 < n; ++k) span += r[k] + r[k + 1];
      f = L / span;
      for (double& x : r) x *= f;
      s[0] = 0.0;
      for (int k = 1; k < n; ++k) s[k] = s[k - 1] + r[k - 1] + r[k];
    }
    return f;
  };
  const int n0 = std::max(2, static_cast<int>(std::lround(L / (o.end_radius + o.mid_radius))) + 1);
  int n = n0;
  double best = 1e300;
  std::vector<double> r;
  for (int cand = std::max(2, n0 - 1); cand <= n0 + 1; ++cand) {
    const double f = profile(cand, r);
    if (std::abs(f - 1.0) < best) {
      best = std::abs(f - 1.0);
      n = cand;
    }
  }
  profile(n, r);
  return r;
}

BondedRib add_bonded_rib(dem::System& sys, const Vector3d& a, const Vector3d& b,
                         const BondedGridOptions& o, int type_along, int type_z) {
  if (!(o.end_radius > 0) || !(o.mid_radius > 0) || o.rows < 1 || o.layers < 1)
    throw std::invalid_argument("bonded rib: radii must be > 0 and rows, layers >= 1");
  const double L = (b - a).norm();
  if (!(L > 2 * o.end_radius)) throw std::invalid_argument("bonded rib: shorter than two balls");
  const Vector3d t = (b - a) / L;
  Vector3d across = Vector3d::UnitZ().cross(t);
  if (across.norm() < 1e-9) throw std::invalid_argument("bonded rib: must lie in the grid plane");
  across.normalize();
  std::vector<double> r = rib_ball_radii(L, o), s(r.size(), 0.0);
  const int n = static_cast<int>(r.size());
  for (int k = 1; k < n; ++k) s[k] = s[k - 1] + r[k - 1] + r[k];
  BondedRib rib;
  rib.first_bond = static_cast<int>(sys.bonds().size());
  // ball index grid [k][row][layer] -> sphere index (lone spheres: body = sphere)
  std::vector<int> id(static_cast<std::size_t>(n) * o.rows * o.layers);
  auto at = [&](int k, int row, int layer) -> int& { return id[(k * o.rows + row) * o.layers + layer]; };
  for (int k = 0; k < n; ++k)
    for (int row = 0; row < o.rows; ++row)
      for (int layer = 0; layer < o.layers; ++layer) {
        const Vector3d x = a + s[k] * t + (row - 0.5 * (o.rows - 1)) * 2.0 * r[k] * across +
                           (layer - 0.5 * (o.layers - 1)) * 2.0 * r[k] * Vector3d::UnitZ();
        const int body = sys.add_sphere(x, r[k], o.density);
        at(k, row, layer) = sys.body_first_sphere()[body];
        rib.bodies.push_back(body);
        if (k == 0) rib.start_balls.push_back(body);
        if (k == n - 1) rib.end_balls.push_back(body);
      }
  for (int k = 0; k < n; ++k)
    for (int row = 0; row < o.rows; ++row)
      for (int layer = 0; layer < o.layers; ++layer) {
        if (k + 1 < n) sys.add_bond(at(k, row, layer), at(k + 1, row, layer), type_along);
        if (row + 1 < o.rows) sys.add_bond(at(k, row, layer), at(k, row + 1, layer), type_along);
        if (layer + 1 < o.layers) sys.add_bond(at(k, row, layer), at(k, row, layer + 1), type_z);
      }
  rib.n_bonds = static_cast<int>(sys.bonds().size()) - rib.first_bond;
  return rib;
}

int junction_rows_for(const fem::Product& p, const BondedGridOptions& o) {
  return std::max(o.rows, static_cast<int>(std::lround(p.junction_size / (2.0 * o.end_radius))));
}

int junction_layers_of(const BondedGridOptions& o) { return o.junction_layers > 0 ? o.junction_layers : o.layers; }

std::vector<int> add_bonded_junction(dem::System& sys, const Vector3d& c, const BondedGridOptions& o,
                                     int type_plane, int type_z) {
  std::vector<int> balls;
  const double r = o.end_radius;
  const int nj = o.junction_rows;
  const int nl = junction_layers_of(o);
  if (nj < 1) throw std::invalid_argument("bonded junction: junction rows must be >= 1");
  if (nl < 1) throw std::invalid_argument("bonded junction: junction layers must be >= 1");
  for (int i = 0; i < nj; ++i)
    for (int j = 0; j < nj; ++j)
      for (int l = 0; l < nl; ++l) {
        const Vector3d x = c + Vector3d((i - 0.5 * (nj - 1)) * 2 * r, (j - 0.5 * (nj - 1)) * 2 * r,
                                        (l - 0.5 * (nl - 1)) * 2 * r);
        balls.push_back(sys.add_sphere(x, r, o.density));
      }
  // internal bonds: neighbours in plane and between layers
  for (std::size_t a = 0; a < balls.size(); ++a)
    for (std::size_t b = a + 1; b < balls.size(); ++b) {
      const Vector3d d = sys.body_position()[balls[b]] - sys.body_position()[balls[a]];
      if (std::abs(d.norm() - 2 * r) > 1e-9) continue;
      sys.add_bond(sys.body_first_sphere()[balls[a]], sys.body_first_sphere()[balls[b]],
                   std::abs(d.z()) > 0.5 * r ? type_z : type_plane);
    }
  return balls;
}

int bond_touching(dem::System& sys, const std::vector<int>& a, const std::vector<int>& b, int type,
                  double tol) {
  int made = 0;
  const auto& x = sys.body_position();
  const auto& r = sys.sphere_radius();
  const auto& first = sys.body_first_sphere();
  for (int p : a)
    for (int q : b) {
      const double gap = (x[q] - x[p]).norm() - r[first[p]] - r[first[q]];
      if (std::abs(gap) > tol) continue;
      sys.add_bond(first[p], first[q], type);
      ++made;
    }
  return made;
}

int bond_rib_to_block(dem::System& sys, const std::vector<int>& rib_end, const std::vector<int>& block,
                      int type) {
  int made = 0;
  const auto& x = sys.body_position();
  const auto& r = sys.sphere_radius();
  const auto& first = sys.body_first_sphere();
  for (int p : rib_end) {
    const int here = bond_touching(sys, {p}, block, type, 0.1 * r[first[p]]);
    made += here;
    if (here > 0) continue;
    int nearest = -1;
    double best = 1e300;
    for (int q : block) {
      const double gap = (x[q] - x[p]).norm() - r[first[p]] - r[first[q]];
      if (gap < best) {
        best = gap;
        nearest = q;
      }
    }
    if (nearest >= 0) {
      sys.add_bond(first[p], first[nearest], type);
      ++made;
    }
  }
  return made;
}

double rib_start_distance(const dem::System& sys, const std::vector<int>& block, const Vector3d& c,
                          const Vector3d& t, const BondedGridOptions& o, double rib_end_radius) {
  const Vector3d across = Vector3d::UnitZ().cross(t).normalized();
  const auto& x = sys.body_position();
  const auto& r = sys.sphere_radius();
  const auto& first = sys.body_first_sphere();
  double d = 0.0;  // the largest distance at which some rib ball touches some block ball
  for (int row = 0; row < o.rows; ++row)
    for (int layer = 0; layer < o.layers; ++layer) {
      const Vector3d q = (row - 0.5 * (o.rows - 1)) * 2.0 * rib_end_radius * across +
                         (layer - 0.5 * (o.layers - 1)) * 2.0 * rib_end_radius * Vector3d::UnitZ();
      for (int b : block) {
        // |d t + w| = D, w = q - (x_b - c): the larger root
        const Vector3d w = q - (x[b] - c);
        const double D = rib_end_radius + r[first[b]], wt = w.dot(t);
        const double disc = wt * wt - w.squaredNorm() + D * D;
        if (disc >= 0) d = std::max(d, -wt + std::sqrt(disc));
      }
    }
  return d;
}

std::pair<Vector3d, Vector3d> place_rib(const dem::System& sys, const std::vector<int>& block_a, const Vector3d& ca,
                                        const std::vector<int>& block_b, const Vector3d& cb,
                                        const BondedGridOptions& o) {
  const Vector3d t = (cb - ca).normalized();
  double r_end = o.end_radius;
  Vector3d a = ca, b = cb;
  for (int pass = 0; pass < 4; ++pass) {  // the end radius depends on the length, weakly
    a = ca + rib_start_distance(sys, block_a, ca, t, o, r_end) * t;
    b = block_b.empty() ? cb : Vector3d(cb - rib_start_distance(sys, block_b, cb, -t, o, r_end) * t);
    r_end = rib_ball_radii((b - a).norm(), o).front();
  }
  return {a, b};
}

BondedSpecimen build_bonded_specimen(dem::System& sys, const fem::Product& p, const fem::SpecimenSize& s,
                                     const BondedGridOptions& o, double z0) {
  return build_bonded_specimen(sys, p, s, o, Eigen::Matrix3d::Identity(), Vector3d(0, 0, z0));
}

BondedSpecimen build_bonded_specimen(dem::System& sys, const fem::Product& p, const fem::SpecimenSize& s,
                                     const BondedGridOptions& o, const Eigen::Matrix3d& R, const Vector3d& t) {
  // The FE generator's lattice and labels: the same specimen in both grid models.
  fem::SpecimenLabels lab;
  const fem::GridDescription g = fem::generate_specimen(p, s, lab);
  const auto types = add_bond_types(sys, o);
  BondedSpecimen out;
  const std::size_t bonds0 = sys.bonds().size(), balls0 = sys.n_bodies();
  std::vector<Vector3d> lattice, centre;  // generator frame; placed
  for (int n : lab.junction_nodes) {
    lattice.push_back(g.nodes[n].x);
    centre.push_back(R * g.nodes[n].x + t);
  }
  for (const Vector3d& c : centre) {
    out.junction_balls.push_back(add_bonded_junction(sys, c, o, types.junction, types.z));
    out.junction_first_ball.push_back(out.junction_balls.back().front());
  }
  // Ribs join lattice neighbours: square, one pitch along x (LD) or y (TD); triangular,
  // one lattice side along y (TD) or a diagonal (LD).
  const bool square = p.aperture == fem::Aperture::square;
  for (std::size_t a = 0; a < centre.size(); ++a)
    for (std::size_t b = a + 1; b < centre.size(); ++b) {
      const Vector3d d = lattice[b] - lattice[a];
      const bool along_y = std::abs(d.x()) < 1e-9;
      const bool neighbour = square ? (along_y ? std::abs(std::abs(d.y()) - p.pitch_y) < 1e-9
                                               : std::abs(d.y()) < 1e-9 && std::abs(std::abs(d.x()) - p.pitch_x) < 1e-9)
                                    : std::abs(d.norm() - p.pitch_x) < 1e-6 * p.pitch_x;
      if (!neighbour) continue;
      const auto [ra, rb] = place_rib(sys, out.junction_balls[a], centre[a], out.junction_balls[b], centre[b], o);
      const BondedRib rib = add_bonded_rib(sys, ra, rb, o, along_y ? types.td : types.ld, types.z);
      bond_rib_to_block(sys, rib.start_balls, out.junction_balls[a], types.junction);
      bond_rib_to_block(sys, rib.end_balls, out.junction_balls[b], types.junction);
      out.ribs.push_back(rib);
    }
  for (int c : lab.clamp_nodes)
    for (std::size_t k = 0; k < lab.junction_nodes.size(); ++k)
      if (lab.junction_nodes[k] == c)
        out.clamp_balls.insert(out.clamp_balls.end(), out.junction_balls[k].begin(), out.junction_balls[k].end());
  for (int q = 0; q < 5; ++q)
    for (std::size_t k = 0; k < lab.junction_nodes.size(); ++k)
      if (lab.junction_nodes[k] == lab.observation[q]) out.observation[q] = out.junction_first_ball[k];
  out.balls = static_cast<int>(sys.n_bodies() - balls0);
  out.bonds = static_cast<int>(sys.bonds().size() - bonds0);
  return out;
}

}  // namespace bg::coupling
