#include "bonded_pullout_grid.hpp"
#include "dem/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "dem/atomic_file.hpp"
#include "dem/parallel_bond.hpp"

namespace bg::coupling {

namespace {
std::string num(double v) { return dem::number_text(v, 6); }

/// Current index of every body by its id (-1: removed).
std::vector<int> index_by_id(const dem::System& sys) {
  int n = 0;
  for (int id : sys.body_id()) n = std::max(n, id + 1);
  std::vector<int> out(n, -1);
  for (std::size_t b = 0; b < sys.n_bodies(); ++b) out[sys.body_id()[b]] = static_cast<int>(b);
  return out;
}
}  // namespace

void BondedPulloutGrid::set_pair_laws(dem::System& sys, const Laws& laws, const BondedPulloutSettings& s) {
  const double density_scale = s.density_scale;
  if (!(density_scale >= 1))
    throw std::invalid_argument("bonded grid: density scale = " + num(density_scale) + " must be >= 1");
  for (int g : {kGridGroup, kClampGroup}) {
    sys.set_pair_model(0, g, laws.ballast_grid);
    sys.set_group_wall_model(g, laws.grid_wall);
    sys.set_group_gravity(g, 1.0 / density_scale);
    sys.set_group_damping(g, s.local_damping, s.damping_rate);
  }
  sys.set_pair_model(kGridGroup, kGridGroup, laws.grid_grid);
  sys.set_pair_model(kGridGroup, kClampGroup, laws.grid_grid);
  sys.set_pair_model(kClampGroup, kClampGroup, laws.grid_grid);
}

std::vector<FlatRib> BondedPulloutGrid::footprint(const fem::Product& p, const PulloutBox& box,
                                                  const BondedPulloutSettings& s) {
  // Junction blocks and ribs as flat rectangles around the lattice lines: half width
  // rows x the end radius (the rib) or junction rows x it (the block), half depth layers
  // (junction layers) x the end radius.
  const GridLayout l = lay_specimen(p, box, s, 0.0, 1);
  fem::SpecimenLabels lab;
  const fem::GridDescription g = fem::generate_specimen(p, l.size, lab);
  const BondedGridOptions& o = s.options;
  const double hd = o.layers * o.end_radius;
  std::vector<FlatRib> out;
  for (const auto& e : g.elements) {
    const double hw = o.rows * o.end_radius;
    out.push_back({l.R * g.nodes[e.n1].x + l.t, l.R * g.nodes[e.n2].x + l.t, hw, hd});
  }
  const double hj = (o.junction_rows > 0 ? o.junction_rows : junction_rows_for(p, o)) * o.end_radius;
  for (int n : lab.junction_nodes) {
    const Vec3 c = l.R * g.nodes[n].x + l.t;
    out.push_back({c - Vec3(hj, 0, 0), c + Vec3(hj, 0, 0), hj, junction_layers_of(o) * o.end_radius});
  }
  return out;
}

BondedPulloutGrid::BondedPulloutGrid(dem::System& sys, const fem::Product& p, const PulloutBox& box,
                                     const BondedPulloutSettings& s, double z, const Laws& laws)
    : sys_(sys), s_(s), z_(z) {
  set_pair_laws(sys, laws, s);
  BondedGridOptions o = s.options;
  o.density *= s.density_scale;
  if (o.junction_rows <= 0) o.junction_rows = junction_rows_for(p, o);
  const GridLayout l = lay_specimen(p, box, s, z, 1);
  const std::size_t first = sys.n_bodies();
  const int type0 = static_cast<int>(sys.bond_types().size());  // add_bond_types: LD, TD, Z, junction
  for (int k = 0; k < 4; ++k) bond_types_[k] = type0 + k;
  const BondedSpecimen spec = build_bonded_specimen(sys, p, l.size, o, l.R, l.t);
  for (std::size_t b = first; b < sys.n_bodies(); ++b) sys.set_body_group(static_cast<int>(b), kGridGroup);
  double y = 0.0;
  for (int b : spec.clamp_balls) {
    sys.set_body_group(b, kClampGroup);
    y += sys.body_position()[b].y();
  }
  if (spec.clamp_balls.empty()) throw std::invalid_argument("geogrid " + p.name + ": no clamp row");
  clamp_y0_ = y / spec.clamp_balls.size();
  for (int k = 0; k < 5; ++k) {
    if (spec.observation[k] < 0)
      throw std::invalid_argument("geogrid " + p.name + ": too few junctions inside the box for the observation points A..E");
    for (std::size_t j = 0; j < spec.junction_first_ball.size(); ++j)
      if (spec.junction_first_ball[j] == spec.observation[k])
        for (int b : spec.junction_balls[j]) observation_blocks_[k].push_back(sys.body_id()[b]);
  }
  reference_ = observation_points();
  double back = 1e300;
  for (std::size_t b = first; b < sys.n_bodies(); ++b)
    back = std::min(back, sys.body_position()[b].y() - sys.sphere_radius()[sys.body_first_sphere()[b]]);
  length_inside_ = box.hi.y() - back;
  sys.set_bond_rupture(false);
  set_clamp_velocity(0.0);
}

BondedPulloutGrid::BondedPulloutGrid(dem::System& sys, const BondedPulloutSettings& s, const Laws& laws,
                                     const dem::CheckpointExtras& ex)
    : sys_(sys), s_(s) {
  set_pair_laws(sys, laws, s);
  load(ex);
  sys.set_bond_rupture(false);
}

void BondedPulloutGrid::set_clamp_velocity(double v) {
  // called every step of the pull: fixed bodies keep their velocity (re-sorting carries
  // it), so the clamp balls are visited only when the velocity changes
  if (clamp_applied_ && v == clamp_v_) return;
  clamp_v_ = v;
  clamp_applied_ = true;
  for (std::size_t b = 0; b < sys_.n_bodies(); ++b)
    if (sys_.body_group()[b] == kClampGroup) {
      sys_.set_fixed(static_cast<int>(b), true);
      sys_.set_body_velocity(static_cast<int>(b), Vec3(0, v, 0), Vec3::Zero());
    }
}

void BondedPulloutGrid::set_settling(bool on) {
  settling_ = on;
  for (int g : {kGridGroup, kClampGroup})
    sys_.set_group_damping(g, on ? s_.settling_local_damping : s_.local_damping, s_.damping_rate);
}

void BondedPulloutGrid::hold(bool on) {
  held_ = on;
  clamp_applied_ = false;
  for (std::size_t b = 0; b < sys_.n_bodies(); ++b) {
    const int g = sys_.body_group()[b];
    if (g == kGridGroup) {
      sys_.set_fixed(static_cast<int>(b), on);
      if (on) sys_.set_body_velocity(static_cast<int>(b), Vec3::Zero(), Vec3::Zero());
    }
  }
  set_clamp_velocity(on ? 0.0 : clamp_v_);
}

double BondedPulloutGrid::clamp_displacement() const {
  double y = 0.0;
  int n = 0;
  for (std::size_t b = 0; b < sys_.n_bodies(); ++b)
    if (sys_.body_group()[b] == kClampGroup) {
      y += sys_.body_position()[b].y();
      ++n;
    }
  return n ? y / n - clamp_y0_ : 0.0;
}

double BondedPulloutGrid::pull_force() const {
  // the clamp balls move at the prescribed velocity whatever acts on them: the clamp
  // supplies minus the bond and contact forces on them
  double F = 0.0;
  for (std::size_t b = 0; b < sys_.n_bodies(); ++b)
    if (sys_.body_group()[b] == kClampGroup) F -= sys_.body_force()[b].y();
  return F;
}

std::array<Vec3, 5> BondedPulloutGrid::observation_points() const {
  std::array<Vec3, 5> x;
  const auto idx = index_by_id(sys_);
  for (int k = 0; k < 5; ++k) {
    Vec3 sum = Vec3::Zero();
    for (int id : observation_blocks_[k]) {
      const int b = id >= 0 && id < static_cast<int>(idx.size()) ? idx[id] : -1;
      if (b < 0) throw std::runtime_error("bonded grid: observation ball (id " + std::to_string(id) + ") is gone");
      sum += sys_.body_position()[b];
    }
    x[k] = sum / static_cast<double>(observation_blocks_[k].size());
  }
  return x;
}

double BondedPulloutGrid::max_fibre_strain() const {
  double worst = 0.0;
  for (const auto& b : sys_.bonds()) {
    if (b.broken || !is_grid(sys_.sphere_body()[b.i])) continue;
    double sigma, tau;
    dem::bond_stresses(b, sigma, tau);
    const auto& p = sys_.bond_types()[b.type];
    worst = std::max({worst, sigma / p.tensile_strength, tau / p.shear_strength});
  }
  return worst;
}

int BondedPulloutGrid::broken() const {
  int n = 0;
  for (const auto& b : sys_.bonds()) n += b.broken && is_grid(sys_.sphere_body()[b.i]) ? 1 : 0;
  return n;
}

double BondedPulloutGrid::half_thickness() const {
  double h = 0.0;
  for (std::size_t b = 0; b < sys_.n_bodies(); ++b)
    if (is_grid(static_cast<int>(b)))
      h = std::max(h, std::abs(sys_.body_position()[b].z() - z_) + sys_.sphere_radius()[sys_.body_first_sphere()[b]]);
  return h;
}

double BondedPulloutGrid::mass() const {
  double m = 0.0;
  for (std::size_t b = 0; b < sys_.n_bodies(); ++b)
    if (is_grid(static_cast<int>(b))) m += sys_.body_mass()[b];
  return m;
}

void BondedPulloutGrid::conform(const std::function<Vec3(const Vec3&)>& shape,
                                const std::function<dem::Mat3(const Vec3&)>& turn) {
  // each grid ball's place and turn, found once (a shape map searches the grid's elements)
  const std::vector<Vec3> laid = sys_.body_position();
  std::vector<Vec3> now(laid.size());
  std::vector<dem::Mat3> turned(turn ? laid.size() : 0);
  for (std::size_t b = 0; b < laid.size(); ++b) {
    if (!is_grid(static_cast<int>(b))) continue;
    now[b] = shape(laid[b]);
    if (turn) turned[b] = turn(laid[b]);
  }
  if (turn) {
    const auto& body = sys_.sphere_body();
    const auto& r = sys_.sphere_radius();
    for (std::size_t k = 0; k < sys_.bonds().size(); ++k) {
      const dem::BondState& bd = sys_.bonds()[k];
      const int bi = body[bd.i], bj = body[bd.j];
      if (!is_grid(bi) || !is_grid(bj)) continue;
      dem::load_bond_by_motion(sys_.bond_types()[bd.type], sys_.bond_state(k), laid[bi], laid[bj], r[bd.i], r[bd.j],
                               now[bi], now[bj], turned[bi], turned[bj]);
    }
  }
  double y = 0.0;
  int n = 0;
  for (std::size_t b = 0; b < sys_.n_bodies(); ++b) {
    if (!is_grid(static_cast<int>(b))) continue;
    const Vec3& x = now[b];
    sys_.set_body_pose(static_cast<int>(b), x, sys_.body_orientation()[b]);
    if (sys_.body_group()[b] == kClampGroup) {
      y += x.y();
      ++n;
    } else {
      sys_.set_body_velocity(static_cast<int>(b), Vec3::Zero(), Vec3::Zero());
    }
  }
  if (n) clamp_y0_ = y / n;  // the pull's displacement counts from the clamp row's place now
  sys_.invalidate_neighbor_list();
}

BondedPulloutGrid::Overlap BondedPulloutGrid::deepest_ballast_overlap() const {
  const auto& x = sys_.sphere_position();
  const auto& r = sys_.sphere_radius();
  const auto& body = sys_.sphere_body();
  std::vector<int> grid, ballast;
  double zlo = 1e300, zhi = -1e300;
  for (std::size_t s = 0; s < sys_.n_spheres(); ++s)
    if (is_grid(body[s])) {
      grid.push_back(static_cast<int>(s));
      zlo = std::min(zlo, x[s].z() - r[s]);
      zhi = std::max(zhi, x[s].z() + r[s]);
    }
  for (std::size_t s = 0; s < sys_.n_spheres(); ++s)
    if (!is_grid(body[s]) && x[s].z() + r[s] > zlo && x[s].z() - r[s] < zhi) ballast.push_back(static_cast<int>(s));
  Overlap deepest;
  for (int g : grid)
    for (int b : ballast) {
      const double d = r[g] + r[b] - (x[b] - x[g]).norm();
      if (d > deepest.depth) deepest = {d, r[g], x[g]};
    }
  return deepest;
}

int BondedPulloutGrid::balls() const {
  int n = 0;
  for (std::size_t b = 0; b < sys_.n_bodies(); ++b) n += is_grid(static_cast<int>(b)) ? 1 : 0;
  return n;
}

int BondedPulloutGrid::bonds() const {
  int n = 0;
  for (const auto& b : sys_.bonds()) n += is_grid(sys_.sphere_body()[b.i]) ? 1 : 0;
  return n;
}

std::string BondedPulloutGrid::summary_line() const {
  return std::to_string(balls()) + " bonded balls, " + std::to_string(bonds()) + " parallel bonds";
}

std::vector<std::array<Vec3, 2>> BondedPulloutGrid::segments() const {
  // the in-plane bonds (not those between the two layers), centre to centre
  std::vector<std::array<Vec3, 2>> out;
  const auto& x = sys_.sphere_position();
  for (const auto& b : sys_.bonds()) {
    if (b.broken || !is_grid(sys_.sphere_body()[b.i])) continue;
    const Vec3 d = x[b.j] - x[b.i];
    if (std::abs(d.z()) > 0.7 * d.norm()) continue;
    out.push_back({{x[b.i], x[b.j]}});
  }
  return out;
}

Vec3 BondedPulloutGrid::contact_force() const {
  Vec3 f = Vec3::Zero();
  const auto& body = sys_.sphere_body();
  for (const auto& c : sys_.contacts()) {
    const bool gi = is_grid(body[c.i]), gj = is_grid(body[c.j]);
    if (gi && !gj) f += c.force;  // force on i (the grid ball)
    else if (gj && !gi) f -= c.force;
  }
  return f;
}

Vec3 BondedPulloutGrid::wall_force() const {
  Vec3 f = Vec3::Zero();
  for (const auto& c : sys_.wall_contacts())
    if (is_grid(sys_.sphere_body()[c.sphere])) f += c.force;
  return f;
}

int BondedPulloutGrid::contacts() const {
  int n = 0;
  const auto& body = sys_.sphere_body();
  for (const auto& c : sys_.contacts()) n += is_grid(body[c.i]) != is_grid(body[c.j]) ? 1 : 0;
  return n;
}

void BondedPulloutGrid::write_vtu(const std::string& path) const {
  // balls as points (radius), intact bonds as lines (normal force, tension > 0)
  std::vector<int> point_of_sphere(sys_.n_spheres(), -1);
  std::vector<int> spheres;
  for (std::size_t s = 0; s < sys_.n_spheres(); ++s)
    if (is_grid(sys_.sphere_body()[s])) {
      point_of_sphere[s] = static_cast<int>(spheres.size());
      spheres.push_back(static_cast<int>(s));
    }
  std::vector<const dem::BondState*> bonds;
  for (const auto& b : sys_.bonds())
    if (!b.broken && point_of_sphere[b.i] >= 0 && point_of_sphere[b.j] >= 0) bonds.push_back(&b);
  dem::AtomicOfstream f(path);
  auto& o = f.stream();
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<UnstructuredGrid>\n<Piece NumberOfPoints=\"" << spheres.size() << "\" NumberOfCells=\"" << bonds.size()
    << "\">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (int s : spheres) {
    const Vec3& x = sys_.sphere_position()[s];
    o << x.x() << ' ' << x.y() << ' ' << x.z() << '\n';
  }
  o << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int32\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto* b : bonds) o << point_of_sphere[b->i] << ' ' << point_of_sphere[b->j] << '\n';
  o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < bonds.size(); ++k) o << 2 * (k + 1) << '\n';
  o << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < bonds.size(); ++k) o << "3\n";
  o << "</DataArray>\n</Cells>\n<PointData Scalars=\"radius\">\n"
    << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (int s : spheres) o << sys_.sphere_radius()[s] << '\n';
  o << "</DataArray>\n</PointData>\n<CellData Scalars=\"bond_normal_force\">\n"
    << "<DataArray type=\"Float64\" Name=\"bond_normal_force\" format=\"ascii\">\n";
  for (const auto* b : bonds) o << b->fn << '\n';
  o << "</DataArray>\n<DataArray type=\"Int32\" Name=\"bond_type\" format=\"ascii\">\n";
  for (const auto* b : bonds) o << b->type << '\n';
  o << "</DataArray>\n</CellData>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  f.commit();
}

