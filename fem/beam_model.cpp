#include "beam_model.hpp"
#include "elastic_brittle.hpp"
#include "junction_rotation_yield.hpp"

#include <deal.II/base/index_set.h>
#include <deal.II/base/mpi.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/sparsity_pattern.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SparseLU>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

#include "common/omp_team.hpp"

namespace bg::fem {

using namespace dealii;

namespace {
// Broken elements keep this fraction of their elastic stiffness, so that parts of the
// grid cut loose by a rupture do not make the system singular (they just hang there).
constexpr double kResidualStiffness = 1e-9;
using Vec24 = Eigen::Matrix<double, 24, 1>;

}  // namespace

struct BeamModel::Impl {
  GridDescription grid;
  std::vector<std::shared_ptr<const BeamMaterial>> materials;
  std::vector<CorotationalBeam> beams;
  std::vector<ElementMaterialState> mat_state;
  std::vector<RotationYieldState> con_state;    // per connector (junction_rotation_yield.hpp)
  std::vector<Vec12> element_force;            // explicit_internal_forces scratch
  std::vector<LocalStiffness> linear_k;        // per element, materials linear while intact
  std::vector<unsigned char> has_linear_k;
  std::vector<unsigned char> has_history;       // per element: a plastic law (commit each step)
  std::vector<unsigned char> element_ruptured;  // explicit_internal_forces scratch
  std::vector<Vec12> connector_force_buf;       // explicit_internal_forces scratch
  // Per node, the element ends (2 e + end) and then the connector ends (2 (ne + c) + end)
  // that load it, in the order of a serial scatter: the node sums in parallel give
  // bitwise the serial result.
  std::vector<int> node_term_start, node_terms;
  std::vector<Vec3> X0, x;
  std::vector<Mat3> R;
  std::vector<PrescribedDof> prescribed;
  std::vector<double> prescribed_applied;  // value applied so far, per prescribed dof
  std::vector<NodalLoad> loads;
  double lambda = 0.0;
  // Largest reference force of the converged states so far: after a rupture the forces
  // may drop by orders of magnitude, and the noise floor of the element forces stays
  // at the level of the largest ones.
  double force_scale = 0.0;

  Triangulation<1, 3> tria;
  FESystem<1, 3> fe{FE_Q<1, 3>(1), 6};
  DoFHandler<1, 3> dh;
  std::vector<std::array<types::global_dof_index, 6>> node_dofs;
  std::vector<int> cell_element;  // active cell index -> element
  // The tangent, made on the first Newton step (static_solve; the explicit dynamics of a
  // pull-out never needs it): column-major with the pattern of deal.II's sparsity
  // pattern (the DoFHandler's couplings and the connectors'), each element's and
  // connector's 144 entries found once (slots into the value array), and factorised by
  // Eigen's supernodal sparse LU with the column ordering (COLAMD) analysed once.
  SparsityPattern pattern;
  using SpMat = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  SpMat K;
  bool K_made = false;
  std::vector<std::array<int, 144>> element_slots, connector_slots;
  Eigen::SparseLU<SpMat, Eigen::COLAMDOrdering<int>> lu;
  void make_tangent_matrix() {
    if (K_made) return;
    const int n = static_cast<int>(dh.n_dofs());
    std::vector<Eigen::Triplet<double, int>> t;
    t.reserve(pattern.n_nonzero_elements());
    for (auto it = pattern.begin(); it != pattern.end(); ++it)
      t.emplace_back(static_cast<int>(it->row()), static_cast<int>(it->column()), 0.0);
    K.resize(n, n);
    K.setFromTriplets(t.begin(), t.end());
    K.makeCompressed();
    auto slots = [&](const std::array<types::global_dof_index, 12>& d, std::array<int, 144>& out) {
      for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 12; ++j)
          out[12 * j + i] = static_cast<int>(&K.coeffRef(static_cast<int>(d[i]), static_cast<int>(d[j])) - K.valuePtr());
    };
    element_slots.resize(grid.elements.size());
    for (std::size_t e = 0; e < grid.elements.size(); ++e)
      slots(element_dofs(grid.elements[e].n1, grid.elements[e].n2), element_slots[e]);
    connector_slots.resize(grid.connectors.size());
    for (std::size_t c = 0; c < grid.connectors.size(); ++c)
      slots(element_dofs(grid.connectors[c].a, grid.connectors[c].b), connector_slots[c]);
    lu.analyzePattern(K);
    K_made = true;
  }
  // A yielding connector's in-plane spring: the state after the step that ends here.
  void commit_connector(std::size_t c) {
    const ConnectorSpec& cs = grid.connectors[c];
    const Vec3 phi = rotation_log(R[cs.a] * R[cs.b].transpose());
    rotation_yield_update(cs.k_rot, cs.rotation_yield, con_state[c], phi.dot(R[cs.b] * cs.normal.normalized()));
  }
  static void add_block(double* v, const std::array<int, 144>& slot, const Mat12& A) {
    for (int k = 0; k < 144; ++k) v[slot[k]] += A.data()[k];  // both column-major
  }
  std::vector<double> f_int;  // internal force per global dof (last assembly)

