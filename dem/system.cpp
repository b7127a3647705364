#include "system.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "common/omp_team.hpp"
#include "linear_contact.hpp"
#include "rigid_body_rotation.hpp"

namespace bg::dem {

namespace {
inline double sgn(double v) { return (v > 0) - (v < 0); }
constexpr double kPi = 3.14159265358979323846;
}  // namespace

System::System(const SystemSettings& s) : settings_(s) {
  if (!(s.dt > 0)) throw std::invalid_argument("time step dt must be > 0");
  if (s.skin < 0) throw std::invalid_argument("neighbour skin must be >= 0");
  if (!(s.skin_radius_ratio >= 0)) throw std::invalid_argument("neighbour skin radius ratio must be >= 0");
  if (s.local_damping < 0 || s.local_damping >= 1)
    throw std::invalid_argument("local damping alpha must be in [0, 1)");
}

int System::add_contact_model(std::unique_ptr<ContactModel> m) {
  linear_.push_back(dynamic_cast<const LinearContact*>(m.get()));
  models_.push_back(std::move(m));
  return static_cast<int>(models_.size()) - 1;
}

void System::replace_contact_model(int model, std::unique_ptr<ContactModel> m) {
  if (model < 0 || model >= static_cast<int>(models_.size()) || !m)
    throw std::invalid_argument("replace_contact_model: no model " + std::to_string(model));
  linear_[model] = dynamic_cast<const LinearContact*>(m.get());
  models_[model] = std::move(m);
}

void System::set_pair_model(int ga, int gb, int model) {
  if (ga < 0 || gb < 0) throw std::invalid_argument("set_pair_model: groups must be >= 0");
  if (model < 0 || model >= static_cast<int>(models_.size()))
    throw std::invalid_argument("set_pair_model: unknown contact model " + std::to_string(model));
  const int n = std::max({n_groups_, ga + 1, gb + 1});
  if (n > n_groups_) {
    std::vector<int> t(n * n, -1);
    for (int a = 0; a < n_groups_; ++a)
      for (int b = 0; b < n_groups_; ++b) t[a * n + b] = pair_models_[a * n_groups_ + b];
    pair_models_ = std::move(t);
    n_groups_ = n;
  }
  pair_models_[ga * n + gb] = pair_models_[gb * n + ga] = model;
}

void System::set_group_wall_model(int group, int model) {
  if (group < 0) throw std::invalid_argument("set_group_wall_model: group must be >= 0");
  if (model < 0 || model >= static_cast<int>(models_.size()))
    throw std::invalid_argument("set_group_wall_model: unknown contact model " + std::to_string(model));
  if (static_cast<int>(group_wall_models_.size()) <= group) group_wall_models_.resize(group + 1, -1);
  group_wall_models_[group] = model;
}

void System::set_group_damping(int group, double local, double rate) {
  if (group < 0 || !(local >= 0 && local < 1) || !(rate >= 0))
    throw std::invalid_argument("set_group_damping: group >= 0, local damping in [0, 1) and rate >= 0 required");
  if (static_cast<int>(group_damping_.size()) <= group) group_damping_.resize(group + 1);
  group_damping_[group] = {true, local, rate};
}

void System::set_group_gravity(int group, double factor) {
  if (group < 0 || !(factor >= 0)) throw std::invalid_argument("set_group_gravity: group and factor must be >= 0");
  if (static_cast<int>(group_gravity_.size()) <= group) group_gravity_.resize(group + 1, 1.0);
  group_gravity_[group] = factor;
}

void System::set_body_group(int body, int group) {
  if (group < 0) throw std::invalid_argument("set_body_group: group must be >= 0");
  body_group_.at(body) = group;
}

int System::add_template(const ClumpTemplate& t, double density,
                         const MassPropertiesOptions& opt) {
  if (t.centers.empty() || t.centers.size() != t.radii.size())
    throw std::invalid_argument("clump template: needs one radius per sphere centre");
  for (double r : t.radii)
    if (!(r > 0)) throw std::invalid_argument("clump template: sphere radius must be > 0");
  if (!(density > 0)) throw std::invalid_argument("clump template: density must be > 0");
  const MassProperties mp = compute_mass_properties(t, density, opt);
  BodyTemplate bt;
  bt.mass = mp.mass;
  bt.volume = mp.volume;
  bt.inertia = mp.principal_moments;
  // Moments equal to round-off are made exactly equal, so symmetric bodies take the
  // exact rotation paths (see rigid_body_rotation.hpp).
  const double tol = 1e-10 * bt.inertia.maxCoeff();
  for (int a = 0; a < 3; ++a)
    for (int b = a + 1; b < 3; ++b)
      if (std::abs(bt.inertia[a] - bt.inertia[b]) < tol)
        bt.inertia[a] = bt.inertia[b] = 0.5 * (bt.inertia[a] + bt.inertia[b]);
  bt.principal = Quat(mp.principal_axes);
  bt.principal.normalize();
  bt.com = mp.com;
  bt.density = density;
  const Mat3 Pt = mp.principal_axes.transpose();
  for (std::size_t k = 0; k < t.centers.size(); ++k) {
    bt.local.push_back(Pt * (t.centers[k] - mp.com));
    bt.radius.push_back(t.radii[k]);
  }
  return push_template(bt);
}

int System::add_scaled_template(int id, double scale) {
  if (id < 0 || id >= static_cast<int>(templates_.size()))
    throw std::invalid_argument("scaled template: no template " + std::to_string(id));
  if (!(scale > 0)) throw std::invalid_argument("scaled template: scale must be > 0");
  BodyTemplate t = templates_[static_cast<std::size_t>(id)];
  for (auto& x : t.local) x *= scale;
  for (auto& r : t.radius) r *= scale;
  const double s3 = scale * scale * scale;
  t.mass *= s3;
  t.volume *= s3;
  t.inertia *= s3 * scale * scale;
  t.com *= scale;
  return push_template(t);
}

int System::push_template(const BodyTemplate& t) {
  // A body whose spheres all lie on its symmetry axis (a two-ball clump) needs only that
  // axis in the integration. Whether the template's do, and its inverse moments, are
  // found here once (a body takes them only while its moments are still its template's).
  AxisymmetricTemplate ta;
  ta.axis = symmetry_axis(t.inertia);
  if (ta.axis >= 0) {
    const int a_1 = (ta.axis + 1) % 3, a_2 = (ta.axis + 2) % 3;
    for (const Vec3& x : t.local)
      if (x[a_1] != 0.0 || x[a_2] != 0.0) ta.axis = -1;
    if (ta.axis >= 0) {
      ta.ia_inv = 1.0 / t.inertia[ta.axis];
      ta.ip_inv = 1.0 / t.inertia[a_1];
    }
  }
  templates_.push_back(t);
  template_axis_.push_back(ta);
  return static_cast<int>(templates_.size()) - 1;
}

void System::append_body_spheres(int b, int template_id) {
  const BodyTemplate& t = templates_[template_id];
  body_first_.push_back(static_cast<int>(sph_r_.size()));
  body_count_.push_back(static_cast<int>(t.local.size()));
  for (std::size_t k = 0; k < t.local.size(); ++k) {
    sph_local_.push_back(t.local[k]);
    sph_r_.push_back(t.radius[k]);
    sph_body_.push_back(b);
    sph_x_.push_back(Vec3::Zero());
    sph_v_.push_back(Vec3::Zero());
    sph_x_ref_.push_back(Vec3::Constant(1e300));
  }
}

int System::add_body(int template_id, const Vec3& origin, const Quat& q, const Vec3& velocity,
                     const Vec3& omega) {
  if (template_id < 0 || template_id >= static_cast<int>(templates_.size()))
    throw std::invalid_argument("add_body: unknown template id");
  const BodyTemplate& t = templates_[template_id];
  const int b = static_cast<int>(body_m_.size());
  const Quat qb = (q * t.principal).normalized();
  body_x_.push_back(origin + q * t.com);
  body_v_.push_back(velocity);
  body_q_.push_back(qb);
  body_m_.push_back(t.mass);
  body_i_.push_back(t.inertia);
  const Mat3 R = qb.toRotationMatrix();
  body_l_.push_back(R * t.inertia.asDiagonal() * R.transpose() * omega);
  body_w_.push_back(omega);
  body_f_.push_back(Vec3::Zero());
  body_t_.push_back(Vec3::Zero());
  body_template_.push_back(template_id);
  body_fixed_.push_back(0);
  body_group_.push_back(0);
  body_id_.push_back(next_body_id_++);
  append_body_spheres(b, template_id);
  update_spheres_of_body(b);
  nl_valid_ = false;
  return b;
}

int System::add_sphere(const Vec3& x, double r, double density, const Vec3& v) {
  if (!(r > 0)) throw std::invalid_argument("add_sphere: radius must be > 0");
  if (!(density > 0)) throw std::invalid_argument("add_sphere: density must be > 0");
  const int b = static_cast<int>(body_m_.size());
  const double m = density * 4.0 / 3.0 * kPi * r * r * r;
  body_x_.push_back(x);
  body_v_.push_back(v);
  body_q_.push_back(Quat::Identity());
  body_m_.push_back(m);
  body_i_.push_back(Vec3::Constant(0.4 * m * r * r));
  body_l_.push_back(Vec3::Zero());
  body_w_.push_back(Vec3::Zero());
  body_f_.push_back(Vec3::Zero());
  body_t_.push_back(Vec3::Zero());
  body_template_.push_back(-1);
  body_fixed_.push_back(0);
  body_group_.push_back(0);
  body_id_.push_back(next_body_id_++);
  body_first_.push_back(static_cast<int>(sph_r_.size()));
  body_count_.push_back(1);
  sph_local_.push_back(Vec3::Zero());
  sph_r_.push_back(r);
  sph_body_.push_back(b);
  sph_x_.push_back(x);
  sph_v_.push_back(v);
  sph_x_ref_.push_back(Vec3::Constant(1e300));
  nl_valid_ = false;
  return b;
}

void System::set_sphere_radius(int b, double r) {
  if (body_count_[b] != 1 || body_template_[b] != -1)
    throw std::invalid_argument("set_sphere_radius: body is not a lone sphere");
  const int s = body_first_[b];
  const double scale = r / sph_r_[s];
  const double m_new = body_m_[b] * scale * scale * scale;
  body_l_[b] *= (m_new * r * r) / (body_m_[b] * sph_r_[s] * sph_r_[s]);
  body_m_[b] = m_new;
  body_i_[b] = Vec3::Constant(0.4 * m_new * r * r);
  sph_r_[s] = r;
  sph_x_ref_[s] = Vec3::Constant(1e300);  // forces a rebuild (the reach grew)
}

void System::scale_body_mass(int b, double factor) {
  if (b < 0 || b >= static_cast<int>(body_m_.size()))
    throw std::invalid_argument("scale_body_mass: unknown body " + std::to_string(b));
  if (!(factor > 0)) throw std::invalid_argument("scale_body_mass: factor must be > 0");
  body_m_[b] *= factor;
  body_i_[b] *= factor;
  body_l_[b] *= factor;  // the same spin
}

namespace {
void check_bond_parameters(const ParallelBondParameters& p) {
  if (!(p.kn >= 0) || !(p.ks >= 0))
    throw std::invalid_argument("parallel bond: stiffnesses kn, ks must be >= 0");
  if (!(p.radius > 0) && !(p.radius_multiplier > 0))
    throw std::invalid_argument("parallel bond: radius or radius multiplier must be > 0");
  if (!(p.tensile_strength > 0) || !(p.shear_strength > 0))
    throw std::invalid_argument("parallel bond: strengths must be > 0");
  if (!(p.damping >= 0)) throw std::invalid_argument("parallel bond: damping must be >= 0");
}
}  // namespace

int System::add_bond_type(const ParallelBondParameters& p) {
  check_bond_parameters(p);
  bond_types_.push_back(p);
  return static_cast<int>(bond_types_.size()) - 1;
}

void System::set_bond_type(int type, const ParallelBondParameters& p) {
  if (type < 0 || type >= static_cast<int>(bond_types_.size()))
    throw std::invalid_argument("set_bond_type: unknown bond type " + std::to_string(type));
  check_bond_parameters(p);
  bond_types_[type] = p;
  for (auto& b : bonds_)
    if (b.type == type) b.radius = bond_radius(p, sph_r_[b.i], sph_r_[b.j]);
}

int System::add_bond(int i, int j, int type) {
  const int ns = static_cast<int>(sph_r_.size());
  if (i < 0 || i >= ns || j < 0 || j >= ns || i == j)
    throw std::invalid_argument("add_bond: invalid sphere index");
  if (sph_body_[i] == sph_body_[j]) throw std::invalid_argument("add_bond: spheres of one body");
  if (type < 0 || type >= static_cast<int>(bond_types_.size()))
    throw std::invalid_argument("add_bond: unknown bond type");
  BondState b;
  b.i = std::min(i, j);
  b.j = std::max(i, j);
  b.type = type;
  b.radius = bond_radius(bond_types_[type], sph_r_[i], sph_r_[j]);
  b.length = (sph_x_[b.j] - sph_x_[b.i]).norm();
  bonds_.push_back(b);
  return static_cast<int>(bonds_.size()) - 1;
}

std::size_t System::n_intact_bonds() const {
  std::size_t n = 0;
  for (const auto& b : bonds_) n += b.broken ? 0 : 1;
  return n;
}

void System::remap_bonds(const std::vector<int>& new_sphere) {
  std::vector<BondState> kept;
  for (BondState b : bonds_) {
    int a = new_sphere[b.i], c = new_sphere[b.j];
    if (a < 0 || c < 0) continue;
    if (a > c) {  // i and j trade places: the state is stored as seen from i
      std::swap(a, c);
      b.fs = -b.fs;
      b.mb = -b.mb;
    }
    b.i = a;
    b.j = c;
    kept.push_back(b);
  }
  bonds_ = std::move(kept);
}

std::vector<int> System::broken_bonds() const {
  std::vector<int> out;
  for (std::size_t k = 0; k < bonds_.size(); ++k)
    if (bonds_[k].broken) out.push_back(static_cast<int>(k));
  std::stable_sort(out.begin(), out.end(), [&](int a, int b) {
    return bonds_[a].broke_at_step < bonds_[b].broke_at_step;
  });
  return out;
}

int System::add_wall(const Wall& w) {
  walls_.push_back(w);
  nl_valid_ = false;
  return static_cast<int>(walls_.size()) - 1;
}

void System::remove_bodies(const std::vector<char>& remove) {
  const int nb = static_cast<int>(body_m_.size());
  std::vector<int> new_sphere(sph_r_.size(), -1);
  int bk = 0, sk = 0;
  for (int b = 0; b < nb; ++b) {
    if (remove[b]) continue;
    body_x_[bk] = body_x_[b];
    body_v_[bk] = body_v_[b];
    body_l_[bk] = body_l_[b];
    body_w_[bk] = body_w_[b];
    body_f_[bk] = body_f_[b];
    body_t_[bk] = body_t_[b];
    body_q_[bk] = body_q_[b];
    body_m_[bk] = body_m_[b];
    body_i_[bk] = body_i_[b];
    body_template_[bk] = body_template_[b];
    body_fixed_[bk] = body_fixed_[b];
    body_group_[bk] = body_group_[b];
    body_id_[bk] = body_id_[b];
    const int first = body_first_[b], count = body_count_[b];
    body_first_[bk] = sk;
    body_count_[bk] = count;
    for (int s = first; s < first + count; ++s) {
      new_sphere[s] = sk;
      sph_x_[sk] = sph_x_[s];
      sph_v_[sk] = sph_v_[s];
      sph_local_[sk] = sph_local_[s];
      sph_x_ref_[sk] = sph_x_ref_[s];
      sph_r_[sk] = sph_r_[s];
      sph_body_[sk] = bk;
      ++sk;
    }
    ++bk;
  }
  auto shrink = [](auto& v, int n) { v.resize(n); };
  shrink(body_x_, bk); shrink(body_v_, bk); shrink(body_l_, bk); shrink(body_w_, bk);
  shrink(body_f_, bk); shrink(body_t_, bk); shrink(body_q_, bk); shrink(body_m_, bk);
  shrink(body_i_, bk); shrink(body_template_, bk); shrink(body_fixed_, bk); shrink(body_group_, bk); shrink(body_id_, bk);
  shrink(body_first_, bk); shrink(body_count_, bk);
  shrink(sph_x_, sk); shrink(sph_v_, sk); shrink(sph_local_, sk); shrink(sph_x_ref_, sk);
  shrink(sph_r_, sk); shrink(sph_body_, sk);
  remap_neighbor_list(new_sphere, nl_);
  remap_bonds(new_sphere);
  nl_valid_ = false;
}

void System::reorder_bodies(const std::vector<int>& order) {
  const int nb = static_cast<int>(body_m_.size());
  if (static_cast<int>(order.size()) != nb)
    throw std::invalid_argument("reorder_bodies: order must list every body once");
  std::vector<char> seen(nb, 0);
  for (int b : order) {
    if (b < 0 || b >= nb || seen[b]) throw std::invalid_argument("reorder_bodies: not a permutation");
    seen[b] = 1;
  }
  auto permute = [&](auto& v) {
    auto old = v;
    for (int k = 0; k < nb; ++k) v[k] = old[order[k]];
  };
  std::vector<int> new_sphere(sph_r_.size(), -1);
  std::vector<int> sphere_order;
  sphere_order.reserve(sph_r_.size());
  for (int k = 0; k < nb; ++k) {
    const int b = order[k];
    for (int s = body_first_[b]; s < body_first_[b] + body_count_[b]; ++s) {
      new_sphere[s] = static_cast<int>(sphere_order.size());
      sphere_order.push_back(s);
    }
  }
  const int ns = static_cast<int>(sph_r_.size());
  auto permute_spheres = [&](auto& v) {
    auto old = v;
    for (int k = 0; k < ns; ++k) v[k] = old[sphere_order[k]];
  };
  permute(body_x_); permute(body_v_); permute(body_l_); permute(body_w_); permute(body_f_);
  permute(body_t_); permute(body_q_); permute(body_m_); permute(body_i_);
  permute(body_template_); permute(body_fixed_); permute(body_group_); permute(body_id_); permute(body_count_);
  permute_spheres(sph_x_); permute_spheres(sph_v_); permute_spheres(sph_local_);
  permute_spheres(sph_x_ref_); permute_spheres(sph_r_);
  for (int k = 0, s = 0; k < nb; ++k) {
    body_first_[k] = s;
    for (int c = 0; c < body_count_[k]; ++c) sph_body_[s++] = k;
  }
  remap_neighbor_list(new_sphere, nl_);
  remap_bonds(new_sphere);
  nl_valid_ = false;
}

void System::sort_bodies_spatially() {
  const int nb = static_cast<int>(body_m_.size());
  if (nb == 0) return;
  double rmax = 0.0;
  for (double r : sph_r_) rmax = std::max(rmax, r);
  const double h = 4.0 * rmax;
  Vec3 lo = Vec3::Constant(1e300);
  for (const Vec3& x : body_x_) lo = lo.cwiseMin(x);
  std::vector<std::array<long, 3>> key(nb);
  for (int b = 0; b < nb; ++b) {
    const Vec3 c = (body_x_[b] - lo) / h;
    key[b] = {static_cast<long>(c.z()), static_cast<long>(c.y()), static_cast<long>(c.x())};
  }
  std::vector<int> order(nb);
  for (int b = 0; b < nb; ++b) order[b] = b;
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return key[a] < key[b]; });
  reorder_bodies(order);
}

