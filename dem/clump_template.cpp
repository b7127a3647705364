// Mass properties of sphere-union clump templates (see clump_template.hpp).
//
// Lens (sphere-sphere intersection) volume, radii r1, r2, centre distance d with
// |r1 - r2| < d < r1 + r2 (Weisstein, "Sphere-Sphere Intersection", MathWorld):
//   V = pi (r1 + r2 - d)^2 (d^2 + 2 d (r1 + r2) - 3 (r1 - r2)^2) / (12 d).
// Solid of revolution with radius rho(t) about the axis, per unit density:
//   V = int pi rho^2 dt,  S = int pi rho^2 t dt,  I_axial = int pi/2 rho^4 dt,
//   I_transverse = int (pi/4 rho^4 + pi rho^2 (t - t_com)^2) dt
// (a thin disc of radius rho has polar moment pi rho^4/2 and diametral pi rho^4/4 per
// unit thickness). On each profile piece rho^2 is quadratic in t, so every integrand is
// a polynomial of degree <= 4 and 3-point Gauss-Legendre is exact.
#include "dem/clump_template.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace bg::dem {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kCollinearTol = 1e-10;  // relative to the template size
// Grid error bounds: kGridSafety * max_p |X_2h,p - X_h| (see clump_template.hpp).
constexpr double kGridSafety = 4.0;

void check_spheres(const std::vector<Vec3>& centers, const std::vector<double>& radii) {
  if (centers.empty() || centers.size() != radii.size())
    throw std::invalid_argument("clump template: need as many radii as centres (>= 1)");
  for (double r : radii)
    if (!(r > 0.0)) throw std::invalid_argument("clump template: radii must be > 0");
}

// 3-point Gauss-Legendre on [a, b]: exact for polynomials of degree <= 5.
template <class F>
double gauss_legendre3(F&& f, double a, double b) {
  const double m = 0.5 * (a + b), h = 0.5 * (b - a), x = h * std::sqrt(0.6);
  return h * (5.0 / 9.0 * (f(m - x) + f(m + x)) + 8.0 / 9.0 * f(m));
}

// Inertia tensor about the centroid from volume moments about `ref`.
Mat3 central_inertia(const GridMoments& g) {
  const Vec3 c = g.first / g.volume;
  const Mat3 second = g.second - g.volume * c * c.transpose();
  return second.trace() * Mat3::Identity() - second;
}

void set_principal(MassProperties& mp) {
  Eigen::SelfAdjointEigenSolver<Mat3> es(mp.inertia);
  mp.principal_moments = es.eigenvalues();
  mp.principal_axes = es.eigenvectors();
  if (mp.principal_axes.determinant() < 0.0) mp.principal_axes.col(2) *= -1.0;
}

MassProperties exact_mass_properties(const RevolutionProfile& p, double density) {
  double V = 0.0, S = 0.0;
  for (const auto& q : p.pieces) {
    const auto rho2 = [&](double t) { return q.r2 - (t - q.tc) * (t - q.tc); };
    V += gauss_legendre3([&](double t) { return kPi * rho2(t); }, q.t0, q.t1);
    S += gauss_legendre3([&](double t) { return kPi * rho2(t) * t; }, q.t0, q.t1);
  }
  const double tcom = S / V;
  double I_ax = 0.0, I_tr = 0.0;
  for (const auto& q : p.pieces) {
    const auto rho2 = [&](double t) { return q.r2 - (t - q.tc) * (t - q.tc); };
    I_ax += gauss_legendre3([&](double t) { return 0.5 * kPi * rho2(t) * rho2(t); },
                            q.t0, q.t1);
    I_tr += gauss_legendre3(
        [&](double t) {
          return kPi * (0.25 * rho2(t) * rho2(t) + rho2(t) * (t - tcom) * (t - tcom));
        },
        q.t0, q.t1);
  }
  MassProperties mp;
  mp.volume = V;
  mp.mass = density * V;
  mp.com = p.origin + tcom * p.axis;
  const Mat3 uu = p.axis * p.axis.transpose();
  mp.inertia = density * (I_tr * (Mat3::Identity() - uu) + I_ax * uu);
  mp.exact = true;
  return mp;
}