  BeamElementState element_state(int e) const {
    const auto& s = grid.elements[e];
    return {x[s.n1], x[s.n2], R[s.n1], R[s.n2]};
  }
  std::array<types::global_dof_index, 12> element_dofs(int n1, int n2) const {
    std::array<types::global_dof_index, 12> d;
    for (int c = 0; c < 6; ++c) {
      d[c] = node_dofs[n1][c];
      d[6 + c] = node_dofs[n2][c];
    }
    return d;
  }
  void element_response(int e, const BeamElementState& st, Vec7& f, Mat7& Kl) const {
    element_response_at(e, beams[e].local_deformation(st), f, Kl);
  }
  void element_response_at(int e, const Vec7& d, Vec7& f, Mat7& Kl) const {
    const auto& sec = grid.sections[grid.elements[e].section];
    const double L0 = beams[e].initial_length();
    const BeamMaterial& mat = *materials[grid.elements[e].material];
    if (mat_state[e].broken) {
      ElementMaterialState intact;
      mat.response(d, sec, L0, intact, f, Kl);
      f *= kResidualStiffness;
      Kl *= kResidualStiffness;
    } else {
      mat.response(d, sec, L0, mat_state[e], f, Kl);
    }
  }
  // Connector energy as a function of the 12 increments q applied to the current state.
  double connector_energy(const ConnectorSpec& c, const Vec12& q, const RotationYieldState* s = nullptr) const {
    const Vec3 ua = x[c.a] + q.segment<3>(0) - X0[c.a];
    const Vec3 ub = x[c.b] + q.segment<3>(6) - X0[c.b];
    const Mat3 Ra = rotation_exp(q.segment<3>(3)) * R[c.a];
    const Mat3 Rb = rotation_exp(q.segment<3>(9)) * R[c.b];
    const Vec3 phi = rotation_log(Ra * Rb.transpose());
    const Vec3 n = Rb * c.normal.normalized();
    const double pn = phi.dot(n);
    const Vec3 pt = phi - pn * n;
    const double kpr = c.k_pen_rot > 0 ? c.k_pen_rot : c.k_pen;
    const double pe = pn - (s ? s->plastic_angle : 0.0);  // the in-plane spring's elastic part
    return 0.5 * c.k_pen * (ua - ub).squaredNorm() + 0.5 * kpr * pt.squaredNorm() +
           0.5 * c.k_rot * pe * pe;
  }
  // Gradient of connector_energy at q0, in closed form. With phi = log(Ra Rb^T),
  // g = dW/dphi = kpr phi + (k_rot - kpr) (phi . n) n, a spin theta_a on Ra moves phi by
  // J_l^-1(phi) theta_a and a spin theta_b on Rb by -J_r^-1(phi) theta_b (Lie-group
  // Jacobians, J_r^-1(phi) = J_l^-1(phi)^T), and it turns n = Rb n0 by theta_b x n:
  //   dW/dtheta_a = J_l^-T g,  dW/dtheta_b = -J_l g + (k_rot - kpr) (phi . n) (n x phi),
  //   J_l^-1(phi) = I - 1/2 [phi]x + (1/t^2 - (1 + cos t) / (2 t sin t)) [phi]x^2, t = |phi|.
  // A yielding in-plane spring (junction_rotation_yield.hpp, from the converged state s):
  // k_rot (phi . n) becomes its moment M(phi . n), so (k_rot - kpr) (phi . n) becomes
  // M - kpr (phi . n) in g and in the n x phi term.
  Vec12 connector_force(const ConnectorSpec& c, const Vec12& q0, const RotationYieldState* s = nullptr) const {
    const Vec3 ua = x[c.a] + q0.segment<3>(0) - X0[c.a];
    const Vec3 ub = x[c.b] + q0.segment<3>(6) - X0[c.b];
    // (the explicit step asks at q0 = 0: exp(0) R = R, skipped)
    const Mat3 Ra = q0.segment<3>(3).isZero(0.0) ? R[c.a] : Mat3(rotation_exp(q0.segment<3>(3)) * R[c.a]);
    const Mat3 Rb = q0.segment<3>(9).isZero(0.0) ? R[c.b] : Mat3(rotation_exp(q0.segment<3>(9)) * R[c.b]);
    const Vec3 phi = rotation_log(Ra * Rb.transpose());
    const Vec3 n = Rb * c.normal.normalized();
    const double kpr = c.k_pen_rot > 0 ? c.k_pen_rot : c.k_pen;
    const double pn = phi.dot(n);
    // (the elastic spring's (k_rot - kpr) pn as before: the same bits for the pull-out)
    const double mn = s && c.rotation_yield.yields()
                          ? rotation_yield_moment(c.k_rot, c.rotation_yield, *s, pn) - kpr * pn
                          : (c.k_rot - kpr) * pn;
    const Vec3 g = kpr * phi + mn * n;
    // J_l^-1 g = g - 1/2 phi x g + a phi x (phi x g), J_l^-T g the same with + 1/2
    const Vec3 pg = phi.cross(g);
    const Vec3 sym = g + log_map_coefficient(phi.squaredNorm()) * phi.cross(pg);
    Vec12 f;
    const Vec3 ft = c.k_pen * (ua - ub);
    f.segment<3>(0) = ft;
    f.segment<3>(6) = -ft;
    f.segment<3>(3) = sym + 0.5 * pg;
    f.segment<3>(9) = -(sym - 0.5 * pg) + mn * n.cross(phi);
    return f;
  }
  Mat12 connector_tangent(const ConnectorSpec& c, const RotationYieldState* s = nullptr) const {
    Mat12 H;
    for (int m = 0; m < 12; ++m) {
      const double h = (m % 6) >= 3 ? 1e-4 : 1e-5;
      Vec12 q = Vec12::Zero();
      q[m] = h;
      const Vec12 gp = connector_force(c, q, s);
      q[m] = -h;
      const Vec12 gm = connector_force(c, q, s);
      H.col(m) = (gp - gm) / (2 * h);
    }
    return H;
  }

