#include "residual_analysis.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace bg::diagnosis {

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t k = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  double m = v[k];
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), v.begin() + static_cast<long>(k)));
  return m;
}
}  // namespace

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double xq) {
  if (x.empty() || xq < x.front() || xq > x.back()) return std::numeric_limits<double>::quiet_NaN();
  const auto it = std::upper_bound(x.begin(), x.end(), xq);
  if (it == x.end()) return y.back();
  const std::size_t j = static_cast<std::size_t>(it - x.begin());
  if (j == 0) return y.front();
  const double t = (xq - x[j - 1]) / (x[j] - x[j - 1]);
  return y[j - 1] + t * (y[j] - y[j - 1]);
}

double difference_noise(const std::vector<double>& x, const std::vector<double>& y) {
  std::vector<double> e;
  for (std::size_t i = 1; i + 1 < x.size(); ++i) {
    if (!std::isfinite(y[i - 1]) || !std::isfinite(y[i]) || !std::isfinite(y[i + 1])) continue;
    const double h = x[i + 1] - x[i - 1];
    const double a = (x[i + 1] - x[i]) / h, b = (x[i] - x[i - 1]) / h;
    e.push_back(std::abs(a * y[i - 1] + b * y[i + 1] - y[i]) / std::sqrt(a * a + b * b + 1));
  }
  const double mad = 1.4826 * median(e);
  if (mad > 0 || e.empty()) return mad;
  // more than half of the second differences exactly zero (quantised or flat data): the
  // RMS of the pseudo-residuals instead
  double q = 0.0;
  for (double v : e) q += v * v;
  return std::sqrt(q / static_cast<double>(e.size()));
}

ObservedChannel observe(const Recording& r, const std::string& name, double x0, double x1) {
  if (std::find(r.channels.begin(), r.channels.end(), name) == r.channels.end())
    throw std::invalid_argument("recording '" + r.file + "' has no channel '" + name + "'");
  ObservedChannel c;
  c.name = name;
  c.repeats = static_cast<int>(r.repeats.size());
  double lo = x0, hi = x1;
  for (const auto& rep : r.repeats) {
    lo = std::max(lo, rep.x.front());
    hi = std::min(hi, rep.x.back());
  }
  const Repeat& first = r.repeats.front();
  double ymax = 0.0;
  for (const auto& rep : r.repeats)
    for (double v : rep.y.at(name))
      if (std::isfinite(v)) ymax = std::max(ymax, std::abs(v));
  const double floor = ymax > 0 ? 1e-3 * ymax : 1e-12;  // an all-zero channel still divides
  std::vector<double> within;  // each repeat's own difference noise
  for (const auto& rep : r.repeats) within.push_back(difference_noise(rep.x, rep.y.at(name)));
  const double within_noise = median(within);
  std::vector<std::vector<double>> at;  // per kept point: the repeats' values
  for (std::size_t i = 0; i < first.x.size(); ++i) {
    const double x = first.x[i];
    if (x < lo - 1e-15 || x > hi + 1e-15) continue;
    std::vector<double> v;
    for (const auto& rep : r.repeats) {
      const double yi = interpolate(rep.x, rep.y.at(name), x);
      if (std::isfinite(yi)) v.push_back(yi);
    }
    if (v.size() != r.repeats.size()) continue;  // a missing value in some repeat
    double mean = 0.0;
    for (double yi : v) mean += yi;
    mean /= static_cast<double>(v.size());
    c.x.push_back(x);
    c.y.push_back(mean);
    at.push_back(v);
  }
  // Specimen-to-specimen stiffness scatter scales a repeat's whole curve, and the
  // baseline's own refit (modulus, spring) absorbs a scale: the point scatter that a
  // difference of shape must beat is the repeats' after each is scaled onto the mean
  // (least squares, a_r = sum y_r m / sum m^2).
  const std::size_t R = r.repeats.size();
  std::vector<double> scale(R, 1.0);
  if (R > 1) {
    for (std::size_t k = 0; k < R; ++k) {
      double num = 0, den = 0;
      for (std::size_t i = 0; i < at.size(); ++i) {
        num += at[i][k] * c.y[i];
        den += c.y[i] * c.y[i];
      }
      if (den > 0 && num > 0) scale[k] = num / den;
    }
  }
  for (std::size_t i = 0; i < at.size(); ++i) {
    double s = within_noise;
    if (R > 1) {
      double mean = 0.0;
      for (std::size_t k = 0; k < R; ++k) mean += at[i][k] / scale[k];
      mean /= static_cast<double>(R);
      double var = 0.0;
      for (std::size_t k = 0; k < R; ++k) var += (at[i][k] / scale[k] - mean) * (at[i][k] / scale[k] - mean);
      s = std::sqrt(var / static_cast<double>(R - 1));
      s = std::max(s, within_noise) / std::sqrt(static_cast<double>(R));
    }
    c.sigma.push_back(std::max(s, floor));
  }
  if (c.x.size() < 5)
    throw std::invalid_argument("recording '" + r.file + "': channel '" + name + "' has " + std::to_string(c.x.size()) +
                                " points in the compared range; at least 5 are needed");
  if (c.repeats > 1) {
    // The scatter at single points is itself uncertain (R - 1 degrees of freedom): use a
    // running median over 9 points, so one quiet point does not dominate chi^2.
    std::vector<double> sm(c.sigma.size());
    for (std::size_t i = 0; i < c.sigma.size(); ++i) {
      const std::size_t a = i >= 4 ? i - 4 : 0, b = std::min(c.sigma.size(), i + 5);
      sm[i] = median(std::vector<double>(c.sigma.begin() + static_cast<long>(a), c.sigma.begin() + static_cast<long>(b)));
    }
    c.sigma = sm;
  }
  c.noise = median(c.sigma);
  c.noise_source = c.repeats > 1 ? "scatter of " + std::to_string(c.repeats) + " repeats" : "difference estimator";
  return c;
}

