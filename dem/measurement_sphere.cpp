// Solid volume and porosity in a measurement sphere (see measurement_sphere.hpp).
//
// Collinear cut bodies: with the ball at the origin and the body axis origin + t u,
// the plane at t cuts the body in a disc of radius rho(t) centred on the axis and the
// ball in a disc of radius s(t) = sqrt(R^2 - (t - t_m)^2), t_m = -origin . u, whose
// centre is a constant distance e = |origin + t_m u| from the axis. The area common to
// two discs (radii a, b, centre distance d) is (Weisstein, "Circle-Circle
// Intersection", MathWorld)
//   A = a^2 acos((d^2 + a^2 - b^2) / (2 d a)) + b^2 acos((d^2 + b^2 - a^2) / (2 d b))
//       - 1/2 sqrt((-d + a + b)(d + a - b)(d - a + b)(d + a + b))
// for |a - b| < d < a + b, pi min(a, b)^2 for d <= |a - b| and 0 for d >= a + b.
// The regime changes where e = rho + s or e = |rho - s|; squaring twice with
// Q1 = rho^2, Q2 = s^2 gives (Q1 - Q2)^2 - 2 e^2 (Q1 + Q2) + e^4 = 0, a quadratic in t
// on each profile piece (Q1 - Q2 is linear), so those kinks become breakpoints and
// V = int A(t) dt is integrated by adaptive Gauss-Kronrod (7/15 points, QUADPACK qk15
// nodes) on smooth sub-intervals. (The |K15 - G7| test alone misses these kinks:
// without the breakpoints errors reach 1e-8; with them they are at round-off.)
#include "dem/measurement_sphere.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "dem/clump_template.hpp"

namespace bg::dem {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRelTol = 1e-10;

double disc_intersection_area(double a, double b, double d) {
  if (d >= a + b) return 0.0;
  if (d <= std::abs(a - b)) return kPi * std::min(a, b) * std::min(a, b);
  const auto acos_c = [](double x) { return std::acos(std::clamp(x, -1.0, 1.0)); };
  const double k = (-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b);
  return a * a * acos_c((d * d + a * a - b * b) / (2.0 * d * a)) +
         b * b * acos_c((d * d + b * b - a * a) / (2.0 * d * b)) - 0.5 * std::sqrt(std::max(k, 0.0));
}

// Gauss-Kronrod 15-point nodes/weights (x >= 0 half) and the embedded 7-point Gauss
// weights (on the odd Kronrod nodes), from QUADPACK qk15.
constexpr double kXgk[8] = {0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                            0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                            0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                            0.207784955007898467600689403773245, 0.0};
constexpr double kWgk[8] = {0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                            0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                            0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                            0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                           0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

// Bisects until |K15 - G7| <= tol (split evenly between halves).
template <class F>
double gauss_kronrod_adaptive(const F& f, double a, double b, double tol, int depth = 0) {
  const double m = 0.5 * (a + b), h = 0.5 * (b - a);
  const double fc = f(m);
  double k15 = kWgk[7] * fc, g7 = kWg[3] * fc;
  for (int i = 0; i < 7; ++i) {
    const double fs = f(m - h * kXgk[i]) + f(m + h * kXgk[i]);
    k15 += kWgk[i] * fs;
    if (i % 2 == 1) g7 += kWg[i / 2] * fs;
  }
  k15 *= h;
  g7 *= h;
  if (std::abs(k15 - g7) <= tol || depth >= 40) return k15;
  return gauss_kronrod_adaptive(f, a, m, 0.5 * tol, depth + 1) +
         gauss_kronrod_adaptive(f, m, b, 0.5 * tol, depth + 1);
}

// Volume of the solid of revolution `p` inside the ball of radius R at the origin.
double profile_volume_in_ball(const RevolutionProfile& p, double R) {
  const double tm = -p.origin.dot(p.axis);
  const double e = (p.origin + tm * p.axis).norm();
  // Tolerance: kRelTol times the pieces' bounding cylinders, shared by length.
  double bound = 0.0, length = 0.0;
  for (const auto& q : p.pieces) {
    bound += kPi * q.r2 * (q.t1 - q.t0);
    length += q.t1 - q.t0;
  }
  double V = 0.0;
  std::vector<double> bp;
  for (const auto& q : p.pieces) {
    const double t0 = std::max(q.t0, tm - R), t1 = std::min(q.t1, tm + R);
    if (!(t1 > t0)) continue;
    // (Q1 - Q2)^2 - 2 e^2 (Q1 + Q2) + e^4 with Q1 - Q2 = al + be t,
    // Q1 + Q2 = -2 t^2 + 2 (tc + tm) t + ga.
    const double al = q.r2 - R * R + tm * tm - q.tc * q.tc, be = 2.0 * (q.tc - tm);
    const double ga = q.r2 + R * R - q.tc * q.tc - tm * tm, e2 = e * e;
    const double A = be * be + 4.0 * e2, B = 2.0 * al * be - 4.0 * e2 * (q.tc + tm),
                 C = al * al - 2.0 * e2 * ga + e2 * e2;
    bp.assign({t0, t1});
    if (A > 0.0) {
      const double disc = std::max(B * B - 4.0 * A * C, 0.0);
      const double w = -0.5 * (B + std::copysign(std::sqrt(disc), B));
      bp.push_back(w / A);
      if (w != 0.0) bp.push_back(C / w);
    }
    std::sort(bp.begin(), bp.end());
    const auto area = [&](double t) {
      const double rho2 = q.r2 - (t - q.tc) * (t - q.tc), s2 = R * R - (t - tm) * (t - tm);
      return disc_intersection_area(std::sqrt(std::max(rho2, 0.0)), std::sqrt(std::max(s2, 0.0)), e);
    };
    for (std::size_t k = 0; k + 1 < bp.size(); ++k) {
      const double a = std::max(bp[k], t0), b = std::min(bp[k + 1], t1);
      if (b > a) V += gauss_kronrod_adaptive(area, a, b, kRelTol * bound * (b - a) / length);
    }
  }
  return V;
}

}  // namespace

double solid_volume_in_sphere(const MeasurementSphere& m, const std::vector<Vec3>& pos,
                              const std::vector<double>& radius,
                              const std::vector<int>& body_of_sphere, const std::vector<int>* body_group) {
  if (pos.size() != radius.size() || pos.size() != body_of_sphere.size())
    throw std::invalid_argument("solid_volume_in_sphere: array sizes differ");
  const double R = m.radius;
  // Spheres grouped by body: a sort of the indices (skipped if already grouped).
  std::vector<std::size_t> order(pos.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  if (!std::is_sorted(body_of_sphere.begin(), body_of_sphere.end()))
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
      return body_of_sphere[a] < body_of_sphere[b];
    });

