// A particle-size grading (a sieve curve) and the draw of particle sizes from it.
//
// A grading gives, at ascending sieve sizes d_0 < ... < d_m, the fraction of the sample's
// MASS passing, P_0 = 0 ... P_m = 1 (BS EN 933-1; railway ballast: BS EN 13450, e.g.
// Network Rail's 31.5/50 mm ballast, 22.4 mm 0-3 %, 31.5 mm 1-25 %, 40 mm 30-65 %,
// 50 mm 70-99 %, 63 mm 100 %). Between two sieves the mass is taken uniform in d
// (the curve linear in d, as plotted on the sieve chart's linear axis), so the mass
// density is p_m(d) = (P_{i+1} - P_i) / (d_{i+1} - d_i) on [d_i, d_{i+1}].
// Particles are generated one by one, so sizes are drawn by NUMBER: for particles of
// one shape the mass goes as d^3, the number density is n(d) ~ p_m(d) / d^3, and
//   interval i has weight w_i = (P_{i+1} - P_i) / (d_{i+1} - d_i) (d_i^-2 - d_{i+1}^-2) / 2,
//   inside it d = (d_i^-2 - u (d_i^-2 - d_{i+1}^-2))^(-1/2), u uniform in [0, 1)
// (inverse of the d^-3 distribution: exact). A large sample drawn this way passes the
// sieves by mass as the grading says; the tests check that against the curve.
#pragma once
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace bg::dem {

class Grading {
 public:
  Grading() = default;
  /// (sieve size [m], mass fraction passing [0, 1]) ascending in size, non-decreasing
  /// in passing, from 0 to 1. Throws std::invalid_argument naming what is wrong.
  explicit Grading(std::vector<std::pair<double, double>> sieves);
  bool empty() const { return sieves_.empty(); }
  /// A particle size (equivalent-sphere diameter) drawn by number [m].
  double draw(std::mt19937_64& rng) const;
  /// The mass fraction passing size d by the curve [-].
  double passing(double d) const;
  /// The size that a mass fraction f passes (f = 0.5: the mass median d50) [m].
  double size_passing(double f) const;
  double smallest() const;  ///< first sieve with material above it [m]
  double largest() const;   ///< first sieve passing everything [m]
  const std::vector<std::pair<double, double>>& sieves() const { return sieves_; }

 private:
  std::vector<std::pair<double, double>> sieves_;
  std::vector<double> cumulative_;  ///< cumulative interval weights, normalised
};

}  // namespace bg::dem
