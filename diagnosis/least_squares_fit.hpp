// Bounded nonlinear least squares for fitting a model's parameters to a recording
// (plain C++ + Eigen): minimise chi^2(p) = sum_i r_i(p)^2 with r_i = (y_i - m_i(p)) /
// sigma_i, each parameter within [lower, upper].
//
// Parameters are mapped to u in [0, 1] (linearly, or logarithmically for a parameter
// spanning decades). A coarse grid of `grid_points`^k starts (and any extra starts) is
// evaluated first (the objective of a rupture or a slack is not convex), then Levenberg-Marquardt (Marquardt
// 1963; Nocedal & Wright 2006, sec. 10.3) from the best of them: forward-difference
// Jacobian in u (step `fd_step`, 1e-3 by default, taken inwards at a bound), the damped normal equations
// (J^T J + lambda diag(J^T J)) du = -J^T r, steps projected onto the box.
// Uncertainty: cov(u) = (J^T J)^-1 (pseudo-inverse), scaled by max(1, chi^2 / (n - k))
// when the residual is larger than the noise, mapped to p by the Jacobian of u -> p.
// Evaluations are cached, and the grid and the Jacobian's columns run on `jobs` threads;
// so do successive Levenberg-Marquardt tries (lambda, 4 lambda, ...), speculatively: taken in
// order, those after an accepted one discarded, so the fit does not depend on `jobs`.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace bg::diagnosis {

struct FitParameter {
  std::string name;
  double lower = 0.0, upper = 1.0;
  double start = 0.5;      ///< used when grid_points <= 1
  bool log_scale = false;  ///< map logarithmically (lower > 0)
  bool grid = true;        ///< part of the starting grid (else it starts at `start`)
};

struct FitSettings {
  int grid_points = 5;     ///< per parameter, for the starting grid (<= 1: start only)
  int max_iterations = 40;
  double relative_tolerance = 1e-6;  ///< stop when chi^2 improves less than this
  int jobs = 1;            ///< threads for independent evaluations
  double fd_step = 1e-3;   ///< finite-difference step in u (fraction of the range)
  /// More starting points (parameter vectors, clamped to the box), evaluated with the
  /// grid: e.g. grid points with the other parameters moved along their valley
  std::vector<std::vector<double>> extra_starts;
  /// The covariance (a Jacobian at the optimum, one run per parameter); off where only
  /// the optimum is wanted (a profile's inner refits): sigma and covariance then zero
  bool covariance = true;
  // (max_iterations 0 and covariance false: the best of the starting points alone, no
  // Jacobian evaluated)
};

struct FitResult {
  std::vector<double> value, sigma;  ///< fitted parameters and their standard errors
  Eigen::MatrixXd covariance;
  double chi2 = 0.0;
  int evaluations = 0;
  int points = 0;
  std::vector<double> residual;  ///< r at the optimum
};

/// f(p) returns the weighted residuals r_i (NaN entries count as a large miss).
using ResidualFunction = std::function<std::vector<double>(const std::vector<double>& p)>;

FitResult fit_least_squares(const ResidualFunction& f, const std::vector<FitParameter>& p,
                            const FitSettings& s = {});

/// Runs fn(0..n-1) on up to `jobs` threads.
void parallel_for(int n, int jobs, const std::function<void(int)>& fn);

}  // namespace bg::diagnosis
