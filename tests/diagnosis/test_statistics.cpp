// The diagnosis's statistics against known answers:
// - the difference-based noise estimator on a smooth curve plus Gaussian noise of known
//   sigma (n = 2000: the MAD estimate's relative standard error is ~2 %, so 8 % is four
//   of them), also with a kink (a rupture drop) in the curve;
// - repeats: four curves 10 i offset by -3, -1,
//   1, 3: where the curve is low (i < 5) the scaling onto the mean leaves the offsets,
//   whose standard error of the mean is sd / 2 = sqrt(20 / 3) / 2; higher up the scaling
//   can only remove part of them (between 0 and that value); four curves that differ
//   only by a scale (specimen stiffness) have no scatter left, only the floor of 1e-3 of
//   the largest value;
// - locating: a 3-sigma bump over x in [40, 60] of 100 points is found there with its
//   sign and size, pure noise gives no range;
// - Levenberg-Marquardt on y = A exp(-x / tau) + noise: over 200 noisy data sets the
//   estimates scatter about the truth, the reported sigma matches their scatter within
//   15 % (200 samples: ~5 % standard error on a standard deviation), and the 95 %
//   intervals cover the truth in 88-99 % of them; a truth outside the box ends at the
//   bound; on a rough objective the speculative tries of two or three jobs give the
//   one-job fit to the bit.
// - the correlated model discrepancy: the whitened residual's chi^2 equals r^T C^-1 r by
//   Eigen's LDLT of the explicit covariance; over 400 realisations of correlated model
//   error (an Ornstein-Uhlenbeck process, exact AR(1) sampling) plus white noise, the
//   mean chi^2 is n (+- 4 standard errors, sqrt(2 n / 400)) and the window test flags a
//   range in at most 3 % of them, whereas the same error taken as independent per point
//   is flagged in more than a quarter (the reason for the correlated treatment).
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <random>

#include "diagnosis/least_squares_fit.hpp"
#include "diagnosis/residual_analysis.hpp"

using namespace bg::diagnosis;

namespace {
double normal(std::mt19937_64& g) {
  const double u1 = 1.0 - static_cast<double>(g() >> 11) / 9007199254740992.0;
  const double u2 = static_cast<double>(g() >> 11) / 9007199254740992.0;
  return std::sqrt(-2 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}
}  // namespace

TEST(Noise, DifferenceEstimatorRecoversSigma) {
  std::mt19937_64 g(5);
  std::vector<double> x, y, yk;
  const double sigma = 2.0;
  for (int i = 0; i < 2000; ++i) {
    const double xi = 0.01 * i + 0.003 * std::sin(i);  // slightly uneven spacing
    x.push_back(xi);
    const double e = sigma * normal(g);
    y.push_back(100 * std::sin(xi) + e);
    yk.push_back((xi < 12 ? 50 * xi : 0.0) + e);  // a rupture: force drops to zero
  }
  EXPECT_NEAR(difference_noise(x, y), sigma, 0.08 * sigma);
  EXPECT_NEAR(difference_noise(x, yk), sigma, 0.08 * sigma);
}

TEST(Noise, RepeatsGiveTheStandardErrorOfTheMean) {
  Recording r;
  r.file = "synthetic";
  r.control = "strain";
  r.channels = {"force"};
  for (double c : {-3.0, -1.0, 1.0, 3.0}) {
    Repeat rep;
    for (int i = 0; i < 30; ++i) {
      rep.x.push_back(0.001 * i);
      rep.y["force"].push_back(10.0 * i + c);  // max 293: the 1e-3 floor (0.29) stays below
    }
    r.repeats.push_back(rep);
  }
  const ObservedChannel o = observe(r, "force");
  ASSERT_EQ(o.x.size(), 30u);
  for (std::size_t i = 0; i < o.x.size(); ++i) {
    EXPECT_NEAR(o.y[i], 10.0 * i, 1e-9);
    const double sem = std::sqrt(20.0 / 3.0) / 2.0;
    if (i < 2) {
      EXPECT_NEAR(o.sigma[i], sem, 0.15 * sem) << i;  // the running median mixes in i up to 4
    } else {
      EXPECT_LE(o.sigma[i], 1.05 * sem) << i;
    }
  }
  EXPECT_EQ(o.repeats, 4);
  for (int k = 0; k < 4; ++k) {
    const double a = 0.9 + 0.05 * k;
    for (int i = 0; i < 30; ++i) r.repeats[k].y["force"][i] = a * 10.0 * i;
  }
  const ObservedChannel q = observe(r, "force");
  for (std::size_t i = 0; i < q.x.size(); ++i) EXPECT_NEAR(q.sigma[i], 1e-3 * 1.05 * 290.0, 1e-9) << i;
}

TEST(Locate, FindsABumpAndNothingInNoise) {
  std::mt19937_64 g(11);
  ObservedChannel c;
  c.name = "force";
  std::vector<double> m;
  for (int i = 0; i < 100; ++i) {
    c.x.push_back(i);
    m.push_back(100.0);
    c.y.push_back(100.0 + normal(g) + (i >= 40 && i <= 60 ? 3.0 : 0.0));
    c.sigma.push_back(1.0);
  }
  const auto r = locate(c, m);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].sign, 1);
  EXPECT_NEAR(r[0].x0, 40, 3.5);  // the window (5 points) blurs the edges by up to 2.5
  EXPECT_NEAR(r[0].x1, 60, 3.5);
  EXPECT_NEAR(r[0].relative, 0.03, 0.01);
  for (int i = 40; i <= 60; ++i) c.y[i] -= 3.0;
  EXPECT_TRUE(locate(c, m).empty());
}