  // Assembles f_int and (if with_matrix) K at the current state.
  void assemble(bool with_matrix) {
    const std::size_t n = dh.n_dofs();
    f_int.assign(n, 0.0);
    if (with_matrix) {
      make_tangent_matrix();
      std::fill(K.valuePtr(), K.valuePtr() + K.nonZeros(), 0.0);
    }
    for (std::size_t e = 0; e < beams.size(); ++e) {
      const BeamElementState st = element_state(static_cast<int>(e));
      Vec7 fl;
      Mat7 Kl;
      element_response(static_cast<int>(e), st, fl, Kl);
      const auto d = element_dofs(grid.elements[e].n1, grid.elements[e].n2);
      const Vec12 fe12 = beams[e].internal_force(st, fl);
      for (int i = 0; i < 12; ++i) f_int[d[i]] += fe12[i];
      if (with_matrix) {
        add_block(K.valuePtr(), element_slots[e], beams[e].tangent(st, fl, Kl));
      }
    }
    for (std::size_t ci = 0; ci < grid.connectors.size(); ++ci) {
      const ConnectorSpec& c = grid.connectors[ci];
      const auto d = element_dofs(c.a, c.b);
      const Vec12 g = connector_force(c, Vec12::Zero(), &con_state[ci]);
      for (int i = 0; i < 12; ++i) f_int[d[i]] += g[i];
      if (with_matrix) {
        add_block(K.valuePtr(), connector_slots[ci], connector_tangent(c, &con_state[ci]));
      }
    }
  }

  std::vector<double> external(double lam) const {
    std::vector<double> f(dh.n_dofs(), 0.0);
    for (const auto& l : loads) f[node_dofs[l.node][l.component]] += lam * l.value;
    return f;
  }
  std::vector<char> prescribed_mask() const {
    std::vector<char> m(dh.n_dofs(), 0);
    for (const auto& p : prescribed) m[node_dofs[p.node][p.component]] = 1;
    return m;
  }
  double residual_norm(const std::vector<double>& fext, const std::vector<char>& mask) const {
    double s = 0.0;
    for (std::size_t i = 0; i < f_int.size(); ++i)
      if (!mask[i]) s += (f_int[i] - fext[i]) * (f_int[i] - fext[i]);
    return std::sqrt(s);
  }
  double reference_force(const std::vector<double>& fext, const std::vector<char>& mask) const {
    double s = 0.0;
    for (std::size_t i = 0; i < f_int.size(); ++i)
      s += mask[i] ? f_int[i] * f_int[i] : fext[i] * fext[i];
    return std::sqrt(s);
  }
  void apply_increment(const std::vector<double>& du, double alpha) {
    for (std::size_t nd = 0; nd < x.size(); ++nd) {
      Vec3 dx, dt;
      for (int c = 0; c < 3; ++c) {
        dx[c] = du[node_dofs[nd][c]];
        dt[c] = du[node_dofs[nd][3 + c]];
      }
      x[nd] += alpha * dx;
      R[nd] = rotation_exp(alpha * dt) * R[nd];
    }
  }

  // Newton at load factor lam (prescribed dofs moved to their values at lam first).
  bool newton(double lam, const SolverSettings& st, int& iterations) {
    const auto mask = prescribed_mask();
    const auto fext = external(lam);
    const std::size_t n = dh.n_dofs();
    // the prescribed dofs' increments: their jump to lam on the first iteration, then 0
    std::vector<std::pair<int, double>> first_bc;
    for (std::size_t k = 0; k < prescribed.size(); ++k)
      first_bc.push_back({static_cast<int>(node_dofs[prescribed[k].node][prescribed[k].component]),
                          lam * prescribed[k].value - prescribed_applied[k]});
    bool first = true;
    double rnorm = 0.0;
    Eigen::VectorXd rhs(static_cast<Eigen::Index>(n));
    for (iterations = 0; iterations < st.max_iterations; ++iterations) {
      // the residual first, the tangent only if another iteration is needed
      assemble(false);
      const double ref = std::max({reference_force(fext, mask), 1e-4 * force_scale, 1e-12});
      rnorm = residual_norm(fext, mask);
      if (std::getenv("BG_NEWTON_DEBUG")) std::fprintf(stderr, "newton it %d r %.3e ref %.3e\n", iterations, rnorm, ref);
      if (!first && rnorm <= st.tolerance * ref) {
        force_scale = std::max(force_scale, reference_force(fext, mask));
        return true;
      }
      assemble(true);
      for (std::size_t i = 0; i < n; ++i) rhs[static_cast<Eigen::Index>(i)] = fext[i] - f_int[i];
      // Prescribed dofs: the row cleared, its diagonal set to the mean diagonal
      // magnitude (the system's scale) and the right side to that times the increment;
      // the columns are kept (the other rows see the prescribed increment through them).
      double diag = 0.0;
      for (int i = 0; i < K.outerSize(); ++i) diag += std::abs(K.coeff(i, i));
      diag = diag > 0 ? diag / static_cast<double>(K.outerSize()) : 1.0;
      for (int col = 0; col < K.outerSize(); ++col)
        for (SpMat::InnerIterator it(K, col); it; ++it)
          if (mask[static_cast<std::size_t>(it.row())]) it.valueRef() = it.row() == col ? diag : 0.0;
      for (const auto& b : first_bc) rhs[b.first] = diag * (first ? b.second : 0.0);
      lu.factorize(K);
      if (lu.info() != Eigen::Success) return false;
      const Eigen::VectorXd du = lu.solve(rhs);
      if (lu.info() != Eigen::Success) return false;
      std::vector<double> d(du.data(), du.data() + n);
      for (double v : d)
        if (!std::isfinite(v)) return false;
      // Backtracking line search on the free residual (not on the first iteration of
      // a step under displacement control: the prescribed jump must be taken whole).
      const auto x_save = x;
      const auto R_save = R;
      double alpha = 1.0;
      apply_increment(d, alpha);
      if (st.line_search && !first) {
        for (int ls = 0; ls < 5; ++ls) {
          assemble(false);
          const double r_new = residual_norm(fext, mask);
          if (std::isfinite(r_new) && r_new <= (1.0 - 1e-4 * alpha) * rnorm) break;
          x = x_save;
          R = R_save;
          alpha *= 0.5;
          apply_increment(d, alpha);
        }
      }
      if (first)
        for (std::size_t k = 0; k < prescribed.size(); ++k)
          prescribed_applied[k] = lam * prescribed[k].value;
      first = false;
      double dnorm = 0.0;
      for (double v : d) dnorm = std::max(dnorm, std::abs(v));
      if (!std::isfinite(dnorm)) return false;
    }
    assemble(false);
    const double ref = std::max({reference_force(fext, mask), 1e-4 * force_scale, 1e-12});
    return residual_norm(fext, mask) <= st.tolerance * ref;
  }
};