void BondedPulloutGrid::save(dem::CheckpointExtras& ex) const {
  ex.strings["grid_model"] = "bonded";
  ex.values["grid_height"] = z_;
  ex.values["bonded_clamp_y0"] = clamp_y0_;
  ex.values["bonded_clamp_velocity"] = clamp_v_;
  ex.values["bonded_length_inside"] = length_inside_;
  ex.values["bonded_held"] = held_ ? 1.0 : 0.0;
  ex.values["bonded_density_scale"] = s_.density_scale;
  std::vector<double> ids, sizes, blocks, ref;
  for (int k = 0; k < 5; ++k) {
    ids.push_back(observation_blocks_[k].front());
    sizes.push_back(static_cast<double>(observation_blocks_[k].size()));
    blocks.insert(blocks.end(), observation_blocks_[k].begin(), observation_blocks_[k].end());
    for (int c = 0; c < 3; ++c) ref.push_back(reference_[k][c]);
  }
  ex.arrays["bonded_observation_ids"] = ids;
  ex.arrays["bonded_observation_block_sizes"] = sizes;
  ex.arrays["bonded_observation_blocks"] = blocks;
  ex.arrays["bonded_observation_reference"] = ref;
  ex.arrays["bonded_bond_types"] = std::vector<double>(bond_types_.begin(), bond_types_.end());
}

