// Stable time step of the current contact network (System::stable_time_step).
//
// The single-contact estimate (critical_time_step, PFC3D's) ignores that a body in a
// dense bed sits on many springs at once and that a tangential spring turns the body as
// well as pushing it: in a settled pile of frictional spheres the fastest mode is ~5x
// faster than sqrt(k/m) (measured: a 250-sphere pile, kn = ks = 1e7 N/m, r = 10 mm,
// single-contact estimate 2.1e-5 s, chatters at 5e-6 s with local damping 0.7, calm at
// 4e-6 s). Here the linearised equations of motion of the touching network,
//   M q'' = -K q,   q = (u, theta) per free body (6 DOF),
// are used: each contact adds the spring K_c = kn n n^T + ks (I - n n^T) acting on the
// relative displacement of the two contact points, u_a + theta_a x rho_a - (same for b),
// rho the arm from the body's centre of mass to the contact point (walls and fixed bodies
// do not move), plus the rolling spring kr on the tangential relative rotation when the
// model has one; intact parallel bonds add kn A, ks A, kn I and ks J springs; contacts
// of external force sources (the FE ribs) are springs to ground, like walls. The
// largest eigenvalue omega_max^2 of M^-1 K comes from Lanczos
// iterations on the symmetric M^-1/2 K M^-1/2 (extreme Ritz values converge first;
// no re-orthogonalisation is needed for the largest one).
// Central differences are stable for omega dt < 2 (e.g. Belytschko, Liu & Moran,
// Nonlinear Finite Elements, 2000, sec. 6.2); a viscous modal damping ratio xi lowers the
// bound to 2 (sqrt(1 + xi^2) - xi) / omega; Cundall's local damping multiplies a force
// that opposes the motion by (1 + alpha), i.e. the stiffness of an oscillation by up to
// (1 + alpha): dt_stable = 2 (sqrt(1 + xi^2) - xi) / (omega_max sqrt(1 + alpha)).
#include <Eigen/Eigenvalues>
#include <cmath>
#include <random>

#include "system.hpp"

