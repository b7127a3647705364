#include "grid_coupling.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "common/omp_team.hpp"

namespace bg::coupling {

std::vector<int> contact_surfaces(const fem::GridDescription& g) {
  const int ne = static_cast<int>(g.elements.size());
  std::vector<int> parent(ne);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  // node -> the node it is joined to through a connector (same point)
  std::vector<int> twin(g.nodes.size(), -1);
  for (const auto& c : g.connectors) {
    twin[c.a] = c.b;
    twin[c.b] = c.a;
  }
  std::vector<std::vector<int>> at(g.nodes.size());
  for (int e = 0; e < ne; ++e) {
    at[g.elements[e].n1].push_back(e);
    at[g.elements[e].n2].push_back(e);
  }
  const double cos_max = std::cos(5.0 * 3.14159265358979323846 / 180.0);
  auto tangent = [&](int e) {
    return (g.nodes[g.elements[e].n2].x - g.nodes[g.elements[e].n1].x).normalized().eval();
  };
  for (std::size_t n = 0; n < g.nodes.size(); ++n) {
    std::vector<int> here = at[n];
    if (twin[n] >= 0) here.insert(here.end(), at[twin[n]].begin(), at[twin[n]].end());
    for (std::size_t i = 0; i < here.size(); ++i)
      for (std::size_t j = i + 1; j < here.size(); ++j)
        if (std::abs(tangent(here[i]).dot(tangent(here[j]))) > cos_max) parent[find(here[i])] = find(here[j]);
  }
  std::vector<int> id(ne, -1), out(ne);
  int next = 0;
  for (int e = 0; e < ne; ++e) {
    const int r = find(e);
    if (id[r] < 0) id[r] = next++;
    out[e] = id[r];
  }
  return out;
}

GridCoupling::GridCoupling(dem::System& sys, fem::BeamModel& model, fem::ExplicitBeamDynamics& dynamics,
                           const fem::GridDescription& g, std::unique_ptr<dem::ContactModel> law,
                           const RibContactSettings& s, double grid_safety)
    : sys_(sys), model_(model), dyn_(dynamics), specs_(g.elements), sections_(g.sections),
      surface_(contact_surfaces(g)), contact_(std::move(law), s) {
  if (!(grid_safety > 0 && grid_safety <= 1)) throw std::invalid_argument("grid coupling: safety must be in (0, 1]");
  if (model.n_elements() != g.elements.size()) throw std::invalid_argument("grid coupling: model and grid differ");
  // Per node: its (rigid pair's) mass and rotary inertia, and the largest arm a contact
  // has about its axis, the half diagonal of the sections that meet there.
  const int nn = static_cast<int>(model.n_nodes());
  std::vector<double> arm(nn, 0.0);
  for (const auto& e : specs_) {
    const auto& sec = sections_[e.section];
    const double a = 0.5 * std::hypot(sec.width, sec.depth);
    arm[e.n1] = std::max(arm[e.n1], a);
    arm[e.n2] = std::max(arm[e.n2], a);
  }
  for (const auto& c : g.connectors) arm[c.a] = arm[c.b] = std::max(arm[c.a], arm[c.b]);
  for (const auto& sec : sections_) min_section_ = std::min(min_section_, std::min(sec.width, sec.depth));
  const double k = contact_.law().max_stiffness();
  limits_.elements = dynamics.stable_time_step();
  limits_.contact_translation = limits_.contact_rotation = 1e300;
  for (int n = 0; n < nn; ++n) {
    limits_.contact_translation = std::min(limits_.contact_translation, 2.0 * std::sqrt(dynamics.effective_mass(n) / k));
    if (arm[n] > 0)
      limits_.contact_rotation =
          std::min(limits_.contact_rotation, 2.0 * std::sqrt(dynamics.effective_rotary_inertia(n) / (k * arm[n] * arm[n])));
  }
  limits_.safety = grid_safety;
  grid_dt_ = grid_safety * std::min({limits_.elements, limits_.contact_translation, limits_.contact_rotation});
  sys_.set_external_forces(this);
}

GridCoupling::~GridCoupling() { sys_.set_external_forces(nullptr); }

std::vector<RibElement> GridCoupling::elements() const {
  std::vector<RibElement> out;
  fill_elements(out);
  return out;
}

void GridCoupling::fill_elements(std::vector<RibElement>& out) const {
  out.resize(specs_.size());
  omp_team(threads(), [&] { fill_elements_in_team(out); });
}

void GridCoupling::fill_elements_in_team(std::vector<RibElement>& out) const {
  // out sized by the caller; a work-shared loop without a barrier of its own
  const auto& v = dyn_.velocity();
  const auto& w = dyn_.angular_velocity();
  const int ne = static_cast<int>(specs_.size());
#pragma omp for schedule(static) nowait
  for (int k = 0; k < ne; ++k) {
    const fem::BeamElementSpec& s = specs_[k];
    RibElement& e = out[k];
    e.n1 = s.n1;
    e.n2 = s.n2;
    e.x1 = model_.position(s.n1);
    e.x2 = model_.position(s.n2);
    e.v1 = v[s.n1];
    e.v2 = v[s.n2];
    e.w1 = w[s.n1];
    e.w2 = w[s.n2];
    e.across = 0.5 * (model_.rotation(s.n1) + model_.rotation(s.n2)) * s.across;
    e.width = sections_[s.section].width;
    e.depth = sections_[s.section].depth;
    e.surface = surface_[k];
    e.active = !model_.broken(k);
  }
}

double GridCoupling::refresh_elements(std::vector<RibElement>& els, bool spheres, double& sphere_drift) {
  // One team for what a (sub-)step needs before its contacts: the rib elements at the
  // grid's current state, the nodes' drift since the candidate list (returned) and, if
  // asked, the spheres' (set into sphere_drift unless the DEM re-sorted or removed
  // bodies). One team where there were three.
  els.resize(specs_.size());
  const auto& sx = sys_.sphere_position();
  const auto& id = sys_.body_id();
  const auto& body = sys_.sphere_body();
  const long n = spheres ? static_cast<long>(sx.size()) : 0;
  const int nn = static_cast<int>(list_node_x_.size());
  double ds = 0.0, dn = 0.0;
  int moved = 0;
  omp_team(threads(), [&] {
#pragma omp for schedule(static) reduction(max : ds) reduction(| : moved) nowait
    for (long s = 0; s < n; ++s) {
      moved |= id[body[s]] != list_id_[s] ? 1 : 0;
      ds = std::max(ds, (sx[s] - list_x_[s]).squaredNorm());
    }
    fill_elements_in_team(els);
#pragma omp for schedule(static) reduction(max : dn) nowait
    for (int k = 0; k < nn; ++k) dn = std::max(dn, (model_.position(k) - list_node_x_[k]).squaredNorm());
  });  // (the team's end: every loop and reduction done)
  if (spheres && !moved) sphere_drift = std::sqrt(ds);
  return std::sqrt(dn);
}

void GridCoupling::add(const dem::System& sys, std::vector<Vec3>& f, std::vector<Vec3>& t) {
  const auto& id = sys.body_id();
  const auto& first = sys.body_first_sphere();
  const std::size_t ns = sys.n_spheres();
  std::vector<int> index;  // body id -> index, built only if the bodies were re-sorted
  for (const MeanForce& m : mean_) {
    int b = static_cast<std::size_t>(m.sphere) < ns ? sys.sphere_body()[m.sphere] : -1;
    if (b < 0 || id[b] != m.id || m.sphere - first[b] != m.local) {
      if (index.empty()) {
        int max_id = 0;
        for (int v : id) max_id = std::max(max_id, v);
        index.assign(max_id + 1, -1);
        for (std::size_t q = 0; q < id.size(); ++q) index[id[q]] = static_cast<int>(q);
      }
      b = m.id < static_cast<int>(index.size()) ? index[m.id] : -1;
      if (b < 0) continue;  // removed
    }
    const int here = first[b] + m.local;
    f[here] += m.f;
    t[here] += m.t;
  }
}

void GridCoupling::build_candidates(const std::vector<RibElement>& els) {
  const auto& sx = sys_.sphere_position();
  double rmin = 1e300;
  for (double r : sys_.sphere_radius()) rmin = std::min(rmin, r);
  list_margin_ = 0.2 * std::min(rmin, min_section_);
  contact_.find_candidates(sys_, els, list_margin_);
  list_x_.assign(sx.begin(), sx.end());
  list_id_.resize(sx.size());
  for (std::size_t s = 0; s < sx.size(); ++s) list_id_[s] = sys_.body_id()[sys_.sphere_body()[s]];
  list_node_x_.resize(model_.n_nodes());
  for (std::size_t n = 0; n < list_node_x_.size(); ++n) list_node_x_[n] = model_.position(static_cast<int>(n));
  ++list_builds_;
}

void GridCoupling::step() { sys_.step(); }

int GridCoupling::substeps_when_free() const {
  return std::max(1, static_cast<int>(std::ceil(sys_.settings().dt / grid_dt_)));
}

void GridCoupling::before_forces(const dem::System&) {
  const double dt = sys_.settings().dt;
  substeps_ = frozen_ ? 1 : substeps_when_free();
  const double h = dt / substeps_;
  const std::size_t ns = sys_.n_spheres();
  const int nn = static_cast<int>(model_.n_nodes());
  // The candidate list (broad phase) is found with a margin and kept, Verlet-style,
  // while the largest sphere displacement plus the largest node displacement since then
  // stays below the margin. The spheres stand still over the sub-steps: their drift is
  // measured once per DEM step, the nodes' at every sub-step.
  std::vector<RibElement>& els = els_;
  double sphere_drift = 1e300;  // invalid list: rebuild
  const bool listed = list_x_.size() == ns && list_node_x_.size() == static_cast<std::size_t>(nn);
  const double first_node_drift = refresh_elements(els, listed, sphere_drift);
  if (sphere_drift + first_node_drift >= list_margin_) {
    build_candidates(els);
    sphere_drift = 0.0;
  }
  contact_.keep_candidates(true);
  // the mean force on each touched sphere over the sub-steps (summed in sub-step order);
  // fs_, ts_ and slot_ are left zero (and -1) by the step before, entry by entry: cleared
  // in full only when the sphere count changes (a memset of every sphere's entry each
  // step cost ~1 % of the pull)
  if (fs_.size() != ns || ts_.size() != ns || slot_.size() != ns) {
    fs_.assign(ns, Vec3::Zero());
    ts_.assign(ns, Vec3::Zero());
    slot_.assign(ns, -1);
  }
  mean_.clear();
  for (int k = 0; k < substeps_; ++k) {
    if (k > 0) {
      const double node_drift_now = refresh_elements(els, false, sphere_drift);  // spheres kept
      if (sphere_drift + node_drift_now >= list_margin_) {
        build_candidates(els);
        sphere_drift = 0.0;
      }
    }
    contact_.compute(sys_, els, nn, h, fs_, ts_, node_f_, node_m_);
    for (const RibContactRecord& c : contact_.contacts()) {
      const int s = c.sphere;
      if (fs_[s].isZero() && ts_[s].isZero()) continue;  // already taken (several contacts)
      if (slot_[s] < 0) {
        const int b = sys_.sphere_body()[s];
        slot_[s] = static_cast<int>(mean_.size());
        mean_.push_back({s, sys_.body_id()[b], s - sys_.body_first_sphere()[b], Vec3::Zero(), Vec3::Zero()});
      }
      mean_[slot_[s]].f += fs_[s] / substeps_;
      mean_[slot_[s]].t += ts_[s] / substeps_;
      fs_[s].setZero();
      ts_[s].setZero();
    }
    if (frozen_) continue;
    dyn_.set_external(node_f_, node_m_);
    dyn_.step(h);
  }
  for (const MeanForce& m : mean_) slot_[m.sphere] = -1;
  // the DEM step that follows hands the particles the mean force (add())
}

void GridCoupling::save(dem::CheckpointExtras& ex) const {
  const int nn = static_cast<int>(model_.n_nodes()), ne = static_cast<int>(model_.n_elements());
  std::vector<double> x, R, v, w, mat, hist_key, hist_f;
  for (int n = 0; n < nn; ++n) {
    for (int k = 0; k < 3; ++k) {
      x.push_back(model_.position(n)[k]);
      v.push_back(dyn_.velocity()[n][k]);
      w.push_back(dyn_.angular_velocity()[n][k]);
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) R.push_back(model_.rotation(n)(i, j));
  }
  // the plastic laws' state (ribs: strain and hardening; junctions: plastic angle and
  // hardening), zero for elastic ones
  std::vector<double> plastic, con_plastic;
  for (int e = 0; e < ne; ++e) {
    mat.push_back(model_.broken(e) ? 1.0 : 0.0);
    mat.push_back(model_.max_fibre_strain_seen(e));
    plastic.push_back(model_.material_state(e).plastic_strain);
    plastic.push_back(model_.material_state(e).hardening);
  }
  for (std::size_t c = 0; c < model_.n_connectors(); ++c) {
    con_plastic.push_back(model_.connector_state(static_cast<int>(c)).plastic_angle);
    con_plastic.push_back(model_.connector_state(static_cast<int>(c)).hardening);
  }
  // histories in key order (the history's own)
  for (const auto& [key, h] : contact_.history()) {
    hist_key.push_back(static_cast<double>(key >> 32));
    hist_key.push_back(static_cast<double>(key & 0xffffffffu));
    for (int k = 0; k < 3; ++k) hist_f.push_back(h.fs[k]);
    for (int k = 0; k < 3; ++k) hist_f.push_back(h.mr[k]);
  }
  ex.arrays["grid_x"] = x;
  ex.arrays["grid_R"] = R;
  ex.arrays["grid_v"] = v;
  ex.arrays["grid_w"] = w;
  ex.arrays["grid_material"] = mat;
  ex.arrays["grid_plastic"] = plastic;
  ex.arrays["grid_connector_plastic"] = con_plastic;
  ex.arrays["grid_ruptured"] = std::vector<double>(dyn_.ruptured().begin(), dyn_.ruptured().end());
  ex.arrays["rib_history_key"] = hist_key;
  ex.arrays["rib_history_force"] = hist_f;
  ex.values["grid_time"] = dyn_.time();
  ex.values["grid_frozen"] = frozen_ ? 1.0 : 0.0;
}

void GridCoupling::load(const dem::CheckpointExtras& ex) {
  const int nn = static_cast<int>(model_.n_nodes()), ne = static_cast<int>(model_.n_elements());
  auto get = [&](const std::string& name, std::size_t size) -> const std::vector<double>& {
    const auto it = ex.arrays.find(name);
    if (it == ex.arrays.end() || (size > 0 && it->second.size() != size))
      throw std::runtime_error("grid checkpoint: '" + name + "' is missing or not of this grid");
    return it->second;
  };
  const auto& x = get("grid_x", 3 * nn);
  const auto& R = get("grid_R", 9 * nn);
  const auto& v = get("grid_v", 3 * nn);
  const auto& w = get("grid_w", 3 * nn);
  const auto& mat = get("grid_material", 2 * ne);
  const auto& rup = get("grid_ruptured", 0);
  const auto& key = get("rib_history_key", 0);
  const auto& hf = get("rib_history_force", 0);
  if (!ex.values.count("grid_time") || key.size() % 2 || hf.size() != 3 * key.size())
    throw std::runtime_error("grid checkpoint: inconsistent grid state");
  for (int n = 0; n < nn; ++n) {
    dem::Mat3 Rn;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Rn(i, j) = R[9 * n + 3 * i + j];
    model_.set_node_state(n, Vec3(x[3 * n], x[3 * n + 1], x[3 * n + 2]), Rn);
    dyn_.set_velocity(n, Vec3(v[3 * n], v[3 * n + 1], v[3 * n + 2]), Vec3(w[3 * n], w[3 * n + 1], w[3 * n + 2]));
  }
  // (a checkpoint written before the plastic state was kept has none: elastic grids only)
  const bool has_plastic = ex.arrays.count("grid_plastic") != 0;
  const auto& plastic = has_plastic ? get("grid_plastic", 2 * ne) : mat;
  for (int e = 0; e < ne; ++e) {
    fem::ElementMaterialState s;
    s.broken = mat[2 * e] != 0.0;
    s.max_fibre_strain = mat[2 * e + 1];
    if (has_plastic) {
      s.plastic_strain = plastic[2 * e];
      s.hardening = plastic[2 * e + 1];
    }
    model_.set_material_state(e, s);
  }
  if (ex.arrays.count("grid_connector_plastic")) {
    const auto& cp = get("grid_connector_plastic", 2 * model_.n_connectors());
    for (std::size_t c = 0; c < model_.n_connectors(); ++c)
      model_.set_connector_state(static_cast<int>(c), {cp[2 * c], cp[2 * c + 1]});
  }
  dyn_.restore(ex.values.at("grid_time"), std::vector<int>(rup.begin(), rup.end()));
  frozen_ = ex.values.count("grid_frozen") && ex.values.at("grid_frozen") != 0.0;
  // (a checkpoint of a version that keyed by body and surface only: its histories go to
  // the body's first sphere)
  RibHistory& h = contact_.history();
  h.clear();
  for (std::size_t k = 0; 2 * k < key.size(); ++k) {
    const std::uint64_t id = (static_cast<std::uint64_t>(key[2 * k]) << 32) | static_cast<std::uint64_t>(key[2 * k + 1]);
    dem::ContactHistory c;
    c.fs = Vec3(hf[6 * k], hf[6 * k + 1], hf[6 * k + 2]);
    c.mr = Vec3(hf[6 * k + 3], hf[6 * k + 4], hf[6 * k + 5]);
    h.set(id, c);
  }
  list_x_.clear();  // the candidate list is found again at the next step
}

void GridCoupling::ground_springs(std::vector<GroundSpring>& out) const {
  out.clear();
  double kn, ks;
  contact_.law().linear_stiffness(kn, ks);
  for (const RibContactRecord& c : contact_.contacts()) out.push_back({c.sphere, c.point, -c.normal, kn, ks});
}

void GridCoupling::run(long steps) {
  for (long k = 0; k < steps; ++k) step();
}

}  // namespace bg::coupling