void BondedPulloutGrid::load(const dem::CheckpointExtras& ex) {
  const auto it = ex.strings.find("grid_model");
  if (it == ex.strings.end() || it->second != "bonded") throw std::runtime_error("checkpoint holds no bonded grid state");
  // another density scale than the file's: the grid balls' masses are rescaled (their
  // weight is set_pair_laws' 1/density_scale of the new mass: still the real one)
  const double scale = ex.values.at("bonded_density_scale");
  if (std::abs(scale - s_.density_scale) > 1e-12 * scale) {
    for (std::size_t b = 0; b < sys_.n_bodies(); ++b)
      if (is_grid(static_cast<int>(b))) sys_.scale_body_mass(static_cast<int>(b), s_.density_scale / scale);
    std::fprintf(stderr, "the bonded grid's density scale: %s in the file, %s in this run (masses rescaled)\n",
                 num(scale).c_str(), num(s_.density_scale).c_str());
  }
  z_ = ex.values.at("grid_height");
  clamp_y0_ = ex.values.at("bonded_clamp_y0");
  clamp_v_ = ex.values.at("bonded_clamp_velocity");
  length_inside_ = ex.values.at("bonded_length_inside");
  held_ = ex.values.at("bonded_held") != 0.0;
  const auto& ids = ex.arrays.at("bonded_observation_ids");
  const auto& ref = ex.arrays.at("bonded_observation_reference");
  if (ids.size() != 5 || ref.size() != 15) throw std::runtime_error("checkpoint: bonded grid observation points malformed");
  const auto sizes = ex.arrays.find("bonded_observation_block_sizes");
  const auto blocks = ex.arrays.find("bonded_observation_blocks");
  std::size_t next = 0;
  for (int k = 0; k < 5; ++k) {
    observation_blocks_[k].clear();
    reference_[k] = Vec3(ref[3 * k], ref[3 * k + 1], ref[3 * k + 2]);
    if (sizes == ex.arrays.end() || blocks == ex.arrays.end()) {  // written before session 33
      observation_blocks_[k].push_back(static_cast<int>(ids[k]));
      continue;
    }
    const double n = sizes->second.size() == 5 ? sizes->second[k] : 0.0;
    if (!(n >= 1) || next + static_cast<std::size_t>(n) > blocks->second.size())
      throw std::runtime_error("checkpoint: bonded grid observation junctions malformed");
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i)
      observation_blocks_[k].push_back(static_cast<int>(blocks->second[next++]));
  }
  if (sizes == ex.arrays.end() || blocks == ex.arrays.end())
    std::fprintf(stderr,
                 "the bonded grid's observation points A..E are one corner ball of each junction (a file written "
                 "before they became the junction blocks' centroids): its strains A..E mix the junctions' turn "
                 "and tilt in\n");
  // files written before the types were recorded: the grid's four are the only ones
  const auto t = ex.arrays.find("bonded_bond_types");
  if (t != ex.arrays.end() && t->second.size() != 4) throw std::runtime_error("checkpoint: bonded grid bond types malformed");
  for (int k = 0; k < 4; ++k) {
    bond_types_[k] = t != ex.arrays.end() ? static_cast<int>(t->second[k]) : k;
    if (bond_types_[k] < 0 || bond_types_[k] >= static_cast<int>(sys_.bond_types().size()))
      throw std::runtime_error("checkpoint: the bonded grid's bond type " + std::to_string(bond_types_[k]) +
                               " is not in the file (" + std::to_string(sys_.bond_types().size()) + " types)");
  }
}

