#include "least_squares_fit.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace bg::diagnosis {

void parallel_for(int n, int jobs, const std::function<void(int)>& fn) {
  const int nt = std::max(1, std::min(jobs, n));
  if (nt == 1) {
    for (int i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<int> next{0};
  std::exception_ptr err;
  std::mutex em;
  std::vector<std::thread> pool;
  for (int t = 0; t < nt; ++t)
    pool.emplace_back([&] {
      for (int i; (i = next++) < n;) {
        try {
          fn(i);
        } catch (...) {
          std::lock_guard<std::mutex> l(em);
          if (!err) err = std::current_exception();
        }
      }
    });
  for (auto& th : pool) th.join();
  if (err) std::rethrow_exception(err);
}

namespace {
struct Mapper {
  const std::vector<FitParameter>& p;
  double to_p(int k, double u) const {
    u = std::clamp(u, 0.0, 1.0);
    const auto& q = p[k];
    return q.log_scale ? q.lower * std::pow(q.upper / q.lower, u) : q.lower + u * (q.upper - q.lower);
  }
  double to_u(int k, double v) const {
    const auto& q = p[k];
    const double u = q.log_scale ? std::log(v / q.lower) / std::log(q.upper / q.lower) : (v - q.lower) / (q.upper - q.lower);
    return std::clamp(u, 0.0, 1.0);
  }
  double dp_du(int k, double u) const {
    const auto& q = p[k];
    return q.log_scale ? to_p(k, u) * std::log(q.upper / q.lower) : q.upper - q.lower;
  }
};
}  // namespace

FitResult fit_least_squares(const ResidualFunction& f, const std::vector<FitParameter>& p, const FitSettings& s) {
  const int k = static_cast<int>(p.size());
  for (const auto& q : p)
    if (!(q.upper > q.lower) || (q.log_scale && !(q.lower > 0)))
      throw std::invalid_argument("fit: parameter '" + q.name + "' has an empty or invalid range");
  Mapper map{p};
  std::map<std::vector<long long>, std::vector<double>> cache;
  std::mutex cm;
  int evals = 0;
  auto eval = [&](const Eigen::VectorXd& u) {
    std::vector<long long> key(k);
    std::vector<double> v(k);
    for (int i = 0; i < k; ++i) {
      key[i] = std::llround(std::clamp(u[i], 0.0, 1.0) * 1e12);
      v[i] = map.to_p(i, u[i]);
    }
    {
      std::lock_guard<std::mutex> l(cm);
      const auto it = cache.find(key);
      if (it != cache.end()) return it->second;
    }
    std::vector<double> r = f(v);
    for (double& x : r)
      if (!std::isfinite(x)) x = 1e6;
    std::lock_guard<std::mutex> l(cm);
    ++evals;
    cache[key] = r;
    return r;
  };
  auto chi2 = [](const std::vector<double>& r) {
    double c = 0;
    for (double x : r) c += x * x;
    return c;
  };
  // starting grid
  std::vector<Eigen::VectorXd> starts;
  if (s.grid_points <= 1 || k == 0) {
    Eigen::VectorXd u(k);
    for (int i = 0; i < k; ++i) u[i] = map.to_u(i, p[i].start);
    starts.push_back(u);
  } else {
    const int g = s.grid_points;
    std::vector<int> dims;
    for (int i = 0; i < k; ++i)
      if (p[i].grid) dims.push_back(i);
    int total = 1;
    for (std::size_t d = 0; d < dims.size(); ++d) total *= g;
    for (int c = 0; c < total; ++c) {
      Eigen::VectorXd u(k);
      for (int i = 0; i < k; ++i) u[i] = map.to_u(i, p[i].start);
      int rest = c;
      for (int i : dims) {
        u[i] = (rest % g + 0.5) / g;
        rest /= g;
      }
      starts.push_back(u);
    }
  }
  for (const auto& v : s.extra_starts) {
    if (static_cast<int>(v.size()) != k) throw std::invalid_argument("fit: an extra start of the wrong size");
    Eigen::VectorXd u(k);
    for (int i = 0; i < k; ++i) u[i] = map.to_u(i, std::clamp(v[i], p[i].lower, p[i].upper));
    starts.push_back(u);
  }
  std::vector<double> start_chi(starts.size());
  parallel_for(static_cast<int>(starts.size()), s.jobs, [&](int i) { start_chi[i] = chi2(eval(starts[i])); });
  Eigen::VectorXd u = starts[std::min_element(start_chi.begin(), start_chi.end()) - start_chi.begin()];
  std::vector<double> r = eval(u);
  double c = chi2(r);
  const int n = static_cast<int>(r.size());
  auto jacobian = [&](const Eigen::VectorXd& at) {
    Eigen::MatrixXd J(n, k);
    const std::vector<double> r0 = eval(at);
    parallel_for(k, s.jobs, [&](int j) {
      Eigen::VectorXd v = at;
      double h = s.fd_step;
      if (v[j] + h > 1.0) h = -h;
      v[j] += h;
      const std::vector<double> r1 = eval(v);
      for (int i = 0; i < n; ++i) J(i, j) = (r1[i] - r0[i]) / h;
    });
    return J;
  };
  double lambda = 1e-2;
  const bool steps = s.max_iterations > 0;  // else the best start, and a Jacobian only for the covariance
  Eigen::MatrixXd J = k > 0 && steps ? jacobian(u) : Eigen::MatrixXd(n, 0);
  Eigen::VectorXd j_at = u;
  for (int it = 0; it < s.max_iterations && k > 0; ++it) {
    const Eigen::Map<const Eigen::VectorXd> rv(r.data(), n);
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * rv;
    bool improved = false;
    auto trial = [&](double lam) {
      Eigen::MatrixXd M = A;
      for (int i = 0; i < k; ++i) M(i, i) += lam * std::max(A(i, i), 1e-12);
      const Eigen::VectorXd du = -M.ldlt().solve(g);
      return Eigen::VectorXd((u + du).cwiseMax(0.0).cwiseMin(1.0));
    };
    // Up to eight tries, lambda growing fourfold after each rejected one. With several jobs
    // the next tries are run side by side, speculatively: they are taken in order, and those
    // after an accepted one are discarded, so the fit is the one-job fit, in less wall time.
    for (int tries = 0; tries < 8 && !improved;) {
      std::vector<Eigen::VectorXd> batch;
      bool tiny = false;
      for (double lam = lambda; static_cast<int>(batch.size()) < std::max(1, s.jobs) && tries + static_cast<int>(batch.size()) < 8;
           lam *= 4) {
        Eigen::VectorXd un = trial(lam);
        if ((un - u).norm() < 1e-10) {
          tiny = true;
          break;
        }
        batch.push_back(std::move(un));
      }
      std::vector<std::vector<double>> rb(batch.size());
      parallel_for(static_cast<int>(batch.size()), s.jobs, [&](int q) { rb[q] = eval(batch[q]); });
      bool accepted = false;
      for (std::size_t q = 0; q < batch.size() && !accepted; ++q, ++tries) {
        const double cn = chi2(rb[q]);
        if (cn < c) {
          const double gain = (c - cn) / std::max(c, 1e-300);
          u = batch[q];
          r = rb[q];
          c = cn;
          lambda = std::max(1e-7, lambda / 3);
          improved = gain > s.relative_tolerance;
          accepted = true;
        } else {
          lambda *= 4;
        }
      }
      if (accepted || tiny) break;
    }
    if (!improved) break;
    J = jacobian(u);
    j_at = u;
  }
  if (k > 0 && s.covariance && (!steps || (j_at - u).norm() > 0)) J = jacobian(u);  // the covariance needs J at the optimum
  FitResult out;
  out.points = n;
  out.chi2 = c;
  out.residual = r;
  out.value.resize(k);
  out.sigma.assign(k, 0.0);
  out.covariance = Eigen::MatrixXd::Zero(k, k);
  for (int i = 0; i < k; ++i) out.value[i] = map.to_p(i, u[i]);
  if (k > 0 && s.covariance) {
    const Eigen::MatrixXd A = J.transpose() * J;
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::VectorXd sv = svd.singularValues();
    // a direction the data do not constrain gets the variance of a uniform spread over
    // the box (1/12 in u), not zero: such a parameter is reported as undetermined
    Eigen::MatrixXd cov_u = Eigen::MatrixXd::Zero(k, k);
    for (int i = 0; i < k; ++i) {
      const double var = sv[i] > 1e-10 * sv[0] && sv[i] > 0 ? std::min(1.0 / sv[i], 1.0 / 12.0) : 1.0 / 12.0;
      cov_u += var * svd.matrixV().col(i) * svd.matrixV().col(i).transpose();
    }
    if (n > k) cov_u *= std::max(1.0, c / (n - k));
    Eigen::VectorXd D(k);
    for (int i = 0; i < k; ++i) D[i] = map.dp_du(i, u[i]);
    out.covariance = D.asDiagonal() * cov_u * D.asDiagonal();
    for (int i = 0; i < k; ++i) out.sigma[i] = std::sqrt(std::max(0.0, out.covariance(i, i)));
  }
  out.evaluations = evals;
  return out;
}

}  // namespace bg::diagnosis