TEST(LeastSquares, ExponentialDecayEstimatesAndIntervals) {
  const double A = 5.0, tau = 2.0, sigma = 0.05;
  std::vector<double> x;
  for (int i = 0; i < 50; ++i) x.push_back(0.1 * i);
  std::vector<FitParameter> p = {{"A", 1, 10, 3, false}, {"tau", 0.5, 8, 1, true}};
  FitSettings s;
  s.grid_points = 3;
  std::mt19937_64 g(3);
  const int N = 200;
  double sa = 0, saa = 0, st = 0, stt = 0, reported_a = 0, reported_t = 0;
  int cover = 0;
  for (int k = 0; k < N; ++k) {
    std::vector<double> y;
    for (double xi : x) y.push_back(A * std::exp(-xi / tau) + sigma * normal(g));
    const FitResult f = fit_least_squares(
        [&](const std::vector<double>& v) {
          std::vector<double> r;
          for (std::size_t i = 0; i < x.size(); ++i) r.push_back((y[i] - v[0] * std::exp(-x[i] / v[1])) / sigma);
          return r;
        },
        p, s);
    sa += f.value[0];
    saa += f.value[0] * f.value[0];
    st += f.value[1];
    stt += f.value[1] * f.value[1];
    reported_a += f.sigma[0] / N;
    reported_t += f.sigma[1] / N;
    cover += std::abs(f.value[0] - A) <= 1.96 * f.sigma[0];
    cover += std::abs(f.value[1] - tau) <= 1.96 * f.sigma[1];
  }
  const double ma = sa / N, mt = st / N;
  const double sda = std::sqrt(saa / N - ma * ma), sdt = std::sqrt(stt / N - mt * mt);
  EXPECT_NEAR(ma, A, 3 * sda / std::sqrt(N) + 1e-3);
  EXPECT_NEAR(mt, tau, 3 * sdt / std::sqrt(N) + 1e-3);
  EXPECT_NEAR(reported_a / sda, 1.0, 0.15);
  EXPECT_NEAR(reported_t / sdt, 1.0, 0.15);
  const double coverage = cover / (2.0 * N);
  EXPECT_GT(coverage, 0.88);
  EXPECT_LT(coverage, 0.99);
}