BeamModel::BeamModel(const GridDescription& grid, std::shared_ptr<const BeamMaterial> material)
    : BeamModel(grid, std::vector<std::shared_ptr<const BeamMaterial>>{std::move(material)}) {}

BeamModel::BeamModel(const GridDescription& grid,
                     std::vector<std::shared_ptr<const BeamMaterial>> materials)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.grid = grid;
  m.materials = std::move(materials);
  for (const auto& mt : m.materials)
    if (!mt) throw std::invalid_argument("beam model: a material is missing");
  const int nn = static_cast<int>(grid.nodes.size());
  for (const auto& e : grid.elements) {
    if (e.material < 0 || e.material >= static_cast<int>(m.materials.size()))
      throw std::invalid_argument("beam model: element with an invalid material index");
    if (e.n1 < 0 || e.n1 >= nn || e.n2 < 0 || e.n2 >= nn || e.n1 == e.n2)
      throw std::invalid_argument("beam model: element with an invalid node index");
    if (e.section < 0 || e.section >= static_cast<int>(grid.sections.size()))
      throw std::invalid_argument("beam model: element with an invalid section index");
    m.beams.emplace_back(grid.nodes[e.n1].x, grid.nodes[e.n2].x, e.across);
  }
  for (const auto& c : grid.connectors) {
    if (c.a < 0 || c.a >= nn || c.b < 0 || c.b >= nn || c.a == c.b)
      throw std::invalid_argument("beam model: connector with an invalid node index");
    if (c.rotation_yield.yields()) check_rotation_yield(c.rotation_yield);
  }
  m.mat_state.assign(grid.elements.size(), {});
  m.con_state.assign(grid.connectors.size(), {});
  for (const auto& nd : grid.nodes) m.X0.push_back(nd.x);
  m.x = m.X0;
  m.R.assign(nn, Mat3::Identity());

  std::vector<Point<3>> vertices;
  for (const auto& nd : grid.nodes) vertices.emplace_back(nd.x.x(), nd.x.y(), nd.x.z());
  std::vector<CellData<1>> cells(grid.elements.size());
  for (std::size_t e = 0; e < grid.elements.size(); ++e) {
    cells[e].vertices = {static_cast<unsigned int>(grid.elements[e].n1),
                         static_cast<unsigned int>(grid.elements[e].n2)};
    cells[e].material_id = static_cast<types::material_id>(grid.elements[e].kind);
  }
  {
    std::vector<char> used(grid.nodes.size(), 0);
    for (const auto& e : grid.elements) used[e.n1] = used[e.n2] = 1;
    for (std::size_t k = 0; k < used.size(); ++k)
      if (!used[k])
        throw std::invalid_argument("beam model: node " + std::to_string(k) + " ('" + grid.nodes[k].tag +
                                    "') belongs to no element (a dangling rib end?); every node must");
  }
  m.tria.create_triangulation(vertices, cells, SubCellData());
  m.dh.reinit(m.tria);
  m.dh.distribute_dofs(m.fe);
  m.node_dofs.assign(nn, {});
  std::map<std::pair<int, int>, int> by_nodes;
  for (std::size_t e = 0; e < grid.elements.size(); ++e)
    by_nodes[{std::min(grid.elements[e].n1, grid.elements[e].n2),
              std::max(grid.elements[e].n1, grid.elements[e].n2)}] = static_cast<int>(e);
  m.cell_element.assign(m.tria.n_active_cells(), -1);
  for (const auto& cell : m.dh.active_cell_iterators()) {
    const int a = static_cast<int>(cell->vertex_index(0)), b = static_cast<int>(cell->vertex_index(1));
    for (unsigned int v = 0; v < 2; ++v)
      for (unsigned int c = 0; c < 6; ++c)
        m.node_dofs[cell->vertex_index(v)][c] = cell->vertex_dof_index(v, c);
    m.cell_element[cell->active_cell_index()] = by_nodes.at({std::min(a, b), std::max(a, b)});
  }
  DynamicSparsityPattern dsp(m.dh.n_dofs());
  DoFTools::make_sparsity_pattern(m.dh, dsp);
  for (const auto& c : grid.connectors)
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) {
        dsp.add(m.node_dofs[c.a][i], m.node_dofs[c.b][j]);
        dsp.add(m.node_dofs[c.b][i], m.node_dofs[c.a][j]);
        dsp.add(m.node_dofs[c.a][i], m.node_dofs[c.a][j]);
        dsp.add(m.node_dofs[c.b][i], m.node_dofs[c.b][j]);
      }
  m.pattern.copy_from(dsp);
}

