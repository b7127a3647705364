// Random numbers for sample generation, from std::mt19937_64 (whose output sequence is
// fixed by the C++ standard, unlike the std distributions), so a seed gives the same
// sample on every platform.
#pragma once
#include <cmath>
#include <random>

#include "types.hpp"

namespace bg::dem {

/// Uniform in [0, 1) with 53 random bits.
inline double uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

/// Uniformly distributed rotation (Shoemake 1992, Graphics Gems III).
inline Quat random_rotation(std::mt19937_64& rng) {
  constexpr double kTwoPi = 6.28318530717958647692;
  const double u1 = uniform01(rng), u2 = uniform01(rng), u3 = uniform01(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Quat(b * std::cos(kTwoPi * u3), a * std::sin(kTwoPi * u2), a * std::cos(kTwoPi * u2),
              b * std::sin(kTwoPi * u3))
      .normalized();
}

}  // namespace bg::dem
