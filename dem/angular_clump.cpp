#include "angular_clump.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "random.hpp"

namespace bg::dem {

std::vector<ClumpTemplate> angular_clumps(int count, double R, const AngularClumpSettings& s, std::uint64_t seed) {
  if (count < 1) throw std::invalid_argument("angular clumps: need at least one shape");
  if (!(R > 0)) throw std::invalid_argument("angular clumps: equivalent radius must be > 0");
  if (s.balls < 3) throw std::invalid_argument("angular clumps: balls per clump must be >= 3");
  if (!(s.elongation > 0 && s.elongation <= 1) || !(s.flatness > 0 && s.flatness <= 1))
    throw std::invalid_argument("angular clumps: elongation and flatness must be in (0, 1]");
  if (!(s.variation >= 0 && s.variation < 0.5))
    throw std::invalid_argument("angular clumps: variation must be in [0, 0.5)");
  std::mt19937_64 rng(seed);
  std::vector<ClumpTemplate> out;
  for (int n = 0; n < count; ++n) {
    auto scatter = [&](double v) { return std::min(1.0, v * (1.0 + s.variation * (2.0 * uniform01(rng) - 1.0))); };
    const double e = scatter(s.elongation), f = scatter(s.flatness);
    const Vec3 axes(1.0, e, e * f);
    const double core = 0.85 * axes.z();
    // candidate surface points: uniform directions mapped onto the ellipsoid
    std::vector<Vec3> cand;
    for (int k = 0; k < 400; ++k) {
      const double z = 2.0 * uniform01(rng) - 1.0, phi = 6.28318530717958647692 * uniform01(rng);
      const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
      cand.push_back(Vec3(r * std::cos(phi), r * std::sin(phi), z).cwiseProduct(axes));
    }
    std::vector<Vec3> corners = {Vec3(1, 0, 0), Vec3(-1, 0, 0)};
    while (static_cast<int>(corners.size()) < s.balls - 1) {
      double best = -1.0;
      Vec3 pick = cand.front();
      for (const Vec3& c : cand) {
        double dmin = 1e300;
        for (const Vec3& q : corners) dmin = std::min(dmin, (c - q).squaredNorm());
        if (dmin > best) {
          best = dmin;
          pick = c;
        }
      }
      corners.push_back(pick);
    }
    corners.resize(static_cast<std::size_t>(s.balls - 1));
    ClumpTemplate t;
    t.centers.push_back(Vec3::Zero());
    t.radii.push_back(core);
    for (const Vec3& p : corners) {
      const double d = p.norm();
      const double rho = std::min(d, std::max(0.55 * (d - core), (0.35 + 0.15 * uniform01(rng)) * axes.z()));
      t.centers.push_back(p * (1.0 - rho / d));
      t.radii.push_back(rho);
    }
    MassPropertiesOptions opt;
    opt.cells_per_radius = 48;
    const double v = compute_mass_properties(t, 1.0, opt).volume;
    const double scale = std::cbrt(4.0 / 3.0 * 3.14159265358979323846 * R * R * R / v);
    for (auto& c : t.centers) c *= scale;
    for (auto& r : t.radii) r *= scale;
    out.push_back(t);
  }
  return out;
}

Vec3 principal_dimensions(const ClumpTemplate& t) {
  const MassProperties mp = compute_mass_properties(t, 1.0);
  std::vector<double> ext;
  for (int a = 0; a < 3; ++a) {
    const Vec3 axis = mp.principal_axes.col(a);
    double lo = 1e300, hi = -1e300;
    for (std::size_t k = 0; k < t.centers.size(); ++k) {
      const double c = axis.dot(t.centers[k]);
      lo = std::min(lo, c - t.radii[k]);
      hi = std::max(hi, c + t.radii[k]);
    }
    ext.push_back(hi - lo);
  }
  std::sort(ext.begin(), ext.end(), std::greater<double>());
  return {ext[0], ext[1], ext[2]};
}

}  // namespace bg::dem