void System::set_applied_force(int body_id, const Vec3& F) {
  if (!F.allFinite()) throw std::invalid_argument("applied force: not finite");
  for (auto& [id, f] : applied_)
    if (id == body_id) {
      f = F;
      return;
    }
  applied_.push_back({body_id, F});
}

int System::index_of_body(int id) const {
  for (std::size_t b = 0; b < body_id_.size(); ++b)
    if (body_id_[b] == id) return static_cast<int>(b);
  return -1;
}

void System::set_body_velocity(int b, const Vec3& v, const Vec3& w) {
  body_v_[b] = v;
  const Mat3 R = body_q_[b].toRotationMatrix();
  body_l_[b] = R * body_i_[b].asDiagonal() * R.transpose() * w;
  body_w_[b] = w;
  update_spheres_of_body(b);
}

void System::set_body_pose(int b, const Vec3& x, const Quat& q) {
  body_x_[b] = x;
  body_q_[b] = q.normalized();
  const Mat3 R = body_q_[b].toRotationMatrix();
  body_w_[b] = R * body_i_[b].cwiseInverse().asDiagonal() * R.transpose() * body_l_[b];
  update_spheres_of_body(b);
}

void System::update_spheres_of_body(int b) {
  const Mat3 R = body_q_[b].toRotationMatrix();
  const int first = body_first_[b], end = first + body_count_[b];
  for (int s = first; s < end; ++s) {
    const Vec3 arm = R * sph_local_[s];
    sph_x_[s] = body_x_[b] + arm;
    sph_v_[s] = body_v_[b] + body_w_[b].cross(arm);
  }
}