BeamModel::~BeamModel() = default;

std::size_t BeamModel::n_nodes() const { return impl_->x.size(); }
std::size_t BeamModel::n_elements() const { return impl_->beams.size(); }
std::size_t BeamModel::n_dofs() const { return impl_->dh.n_dofs(); }
std::size_t BeamModel::n_connectors() const { return impl_->grid.connectors.size(); }

void BeamModel::set_prescribed(const std::vector<PrescribedDof>& p) {
  for (const auto& d : p)
    if (d.node < 0 || d.node >= static_cast<int>(n_nodes()) || d.component < 0 || d.component > 5)
      throw std::invalid_argument("beam model: prescribed dof with an invalid node or component");
  impl_->prescribed = p;
  impl_->prescribed_applied.assign(p.size(), 0.0);
  for (std::size_t k = 0; k < p.size(); ++k) impl_->prescribed_applied[k] = impl_->lambda * p[k].value;
}

void BeamModel::set_loads(const std::vector<NodalLoad>& l) {
  for (const auto& d : l)
    if (d.node < 0 || d.node >= static_cast<int>(n_nodes()) || d.component < 0 || d.component > 5)
      throw std::invalid_argument("beam model: load with an invalid node or component");
  impl_->loads = l;
}

std::vector<StepReport> BeamModel::solve_to(double target, double increment,
                                            const SolverSettings& st) {
  Impl& m = *impl_;
  if (!(increment > 0)) throw std::invalid_argument("beam model: load increment must be > 0");
  std::vector<StepReport> out;
  double step = increment;
  int cuts = 0;
  while (m.lambda < target - 1e-14 * std::abs(target)) {
    const double lam = std::min(target, m.lambda + step);
    const auto x_save = m.x;
    const auto R_save = m.R;
    const auto applied_save = m.prescribed_applied;
    StepReport rep;
    rep.load_factor = lam;
    rep.converged = m.newton(lam, st, rep.iterations);
    if (!rep.converged) {
      m.x = x_save;
      m.R = R_save;
      m.prescribed_applied = applied_save;
      if (++cuts > st.max_cuts) {
        out.push_back(rep);
        return out;
      }
      step *= 0.5;
      continue;
    }
    m.lambda = lam;
    // Ruptures at the converged state; re-equilibrate at the same factor after each.
    for (int round = 0; round < 100; ++round) {
      const std::vector<int> now = check_ruptures();
      if (now.empty()) break;
      rep.ruptured.insert(rep.ruptured.end(), now.begin(), now.end());
      int it = 0;
      if (!m.newton(lam, st, it)) {
        rep.converged = false;
        out.push_back(rep);
        return out;
      }
    }
    out.push_back(rep);
    if (cuts > 0 && rep.iterations < 6 && step < increment) step = std::min(increment, 2 * step);
  }
  return out;
}

void BeamModel::explicit_internal_forces(std::vector<Vec3>& force, std::vector<Vec3>& moment, int threads,
                                         std::vector<int>* ruptured, const RateDamping* damping) {
  begin_internal_forces(force, moment, damping);
  omp_team(std::max(1, threads), [&] { internal_forces_in_team(force, moment, ruptured != nullptr, damping); });
  end_internal_forces(ruptured);
}

void BeamModel::begin_internal_forces(std::vector<Vec3>& force, std::vector<Vec3>& moment,
                                      const RateDamping* damping) {
  Impl& m = *impl_;
  const int ne = static_cast<int>(m.beams.size());
  m.element_force.resize(ne);
  m.element_ruptured.assign(ne, 0);
  if (static_cast<int>(m.linear_k.size()) != ne) {  // once: the constant local stiffnesses
    m.linear_k.assign(ne, LocalStiffness());
    m.has_linear_k.assign(ne, 0);
    m.has_history.assign(ne, 0);
    for (int e = 0; e < ne; ++e) {
      const auto& spec = m.grid.elements[e];
      const BeamMaterial& mat = *m.materials[spec.material];
      m.has_history[e] = mat.has_history() ? 1 : 0;
      if (!mat.linear_while_intact()) continue;
      m.linear_k[e] = LocalStiffness(mat.stiffness(m.grid.sections[spec.section]), m.beams[e].initial_length());
      m.has_linear_k[e] = 1;
    }
  }
  const int nc = static_cast<int>(m.grid.connectors.size());
  const int nn = static_cast<int>(m.x.size());
  if (static_cast<int>(m.node_term_start.size()) != nn + 1) {  // once
    std::vector<std::vector<int>> at(nn);
    for (int e = 0; e < ne; ++e) {
      at[m.grid.elements[e].n1].push_back(2 * e);
      at[m.grid.elements[e].n2].push_back(2 * e + 1);
    }
    for (int c = 0; c < nc; ++c) {
      at[m.grid.connectors[c].a].push_back(2 * (ne + c));
      at[m.grid.connectors[c].b].push_back(2 * (ne + c) + 1);
    }
    m.node_term_start.assign(1, 0);
    m.node_terms.clear();
    for (const auto& list : at) {
      m.node_terms.insert(m.node_terms.end(), list.begin(), list.end());
      m.node_term_start.push_back(static_cast<int>(m.node_terms.size()));
    }
  }
  m.connector_force_buf.resize(nc);
  const double beta = damping ? damping->beta : 0.0;
  if (beta > 0 && (!damping->v || !damping->w || static_cast<int>(damping->v->size()) != nn ||
                   static_cast<int>(damping->w->size()) != nn))
    throw std::invalid_argument("beam model: stiffness damping needs one velocity and spin per node");
  force.resize(nn);
  moment.resize(nn);
}

