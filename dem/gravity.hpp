// Gravity that may change in time: g(t) = g_mag(t) * direction, with g_mag piecewise
// linear through (t_k, g_k) and constant outside the table. The paper ramps
// 98.1 -> 9.81 m/s^2 while the clumps settle (Chen et al. 2013, sec. 3.3).
#pragma once
#include <utility>
#include <vector>

#include "types.hpp"

namespace bg::dem {

struct GravitySchedule {
  Vec3 direction = -Vec3::UnitZ();
  std::vector<std::pair<double, double>> table{{0.0, 9.81}};  ///< (t [s], |g| [m/s^2])

  static GravitySchedule constant(double g) {
    GravitySchedule s;
    s.table = {{0.0, g}};
    return s;
  }
  /// Linear ramp from g0 at t0 to g1 at t0 + duration.
  static GravitySchedule ramp(double t0, double g0, double g1, double duration) {
    GravitySchedule s;
    s.table = {{t0, g0}, {t0 + duration, g1}};
    return s;
  }
  double magnitude(double t) const {
    if (table.empty()) return 0.0;
    if (t <= table.front().first) return table.front().second;
    for (std::size_t k = 1; k < table.size(); ++k)
      if (t < table[k].first) {
        const auto& a = table[k - 1];
        const auto& b = table[k];
        return a.second + (b.second - a.second) * (t - a.first) / (b.first - a.first);
      }
    return table.back().second;
  }
  Vec3 at(double t) const { return magnitude(t) * direction; }
};

}  // namespace bg::dem