int System::first_non_finite_body() const {
  for (std::size_t b = 0; b < body_x_.size(); ++b)
    if (!body_x_[b].allFinite()) return static_cast<int>(b);
  return -1;
}

double System::critical_time_step() const {
  // Group 0 (the particles): the largest stiffness of any law set up (conservative: a
  // preparation may switch laws later). Other groups: the laws they meet, their pair
  // laws with every group present and their wall law.
  double k0 = 0.0, kr0 = 0.0;
  for (const auto& m : models_) {
    k0 = std::max(k0, m->max_stiffness());
    kr0 = std::max(kr0, m->max_rolling_stiffness_per_r2());
  }
  int ngroups = 1;
  for (int g : body_group_) ngroups = std::max(ngroups, g + 1);
  std::vector<char> present(ngroups, 0);
  for (int g : body_group_) present[g] = 1;
  std::vector<double> kg(ngroups, k0), krg(ngroups, kr0);
  for (int g = 1; g < ngroups; ++g) {
    if (!present[g]) continue;
    kg[g] = krg[g] = 0.0;
    auto meet = [&](int m) {
      kg[g] = std::max(kg[g], models_[m]->max_stiffness());
      krg[g] = std::max(krg[g], models_[m]->max_rolling_stiffness_per_r2());
    };
    for (int h = 0; h < ngroups; ++h)
      if (present[h]) meet(group_pair_model(g, h));
    if (g < static_cast<int>(group_wall_models_.size()) && group_wall_models_[g] >= 0) meet(group_wall_models_[g]);
    else
      for (const auto& w : walls_) meet(w.model);
  }
  const double kext = external_ ? external_->max_stiffness() : 0.0;
  double krot_bond = 0.0, kbond = 0.0;  // the bonds' stiffness, added to every body
  for (const auto& b : bonds_) {
    const BondGeometry g = bond_geometry(b.radius);
    const ParallelBondParameters& p = bond_types_[b.type];
    kbond = std::max({kbond, p.kn * g.area, p.ks * g.area});
    krot_bond = std::max({krot_bond, p.kn * g.inertia, p.ks * g.polar});
  }
  double dt = 1e300;
  for (std::size_t b = 0; b < body_m_.size(); ++b) {
    const double k = std::max({kg[body_group_[b]], kext, kbond}), kr_per_r2 = krg[body_group_[b]];
    if (k <= 0) continue;
    dt = std::min(dt, std::sqrt(body_m_[b] / k));
    const int first = body_first_[b], end = first + body_count_[b];
    for (int a = 0; a < 3; ++a) {
      double lever = 0.0, rmax = 0.0;
      for (int s = first; s < end; ++s) {
        Vec3 p = sph_local_[s];
        p[a] = 0.0;
        lever = std::max(lever, p.norm() + sph_r_[s]);
        rmax = std::max(rmax, sph_r_[s]);
      }
      const double krot = k * lever * lever + kr_per_r2 * rmax * rmax + krot_bond;
      dt = std::min(dt, std::sqrt(body_i_[b][a] / krot));
    }
  }
  return dt;
}