  const Vec3 origin = Vec3::Zero();
  std::vector<Vec3> c;  // spheres of one body not entirely outside, relative to m.center
  std::vector<double> r;
  RevolutionProfile profile;
  double V = 0.0;
  for (std::size_t g = 0; g < order.size();) {
    const int body = body_of_sphere[order[g]];
    if (body_group && (*body_group)[body] != 0) {  // not a particle: skip the body
      while (g < order.size() && body_of_sphere[order[g]] == body) ++g;
      continue;
    }
    c.clear();
    r.clear();
    bool inside = true;
    for (; g < order.size() && body_of_sphere[order[g]] == body; ++g) {
      const std::size_t k = order[g];
      const Vec3 rel = pos[k] - m.center;
      const double d = rel.norm();
      if (d - radius[k] >= R) continue;  // entirely outside: contributes nothing
      inside = inside && d + radius[k] <= R;
      c.push_back(rel);
      r.push_back(radius[k]);
    }
    if (c.empty()) continue;
    if (c.size() == 1)
      V += inside ? 4.0 / 3.0 * kPi * r[0] * r[0] * r[0] : sphere_in_ball_volume(c[0], r[0], R);
    else if (build_revolution_profile(c, r, profile))
      V += inside ? profile_volume(profile) : profile_volume_in_ball(profile, R);
    else
      V += integrate_union_on_grid(c, r, MassPropertiesOptions{}.cells_per_radius,
                                   inside ? nullptr : &origin, R)
               .fine.volume;
  }
  return V;
}

double porosity_in_sphere(const MeasurementSphere& m, const std::vector<Vec3>& pos,
                          const std::vector<double>& radius,
                          const std::vector<int>& body_of_sphere, const std::vector<int>* body_group) {
  if (!(m.radius > 0.0)) throw std::invalid_argument("porosity_in_sphere: radius must be > 0");
  return 1.0 - solid_volume_in_sphere(m, pos, radius, body_of_sphere, body_group) /
                   (4.0 / 3.0 * kPi * m.radius * m.radius * m.radius);
}

}  // namespace bg::dem