MassProperties grid_mass_properties(const ClumpTemplate& t, double density,
                                    int cells_per_radius) {
  const GridIntegration g = integrate_union_on_grid(t.centers, t.radii, cells_per_radius);
  MassProperties mp;
  mp.volume = g.fine.volume;
  mp.mass = density * mp.volume;
  mp.com = g.ref + g.fine.first / g.fine.volume;
  mp.inertia = density * central_inertia(g.fine);
  mp.volume_error_bound = grid_volume_error_bound(g);
  for (const auto& c : g.coarse) {
    mp.inertia_error_bound =
        c.volume > 0.0 ? std::max(mp.inertia_error_bound,
                                  kGridSafety * (density * central_inertia(c) - mp.inertia).norm())
                       : INFINITY;
  }
  mp.exact = false;
  return mp;
}

}  // namespace

ClumpTemplate ClumpTemplate::two_ball(double r, double d) {
  ClumpTemplate t;
  t.centers = {Vec3(-0.5 * d, 0.0, 0.0), Vec3(0.5 * d, 0.0, 0.0)};
  t.radii = {r, r};
  return t;
}

// Union of two unit spheres at distance k: 8 pi / 3 - lens(1, 1, k); it scales as r^3.
double ClumpTemplate::two_ball_radius_for_volume(double R_eq, double d_over_r) {
  if (!(R_eq > 0.0) || !(d_over_r >= 0.0))
    throw std::invalid_argument("two_ball_radius_for_volume: need R_eq > 0, d/r >= 0");
  const double unit_union = 8.0 * kPi / 3.0 - sphere_sphere_intersection_volume(1, 1, d_over_r);
  return R_eq * std::cbrt(4.0 * kPi / 3.0 / unit_union);
}

double sphere_sphere_intersection_volume(double r1, double r2, double d) {
  d = std::abs(d);
  if (d >= r1 + r2) return 0.0;
  if (d <= std::abs(r1 - r2)) {
    const double r = std::min(r1, r2);
    return 4.0 / 3.0 * kPi * r * r * r;
  }
  const double s = r1 + r2 - d, dr = r1 - r2;
  return kPi * s * s * (d * d + 2.0 * d * (r1 + r2) - 3.0 * dr * dr) / (12.0 * d);
}

double sphere_in_ball_volume(const Vec3& c, double r, double R) {
  return sphere_sphere_intersection_volume(r, R, c.norm());
}

// Breakpoints: the poles t_k -+ r_k and the planes where two spheres' profiles cross,
// r_i^2 - (t - t_i)^2 = r_j^2 - (t - t_j)^2, i.e.
//   t = (t_i + t_j)/2 + (r_i^2 - r_j^2) / (2 (t_j - t_i)).
// Between breakpoints the dominating sphere is constant (two profiles differ by a
// linear function of t), so it is found at the interval midpoint.
bool build_revolution_profile(const std::vector<Vec3>& centers,
                              const std::vector<double>& radii, RevolutionProfile& out) {
  out.pieces.clear();
  const std::size_t n = centers.size();
  if (n == 0) return true;
  // The two most distant centres (exactly so for collinear sets) define the axis.
  std::size_t i = 0, j = 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((centers[k] - centers[0]).squaredNorm() > (centers[j] - centers[0]).squaredNorm())
      j = k;
  for (std::size_t k = 0; k < n; ++k)
    if ((centers[k] - centers[j]).squaredNorm() > (centers[i] - centers[j]).squaredNorm())
      i = k;
  const double extent = (centers[i] - centers[j]).norm();
  const double size = std::max(extent, *std::max_element(radii.begin(), radii.end()));
  out.origin = 0.5 * (centers[i] + centers[j]);
  out.axis = Vec3::UnitX();
  if (extent > kCollinearTol * size) {
    out.axis = (centers[i] - centers[j]) / extent;
    Eigen::Index big;
    out.axis.cwiseAbs().maxCoeff(&big);
    if (out.axis[big] < 0.0) out.axis = -out.axis;
  }
  std::vector<double> t(n), bp;
  bp.reserve(n * (n + 3) / 2);
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 rel = centers[k] - out.origin;
    t[k] = rel.dot(out.axis);
    if ((rel - t[k] * out.axis).norm() > kCollinearTol * size) return false;
    bp.push_back(t[k] - radii[k]);
    bp.push_back(t[k] + radii[k]);
  }
  const double tmin = *std::min_element(bp.begin(), bp.end());
  const double tmax = *std::max_element(bp.begin(), bp.end());
  for (std::size_t a = 0; a < n; ++a)
    for (std::size_t b = a + 1; b < n; ++b) {
      const double dt = t[b] - t[a];
      if (dt == 0.0) continue;
      const double ts = 0.5 * (t[a] + t[b]) + (radii[a] * radii[a] - radii[b] * radii[b]) / (2.0 * dt);
      if (ts > tmin && ts < tmax) bp.push_back(ts);
    }
  std::sort(bp.begin(), bp.end());
  for (std::size_t q = 0; q + 1 < bp.size(); ++q) {
    const double a = bp[q], b = bp[q + 1];
    if (!(b > a)) continue;
    const double m = 0.5 * (a + b);
    double best = 0.0;
    std::size_t kb = n;
    for (std::size_t k = 0; k < n; ++k) {
      const double v = radii[k] * radii[k] - (m - t[k]) * (m - t[k]);
      if (v > best) best = v, kb = k;
    }
    if (kb == n) continue;  // gap between disjoint spheres
    const double r2 = radii[kb] * radii[kb];
    if (!out.pieces.empty() && out.pieces.back().t1 == a && out.pieces.back().tc == t[kb] &&
        out.pieces.back().r2 == r2)
      out.pieces.back().t1 = b;
    else
      out.pieces.push_back({a, b, t[kb], r2});
  }
  return true;
}