void System::check_time_step() const {
  const double dtc = critical_time_step();
  if (settings_.dt <= dtc) return;
  std::ostringstream msg;
  msg << "time step dt = " << settings_.dt << " s is above the critical time step "
      << dtc << " s (min over bodies of sqrt(m/k), sqrt(I/(k l^2))); allowed: dt <= "
      << dtc << " s";
  if (!settings_.allow_dt_above_critical) throw std::invalid_argument(msg.str());
  std::fprintf(stderr, "warning: %s; continuing because the override is set\n",
               msg.str().c_str());
}

int System::threads_in_use() const {
  // Below ~1000 spheres per thread a step is too short to share: thread start-up and
  // barriers would dominate (and a busy machine makes them far worse).
  const int by_size = static_cast<int>(sph_r_.size() / 1000);
  return std::clamp(by_size, 1, std::max(1, settings_.threads));
}

bool System::needs_rebuild() const {
  if (!nl_valid_) return true;
  double wall_disp = 0.0;
  for (const auto& w : walls_) wall_disp = std::max(wall_disp, w.displacement_since_build.norm());
  const int n = static_cast<int>(sph_x_.size());
  const double ratio = settings_.skin_radius_ratio;
  int out = 0;  // some sphere moved its share (equal shares: the classic skin / 2 test)
  omp_team(threads_in_use(), [&] {
#pragma omp for reduction(| : out) schedule(static)
    for (int s = 0; s < n; ++s) {
      const double h = skin_share(settings_.skin, ratio, sph_r_[s]);
      const double d = (sph_x_[s] - sph_x_ref_[s]).norm();
      out |= (d > h || d + wall_disp > 2.0 * h) ? 1 : 0;
    }
  });
  return out != 0;
}