namespace bg::dem {

namespace {
struct Spring {
  int a, b;       // bodies (-1: immovable)
  Vec3 ra, rb;    // arms from the centres of mass to the contact point
  Vec3 n;
  double kn = 0.0, ks = 0.0, kr = 0.0;  // kr: rolling (tangential relative rotation)
  double kt = 0.0;  // twisting (normal relative rotation), parallel bonds
};
}  // namespace

double System::stable_time_step(int iterations) const {
  const int nb = static_cast<int>(body_m_.size());
  // Immovable bodies (fixed) drop out of the system.
  auto movable = [&](int b) { return b >= 0 && !body_fixed_[b]; };
  std::vector<Spring> springs;
  auto model_k = [&](int model, double r_eff, double& kn, double& ks, double& kr) {
    const ContactModel& m = *models_[model];
    m.linear_stiffness(kn, ks);
    kr = m.max_rolling_stiffness_per_r2() * r_eff * r_eff;
  };
  // The geometry of a spring between spheres i and j at their contact point; false when
  // neither body moves (or the centres coincide).
  auto pair_spring = [&](int i, int j, Spring& s) {
    const int a = sph_body_[i], b = sph_body_[j];
    if (!movable(a) && !movable(b)) return false;
    const Vec3 d = sph_x_[j] - sph_x_[i];
    const double dist = d.norm();
    if (dist == 0.0) return false;
    s.a = movable(a) ? a : -1;
    s.b = movable(b) ? b : -1;
    s.n = d / dist;
    const double ov = sph_r_[i] + sph_r_[j] - dist;
    const Vec3 c = sph_x_[i] + (sph_r_[i] - 0.5 * ov) * s.n;
    s.ra = c - body_x_[a];
    s.rb = c - body_x_[b];
    return true;
  };
  double xi = 0.0;
  for (const auto& m : models_) xi = std::max(xi, m->max_damping_ratio());
  for (std::size_t p = 0; p < nl_.pi.size(); ++p) {
    if (!nl_.ptouch[p]) continue;
    const int i = nl_.pi[p], j = nl_.pj[p];
    Spring s;
    if (!pair_spring(i, j, s)) continue;
    model_k(pair_model(sph_body_[i], sph_body_[j]), sph_r_[i] * sph_r_[j] / (sph_r_[i] + sph_r_[j]), s.kn, s.ks, s.kr);
    springs.push_back(s);
  }
  for (std::size_t c = 0; c < nl_.ws.size(); ++c) {
    if (!nl_.wtouch[c]) continue;
    const int sp = nl_.ws[c], a = sph_body_[sp];
    if (!movable(a)) continue;
    const Wall& w = walls_[nl_.ww[c]];
    Spring s;
    double ov;
    if (!w.touch(sph_x_[sp], sph_r_[sp], s.n, ov, true)) continue;
    s.a = a;
    s.b = -1;
    s.ra = sph_x_[sp] + (sph_r_[sp] - 0.5 * ov) * s.n - body_x_[a];
    s.rb = Vec3::Zero();
    model_k(wall_model(w, a), sph_r_[sp], s.kn, s.ks, s.kr);
    springs.push_back(s);
  }
  // Contacts of external force sources (the FE grid's ribs): springs to ground, as walls.
  if (external_) {
    std::vector<ExternalForces::GroundSpring> ground;
    external_->ground_springs(ground);
    for (const auto& g : ground) {
      const int a = sph_body_[g.sphere];
      if (!movable(a)) continue;
      Spring s;
      s.a = a;
      s.b = -1;
      s.n = g.normal;
      s.ra = g.point - body_x_[a];
      s.rb = Vec3::Zero();
      s.kn = g.kn;
      s.ks = g.ks;
      springs.push_back(s);
    }
  }
  // Intact parallel bonds: kn A, ks A on the relative displacement, kn I on the
  // tangential and ks J on the normal relative rotation (added to a contact at the
  // same place, as the bond acts alongside it).
  for (const BondState& b : bonds_) {
    if (b.broken) continue;
    Spring s;
    if (!pair_spring(b.i, b.j, s)) continue;
    const BondGeometry g = bond_geometry(b.radius);
    const ParallelBondParameters& p = bond_types_[b.type];
    s.kn = p.kn * g.area;
    s.ks = p.ks * g.area;
    s.kr = p.kn * g.inertia;
    s.kt = p.ks * g.polar;
    springs.push_back(s);
  }
  if (springs.empty()) return critical_time_step();

  // Scaling M^-1/2 per DOF: 1/sqrt(m) for u; for theta the inverse square root of the
  // world inertia tensor, R diag(1/sqrt(I_k)) R^T (symmetric).
  std::vector<Mat3> irs(nb);
  std::vector<double> mrs(nb);
  for (int b = 0; b < nb; ++b) {
    const Mat3 R = body_q_[b].toRotationMatrix();
    irs[b] = R * body_i_[b].cwiseInverse().cwiseSqrt().asDiagonal() * R.transpose();
    mrs[b] = movable(b) ? 1.0 / std::sqrt(body_m_[b]) : 0.0;
    if (!movable(b)) irs[b].setZero();
  }
  using VecX = Eigen::VectorXd;
  const int n = 6 * nb;
  auto apply = [&](const VecX& y, VecX& out) {  // out = M^-1/2 K M^-1/2 y
    VecX x(n);
    for (int b = 0; b < nb; ++b) {
      x.segment<3>(6 * b) = mrs[b] * y.segment<3>(6 * b);
      x.segment<3>(6 * b + 3) = irs[b] * y.segment<3>(6 * b + 3);
    }
    VecX f = VecX::Zero(n);
    for (const Spring& s : springs) {
      Vec3 rel = Vec3::Zero(), rot = Vec3::Zero();
      if (s.a >= 0) {
        rel += x.segment<3>(6 * s.a) + x.segment<3>(6 * s.a + 3).cross(s.ra);
        rot += x.segment<3>(6 * s.a + 3);
      }
      if (s.b >= 0) {
        rel -= x.segment<3>(6 * s.b) + x.segment<3>(6 * s.b + 3).cross(s.rb);
        rot -= x.segment<3>(6 * s.b + 3);
      }
      const double rn = rel.dot(s.n);
      const Vec3 fc = s.kn * rn * s.n + s.ks * (rel - rn * s.n);  // force on b (= -on a)
      Vec3 mr = Vec3::Zero();
      if (s.kr > 0) mr = s.kr * (rot - rot.dot(s.n) * s.n);   // rolling / bending
      if (s.kt > 0) mr += s.kt * rot.dot(s.n) * s.n;           // twisting
      if (s.a >= 0) {
        f.segment<3>(6 * s.a) += fc;
        f.segment<3>(6 * s.a + 3) += s.ra.cross(fc) + mr;
      }
      if (s.b >= 0) {
        f.segment<3>(6 * s.b) -= fc;
        f.segment<3>(6 * s.b + 3) -= s.rb.cross(fc) + mr;
      }
    }
    out.resize(n);
    for (int b = 0; b < nb; ++b) {
      out.segment<3>(6 * b) = mrs[b] * f.segment<3>(6 * b);
      out.segment<3>(6 * b + 3) = irs[b] * f.segment<3>(6 * b + 3);
    }
  };
  // Lanczos from a fixed pseudo-random start (reproducible).
  std::mt19937_64 g(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX v(n), v_prev = VecX::Zero(n), w;
  for (int k = 0; k < n; ++k) v[k] = u(g);
  v.normalize();
  std::vector<double> alpha, beta;
  double b_prev = 0.0;
  const int m = std::min(iterations, n);
  for (int k = 0; k < m; ++k) {
    apply(v, w);
    const double a = v.dot(w);
    w -= a * v + b_prev * v_prev;
    alpha.push_back(a);
    const double bn = w.norm();
    if (bn < 1e-12 * std::abs(a) || k == m - 1) break;
    beta.push_back(bn);
    v_prev = v;
    v = w / bn;
    b_prev = bn;
  }
  const int t = static_cast<int>(alpha.size());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(t, t);
  for (int k = 0; k < t; ++k) {
    T(k, k) = alpha[k];
    if (k + 1 < t) T(k, k + 1) = T(k + 1, k) = beta[k];
  }
  const double lmax = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(T).eigenvalues().maxCoeff();
  if (!(lmax > 0)) return critical_time_step();
  const double omega = std::sqrt(lmax);
  return 2.0 * (std::sqrt(1.0 + xi * xi) - xi) /
         (omega * std::sqrt(1.0 + settings_.local_damping));
}

}  // namespace bg::dem
