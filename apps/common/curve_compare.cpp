#include "curve_compare.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bg::apps {

double interpolate(const Curve& c, double x) {
  if (c.x.empty() || c.x.size() != c.y.size()) throw std::invalid_argument("interpolate: empty or ragged curve");
  if (x <= c.x.front()) return c.y.front();
  if (x >= c.x.back()) return c.y.back();
  const auto it = std::upper_bound(c.x.begin(), c.x.end(), x);
  const std::size_t k = static_cast<std::size_t>(it - c.x.begin());
  const double x0 = c.x[k - 1], x1 = c.x[k];
  return x1 > x0 ? c.y[k - 1] + (x - x0) / (x1 - x0) * (c.y[k] - c.y[k - 1]) : c.y[k];
}

CurveDifference compare_curves_where_shared(const Curve& a, const Curve& b, double x0, double x1) {
  if (a.x.empty() || b.x.empty()) throw std::invalid_argument("compare_curves: empty curve");
  // A shared range narrower than a millionth of the curves' span is round-off of the
  // abscissae (a run recorded to 20.00000006 mm against a split at 20 mm), not a range.
  const double span = std::max(a.x.back(), b.x.back()) - std::min(a.x.front(), b.x.front());
  const double lo = std::max({x0, a.x.front(), b.x.front()}), hi = std::min({x1, a.x.back(), b.x.back()});
  if (!(hi - lo > 1e-6 * span)) return {};
  return compare_curves(a, b, x0, x1);
}

CurveDifference compare_curves(const Curve& a, const Curve& b, double x0, double x1) {
  if (a.x.empty() || b.x.empty()) throw std::invalid_argument("compare_curves: empty curve");
  CurveDifference d;
  d.x0 = std::max({x0, a.x.front(), b.x.front()});
  d.x1 = std::min({x1, a.x.back(), b.x.back()});
  if (!(d.x1 > d.x0)) throw std::invalid_argument("compare_curves: the curves share no range");
  d.x = {d.x0, d.x1};
  for (const Curve* c : {&a, &b})
    for (double x : c->x)
      if (x > d.x0 && x < d.x1) d.x.push_back(x);
  std::sort(d.x.begin(), d.x.end());
  d.x.erase(std::unique(d.x.begin(), d.x.end()), d.x.end());
  double integral = 0.0;
  for (std::size_t k = 0; k < d.x.size(); ++k) {
    d.ya.push_back(interpolate(a, d.x[k]));
    d.yb.push_back(interpolate(b, d.x[k]));
    const double diff = std::abs(d.ya[k] - d.yb[k]);
    if (diff > d.max_abs) {
      d.max_abs = diff;
      d.at_x = d.x[k];
    }
    if (k > 0) {
      const double e0 = d.ya[k - 1] - d.yb[k - 1], e1 = d.ya[k] - d.yb[k];
      integral += 0.5 * (e0 * e0 + e1 * e1) * (d.x[k] - d.x[k - 1]);
    }
  }
  d.rms = std::sqrt(integral / (d.x1 - d.x0));
  return d;
}

}  // namespace bg::apps