namespace {
using RowMajorMap = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
}  // namespace

void set_model_discrepancy(ObservedChannel& c, double s, double l) {
  if (!(s >= 0) || !(l >= 0)) throw std::invalid_argument("model discrepancy: scatter and length must be >= 0");
  c.model_sigma = s;
  c.correlation_length = l;
  c.cholesky.clear();
  if (s == 0.0) return;
  if (l == 0.0) {
    for (double& sg : c.sigma) sg = std::sqrt(sg * sg + s * s);
    c.noise = std::sqrt(c.noise * c.noise + s * s);
    return;
  }
  const Eigen::Index n = static_cast<Eigen::Index>(c.x.size());
  Eigen::MatrixXd C(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      C(i, j) = s * s * std::exp(-std::abs(c.x[i] - c.x[j]) / l) + (i == j ? c.sigma[i] * c.sigma[i] : 0.0);
  const Eigen::LLT<Eigen::MatrixXd> llt(C);
  if (llt.info() != Eigen::Success) throw std::runtime_error("model discrepancy: covariance not positive definite");
  c.cholesky.resize(static_cast<std::size_t>(n * n));
  RowMajorMap(c.cholesky.data(), n, n) = llt.matrixL();
}

std::vector<double> whitened_residual(const ObservedChannel& c, const std::vector<double>& m) {
  const std::size_t n = c.x.size();
  std::vector<double> r(n);
  bool bad = false;
  for (std::size_t i = 0; i < n; ++i) {
    bad = bad || !std::isfinite(m[i]);
    r[i] = c.y[i] - m[i];
  }
  if (bad) return std::vector<double>(n, std::numeric_limits<double>::quiet_NaN());
  if (c.cholesky.empty()) {
    for (std::size_t i = 0; i < n; ++i) r[i] /= c.sigma[i];
    return r;
  }
  const Eigen::Index k = static_cast<Eigen::Index>(n);
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> L(c.cholesky.data(),
                                                                                                   k, k);
  Eigen::Map<Eigen::VectorXd> w(r.data(), k);
  L.triangularView<Eigen::Lower>().solveInPlace(w);  // L w = y - m
  return r;
}

namespace {
// the standard deviation of sum_{k in [a, b)} (y_k - m_k) under the channel's covariance
double window_sigma(const ObservedChannel& c, int a, int b) {
  double v = 0.0;
  for (int i = a; i < b; ++i) v += c.sigma[i] * c.sigma[i];
  if (!c.cholesky.empty()) {
    const double s2 = c.model_sigma * c.model_sigma;
    for (int i = a; i < b; ++i)
      for (int j = a; j < b; ++j) v += s2 * std::exp(-std::abs(c.x[i] - c.x[j]) / c.correlation_length);
  }
  return std::sqrt(v);
}
}  // namespace

std::vector<LocatedRange> locate(const ObservedChannel& c, const std::vector<double>& m, double threshold,
                                 int window) {
  const int n = static_cast<int>(c.x.size());
  if (static_cast<int>(m.size()) != n) throw std::invalid_argument("locate: model and recording sizes differ");
  const int w = window > 0 ? window : std::max(5, n / 20);
  // without a discrepancy: the window mean of z_i = d_i / sigma_i against threshold /
  // sqrt(w); with one: the window's sum of d_i against its standard deviation
  const bool correlated = !c.cholesky.empty();
  std::vector<double> d(n), z(n);
  for (int i = 0; i < n; ++i) {
    d[i] = std::isfinite(m[i]) ? c.y[i] - m[i] : 0.0;
    z[i] = d[i] / c.sigma[i];
  }
  std::vector<int> flag(n, 0);
  for (int i = 0; i < n; ++i) {
    const int a = std::max(0, i - w / 2), b = std::min(n, a + w);
    double s = 0.0;
    for (int k = a; k < b; ++k) s += correlated ? d[k] : z[k];
    const double limit = correlated ? threshold * window_sigma(c, a, b) : threshold * std::sqrt(double(b - a));
    if (std::abs(s) > limit) flag[i] = s > 0 ? 1 : -1;
  }
  std::vector<LocatedRange> out;
  for (int i = 0; i < n;) {
    if (flag[i] == 0) {
      ++i;
      continue;
    }
    int j = i;
    while (j + 1 < n && flag[j + 1] == flag[i]) ++j;
    if (j - i + 1 >= w) {
      LocatedRange r;
      r.x0 = c.x[i];
      r.x1 = c.x[j];
      r.sign = flag[i];
      double sum = 0, a = 0, zs = 0;
      for (int k = i; k <= j; ++k) {
        sum += d[k];
        a += std::abs(c.y[k]);
        zs += z[k];
      }
      r.relative = a > 0 ? sum / a : 0.0;
      r.points = j - i + 1;
      r.z = correlated ? sum / window_sigma(c, i, j + 1) : zs / std::sqrt(static_cast<double>(r.points));
      out.push_back(r);
    }
    i = j + 1;
  }
  return out;
}

double rms_difference(const ObservedChannel& c, const std::vector<double>& m, double x0, double x1) {
  double s = 0.0;
  int k = 0;
  for (std::size_t i = 0; i < c.x.size(); ++i) {
    if (x0 <= x1 && (c.x[i] < x0 || c.x[i] > x1)) continue;
    const double d = std::isfinite(m[i]) ? c.y[i] - m[i] : c.y[i];
    s += d * d;
    ++k;
  }
  return k ? std::sqrt(s / k) : 0.0;
}

double chi_square(const ObservedChannel& c, const std::vector<double>& m) {
  std::vector<double> mm(m);
  for (double& v : mm)
    if (!std::isfinite(v)) v = 0.0;
  double s = 0.0;
  for (double r : whitened_residual(c, mm)) s += r * r;
  return s;
}

std::string describe(const LocatedRange& r, const std::string& channel, double scale, const std::string& unit) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "from %.4g %s to %.4g %s the model %s %s by %.1f %% (%.0f sigma, %d points)",
                r.x0 * scale, unit.c_str(), r.x1 * scale, unit.c_str(),
                r.sign > 0 ? "under-predicts" : "over-predicts", channel.c_str(), 100.0 * std::abs(r.relative),
                std::abs(r.z), r.points);
  return buf;
}

}  // namespace bg::diagnosis
