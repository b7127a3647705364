#include "explicit_dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/omp_team.hpp"

namespace bg::fem {

ExplicitBeamDynamics::ExplicitBeamDynamics(BeamModel& model, double damping_rate, bool rigid_connectors)
    : model_(model), damping_(damping_rate), rigid_(rigid_connectors) {
  if (!(damping_rate >= 0)) throw std::invalid_argument("beam dynamics: damping rate must be >= 0");
  model_.lumped_masses(m_, j_);
  const std::size_t n = model_.n_nodes();
  for (std::size_t k = 0; k < n; ++k)
    if (!(m_[k] > 0) || !(j_[k] > 0))
      throw std::invalid_argument("beam dynamics: a node without mass (not in any element)");
  v_.assign(n, Vec3::Zero());
  w_.assign(n, Vec3::Zero());
  f_ext_.assign(n, Vec3::Zero());
  m_ext_.assign(n, Vec3::Zero());
  partner_.assign(n, -1);
  if (rigid_)
    for (const auto& c : model_.connectors()) {
      if (partner_[c.a] >= 0 || partner_[c.b] >= 0)
        throw std::invalid_argument("beam dynamics: rigid connectors need each node in at most one connector");
      if ((model_.position(c.a) - model_.position(c.b)).norm() > 1e-12)
        throw std::invalid_argument("beam dynamics: a rigid connector's nodes are not at the same place");
      partner_[c.a] = c.b;
      partner_[c.b] = c.a;
    }
}

void ExplicitBeamDynamics::set_local_damping(double alpha) {
  if (!(alpha >= 0 && alpha < 1)) throw std::invalid_argument("beam dynamics: local damping must be in [0, 1)");
  alpha_ = alpha;
}

namespace {
// F - alpha |F| sign(v), per component
Vec3 damped(const Vec3& F, const Vec3& v, double alpha) {
  if (alpha == 0.0) return F;
  Vec3 out = F;
  for (int c = 0; c < 3; ++c)
    if (v[c] != 0.0) out[c] -= alpha * std::abs(F[c]) * (v[c] > 0 ? 1.0 : -1.0);
  return out;
}
}  // namespace

void ExplicitBeamDynamics::set_stiffness_damping(double beta) {
  if (!(beta >= 0 && std::isfinite(beta)))
    throw std::invalid_argument("beam dynamics: stiffness damping must be >= 0 s");
  beta_ = beta;
}

double ExplicitBeamDynamics::stable_time_step() const {
  const double dt0 = model_.element_stable_time_step(!rigid_);
  if (beta_ == 0.0 || dt0 >= 1e299) return dt0;
  const double zeta = beta_ / dt0;  // beta omega_max / 2 with omega_max = 2 / dt0
  return dt0 * (std::sqrt(1.0 + zeta * zeta) - zeta);
}

double ExplicitBeamDynamics::effective_mass(int node) const {
  return m_.at(node) + (partner_[node] >= 0 ? m_[partner_[node]] : 0.0);
}
double ExplicitBeamDynamics::effective_rotary_inertia(int node) const {
  return j_.at(node) + (partner_[node] >= 0 ? j_[partner_[node]] : 0.0);
}

void ExplicitBeamDynamics::prescribe_velocity(int node, int component, double value) {
  if (node < 0 || node >= static_cast<int>(v_.size()) || component < 0 || component > 5)
    throw std::invalid_argument("beam dynamics: prescribed velocity with an invalid node or component");
  for (auto& p : prescribed_)
    if (p.node == node && p.component == component) {
      p.value = value;
      return;
    }
  prescribed_.push_back({node, component, value});
}

void ExplicitBeamDynamics::set_external(const std::vector<Vec3>& force, const std::vector<Vec3>& moment) {
  if (force.size() != v_.size() || moment.size() != v_.size())
    throw std::invalid_argument("beam dynamics: external loads need one force and moment per node");
  f_ext_ = force;
  m_ext_ = moment;
}

void ExplicitBeamDynamics::set_velocity(int node, const Vec3& v, const Vec3& w) {
  v_.at(node) = v;
  w_.at(node) = w;
}

void ExplicitBeamDynamics::step(double dt) {
  std::vector<Vec3>& fi = fi_;
  std::vector<Vec3>& mi = mi_;
  std::vector<int> now;
  // ruptures are checked at the state the step starts from (the forces of this step are
  // those of the intact element; it carries nothing from the next step on)
  BeamModel::RateDamping rate{beta_, &v_, &w_};
  const BeamModel::RateDamping* damping = beta_ > 0 ? &rate : nullptr;
  model_.begin_internal_forces(fi, mi, damping);
  // Every loop below writes only its own node (or its own connector's two nodes: each
  // node is in at most one), so the threads give bitwise the serial result. One team for
  // the internal forces, the velocities and the positions (two fork-joins fewer a step).
  const int n = static_cast<int>(v_.size());
  const int nt = std::max(1, threads_);
  const auto& connectors = model_.connectors();
  const int nc = rigid_ ? static_cast<int>(connectors.size()) : 0;
  omp_team(nt, [&] {
    model_.internal_forces_in_team(fi, mi, check_ruptures_, damping);  // (ends with a barrier)
#pragma omp for schedule(static) nowait  // the connectors' nodes are left to the next loop
    for (int k = 0; k < n; ++k) {
      if (partner_[k] >= 0) continue;  // a rigid connector's node: below
      v_[k] += (dt / m_[k]) * damped(f_ext_[k] - fi[k] - damping_ * m_[k] * v_[k], v_[k], alpha_);
      w_[k] += (dt / j_[k]) * damped(m_ext_[k] - mi[k] - damping_ * j_[k] * w_[k], w_[k], alpha_);
    }
#pragma omp for schedule(static)
    for (int q = 0; q < nc; ++q) {
      const ConnectorSpec& c = connectors[q];
      // the pair moves as one in the tied dofs (see the header); the penalty forces
      // between a and b cancel in the sums
      const int a = c.a, b = c.b;
      const double M = m_[a] + m_[b], J = j_[a] + j_[b];
      const Vec3 n_b = (model_.rotation(b) * c.normal).normalized();
      const Mat3 Pt = Mat3::Identity() - n_b * n_b.transpose();
      const Vec3 v0 = (m_[a] * v_[a] + m_[b] * v_[b]) / M;
      v_[a] = v_[b] = v0 + (dt / M) * damped(f_ext_[a] - fi[a] + f_ext_[b] - fi[b] - damping_ * M * v0, v0, alpha_);
      const Vec3 wt0 = Pt * (j_[a] * w_[a] + j_[b] * w_[b]) / J;
      const Vec3 wt1 =
          wt0 + (dt / J) * Pt * damped(Pt * (m_ext_[a] - mi[a] + m_ext_[b] - mi[b]) - damping_ * J * wt0, wt0, alpha_);
      const double wna = n_b.dot(w_[a]), wnb = n_b.dot(w_[b]);
      w_[a] = wt1 + n_b * (wna + (dt / j_[a]) * (n_b.dot(m_ext_[a] - mi[a]) - damping_ * j_[a] * wna));
      w_[b] = wt1 + n_b * (wnb + (dt / j_[b]) * (n_b.dot(m_ext_[b] - mi[b]) - damping_ * j_[b] * wnb));
    }
#pragma omp single  // (its barrier: the prescribed values are in before any node moves)
    for (const auto& p : prescribed_) {
      Vec3& target = p.component < 3 ? v_[p.node] : w_[p.node];
      target[p.component % 3] = p.value;
      const int q = partner_[p.node];  // a rigid pair follows its prescribed node
      if (q >= 0) (p.component < 3 ? v_[q] : w_[q])[p.component % 3] = p.value;
    }
#pragma omp for schedule(static)  // (its barrier: every node is moved before the pairs are)
    for (int k = 0; k < n; ++k)
      model_.set_node_state(k, model_.position(k) + dt * v_[k], rotation_exp(dt * w_[k]) * model_.rotation(k));
#pragma omp for schedule(static) nowait
    for (int q = 0; q < nc; ++q) {
      const ConnectorSpec& c = connectors[q];
      // Equal spins in the tied dofs keep the pair together only to first order: turning
      // about different normal components, exp(dt w_a) and exp(dt w_b) leave a relative
      // rotation with an O(dt^2) tangential part, which nothing resists (the penalty's
      // forces cancel in the pair's sums) and which would pile up; project it out
      // (as SHAKE does for distance constraints): R_a = exp(phi_n n) R_b.
      const Mat3& Rb = model_.rotation(c.b);
      const Vec3 n_b = (Rb * c.normal).normalized();
      const double phi_n = rotation_log(model_.rotation(c.a) * Rb.transpose()).dot(n_b);
      model_.set_node_state(c.a, model_.position(c.b), rotation_exp(phi_n * n_b) * Rb);
    }
  });
  model_.end_internal_forces(check_ruptures_ ? &now : nullptr);
  for (int e : now) ruptured_.push_back(e);
  time_ += dt;
}

double ExplicitBeamDynamics::kinetic_energy() const {
  double e = 0.0;
  for (std::size_t k = 0; k < v_.size(); ++k)
    e += 0.5 * m_[k] * v_[k].squaredNorm() + 0.5 * j_[k] * w_[k].squaredNorm();
  return e;
}

}  // namespace bg::fem