void BeamModel::internal_forces_in_team(std::vector<Vec3>& force, std::vector<Vec3>& moment, bool ruptured,
                                        const RateDamping* damping) {
  Impl& m = *impl_;
  const int ne = static_cast<int>(m.beams.size());
  const int nc = static_cast<int>(m.grid.connectors.size());
  const int nn = static_cast<int>(m.x.size());
  const double beta = damping ? damping->beta : 0.0;
  {
#pragma omp for schedule(static)
    for (int e = 0; e < ne; ++e) {
      const BeamElementState st = m.element_state(e);
      const CorotationalBeam::Kinematics k = m.beams[e].kinematics(st);
      const bool linear = m.has_linear_k[e] && !m.mat_state[e].broken;
      // the stiffness-proportional damping's force beta K_l d' (for a linear law with the
      // elastic force in one product: K_l (d + beta d'))
      Vec7 rate = Vec7::Zero();
      if (beta > 0) {
        const auto& spec = m.grid.elements[e];
        Vec12 qd;
        qd << (*damping->v)[spec.n1], (*damping->w)[spec.n1], (*damping->v)[spec.n2], (*damping->w)[spec.n2];
        rate = beta * m.beams[e].deformation_rate(k, qd);
      }
      Vec7 fl;
      if (linear) {
        fl = m.linear_k[e] * (beta > 0 ? Vec7(k.d + rate) : k.d);
      } else {
        Mat7 Kl;
        m.element_response_at(e, k.d, fl, Kl);
        if (beta > 0) fl += Kl * rate;
      }
      m.element_force[e] = m.beams[e].internal_force(k, fl);
      // the state after this step (each explicit step is an increment: a plastic law's
      // return map is committed every step, with or without the rupture check)
      if (ruptured) {
        const auto& spec = m.grid.elements[e];
        m.element_ruptured[e] = m.materials[spec.material]->update(k.d, m.grid.sections[spec.section],
                                                                   m.beams[e].initial_length(), m.mat_state[e]);
      } else if (m.has_history[e]) {
        const auto& spec = m.grid.elements[e];
        m.materials[spec.material]->commit_history(k.d, m.grid.sections[spec.section], m.beams[e].initial_length(),
                                                   m.mat_state[e]);
      }
    }
#pragma omp for schedule(static)
    for (int c = 0; c < nc; ++c) {
      const ConnectorSpec& cs = m.grid.connectors[c];
      if (cs.rotation_yield.yields()) {
        // a yielding in-plane spring: its moment from the committed state, then the
        // state after this step committed (the return map per explicit step)
        m.connector_force_buf[c] = m.connector_force(cs, Vec12::Zero(), &m.con_state[c]);
        m.commit_connector(static_cast<std::size_t>(c));
      } else {
        m.connector_force_buf[c] = m.connector_force(cs, Vec12::Zero());
      }
      if (beta > 0) {  // the springs on the relative velocity and spin (small relative rotation)
        const Vec3 dv = (*damping->v)[cs.a] - (*damping->v)[cs.b];
        const Vec3 dw = (*damping->w)[cs.a] - (*damping->w)[cs.b];
        const Vec3 n = m.R[cs.b] * cs.normal.normalized();
        const double kpr = cs.k_pen_rot > 0 ? cs.k_pen_rot : cs.k_pen;
        const Vec3 ft = beta * cs.k_pen * dv;
        const Vec3 mt = beta * (kpr * dw + (cs.k_rot - kpr) * dw.dot(n) * n);
        m.connector_force_buf[c].segment<3>(0) += ft;
        m.connector_force_buf[c].segment<3>(6) -= ft;
        m.connector_force_buf[c].segment<3>(3) += mt;
        m.connector_force_buf[c].segment<3>(9) -= mt;
      }
    }
#pragma omp for schedule(static)
    for (int n = 0; n < nn; ++n) {
      Vec3 f = Vec3::Zero(), t = Vec3::Zero();
      for (int q = m.node_term_start[n]; q < m.node_term_start[n + 1]; ++q) {
        const int term = m.node_terms[q] >> 1, end = 6 * (m.node_terms[q] & 1);
        const Vec12& g = term < ne ? m.element_force[term] : m.connector_force_buf[term - ne];
        f += g.segment<3>(end);
        t += g.segment<3>(end + 3);
      }
      force[n] = f;
      moment[n] = t;
    }  // (the loop's barrier: every node's force is summed when the team goes on)
  }
}

void BeamModel::end_internal_forces(std::vector<int>* ruptured) const {
  const Impl& m = *impl_;
  const int ne = static_cast<int>(m.beams.size());
  if (ruptured)
    for (int e = 0; e < ne; ++e)
      if (m.element_ruptured[e]) ruptured->push_back(e);
}

void BeamModel::nodal_internal_forces(std::vector<Vec3>& force, std::vector<Vec3>& moment) const {
  Impl& m = *impl_;
  m.assemble(false);
  force.assign(m.x.size(), Vec3::Zero());
  moment.assign(m.x.size(), Vec3::Zero());
  for (std::size_t n = 0; n < m.x.size(); ++n)
    for (int c = 0; c < 3; ++c) {
      force[n][c] = m.f_int[m.node_dofs[n][c]];
      moment[n][c] = m.f_int[m.node_dofs[n][3 + c]];
    }
}