double profile_volume(const RevolutionProfile& p) {
  double V = 0.0;
  for (const auto& q : p.pieces)
    V += gauss_legendre3([&](double t) { return kPi * (q.r2 - (t - q.tc) * (t - q.tc)); },
                         q.t0, q.t1);
  return V;
}

// Columns at the midpoints (x_i, y_j) of a grid of spacing h = r_min / n over the
// bounding box; each column meets sphere k in z in [c_z - s, c_z + s],
// s^2 = r_k^2 - (x - c_x)^2 - (y - c_y)^2. The merged intervals (clipped to the ball)
// are integrated exactly in z: int dz = z1 - z0, int z dz = (z1^2 - z0^2)/2,
// int z^2 dz = (z1^3 - z0^3)/3.
GridIntegration integrate_union_on_grid(const std::vector<Vec3>& centers,
                                        const std::vector<double>& radii,
                                        int cells_per_radius, const Vec3* clip_center,
                                        double clip_radius) {
  check_spheres(centers, radii);
  if (cells_per_radius < 1) throw std::invalid_argument("grid: cells_per_radius >= 1");
  Vec3 lo = centers[0] - Vec3::Constant(radii[0]), hi = centers[0] + Vec3::Constant(radii[0]);
  for (std::size_t k = 1; k < centers.size(); ++k) {
    lo = lo.cwiseMin(centers[k] - Vec3::Constant(radii[k]));
    hi = hi.cwiseMax(centers[k] + Vec3::Constant(radii[k]));
  }
  if (clip_center) {
    lo = lo.cwiseMax(*clip_center - Vec3::Constant(clip_radius));
    hi = hi.cwiseMin(*clip_center + Vec3::Constant(clip_radius));
  }
  GridIntegration g;
  g.ref = 0.5 * (lo + hi);
  if ((hi - lo).minCoeff() <= 0.0) return g;

  // Grid edges start an irrational fraction of a cell before the box, so a template
  // symmetric about a grid line does not make the parity sub-grids mirror images of
  // each other (they would then agree exactly and the error estimate would vanish).
  const double h = *std::min_element(radii.begin(), radii.end()) / cells_per_radius;
  const double fx = 0.3819660112501051, fy = 0.2360679774997897;  // 2 - phi, sqrt5 - 2
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / h + fx));
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / h + fy));
  const double x0 = lo.x() - fx * h, y0 = lo.y() - fy * h;

  std::vector<std::size_t> row;  // spheres reaching the current x
  std::vector<std::pair<double, double>> iv;
  for (int ix = 0; ix < nx; ++ix) {
    const double x = x0 + (ix + 0.5) * h;
    row.clear();
    for (std::size_t k = 0; k < centers.size(); ++k)
      if (std::abs(x - centers[k].x()) < radii[k]) row.push_back(k);
    if (row.empty()) continue;
    for (int iy = 0; iy < ny; ++iy) {
      const double y = y0 + (iy + 0.5) * h;
      double zlo = -INFINITY, zhi = INFINITY;
      if (clip_center) {
        const Vec3 d = *clip_center;
        const double s2 = clip_radius * clip_radius - (x - d.x()) * (x - d.x()) -
                          (y - d.y()) * (y - d.y());
        if (s2 <= 0.0) continue;
        zlo = d.z() - std::sqrt(s2);
        zhi = d.z() + std::sqrt(s2);
      }
      iv.clear();
      for (std::size_t k : row) {
        const Vec3& c = centers[k];
        const double s2 = radii[k] * radii[k] - (x - c.x()) * (x - c.x()) - (y - c.y()) * (y - c.y());
        if (s2 > 0.0) iv.emplace_back(c.z() - std::sqrt(s2), c.z() + std::sqrt(s2));
      }
      if (iv.empty()) continue;
      std::sort(iv.begin(), iv.end());
      GridMoments& acc = g.coarse[2 * (ix & 1) + (iy & 1)];
      const double xr = x - g.ref.x(), yr = y - g.ref.y();
      const auto add = [&](double a, double b) {
        a = std::max(a, zlo) - g.ref.z();
        b = std::min(b, zhi) - g.ref.z();
        if (b <= a) return;
        const double L = b - a, m1 = 0.5 * (b * b - a * a), m2 = (b * b * b - a * a * a) / 3.0;
        acc.volume += L;
        acc.first += Vec3(xr * L, yr * L, m1);
        acc.second(0, 0) += xr * xr * L;
        acc.second(1, 1) += yr * yr * L;
        acc.second(2, 2) += m2;
        acc.second(0, 1) += xr * yr * L;
        acc.second(0, 2) += xr * m1;
        acc.second(1, 2) += yr * m1;
      };
      double a = iv[0].first, b = iv[0].second;
      for (std::size_t q = 1; q < iv.size(); ++q) {
        if (iv[q].first > b) {
          add(a, b);
          a = iv[q].first;
        }
        b = std::max(b, iv[q].second);
      }
      add(a, b);
    }
  }
  // Column sums -> integrals: the fine grid has cell area h^2, each parity sub-grid 4 h^2.
  for (auto& c : g.coarse) {
    c.second(1, 0) = c.second(0, 1);
    c.second(2, 0) = c.second(0, 2);
    c.second(2, 1) = c.second(1, 2);
    g.fine.volume += h * h * c.volume;
    g.fine.first += h * h * c.first;
    g.fine.second += h * h * c.second;
    c.volume *= 4.0 * h * h;
    c.first *= 4.0 * h * h;
    c.second *= 4.0 * h * h;
  }
  return g;
}

