#include "grading.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "random.hpp"

namespace bg::dem {

Grading::Grading(std::vector<std::pair<double, double>> s) : sieves_(std::move(s)) {
  if (sieves_.size() < 2) throw std::invalid_argument("grading: needs at least two sieves");
  for (std::size_t i = 0; i < sieves_.size(); ++i) {
    const auto [d, p] = sieves_[i];
    if (!(d > 0)) throw std::invalid_argument("grading: sieve size " + std::to_string(d) + " m must be > 0");
    if (!(p >= 0 && p <= 1)) throw std::invalid_argument("grading: passing fraction must be in [0, 1]");
    if (i > 0 && !(d > sieves_[i - 1].first))
      throw std::invalid_argument("grading: sieve sizes must increase");
    if (i > 0 && p < sieves_[i - 1].second) throw std::invalid_argument("grading: passing must not decrease");
  }
  if (sieves_.front().second != 0.0) throw std::invalid_argument("grading: the smallest sieve must pass 0 %");
  if (sieves_.back().second != 1.0) throw std::invalid_argument("grading: the largest sieve must pass 100 %");
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < sieves_.size(); ++i) {
    const double a = sieves_[i].first, b = sieves_[i + 1].first;
    const double dp = sieves_[i + 1].second - sieves_[i].second;
    sum += dp / (b - a) * 0.5 * (1.0 / (a * a) - 1.0 / (b * b));
    cumulative_.push_back(sum);
  }
  for (double& c : cumulative_) c /= sum;
}

double Grading::draw(std::mt19937_64& rng) const {
  const double u = uniform01(rng), v = uniform01(rng);
  const std::size_t i = std::min<std::size_t>(
      static_cast<std::size_t>(std::upper_bound(cumulative_.begin(), cumulative_.end(), u) - cumulative_.begin()),
      cumulative_.size() - 1);
  const double a = sieves_[i].first, b = sieves_[i + 1].first;
  return 1.0 / std::sqrt(1.0 / (a * a) - v * (1.0 / (a * a) - 1.0 / (b * b)));
}

double Grading::passing(double d) const {
  if (d <= sieves_.front().first) return 0.0;
  if (d >= sieves_.back().first) return 1.0;
  for (std::size_t i = 0; i + 1 < sieves_.size(); ++i)
    if (d <= sieves_[i + 1].first) {
      const auto [a, pa] = sieves_[i];
      const auto [b, pb] = sieves_[i + 1];
      return pa + (d - a) / (b - a) * (pb - pa);
    }
  return 1.0;
}

double Grading::size_passing(double f) const {
  for (std::size_t i = 0; i + 1 < sieves_.size(); ++i) {
    const auto [a, pa] = sieves_[i];
    const auto [b, pb] = sieves_[i + 1];
    if (f <= pb && pb > pa) return a + (f - pa) / (pb - pa) * (b - a);
  }
  return sieves_.back().first;
}

double Grading::smallest() const {
  for (std::size_t i = 0; i + 1 < sieves_.size(); ++i)
    if (sieves_[i + 1].second > 0) return sieves_[i].first;
  return sieves_.front().first;
}

double Grading::largest() const {
  for (const auto& [d, p] : sieves_)
    if (p >= 1.0) return d;
  return sieves_.back().first;
}

}  // namespace bg::dem
