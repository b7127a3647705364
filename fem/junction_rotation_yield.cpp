#include "junction_rotation_yield.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace bg::fem {

double rotation_yield_moment(double k, const RotationYieldParameters& y, const RotationYieldState& s,
                             double phi_n, double* d_plastic) {
  const double trial = k * (phi_n - s.plastic_angle);
  if (d_plastic) *d_plastic = 0.0;
  if (!y.yields()) return trial;
  const double r = y.post_yield_ratio;
  const double H = r < 1 ? k * r / (1 - r) : 0.0;
  const double f = std::abs(trial) - (k * y.yield_angle + H * s.hardening);
  if (f <= 0 || r >= 1) return trial;
  const double gamma = f / (k + H), sgn = trial >= 0 ? 1.0 : -1.0;
  if (d_plastic) *d_plastic = gamma * sgn;
  return trial - k * gamma * sgn;
}

void rotation_yield_update(double k, const RotationYieldParameters& y, RotationYieldState& s, double phi_n) {
  double dp = 0.0;
  rotation_yield_moment(k, y, s, phi_n, &dp);
  s.plastic_angle += dp;
  s.hardening += std::abs(dp);
}

void check_rotation_yield(const RotationYieldParameters& y) {
  char b[160];
  if (!(y.yield_angle > 0)) {
    std::snprintf(b, sizeof b, "Junction/rotation yield angle = %g degree must be > 0 (1e30: no yield)",
                  y.yield_angle * 180.0 / 3.14159265358979323846);
    throw std::invalid_argument(b);
  }
  if (!(y.post_yield_ratio > 0 && y.post_yield_ratio <= 1)) {
    std::snprintf(b, sizeof b, "Junction/rotation post-yield ratio = %g must be in (0, 1]", y.post_yield_ratio);
    throw std::invalid_argument(b);
  }
}

}  // namespace bg::fem