void System::rebuild_neighbors() {
  NeighborBuildInput in{&sph_x_, &sph_r_, &sph_body_, &walls_, settings_.skin,
                        threads_in_use(), settings_.skin_radius_ratio};
  build_neighbor_list(in, nl_);
  ++nl_builds_;
  sph_x_ref_ = sph_x_;
  for (auto& w : walls_) w.displacement_since_build.setZero();
  nl_valid_ = true;
}

void System::step() {
  if (models_.empty()) throw std::logic_error("System::step: no contact model set");
  if (settings_.sort_interval > 0 && step_ - last_sort_step_ >= settings_.sort_interval) {
    sort_bodies_spatially();  // invalidates the list: rebuilt just below
    last_sort_step_ = step_;
  }
  if (needs_rebuild()) rebuild_neighbors();
  if (external_) {
    external_->before_forces(*this);
    compute_forces();  // external_->add() between the two teams
    integrate();
  } else {
    // One team for the forces and the integration: a fork and a join fewer per step.
    // The same work in the same order as compute_forces(); integrate().
    const ForcePass fp = begin_forces();
    const IntegratePass ip = begin_integrate();
    omp_team(fp.threads, [&] {
      forces_in_team(fp);
#pragma omp barrier
      integrate_in_team(ip);
    });
    end_forces();  // the wall reactions (integrate_in_team does not read them)
    buffers_zeroed_ = true;
  }
  update_walls();
  time_ += settings_.dt;
  ++step_;
}

void System::run(long nsteps) {
  for (long k = 0; k < nsteps; ++k) step();
}

template <class Law>
void System::pair_forces(const Law& law, bool rolling, Vec3* f, Vec3* t) {
  // Called inside the parallel region: each thread takes a static share of the pairs.
  const int np = static_cast<int>(nl_.pi.size());
  const double dt = settings_.dt;
  auto rolling_inertia_inv = [this](int b, double r) {
    if (body_fixed_[b]) return 0.0;
    return 1.0 / (body_i_[b].minCoeff() + body_m_[b] * r * r);
  };
  // The arrays as local pointers: a store through the byte flags (ptouch) may alias
  // anything, and would make the compiler reload every vector's data pointer after it.
  const int* const pi = nl_.pi.data();
  const int* const pj = nl_.pj.data();
  const int* const sbody = sph_body_.data();
  const unsigned char* const still = body_still_.data();
  const Vec3* const sx = sph_x_.data();
  const Vec3* const sv = sph_v_.data();
  const double* const sr = sph_r_.data();
  const Vec3* const bw = body_w_.data();
  const double* const bminv = body_minv_.data();
  unsigned char* const ptouch = nl_.ptouch.data();
  ContactHistory* const ph = nl_.ph.data();
  Vec3* const pf = nl_.pf.data();
  double* const pfn = nl_.pfn.data();
  // The reduced mass and its root depend only on the sum of the inverse masses, the
  // same for most pairs (equal clumps): each thread remembers the last one.
  double msum_seen = -1.0, m_eff_seen = 0.0, sqrt_m_seen = 0.0;
  // Two passes over the thread's share: the first finds the touching pairs without a
  // branch on the (unpredictable) touch test, the second computes their forces in the
  // same pair order. On the benchmark's dense bed a third of the candidate pairs touch,
  // in no order a branch predictor can follow.
  std::vector<int>& touching = thread_touching_[omp_get_thread_num()];
  touching.resize(static_cast<std::size_t>(np));
  int* const tp = touching.data();
  int nt = 0;
#pragma omp for schedule(static) nowait
  for (int p = 0; p < np; ++p) {
    const int i = pi[p], j = pj[p];
    if (still[sbody[i]] & still[sbody[j]]) {
      // Two fixed bodies at rest (a held grid): no relative motion, so the history stays
      // as it is, and the force would move nothing. It is not computed, and reported
      // as zero: such pairs are not part of the free assembly (the unbalanced-force
      // ratio and the contact network leave them out).
      pf[p].setZero();
      pfn[p] = 0.0;
      continue;
    }
    const Vec3 d = sx[j] - sx[i];
    const double rsum = sr[i] + sr[j];
    const int touch = !(d.squaredNorm() >= rsum * rsum);  // as before for NaN: touching
    if ((!touch) & ptouch[p]) {  // the contact just opened: forget its history
      ptouch[p] = 0;
      ph[p] = ContactHistory{};
      pfn[p] = 0.0;
    }
    tp[nt] = p;
    nt += touch;
  }
  // The normals of the touching pairs first: a short loop whose square roots and
  // divisions overlap from pair to pair, instead of each waiting in the long one below.
  std::vector<PairGeometry>& geom = thread_geometry_[omp_get_thread_num()];
  geom.resize(static_cast<std::size_t>(nt));
  PairGeometry* const pg = geom.data();
  for (int q = 0; q < nt; ++q) {
    const int p = tp[q];
    const int i = pi[p], j = pj[p];
    const Vec3 d = sx[j] - sx[i];
    const double dist = std::sqrt(d.squaredNorm());
    pg[q].n = d * (1.0 / dist);
    pg[q].overlap = (sr[i] + sr[j]) - dist;
  }
  for (int q = 0; q < nt; ++q) {
    const int p = tp[q];
    const int i = pi[p], j = pj[p];
    const int bi = sbody[i], bj = sbody[j];
    const double ri = sr[i], rj = sr[j];
    const double rsum = ri + rj;
    ptouch[p] = 1;
    ContactKinematics k;
    k.n = pg[q].n;
    k.overlap = pg[q].overlap;
    const double ai = ri - 0.5 * k.overlap, aj = rj - 0.5 * k.overlap;
    const Vec3& wi = bw[bi];
    const Vec3& wj = bw[bj];
    k.v_rel = (sv[i] - sv[j]) + (ai * wi + aj * wj).cross(k.n);
    k.w_rel = wi - wj;
    const double msum = bminv[bi] + bminv[bj];
    if (msum != msum_seen) {
      msum_seen = msum;
      m_eff_seen = 1.0 / std::max(msum, 1e-300);
      sqrt_m_seen = std::sqrt(m_eff_seen);
    }
    k.m_eff = m_eff_seen;
    k.sqrt_m_eff = sqrt_m_seen;
    if (rolling) {
      k.i_eff = 1.0 / std::max(rolling_inertia_inv(bi, ri) + rolling_inertia_inv(bj, rj), 1e-300);
      k.r_eff = ri * rj / rsum;
    } else {
      k.i_eff = k.r_eff = 0.0;
    }
    k.dt = dt;
    ContactResult res;
    law(pair_model(bi, bj), k, ph[p], res);
    pf[p] = res.force;
    pfn[p] = res.normal_force;
    // Torques about the sphere centres: arm a_i n on i, -a_j n on j, both n x F.
    const Vec3 nxf = k.n.cross(res.force);
    f[i] += res.force;
    f[j] -= res.force;
    if (rolling) {
      t[i] += ai * nxf + res.moment;
      t[j] += aj * nxf - res.moment;
    } else {
      t[i] += ai * nxf;
      t[j] += aj * nxf;
    }
  }
}

