#include "fe_pullout_grid.hpp"
#include "dem/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "fem/elastic_brittle.hpp"
#include "fem/elasto_plastic.hpp"

namespace bg::coupling {

std::array<double, 4> observation_strains(const PulloutGrid& g) {
  const auto x = g.observation_points(), X = g.observation_reference();
  std::array<double, 4> e{};
  for (int k = 0; k < 4; ++k) e[k] = (x[k + 1] - x[k]).norm() / (X[k + 1] - X[k]).norm() - 1.0;
  return e;
}

namespace {
std::string num(double v) { return dem::number_text(v, 6); }
}  // namespace

fem::GridDescription FePulloutGrid::lay(const fem::Product& p, const PulloutBox& box, const FeGridSettings& s,
                                        double z, fem::SpecimenLabels& labels) {
  const GridLayout l = lay_specimen(p, box, s, z, s.elements_per_rib);
  fem::GridDescription g = fem::generate_specimen(p, l.size, labels);
  fem::transform_grid(g, l.R, l.t);
  return g;
}

std::vector<FlatRib> FePulloutGrid::footprint(const fem::GridDescription& g) {
  std::vector<FlatRib> out;
  for (const auto& e : g.elements) {
    const auto& sec = g.sections[e.section];
    out.push_back({g.nodes[e.n1].x, g.nodes[e.n2].x, 0.5 * sec.width, 0.5 * sec.depth});
  }
  return out;
}

FePulloutGrid::FePulloutGrid(dem::System& sys, const fem::Product& p, const PulloutBox& box,
                             const FeGridSettings& s, double z, const dem::LinearContactParameters& law)
    : grid_(lay(p, box, s, z, labels_)), z_(z) {
  if (!(s.density_scale >= 1)) throw std::invalid_argument("FE grid: density scale = " + num(s.density_scale) + " must be >= 1");
  fem::ElasticBrittleParameters r = p.rib_material, j = p.junction_material;
  r.density *= s.density_scale;
  j.density *= s.density_scale;
  if (!s.rupture) r.rupture_strain = j.rupture_strain = r.rupture_force = j.rupture_force = 1e300;
  // the product's laws: elastic-brittle, or elasto-plastic ribs / junctions (their state
  // committed every step) and junctions yielding in rotation (the grid's connectors)
  model_ = std::make_unique<fem::BeamModel>(
      grid_, std::vector<std::shared_ptr<const fem::BeamMaterial>>{fem::make_beam_material(r, p.rib_yield),
                                                                  fem::make_beam_material(j, p.junction_yield)});
  dyn_ = std::make_unique<fem::ExplicitBeamDynamics>(*model_, s.damping_rate, true);
  dyn_->set_threads(sys.settings().threads);
  dyn_->set_local_damping(s.local_damping);
  local_damping_ = s.local_damping;
  settling_local_damping_ = s.settling_local_damping;
  dyn_->set_stiffness_damping(s.stiffness_damping);
  dyn_->set_rupture_checks(false);
  rupture_ = s.rupture;
  for (int n : labels_.clamp_nodes)
    for (int c = 0; c < 3; ++c) dyn_->prescribe_velocity(n, c, 0.0);
  coupling_ = std::make_unique<GridCoupling>(sys, *model_, *dyn_, grid_, std::make_unique<dem::LinearContact>(law),
                                             RibContactSettings{}, s.safety);
  for (int k = 0; k < 5; ++k) {
    if (labels_.observation[k] < 0)
      throw std::invalid_argument("geogrid " + p.name + ": too few junctions inside the box for the observation points A..E");
    reference_[k] = grid_.nodes[labels_.observation[k]].x;
  }
  node_elements_.resize(grid_.nodes.size());
  for (std::size_t e = 0; e < grid_.elements.size(); ++e) {
    node_elements_[grid_.elements[e].n1].push_back(static_cast<int>(e));
    node_elements_[grid_.elements[e].n2].push_back(static_cast<int>(e));
  }
  double back = 1e300;
  for (const auto& n : grid_.nodes) back = std::min(back, n.x.y());
  length_inside_ = box.hi.y() - back;
}

FePulloutGrid::~FePulloutGrid() = default;

void FePulloutGrid::set_clamp_velocity(double v) {
  for (int n : labels_.clamp_nodes)
    for (int c = 0; c < 6; ++c) dyn_->prescribe_velocity(n, c, c == 1 ? v : 0.0);
}

double FePulloutGrid::mass() const {
  std::vector<double> m, j;
  model_->lumped_masses(m, j);
  double total = 0.0;
  for (double x : m) total += x;
  return total;
}

double FePulloutGrid::half_thickness() const {
  double h = 0.0;
  for (const auto& s : grid_.sections) h = std::max(h, 0.5 * s.depth);
  return h;
}

std::string FePulloutGrid::summary_line() const {
  const GridCoupling::SubstepLimits& l = coupling_->substep_limits();
  const double least = std::min({l.elements, l.contact_translation, l.contact_rotation});
  const char* what = least == l.elements              ? "the elements' stable step"
                     : least == l.contact_translation ? "a node on a contact spring"
                                                      : "a node turning on a contact spring";
  return std::to_string(grid_.elements.size()) + " elements, " + std::to_string(coupling_->substeps_when_free()) +
         " FE sub-steps per DEM step (at most " + dem::number_text(coupling_->grid_time_step(), 3) + " s: " + what +
         " " + dem::number_text(least, 3) + " s x safety " + dem::number_text(l.safety, 3) + "; the elements' " +
         dem::number_text(l.elements, 3) + " s" +
         (dyn_->stiffness_damping() > 0
              ? " with stiffness damping " + dem::number_text(dyn_->stiffness_damping(), 3) + " s"
              : std::string()) +
         ")";
}

Vec3 FePulloutGrid::contact_force() const {
  Vec3 f = Vec3::Zero();
  for (const Vec3& x : coupling_->grid_force()) f += x;
  return f;
}

void FePulloutGrid::set_settling(bool on) {
  settling_ = on;
  dyn_->set_local_damping(on ? settling_local_damping_ : local_damping_);
}

void FePulloutGrid::set_rupture(bool on) { dyn_->set_rupture_checks(on && rupture_); }

double FePulloutGrid::max_fibre_strain() const {
  double e = 0.0;
  for (std::size_t k = 0; k < model_->n_elements(); ++k)
    if (!model_->broken(static_cast<int>(k))) e = std::max(e, model_->fibre_strain(static_cast<int>(k)));
  return e;
}

std::array<double, 2> FePulloutGrid::junction_rotation() const {
  // a rib end torn off its junction spins freely: left out
  auto intact = [&](int node) {
    for (int e : node_elements_[node])
      if (model_->broken(e)) return false;
    return true;
  };
  double largest = 0.0, sum2 = 0.0;
  int n = 0;
  for (std::size_t c = 0; c < grid_.connectors.size(); ++c) {
    const fem::ConnectorSpec& cs = grid_.connectors[c];
    if (!intact(cs.a) || !intact(cs.b)) continue;
    const double phi = model_->connector_rotation(static_cast<int>(c));
    largest = std::max(largest, std::abs(phi));
    sum2 += phi * phi;
    ++n;
  }
  return {{largest, n ? std::sqrt(sum2 / n) : 0.0}};
}

double FePulloutGrid::clamp_displacement() const {
  double d = 0.0;
  for (int n : labels_.clamp_nodes) d += model_->displacement(n).y();
  return d / labels_.clamp_nodes.size();
}

double FePulloutGrid::pull_force() const {
  // At the clamp nodes (no particles beyond the front wall) the force the clamp applies
  // is the internal force (the nodes move at constant velocity: no inertia term).
  std::vector<Vec3> f, m;
  model_->nodal_internal_forces(f, m);
  double F = 0.0;
  for (int n : labels_.clamp_nodes) F += f[n].y();
  return F;
}

std::array<Vec3, 5> FePulloutGrid::observation_points() const {
  std::array<Vec3, 5> x;
  for (int k = 0; k < 5; ++k) x[k] = model_->position(labels_.observation[k]);
  return x;
}

int FePulloutGrid::broken() const {
  int n = 0;
  for (std::size_t e = 0; e < model_->n_elements(); ++e) n += model_->broken(static_cast<int>(e));
  return n;
}

std::vector<std::array<Vec3, 2>> FePulloutGrid::segments() const {
  std::vector<std::array<Vec3, 2>> out;
  for (std::size_t e = 0; e < grid_.elements.size(); ++e)
    if (!model_->broken(static_cast<int>(e)))
      out.push_back({{model_->position(grid_.elements[e].n1), model_->position(grid_.elements[e].n2)}});
  return out;
}

void FePulloutGrid::write_vtu(const std::string& path) const { model_->write_vtu(path); }

void FePulloutGrid::save(dem::CheckpointExtras& ex) const {
  coupling_->save(ex);
  ex.values["grid_height"] = z_;
  ex.strings["grid_model"] = "fem";
}

void FePulloutGrid::load(const dem::CheckpointExtras& ex) {
  const auto it = ex.strings.find("grid_model");
  if (it == ex.strings.end() || it->second != "fem")
    throw std::runtime_error("checkpoint holds no FE grid state");
  coupling_->load(ex);
}

}  // namespace bg::coupling