double BeamModel::strain_energy() const {
  const Impl& m = *impl_;
  double e = 0.0;
  for (std::size_t k = 0; k < m.beams.size(); ++k) {
    const Vec7 d = m.beams[k].local_deformation(m.element_state(static_cast<int>(k)));
    Vec7 f;
    Mat7 K;
    m.element_response(static_cast<int>(k), m.element_state(static_cast<int>(k)), f, K);
    e += 0.5 * d.dot(f);  // linear local law: W = 1/2 d . K d
  }
  for (std::size_t c = 0; c < m.grid.connectors.size(); ++c)
    e += m.connector_energy(m.grid.connectors[c], Vec12::Zero(), &m.con_state[c]);
  return e;
}

void BeamModel::set_node_state(int node, const Vec3& x, const Mat3& R) {
  impl_->x.at(node) = x;
  impl_->R.at(node) = R;
}

void BeamModel::lumped_masses(std::vector<double>& mass, std::vector<double>& rotary) const {
  const Impl& m = *impl_;
  mass.assign(m.x.size(), 0.0);
  rotary.assign(m.x.size(), 0.0);
  for (std::size_t e = 0; e < m.beams.size(); ++e) {
    const auto& el = m.grid.elements[e];
    const auto& sec = m.grid.sections[el.section];
    const double rho = m.materials[el.material]->density();
    const double L = m.beams[e].initial_length();
    const double half = 0.5 * rho * sec.area * L;
    const double rot = 0.5 * rho * L * (sec.iy + sec.iz) + half * L * L / 12.0;
    for (int n : {el.n1, el.n2}) {
      mass[n] += half;
      rotary[n] += rot;
    }
  }
}

const std::vector<ConnectorSpec>& BeamModel::connectors() const { return impl_->grid.connectors; }

double BeamModel::element_stable_time_step(bool connector_penalties) const {
  const Impl& m = *impl_;
  std::vector<double> mass, rotary;
  lumped_masses(mass, rotary);
  double omega_max = 0.0;
  for (std::size_t e = 0; e < m.beams.size(); ++e) {
    const auto& el = m.grid.elements[e];
    const BeamElementState st = m.element_state(static_cast<int>(e));
    Vec7 fl;
    Mat7 Kl;
    m.element_response(static_cast<int>(e), st, fl, Kl);
    Mat12 K = m.beams[e].tangent(st, fl, Kl);
    K = 0.5 * (K + K.transpose());
    // the element's share of the lumped masses (what it contributes to its nodes)
    const auto& sec = m.grid.sections[el.section];
    const double rho = m.materials[el.material]->density();
    const double L = m.beams[e].initial_length();
    const double half = 0.5 * rho * sec.area * L;
    const double rot = 0.5 * rho * L * (sec.iy + sec.iz) + half * L * L / 12.0;
    Eigen::Matrix<double, 12, 1> minv_sqrt;
    for (int i = 0; i < 12; ++i) minv_sqrt[i] = 1.0 / std::sqrt((i % 6) < 3 ? half : rot);
    const Mat12 A = minv_sqrt.asDiagonal() * K * minv_sqrt.asDiagonal();
    const double lmax = Eigen::SelfAdjointEigenSolver<Mat12>(A, Eigen::EigenvaluesOnly).eigenvalues().maxCoeff();
    omega_max = std::max(omega_max, std::sqrt(std::max(lmax, 0.0)));
  }
  // connectors: a spring k between two lumped masses, omega^2 <= k (1/m_a + 1/m_b)
  for (const auto& c : m.grid.connectors) {
    const double kpr = c.k_pen_rot > 0 ? c.k_pen_rot : c.k_pen;
    const double wt = connector_penalties ? std::sqrt(c.k_pen * (1 / mass[c.a] + 1 / mass[c.b])) : 0.0;
    const double wr = std::sqrt((connector_penalties ? std::max(kpr, c.k_rot) : c.k_rot) *
                                (1 / rotary[c.a] + 1 / rotary[c.b]));
    omega_max = std::max({omega_max, wt, wr});
  }
  return omega_max > 0 ? 2.0 / omega_max : 1e300;
}

std::vector<int> BeamModel::check_ruptures() {
  Impl& m = *impl_;
  std::vector<int> now;
  for (std::size_t e = 0; e < m.beams.size(); ++e) {
    const auto& sec = m.grid.sections[m.grid.elements[e].section];
    const Vec7 d = m.beams[e].local_deformation(m.element_state(static_cast<int>(e)));
    const BeamMaterial& mat = *m.materials[m.grid.elements[e].material];
    if (mat.update(d, sec, m.beams[e].initial_length(), m.mat_state[e]))
      now.push_back(static_cast<int>(e));
  }
  // the yielding junction springs' state after the converged step
  for (std::size_t c = 0; c < m.grid.connectors.size(); ++c)
    if (m.grid.connectors[c].rotation_yield.yields()) m.commit_connector(c);
  return now;
}

double BeamModel::load_factor() const { return impl_->lambda; }
const Vec3& BeamModel::position(int n) const { return impl_->x.at(n); }
const Mat3& BeamModel::rotation(int n) const { return impl_->R.at(n); }
Vec3 BeamModel::displacement(int n) const { return impl_->x.at(n) - impl_->X0.at(n); }

double BeamModel::reaction(int node, int component) const {
  Impl& m = *impl_;
  m.assemble(false);
  const auto fext = m.external(m.lambda);
  const auto dof = m.node_dofs.at(node)[component];
  return m.f_int[dof] - fext[dof];
}