System::ForcePass System::begin_forces() {
  // Per-body inverse mass (0 for fixed bodies) once per step, not per contact; the
  // rolling quantities only when a pair law has rolling resistance.
  const int nbodies = static_cast<int>(body_m_.size());
  body_minv_.resize(nbodies);
  body_still_.resize(nbodies);
  ForcePass fp;
  fp.rolling = models_[particle_model_]->max_rolling_stiffness_per_r2() > 0;
  for (int m : pair_models_)
    if (m >= 0) fp.rolling = fp.rolling || models_[m]->max_rolling_stiffness_per_r2() > 0;
  fp.threads = threads_in_use();
  thread_force_.resize(fp.threads);
  thread_torque_.resize(fp.threads);
  thread_touching_.resize(fp.threads);
  thread_geometry_.resize(fp.threads);
  fp.zeroed = buffers_zeroed_;
  buffers_zeroed_ = false;
  return fp;
}

void System::forces_in_team(const ForcePass& fp) {
  const int nw = static_cast<int>(nl_.ws.size());
  const int nbodies = static_cast<int>(body_m_.size());
  const std::size_t ns = sph_x_.size();
  const double dt = settings_.dt;
  // The built-in linear law is called inline (linear_, set in add_contact_model); any
  // other law through its virtual call.
  const std::vector<const LinearContact*>& linear = linear_;
  {
    // Each thread scatters into its own buffers over a fixed (static) share of the
    // contacts; integrate() adds the buffers in thread order.
    const int tid = omp_get_thread_num();
    if (tid == 0) force_threads_ = omp_get_num_threads();  // may be fewer than asked
#pragma omp for schedule(static)
    for (int b = 0; b < nbodies; ++b) {
      body_minv_[b] = body_fixed_[b] ? 0.0 : 1.0 / body_m_[b];
      body_still_[b] = body_fixed_[b] && body_v_[b].isZero(0.0) && body_w_[b].isZero(0.0);
    }
    // (the loop's barrier: every inverse mass is set before the pairs use them)
    std::vector<Vec3>& f = thread_force_[tid];
    std::vector<Vec3>& t = thread_torque_[tid];
    if (!fp.zeroed || f.size() != ns || t.size() != ns) {  // else integrate() left them zero
      f.assign(ns, Vec3::Zero());
      t.assign(ns, Vec3::Zero());
    }
    pair_forces([this, &linear](int m, const ContactKinematics& k, ContactHistory& h, ContactResult& r) {
      if (linear[m]) linear[m]->compute_one(k, h, r);
      else models_[m]->compute(k, h, r);
    }, fp.rolling, f.data(), t.data());
    // The wall contacts and the bonds only add into the thread's own buffers: no barrier
    // after them (the team's end, or the fused step's barrier, is the one needed).
#pragma omp for schedule(static) nowait
    for (int c = 0; c < nw; ++c) {
      const int s = nl_.ws[c];
      const Wall& w = walls_[nl_.ww[c]];
      ContactKinematics k;
      if (!w.touch(sph_x_[s], sph_r_[s], k.n, k.overlap, nl_.wtouch[c])) {
        if (nl_.wtouch[c]) {
          nl_.wtouch[c] = 0;
          nl_.wh[c] = ContactHistory{};
          nl_.wfn[c] = 0.0;
        }
        continue;
      }
      const int b = sph_body_[s];
      const double a = sph_r_[s] - 0.5 * k.overlap;
      k.v_rel = sph_v_[s] + a * body_w_[b].cross(k.n) - w.velocity;
      k.w_rel = body_w_[b];
      k.m_eff = body_m_[b];
      k.i_eff = body_i_[b].minCoeff() + body_m_[b] * sph_r_[s] * sph_r_[s];
      k.r_eff = sph_r_[s];
      k.dt = dt;
      ContactResult res;
      models_[wall_model(w, b)]->compute(k, nl_.wh[c], res);
      nl_.wf[c] = res.force;
      nl_.wtouch[c] = 1;
      nl_.wfn[c] = res.normal_force;
      f[s] += res.force;
      t[s] += a * k.n.cross(res.force) + res.moment;
    }
    // Parallel bonds, acting at the contact point alongside the contact law.
    const int nbond = static_cast<int>(bonds_.size());
#pragma omp for schedule(static) nowait
    for (int q = 0; q < nbond; ++q) {
      BondState& b = bonds_[q];
      if (b.broken) continue;
      const int i = b.i, j = b.j;
      if (body_still_[sph_body_[i]] & body_still_[sph_body_[j]]) continue;  // as for pairs
      const Vec3 d = sph_x_[j] - sph_x_[i];
      const double dist = d.norm();
      const Vec3 n = d * (1.0 / dist);
      const double ov = sph_r_[i] + sph_r_[j] - dist;
      const double ai = sph_r_[i] - 0.5 * ov, aj = sph_r_[j] - 0.5 * ov;
      const Vec3& wi = body_w_[sph_body_[i]];
      const Vec3& wj = body_w_[sph_body_[j]];
      const Vec3 dv = (sph_v_[j] - aj * wj.cross(n)) - (sph_v_[i] + ai * wi.cross(n));
      const ParallelBondParameters& bp = bond_types_[b.type];
      if (update_bond(bp, b, n, dist, dv, wj - wi, dt, bond_rupture_)) {
        b.broke_at_step = step_;
        continue;
      }
      Vec3 F = b.fn * n + b.fs;  // on i
      Vec3 M = b.mt * n + b.mb;
      if (bp.damping > 0) {
        Vec3 Fv, Mv;
        bond_damping(bp, b, n, dv, wj - wi, Fv, Mv);
        F += Fv;
        M += Mv;
      }
      const Vec3 nxf = n.cross(F);
      f[i] += F;
      t[i] += ai * nxf + M;
      f[j] -= F;
      t[j] += aj * nxf - M;
    }
  }
}