std::array<dem::ParallelBondParameters, 4> BondedPulloutGrid::bond_set() const {
  std::array<dem::ParallelBondParameters, 4> out;
  for (int k = 0; k < 4; ++k) out[k] = sys_.bond_types()[bond_types_[k]];
  return out;
}

std::string BondedPulloutGrid::apply_bond_set(const BondedGridOptions& o) {
  std::string out;
  for (int k = 0; k < 4; ++k) {
    const dem::ParallelBondParameters& old = sys_.bond_types()[bond_types_[k]];
    const dem::ParallelBondParameters& p = coupling::bond_set(o, k);
    if (old.kn == p.kn && old.ks == p.ks && old.tensile_strength == p.tensile_strength &&
        old.shear_strength == p.shear_strength && old.radius == p.radius &&
        old.radius_multiplier == p.radius_multiplier && old.damping == p.damping)
      continue;
    out += std::string(kBondSets[k]) + " bonds: kn " + num(old.kn) + " -> " + num(p.kn) + " Pa/m, ks " + num(old.ks) +
           " -> " + num(p.ks) + " Pa/m, sigma_c " + num(old.tensile_strength) + " -> " + num(p.tensile_strength) +
           " Pa, tau_c " + num(old.shear_strength) + " -> " + num(p.shear_strength) + " Pa, radius " + num(old.radius) +
           " -> " + num(p.radius) + " m" +
           (old.damping != p.damping ? ", damping " + num(old.damping) + " -> " + num(p.damping) + " s" : "") + "\n";
    sys_.set_bond_type(bond_types_[k], p);
  }
  return out;
}

}  // namespace bg::coupling