TEST(LeastSquares, SpeculativeTriesOnTwoJobsGiveTheOneJobFit) {
  // A rough objective (a line plus a deterministic ripple of short period in both
  // parameters, as a chaotic model's realisations): Levenberg-Marquardt's tries are
  // rejected now and then. On two and three jobs the next tries run side by side and the
  // ones after an accepted try are discarded, so the fit must be the one-job fit to the
  // bit, with every point the one-job fit evaluated among its own, and more evaluations
  // (the discarded tries).
  std::vector<FitParameter> p = {{"a", 0, 4, 1, false}, {"b", -1, 1, 0, false}};
  auto fit = [&](int jobs, std::vector<std::vector<double>>& points) {
    std::mutex m;
    FitSettings s;
    s.grid_points = 3;
    s.jobs = jobs;
    return fit_least_squares(
        [&](const std::vector<double>& v) {
          {
            std::lock_guard<std::mutex> l(m);
            points.push_back(v);
          }
          std::vector<double> r;
          for (int i = 0; i < 20; ++i)
            r.push_back((2.3 * i + 0.4 - v[0] * i - v[1]) / 0.5 + std::sin(300 * v[0] + 500 * v[1] + i));
          return r;
        },
        p, s);
  };
  std::vector<std::vector<double>> serial_points;
  const FitResult one = fit(1, serial_points);
  EXPECT_NEAR(one.value[0], 2.3, 0.05);  // the ripple's pull: ~0.01 (sigma 0.5 / ~sqrt(sum i^2))
  for (int jobs : {2, 3}) {
    std::vector<std::vector<double>> points;
    const FitResult f = fit(jobs, points);
    EXPECT_EQ(f.value, one.value) << jobs << " jobs";
    EXPECT_EQ(f.chi2, one.chi2) << jobs << " jobs";
    EXPECT_EQ(f.sigma, one.sigma) << jobs << " jobs";
    EXPECT_GT(f.evaluations, one.evaluations) << jobs << " jobs";
    for (const auto& q : serial_points)
      EXPECT_NE(std::find(points.begin(), points.end(), q), points.end()) << jobs << " jobs: a point of the one-job fit not evaluated";
  }
}

TEST(LeastSquares, AnUnconstrainedParameterIsReportedAsSuch) {
  // b has no effect on the residual: its standard error is that of a uniform spread
  // over its range, (upper - lower) / sqrt(12), not zero
  const FitResult f = fit_least_squares(
      [](const std::vector<double>& v) {
        std::vector<double> r;
        for (int i = 0; i < 10; ++i) r.push_back(2.0 * i - v[0] * i);
        return r;
      },
      {{"a", 0, 4, 1, false}, {"b", 0, 6, 1, false}});
  EXPECT_NEAR(f.value[0], 2.0, 1e-6);
  EXPECT_NEAR(f.sigma[1], 6.0 / std::sqrt(12.0), 1e-9);
}

TEST(LeastSquares, StaysInsideItsBox) {
  // truth a = 3 outside [0, 2]: the fit ends at the upper bound
  const FitResult f = fit_least_squares(
      [](const std::vector<double>& v) {
        std::vector<double> r;
        for (int i = 0; i < 10; ++i) r.push_back(3.0 * i - v[0] * i);
        return r;
      },
      {{"a", 0, 2, 1, false}});
  EXPECT_NEAR(f.value[0], 2.0, 1e-9);
}

TEST(LeastSquares, NoStepsIsTheBestStartAlone) {
  // max_iterations 0 without the covariance: the starting grid and the extra starts are
  // evaluated (here a grid of 4 in a, b at its start, and one extra start) and nothing
  // else, the best of them returned: for a candidate each value of which is another
  // preparation (CandidateSpec::grid_only), where a Jacobian would be two more
  int calls = 0;
  FitSettings s;
  s.grid_points = 4;
  s.max_iterations = 0;
  s.covariance = false;
  s.extra_starts = {{1.9, 0.5}};
  const FitResult f = fit_least_squares(
      [&](const std::vector<double>& v) {
        ++calls;
        std::vector<double> r;
        for (int i = 0; i < 10; ++i) r.push_back(2.0 * i - v[0] * i + v[1] - 0.5);
        return r;
      },
      {{"a", 0, 4, 1, false, true}, {"b", 0, 1, 0.3, false, false}}, s);
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(f.evaluations, 5);
  EXPECT_NEAR(f.value[0], 1.9, 1e-12);  // the extra start beats the grid's 0.5, 1.5, 2.5, 3.5
  EXPECT_NEAR(f.value[1], 0.5, 1e-12);
  EXPECT_EQ(f.sigma, std::vector<double>(2, 0.0));
}