void System::end_forces() {
  const int nw = static_cast<int>(nl_.ws.size());
  if (external_) external_->add(*this, thread_force_[0], thread_torque_[0]);
  // Reaction on the walls (few contacts; serial keeps the sum order fixed).
  for (auto& w : walls_) {
    w.force.setZero();
    w.contacts = 0;
  }
  for (int c = 0; c < nw; ++c) {
    if (!nl_.wtouch[c]) continue;
    Wall& w = walls_[nl_.ww[c]];
    w.force -= nl_.wf[c];
    ++w.contacts;
  }
}

void System::compute_forces() {
  const ForcePass fp = begin_forces();
  omp_team(fp.threads, [&] { forces_in_team(fp); });
  end_forces();
}

void System::integrate() {
  const IntegratePass ip = begin_integrate();
  omp_team(threads_in_use(), [&] { integrate_in_team(ip); });
  buffers_zeroed_ = true;
}

System::IntegratePass System::begin_integrate() {
  return IntegratePass{gravity_.at(time_)};
}

void System::integrate_in_team(const IntegratePass& ip) {
  const int nb = static_cast<int>(body_m_.size());
  const double dt = settings_.dt;
  const double alpha = settings_.local_damping;
  const Vec3 g = ip.g;
  const int nth = force_threads_;  // set by the force pass (a barrier before this)
  // The buffers are read and zeroed for the next step here, each sphere's entries by the
  // thread that owns its body: zeroed by their owner at the step's start, a thread's
  // whole buffer was cache lines the other core then had to fetch back for its half of
  // the bodies (two threads on the benchmark's dense bed: their work 40 % above one
  // thread's). The sums are the same, in the same order.
  Vec3* f0 = thread_force_[0].data();
  Vec3* t0 = thread_torque_[0].data();
  Vec3* f1 = nth > 1 ? thread_force_[1].data() : nullptr;
  Vec3* t1 = nth > 1 ? thread_torque_[1].data() : nullptr;
  Vec3* sx = sph_x_.data();
  Vec3* sv = sph_v_.data();
  const Vec3* sl = sph_local_.data();
  const AxisymmetricTemplate* tax = template_axis_.data();
  {
#pragma omp for schedule(static)
    for (int b = 0; b < nb; ++b) {
      const int first = body_first_[b], end = first + body_count_[b];
      const Vec3 xb = body_x_[b];
      Vec3 F = body_m_[b] * g;
      if (!group_gravity_.empty() && body_group_[b] < static_cast<int>(group_gravity_.size()))
        F *= group_gravity_[body_group_[b]];
      Vec3 T = Vec3::Zero();
      for (int s = first; s < end; ++s) {
        // Buffers are added in thread order (bitwise reproducible for a thread count).
        Vec3 fs = f0[s], ts = t0[s];
        f0[s].setZero();
        t0[s].setZero();
        if (nth > 1) {
          fs += f1[s];
          ts += t1[s];
          f1[s].setZero();
          t1[s].setZero();
          for (int th = 2; th < nth; ++th) {
            fs += thread_force_[th][s];
            ts += thread_torque_[th][s];
            thread_force_[th][s].setZero();
            thread_torque_[th][s].setZero();
          }
        }
        F += fs;
        T += (sx[s] - xb).cross(fs) + ts;
      }
      if (!applied_.empty())  // few entries (a loading frame): looked up by id
        for (const auto& [id, Fa] : applied_)
          if (id == body_id_[b]) F += Fa;
      body_f_[b] = F;
      body_t_[b] = T;
      if (body_fixed_[b]) {
        // at rest, a one-sphere body centred on its sphere is already where the update
        // would put it (x + R 0, v + w x 0: bitwise)
        if (body_still_[b] && end == first + 1 && sl[first].isZero(0.0)) continue;
        body_x_[b] += dt * body_v_[b];
        const Vec3 w = body_w_[b];
        const double ang = w.norm() * dt;
        if (ang > 0) body_q_[b] = (Quat(Eigen::AngleAxisd(ang, w.normalized())) * body_q_[b]).normalized();
        update_spheres_of_body(b);
        continue;
      }
      Vec3 v = body_v_[b];
      Vec3 L = body_l_[b];
      const int grp = body_group_[b];
      const bool own = grp < static_cast<int>(group_damping_.size()) && group_damping_[grp].set;
      const double a_b = own ? group_damping_[grp].local : alpha;
      if (a_b > 0) {
        const Vec3 w_old = body_w_[b];
        for (int a = 0; a < 3; ++a) {
          F[a] -= a_b * std::abs(F[a]) * sgn(v[a]);
          T[a] -= a_b * std::abs(T[a]) * sgn(w_old[a]);
        }
      }
      if (own && group_damping_[grp].rate > 0) {  // mass-proportional: -c m v, -c L
        F -= group_damping_[grp].rate * body_m_[b] * v;
        T -= group_damping_[grp].rate * L;
      }
      v += (dt * body_minv_[b]) * F;
      const Vec3 x = xb + dt * v;
      L += dt * T;
      // A two-ball clump: the same arithmetic as the general path below, without the
      // matrix.
      const int tpl = body_template_[b];
      if (tpl >= 0 && tax[tpl].axis >= 0 && body_i_[b] == templates_[tpl].inertia) {
        const int ax = tax[tpl].axis;
        Vec3 e;
        const Vec3 w = advance_axisymmetric(body_q_[b], L, tax[tpl].ia_inv, tax[tpl].ip_inv, ax, dt, e);
        body_v_[b] = v;
        body_x_[b] = x;
        body_l_[b] = L;
        body_w_[b] = w;
        for (int s = first; s < end; ++s) {
          const Vec3 arm = sl[s][ax] * e;
          sx[s] = x + arm;
          sv[s] = v + w.cross(arm);
        }
        continue;
      }
      if (end == first + 1 && sl[first].isZero(0.0) && isotropic(body_i_[b])) {
        // One sphere at the centre of a body of isotropic inertia (a bonded grid's ball):
        // advance_rotation's isotropic w = L / I, without the rotation matrix its sphere
        // does not need; the quaternion kept unit by a Newton step for 1/sqrt instead of
        // a division by its norm (it moves nothing: the sphere sits on the axis of any
        // turn).
        const Vec3 w = L / body_i_[b].x();
        Quat& q = body_q_[b];
        q = rotation_quaternion(dt * w) * q;
        q.coeffs() *= 1.5 - 0.5 * q.squaredNorm();
        body_v_[b] = v;
        body_x_[b] = x;
        body_l_[b] = L;
        body_w_[b] = w;
        sx[first] = x;
        sv[first] = v;
        continue;
      }
      Mat3 R;
      const Vec3 w = advance_rotation(body_q_[b], L, body_i_[b], dt, R);
      body_v_[b] = v;
      body_x_[b] = x;
      body_l_[b] = L;
      body_w_[b] = w;
      for (int s = first; s < end; ++s) {
        const Vec3 arm = R * sl[s];
        sx[s] = x + arm;
        sv[s] = v + w.cross(arm);
      }
    }
  }
}