double grid_volume_error_bound(const GridIntegration& g) {
  double bound = 0.0;
  for (const auto& c : g.coarse)
    bound = std::max(bound, kGridSafety * std::abs(c.volume - g.fine.volume));
  return bound;
}

namespace {

/// Spheres that do not overlap (touching allowed): the union is their sum, exactly:
/// V = sum 4/3 pi r^3, the COM the volume-weighted mean, and the inertia the sum of the
/// spheres' 2/5 m r^2 I plus the parallel-axis terms m (|d|^2 I - d d^T).
bool disjoint(const ClumpTemplate& t) {
  const std::size_t n = t.centers.size();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double rs = t.radii[i] + t.radii[j];
      if ((t.centers[i] - t.centers[j]).squaredNorm() < rs * rs * (1 - 1e-12)) return false;
    }
  return true;
}

MassProperties disjoint_mass_properties(const ClumpTemplate& t, double density) {
  MassProperties mp;
  const double pi = 3.14159265358979323846;
  Vec3 first = Vec3::Zero();
  for (std::size_t k = 0; k < t.centers.size(); ++k) {
    const double v = 4.0 / 3.0 * pi * std::pow(t.radii[k], 3);
    mp.volume += v;
    first += v * t.centers[k];
  }
  mp.mass = density * mp.volume;
  mp.com = first / mp.volume;
  for (std::size_t k = 0; k < t.centers.size(); ++k) {
    const double m = density * 4.0 / 3.0 * pi * std::pow(t.radii[k], 3);
    const Vec3 d = t.centers[k] - mp.com;
    mp.inertia += (0.4 * m * t.radii[k] * t.radii[k] + m * d.squaredNorm()) * Mat3::Identity() -
                  m * d * d.transpose();
  }
  mp.exact = true;
  return mp;
}

}  // namespace

MassProperties compute_mass_properties(const ClumpTemplate& t, double density,
                                       const MassPropertiesOptions& opt) {
  check_spheres(t.centers, t.radii);
  RevolutionProfile p;
  MassProperties mp = !opt.force_grid && build_revolution_profile(t.centers, t.radii, p)
                          ? exact_mass_properties(p, density)
                      : !opt.force_grid && disjoint(t)
                          ? disjoint_mass_properties(t, density)
                          : grid_mass_properties(t, density, opt.cells_per_radius);
  set_principal(mp);
  return mp;
}

}  // namespace bg::dem