namespace {
// n points on [0, 1], white noise sigma_w, correlated error of sd s and length l
ObservedChannel ou_channel(std::mt19937_64& g, int n, double sw, double s, double l, std::vector<double>& truth_model) {
  ObservedChannel c;
  c.name = "force";
  double e = s * normal(g);
  for (int i = 0; i < n; ++i) {
    const double x = static_cast<double>(i) / (n - 1);
    if (i > 0) {
      const double rho = std::exp(-(x - c.x.back()) / l);
      e = rho * e + s * std::sqrt(1 - rho * rho) * normal(g);  // exact OU step
    }
    c.x.push_back(x);
    truth_model.push_back(10.0 * x);
    c.y.push_back(10.0 * x + e + sw * normal(g));
    c.sigma.push_back(sw);
  }
  c.noise = sw;
  return c;
}
}  // namespace

TEST(ModelDiscrepancy, WhitenedChiSquareIsTheGeneralisedOne) {
  std::mt19937_64 g(3);
  std::vector<double> m;
  ObservedChannel c = ou_channel(g, 40, 0.2, 1.0, 0.3, m);
  set_model_discrepancy(c, 1.0, 0.3);
  const int n = 40;
  Eigen::MatrixXd C(n, n);
  Eigen::VectorXd r(n);
  for (int i = 0; i < n; ++i) {
    r(i) = c.y[i] - m[i];
    for (int j = 0; j < n; ++j) C(i, j) = std::exp(-std::abs(c.x[i] - c.x[j]) / 0.3) + (i == j ? 0.04 : 0.0);
  }
  const double want = r.dot(C.ldlt().solve(r));
  EXPECT_NEAR(chi_square(c, m), want, 1e-9 * want);
  // without a discrepancy: the plain sum
  ObservedChannel w = c;
  w.cholesky.clear();
  double plain = 0;
  for (int i = 0; i < n; ++i) plain += std::pow((c.y[i] - m[i]) / 0.2, 2);
  EXPECT_NEAR(chi_square(w, m), plain, 1e-9 * plain);
  EXPECT_THROW(set_model_discrepancy(c, -1.0, 0.3), std::invalid_argument);
}

TEST(ModelDiscrepancy, CorrelatedErrorIsNotAMismatchWhenDeclared) {
  std::mt19937_64 g(11);
  const int n = 100, runs = 400;
  double chi = 0;
  int flagged_declared = 0, flagged_white = 0;
  for (int k = 0; k < runs; ++k) {
    std::vector<double> m;
    ObservedChannel c = ou_channel(g, n, 0.1, 1.0, 0.25, m);
    ObservedChannel white = c;
    set_model_discrepancy(c, 1.0, 0.25);
    set_model_discrepancy(white, 1.0, 0.0);  // the same error taken as independent per point
    chi += chi_square(c, m);
    flagged_declared += !locate(c, m, 4.0).empty();
    flagged_white += !locate(white, m, 4.0).empty();
  }
  EXPECT_NEAR(chi / runs, n, 4 * std::sqrt(2.0 * n / runs));
  EXPECT_LE(flagged_declared, runs * 3 / 100);
  EXPECT_GE(flagged_white, runs / 4);
  std::printf("[ info ] correlated model error flagged: declared %d/%d, as white noise %d/%d\n", flagged_declared,
              runs, flagged_white, runs);
}