void System::update_walls() {
  const double dt = settings_.dt;
  for (auto& w : walls_) {
    if (w.servo.enabled) {
      const Vec3 n = w.normal();
      const double gain = w.servo.relaxation /
                          (models_[w.model]->max_stiffness() * std::max(1, w.contacts) * dt);
      double vn = gain * (w.servo.target_force - w.normal_load());
      vn = std::clamp(vn, -w.servo.max_speed, w.servo.max_speed);
      w.velocity = (w.velocity - w.velocity.dot(n) * n) + vn * n;
    }
    const Vec3 d = dt * w.velocity;
    w.center += d;
    w.displacement_since_build += d;
  }
}

double System::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t b = 0; b < body_m_.size(); ++b)
    e += 0.5 * body_m_[b] * body_v_[b].squaredNorm() + 0.5 * body_w_[b].dot(body_l_[b]);
  return e;
}

double System::gravitational_potential() const {
  const double g = gravity_.magnitude(time_);
  double e = 0.0;
  for (std::size_t b = 0; b < body_m_.size(); ++b) {
    const int grp = body_group_[b];
    const double f = grp < static_cast<int>(group_gravity_.size()) ? group_gravity_[grp] : 1.0;
    e -= f * body_m_[b] * g * body_x_[b].dot(gravity_.direction);
  }
  return e;
}

double System::elastic_energy() const {
  double e = 0.0;
  for (std::size_t p = 0; p < nl_.pi.size(); ++p) {
    const double ov = sph_r_[nl_.pi[p]] + sph_r_[nl_.pj[p]] -
                      (sph_x_[nl_.pj[p]] - sph_x_[nl_.pi[p]]).norm();
    if (ov > 0)
      e += models_[pair_model(sph_body_[nl_.pi[p]], sph_body_[nl_.pj[p]])]->elastic_energy(ov, nl_.ph[p]);
  }
  for (std::size_t c = 0; c < nl_.ws.size(); ++c) {
    Vec3 n;
    double ov;
    const Wall& w = walls_[nl_.ww[c]];
    if (nl_.wtouch[c] && w.touch(sph_x_[nl_.ws[c]], sph_r_[nl_.ws[c]], n, ov))
      e += models_[wall_model(w, sph_body_[nl_.ws[c]])]->elastic_energy(ov, nl_.wh[c]);
  }
  return e;
}

std::size_t System::n_contacts() const {
  return static_cast<std::size_t>(std::count(nl_.ptouch.begin(), nl_.ptouch.end(), 1));
}

std::size_t System::n_wall_contacts() const {
  return static_cast<std::size_t>(std::count(nl_.wtouch.begin(), nl_.wtouch.end(), 1));
}

std::vector<System::WallContactRecord> System::wall_contacts() const {
  std::vector<WallContactRecord> out;
  for (std::size_t c = 0; c < nl_.ws.size(); ++c)
    if (nl_.wtouch[c]) out.push_back({nl_.ws[c], nl_.ww[c], nl_.wf[c]});
  return out;
}

double System::mean_unbalanced_force_ratio(int group) const {
  auto in = [&](int b) { return group < 0 || body_group_[b] == group; };
  double fsum = 0.0;
  std::size_t nfree = 0;
  for (std::size_t b = 0; b < body_m_.size(); ++b) {
    if (body_fixed_[b] || !in(static_cast<int>(b))) continue;
    fsum += body_f_[b].norm();
    ++nfree;
  }
  double csum = 0.0;
  std::size_t nc = 0;
  for (std::size_t p = 0; p < nl_.pfn.size(); ++p)
    if (nl_.pfn[p] > 0 && (in(sph_body_[nl_.pi[p]]) || in(sph_body_[nl_.pj[p]]))) {
      csum += nl_.pfn[p];
      ++nc;
    }
  for (std::size_t c = 0; c < nl_.wfn.size(); ++c)
    if (nl_.wfn[c] > 0 && in(sph_body_[nl_.ws[c]])) {
      csum += nl_.wfn[c];
      ++nc;
    }
  if (nfree == 0) return 0.0;
  if (nc == 0 || csum == 0.0) return std::numeric_limits<double>::infinity();
  return (fsum / nfree) / (csum / nc);
}

double System::max_overlap_ratio() const {
  double worst = 0.0;
  for (std::size_t p = 0; p < nl_.pi.size(); ++p) {
    if (!nl_.ptouch[p]) continue;
    const int i = nl_.pi[p], j = nl_.pj[p];
    const double overlap = sph_r_[i] + sph_r_[j] - (sph_x_[j] - sph_x_[i]).norm();
    worst = std::max(worst, overlap / std::min(sph_r_[i], sph_r_[j]));
  }
  return worst;
}

std::vector<System::ContactRecord> System::contacts() const {
  std::vector<ContactRecord> out;
  for (std::size_t p = 0; p < nl_.pi.size(); ++p) {
    if (!nl_.ptouch[p]) continue;
    const int i = nl_.pi[p], j = nl_.pj[p];
    const Vec3 d = sph_x_[j] - sph_x_[i];
    const double dist = d.norm();
    const double ov = sph_r_[i] + sph_r_[j] - dist;
    out.push_back({i, j, nl_.pf[p], sph_x_[i] + (sph_r_[i] - 0.5 * ov) * d / dist});
  }
  return out;
}

}  // namespace bg::dem