Vec7 BeamModel::local_deformation(int e) const {
  return impl_->beams.at(e).local_deformation(impl_->element_state(e));
}

double BeamModel::axial_force(int e) const {
  Vec7 f;
  Mat7 K;
  impl_->element_response(e, impl_->element_state(e), f, K);
  return f[0];
}

double BeamModel::fibre_strain(int e) const {
  const auto& sec = impl_->grid.sections[impl_->grid.elements.at(e).section];
  return ElasticBrittle::fibre_strain(local_deformation(e), sec, impl_->beams[e].initial_length());
}

bool BeamModel::broken(int e) const { return impl_->mat_state.at(e).broken; }
double BeamModel::max_fibre_strain_seen(int e) const { return impl_->mat_state.at(e).max_fibre_strain; }
void BeamModel::set_material_state(int e, bool broken, double max_fibre_strain) {
  impl_->mat_state.at(e).broken = broken;
  impl_->mat_state.at(e).max_fibre_strain = max_fibre_strain;
}
const ElementMaterialState& BeamModel::material_state(int e) const { return impl_->mat_state.at(e); }
void BeamModel::set_material_state(int e, const ElementMaterialState& s) { impl_->mat_state.at(e) = s; }
const RotationYieldState& BeamModel::connector_state(int c) const { return impl_->con_state.at(c); }
double BeamModel::connector_rotation(int c) const {
  const ConnectorSpec& cs = impl_->grid.connectors.at(c);
  const Vec3 phi = rotation_log(impl_->R[cs.a] * impl_->R[cs.b].transpose());
  return phi.dot(impl_->R[cs.b] * cs.normal.normalized());
}
void BeamModel::set_connector_state(int c, const RotationYieldState& s) { impl_->con_state.at(c) = s; }

namespace {
void commit(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
}
}  // namespace

void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& snapshots) {
  const std::string tmp = path + ".part";
  {
    std::ofstream f(tmp);
    f << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
    f.precision(12);
    for (const auto& [t, file] : snapshots)
      f << "  <DataSet timestep=\"" << t << "\" part=\"0\" file=\"" << file << "\"/>\n";
    f << "</Collection>\n</VTKFile>\n";
    if (!f) throw std::runtime_error("error writing '" + tmp + "'");
  }
  commit(tmp, path);
}

void BeamModel::write_reactions_csv(const std::string& path) const {
  const Impl& m = *impl_;
  const std::string tmp = path + ".part";
  {
    std::ofstream f(tmp);
    f << "node,tag,component,prescribed,reaction\n";
    f.precision(12);
    for (const auto& p : m.prescribed)
      f << p.node << ',' << m.grid.nodes[p.node].tag << ',' << p.component << ','
        << m.lambda * p.value << ',' << reaction(p.node, p.component) << '\n';
    if (!f) throw std::runtime_error("error writing '" + tmp + "'");
  }
  commit(tmp, path);
}

void BeamModel::write_vtu(const std::string& path) const {
  const Impl& m = *impl_;
  Vector<double> field(m.dh.n_dofs());
  for (std::size_t nd = 0; nd < m.x.size(); ++nd) {
    const Vec3 u = m.x[nd] - m.X0[nd];
    const Vec3 th = rotation_log(m.R[nd]);
    for (int c = 0; c < 3; ++c) {
      field[m.node_dofs[nd][c]] = u[c];
      field[m.node_dofs[nd][3 + c]] = th[c];
    }
  }
  const std::size_t nc = m.tria.n_active_cells();
  Vector<double> axial(nc), strain(nc), my(nc), mz(nc), brk(nc), kind(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    const int e = m.cell_element[c];
    Vec7 f;
    Mat7 K;
    m.element_response(e, m.element_state(e), f, K);
    axial[c] = f[0];
    strain[c] = fibre_strain(e);
    my[c] = 0.5 * (f[5] - f[2]);
    mz[c] = 0.5 * (f[6] - f[3]);
    brk[c] = m.mat_state[e].broken ? 1.0 : 0.0;
    kind[c] = m.grid.elements[e].kind;
  }
  DataOut<1, 3> out;
  out.attach_dof_handler(m.dh);
  std::vector<std::string> names = {"displacement", "displacement", "displacement",
                                    "rotation",     "rotation",     "rotation"};
  std::vector<DataComponentInterpretation::DataComponentInterpretation> interp(
      6, DataComponentInterpretation::component_is_part_of_vector);
  out.add_data_vector(field, names, DataOut<1, 3>::type_dof_data, interp);
  out.add_data_vector(axial, "axial_force_N", DataOut<1, 3>::type_cell_data);
  out.add_data_vector(strain, "fibre_strain", DataOut<1, 3>::type_cell_data);
  out.add_data_vector(my, "bending_moment_y_Nm", DataOut<1, 3>::type_cell_data);
  out.add_data_vector(mz, "bending_moment_z_Nm", DataOut<1, 3>::type_cell_data);
  out.add_data_vector(brk, "broken", DataOut<1, 3>::type_cell_data);
  out.add_data_vector(kind, "kind", DataOut<1, 3>::type_cell_data);
  out.build_patches();
  const std::string tmp = path + ".part";
  {
    std::ofstream f(tmp);
    if (!f) throw std::runtime_error("cannot write '" + tmp + "'");
    out.write_vtu(f);
    if (!f) throw std::runtime_error("error writing '" + tmp + "'");
  }
  commit(tmp, path);
}

}  // namespace bg::fem
