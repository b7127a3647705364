#include "diagnosis.hpp"

#include <algorithm>
#include <tuple>
#include <atomic>
#include <mutex>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <stdexcept>

namespace bg::diagnosis {

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::no_mismatch: return "no significant mismatch";
    case Verdict::unexplained: return "mismatch not explained";
    case Verdict::partly_explained: return "partly explained";
    case Verdict::ambiguous: return "ambiguous";
    case Verdict::explained: return "explained";
  }
  return "?";
}

namespace {
using Curves = std::map<std::string, std::vector<double>>;

struct Problem {
  const Scenario& s;
  const std::vector<ObservedChannel>& ch;
  double xmax;
  int n = 0;
  mutable std::atomic<int> failed{0};
  mutable std::mutex fm;
  mutable std::string first_failure;
  Curves model(int cand, const std::vector<double>& v) const {
    return guarded([&] { return s.simulate(cand, v, xmax); });
  }
  // on replicate k of a chaotic model (Scenario::replicate)
  Curves replicate(int cand, const std::vector<double>& v, int k) const {
    return guarded([&] { return s.replicate(cand, v, k, xmax); });
  }
  Curves guarded(const std::function<Simulated()>& run) const {
    Simulated sim;
    try {
      sim = run();
    } catch (const std::exception& e) {
      // a simulation that fails (a diverging corner of a parameter box) counts as a
      // large miss, not as the end of the diagnosis
      if (failed++ == 0) {
        std::lock_guard<std::mutex> l(fm);
        first_failure = e.what();
      }
      Curves out;
      for (const auto& c : ch) out[c.name].assign(c.x.size(), std::numeric_limits<double>::quiet_NaN());
      return out;
    }
    return curves(sim);
  }
  // a simulation's channels at the observed points
  Curves curves(const Simulated& sim) const {
    Curves out;
    for (const auto& c : ch) {
      const auto it = sim.y.find(c.name);
      if (it == sim.y.end()) throw std::runtime_error("the simulation gives no channel '" + c.name + "'");
      auto& m = out[c.name];
      m.resize(c.x.size());
      for (std::size_t i = 0; i < c.x.size(); ++i) m[i] = interpolate(sim.x, it->second, c.x[i]);
    }
    return out;
  }
  std::vector<double> residual(const Curves& m) const {
    std::vector<double> r;
    for (const auto& c : ch) {
      const std::vector<double> w = whitened_residual(c, m.at(c.name));
      r.insert(r.end(), w.begin(), w.end());
    }
    return r;
  }
};

// ln det C of a channel's covariance (from its Cholesky factor, or its sigmas when diagonal)
double log_det(const ObservedChannel& c) {
  double s = 0.0;
  const std::size_t n = c.x.size();
  if (c.cholesky.empty())
    for (double sg : c.sigma) s += 2.0 * std::log(sg);
  else
    for (std::size_t i = 0; i < n; ++i) s += 2.0 * std::log(c.cholesky[i * n + i]);
  return s;
}

double chi2_of(const std::vector<double>& r) {
  double c = 0;
  for (double x : r) c += std::isfinite(x) ? x * x : 1e12;
  return c;
}

void fill(ModelFit& f, const Problem& pb, const std::vector<ParameterSpec>& specs, const std::vector<double>& v,
          const std::vector<double>& sig, int k, const DiagnosisSettings& st,
          const std::vector<std::pair<double, double>>& interval = {}) {
  f.raw = v;
  f.values.clear();
  for (std::size_t j = 0; j < specs.size(); ++j) {
    const double s = j < sig.size() ? sig[j] : 0.0;
    FittedValue fv{specs[j].name, specs[j].unit, specs[j].display_unit, v[j], s, specs[j].display_scale,
                   specs[j].nominal, v[j] - 1.96 * s, v[j] + 1.96 * s};
    if (j < interval.size()) std::tie(fv.low95, fv.high95) = interval[j];
    f.values.push_back(fv);
  }
  f.parameters = k;
  f.chi2 = chi2_of(pb.residual(f.model));
  f.bic = f.chi2 + k * std::log(static_cast<double>(pb.n));
  f.located.clear();
  for (const auto& c : pb.ch) f.located[c.name] = locate(c, f.model.at(c.name), st.locate_threshold);
}

// z-RMS over the points inside `ranges` (per channel), all points when there are none.
double rms_in(const std::vector<ObservedChannel>& ch, const Curves& m,
              const std::map<std::string, std::vector<LocatedRange>>& ranges) {
  bool any = false;
  for (const auto& [name, rs] : ranges) any = any || !rs.empty();
  double s = 0;
  int n = 0;
  for (const auto& c : ch) {
    const auto& rs = ranges.at(c.name);
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      bool in = !any;
      for (const auto& r : rs) in = in || (c.x[i] >= r.x0 && c.x[i] <= r.x1);
      if (!in) continue;
      const double mi = m.at(c.name)[i];
      const double d = std::isfinite(mi) ? (c.y[i] - mi) / c.sigma[i] : 1e6;
      s += d * d;
      ++n;
    }
  }
  return n ? std::sqrt(s / n) : 0.0;
}

std::vector<FitParameter> fit_parameters(const std::vector<ParameterSpec>& specs, const std::vector<double>& start,
                                         std::size_t grid_from) {
  std::vector<FitParameter> p;
  for (std::size_t j = 0; j < specs.size(); ++j) {
    FitParameter q{specs[j].name, specs[j].lower, specs[j].upper, start[j], specs[j].log_scale, j >= grid_from};
    p.push_back(q);
  }
  return p;
}

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

// A parameter's value and its place u in [0, 1] of its range (log for a log-scale one),
// as the fit maps them (least_squares_fit.hpp)
double to_u(const ParameterSpec& p, double x) {
  x = std::clamp(x, p.lower, p.upper);
  return p.log_scale ? std::log(x / p.lower) / std::log(p.upper / p.lower) : (x - p.lower) / (p.upper - p.lower);
}
double from_u(const ParameterSpec& p, double u) {
  u = std::clamp(u, 0.0, 1.0);
  return p.log_scale ? p.lower * std::pow(p.upper / p.lower, u) : p.lower + u * (p.upper - p.lower);
}

// A rough model's fitted candidate: every point its fit and scan evaluated with its chi^2,
// the curvature's standard errors, the best chi^2, and the parts of its Delta chi^2
struct Profile {
  std::vector<std::pair<std::vector<double>, double>> seen;
  std::vector<double> curvature_sigma;
  double chi_min = 0.0, statistical = 3.84, chaos = 0.0;
  int interpolate = -1;  ///< profile_intervals' (a one-parameter candidate's, -1: none)
  bool to_neighbours = false;  ///< and its to_neighbours (a grid-only candidate)
};

// A rough model's 95 % intervals: the curvature's (in log for a log-scale parameter),
// widened to every evaluated point with chi^2 <= `threshold`, inside the parameter's
// range; `sigma` (in: the curvature's) becomes at least the larger half-width / 1.96.
// Parameter `interpolate` (a one-parameter candidate's; -1: none) reaches on beyond its
// outermost point within the threshold to where its profile, linear in u between that
// point and the next evaluated one out (the lowest chi^2 at each value), crosses the
// threshold; to the range's end if no point lies further out. (Its points are those of a
// starting grid, a few per range: the span of the points alone stops a spacing short.)
// With `to_neighbours` (a grid-only candidate, each value another sample: its chi^2 from
// one value to the next is the scatter between samples, not a slope) it reaches the next
// evaluated values themselves.
std::vector<std::pair<double, double>> profile_intervals(const std::vector<ParameterSpec>& specs,
                                                         const std::vector<double>& value, std::vector<double>& sigma,
                                                         const std::vector<std::pair<std::vector<double>, double>>& seen,
                                                         double threshold, int interpolate = -1,
                                                         bool to_neighbours = false) {
  std::vector<std::pair<double, double>> interval;
  for (std::size_t j = 0; j < value.size() && j < sigma.size(); ++j) {
    const ParameterSpec& p = specs[j];
    double lo = value[j] - 1.96 * sigma[j], hi = value[j] + 1.96 * sigma[j];
    if (p.log_scale && value[j] > 0) {
      const double f = std::exp(1.96 * sigma[j] / value[j]);
      lo = value[j] / f;
      hi = value[j] * f;
    }
    for (const auto& [v, chi] : seen)
      if (chi <= threshold) {
        lo = std::min(lo, v[j]);
        hi = std::max(hi, v[j]);
      }
    if (static_cast<int>(j) == interpolate) {
      std::map<double, double> prof;  // u -> the lowest chi^2 there
      for (const auto& [v, chi] : seen) {
        const double u = to_u(p, v[j]);
        const auto it = prof.find(u);
        if (it == prof.end() || chi < it->second) prof[u] = chi;
      }
      double ulo = 2.0, uhi = -1.0;
      for (const auto& [u, chi] : prof)
        if (chi <= threshold) {
          ulo = std::min(ulo, u);
          uhi = std::max(uhi, u);
        }
      if (uhi >= 0.0) {
        auto cross = [&](double ui, double ci, double ue, double ce) {  // ci <= threshold < ce
          return to_neighbours ? ue : ui + (ue - ui) * (threshold - ci) / (ce - ci);
        };
        const auto in_lo = prof.find(ulo), in_hi = prof.find(uhi);
        const double u0 = in_lo == prof.begin()
                              ? 0.0
                              : cross(ulo, in_lo->second, std::prev(in_lo)->first, std::prev(in_lo)->second);
        const double u1 = std::next(in_hi) == prof.end()
                              ? 1.0
                              : cross(uhi, in_hi->second, std::next(in_hi)->first, std::next(in_hi)->second);
        lo = std::min(lo, from_u(p, u0));
        hi = std::max(hi, from_u(p, u1));
      }
    }
    lo = std::clamp(lo, p.lower, value[j]);
    hi = std::clamp(hi, value[j], p.upper);
    interval.push_back({lo, hi});
    sigma[j] = std::max(sigma[j], std::max(value[j] - lo, hi - value[j]) / 1.96);
  }
  return interval;
}

// The sample variance of x (n - 1 in the denominator; 0 for fewer than two values)
double sample_variance(const std::vector<double>& x) {
  if (x.size() < 2) return 0.0;
  double mean = 0.0, var = 0.0;
  for (double v : x) mean += v / static_cast<double>(x.size());
  for (double v : x) var += (v - mean) * (v - mean) / (static_cast<double>(x.size()) - 1.0);
  return var;
}

// The chaos of a rough model in a fitted one-parameter candidate's value. The fit ran on
// one realisation of the model and the recording is another: on realisation k the
// model's curve at the fit is the replicate's, m + delta_k, and a refit of the parameter
// (in u, its range mapped to [0, 1], logarithmically for a log-scale one) would move it
// by the linearised least-squares shift du_k = -s^T r_k / s^T s, r_k the replicate's
// whitened residual, s = dr/du the secant between the profile-scan points either side of
// the fit (one side and the fit at an end; a local difference of a rough model is its
// roughness, not its sensitivity); the baseline's parameters held at theirs. The spread of
// du_k over the replicates, times sqrt(2) for the recording's own realisation, is the
// realisation's standard error of u (the "sandwich" of the misspecified fit; White 1982),
// added in quadrature to each half of the fit's 95 % interval. Returns the note for the
// report, empty when there is nothing to widen (not one-parameter, no scan, < 2 replicates).
std::string widen_for_realisations(ModelFit& m, const Problem& pb, const CandidateSpec& cand, std::size_t j,
                                   const std::vector<std::vector<double>>& scan, int ci,
                                   const std::vector<Curves>& reps, const Eigen::MatrixXd& jb) {
  if (cand.parameters.size() != 1 || scan.empty() || reps.size() < 2 || m.values.size() != j + 1 ||
      m.raw.size() != j + 1)
    return "";
  const ParameterSpec& p = cand.parameters[0];
  const double span = p.log_scale ? std::log(p.upper / p.lower) : p.upper - p.lower;
  const double u0 = to_u(p, m.raw[j]);
  int below = -1, above = -1;
  for (int k = 0; k < static_cast<int>(scan.size()); ++k) {
    const double uk = to_u(p, scan[k][j]);
    if (uk < u0 && (below < 0 || uk > to_u(p, scan[below][j]))) below = k;
    if (uk > u0 && (above < 0 || uk < to_u(p, scan[above][j]))) above = k;
  }
  if (below < 0 && above < 0) return "";
  const std::vector<double> r0 = pb.residual(m.model);
  auto at = [&](int k) { return k < 0 ? r0 : pb.residual(pb.model(ci, scan[k])); };
  const std::vector<double> ra = at(above), rb = at(below);
  const double du = (above < 0 ? u0 : to_u(p, scan[above][j])) - (below < 0 ? u0 : to_u(p, scan[below][j]));
  const long n = static_cast<long>(r0.size());
  // the candidate's sensitivity and the baseline's (jb, per unit step of u), the shift of
  // the candidate's u in the joint linear refit (jb's part projected out: Frisch-Waugh)
  Eigen::MatrixXd M(n, jb.cols() + 1);
  M.leftCols(jb.cols()) = jb;
  for (long i = 0; i < n; ++i) M(i, jb.cols()) = std::isfinite(ra[i]) && std::isfinite(rb[i]) ? (ra[i] - rb[i]) / du : 0.0;
  if (!(M.col(jb.cols()).squaredNorm() > 0)) return "";
  const auto qr = M.colPivHouseholderQr();
  if (qr.rank() < M.cols()) return "";
  std::vector<double> shift;
  for (const Curves& c : reps) {
    const std::vector<double> r = pb.residual(c);
    Eigen::VectorXd rv(n);
    for (long i = 0; i < n; ++i) rv[i] = std::isfinite(r[i]) ? r[i] : 0.0;
    shift.push_back(-qr.solve(rv)[jb.cols()]);
  }
  const double su = std::sqrt(2.0 * sample_variance(shift));
  FittedValue& v = m.values[j];
  const double lo0 = v.low95, hi0 = v.high95;
  v.low95 = std::min(v.value, from_u(p, u0 - std::hypot(u0 - to_u(p, lo0), 1.96 * su)));
  v.high95 = std::max(v.value, from_u(p, u0 + std::hypot(to_u(p, hi0) - u0, 1.96 * su)));
  v.sigma = std::max(v.sigma, std::max(v.value - v.low95, v.high95 - v.value) / 1.96);
  const double d = v.display_scale;
  auto g = [](double x) { return fmt("%.3g", x); };
  const std::string spread = p.log_scale ? "a factor " + g(std::exp(1.96 * su * span)) + " either way"
                                         : "+- " + g(1.96 * su * span * d) + " " + v.display_unit;
  return m.title + ": its " + v.name + " would move between the model's realisations by " + spread +
         " (95 %; the linearised refit on " + std::to_string(reps.size()) +
         " replicates, x sqrt(2) for the recording's own realisation): its 95 % interval widened from " +
         g(lo0 * d) + "-" + g(hi0 * d) + " to " + g(v.low95 * d) + "-" + g(v.high95 * d) + " " + v.display_unit;
}

// One end of a smooth model's profile-likelihood 95 % interval (Venzon & Moolgavkar 1988;
// Bates & Watts 1988, sec. 6.1): the value of parameter j on `side` (+1 up, -1 down) of
// the fit where the profile chi2_p(theta_j) = min over the other parameters of chi^2
// has risen by 3.84 s^2 from chi2_min. In u (the range mapped to [0, 1]) from the fit:
// the curvature's bound first, then outwards by doubling until the signed root
// z = sqrt((chi2_p - chi2_min) / s^2) passes 1.96 (or the range ends), then regula falsi
// on z, which is linear in theta_j where the model is; the other parameters refitted at
// every point, each refit started where the profile's trace predicts them: for the first
// point the fit's covariance (the others' regression on theta_j, C_kj / C_jj), later the
// straight line through the two traced points nearest in theta_j.
struct ProfileEnd {
  double bound = 0.0;
  bool at_range = false;  ///< the profile stays below the threshold to the range's end
  int runs = 0;
  double lowest = 0.0;    ///< the lowest chi^2 the profile met (below chi2_min: the fit was not the minimum)
};
ProfileEnd profile_end(const Problem& pb, int c, const std::vector<ParameterSpec>& specs,
                       const std::vector<double>& fit, const Eigen::MatrixXd& cov, std::size_t j, double sigma,
                       int side, double chi_min, double s2, FitSettings inner) {
  const ParameterSpec& p = specs[j];
  const double u0 = to_u(p, fit[j]);
  const double room = side > 0 ? 1.0 - u0 : u0;
  ProfileEnd out;
  out.lowest = chi_min;
  if (room <= 1e-9) {
    out.bound = fit[j];
    out.at_range = true;
    return out;
  }
  inner.grid_points = 1;
  inner.extra_starts.clear();
  inner.covariance = false;
  inner.jobs = 1;
  // the threshold is 3.84 s^2 and the root is wanted to 2 %: the inner refits need chi^2
  // to 1e-4 of itself (s^2 >= chi^2 / dof), not the fit's 1e-6
  inner.relative_tolerance = std::max(inner.relative_tolerance, 1e-4);
  const long n = static_cast<long>(specs.size());
  std::vector<std::pair<double, std::vector<double>>> trace = {{0.0, fit}};  // (t, the refit there)
  auto predict = [&](double t) {
    std::vector<double> v = fit;
    const double xj = from_u(p, u0 + side * t);
    if (trace.size() < 2) {
      if (cov.rows() == n && cov.cols() == n && cov(j, j) > 0)
        for (long k = 0; k < n; ++k)
          if (k != static_cast<long>(j)) v[k] = fit[k] + cov(k, j) / cov(j, j) * (xj - fit[j]);
    } else {
      std::vector<std::size_t> near(trace.size());
      for (std::size_t q = 0; q < near.size(); ++q) near[q] = q;
      std::sort(near.begin(), near.end(), [&](std::size_t a, std::size_t b) {
        return std::abs(trace[a].first - t) < std::abs(trace[b].first - t);
      });
      const auto &A = trace[near[0]], &B = trace[near[1]];
      const double w = (t - A.first) / (B.first - A.first);
      for (long k = 0; k < n; ++k) v[k] = A.second[k] + w * (B.second[k] - A.second[k]);
    }
    for (long k = 0; k < n; ++k) v[k] = std::clamp(v[k], specs[k].lower, specs[k].upper);
    return v;
  };
  auto z_at = [&](double t) {
    const double xj = from_u(p, u0 + side * t);
    const std::vector<double> warm = predict(t);
    std::vector<FitParameter> fp;
    std::vector<std::size_t> idx;
    for (std::size_t k = 0; k < specs.size(); ++k)
      if (k != j) {
        fp.push_back({specs[k].name, specs[k].lower, specs[k].upper, warm[k], specs[k].log_scale, false});
        idx.push_back(k);
      }
    auto full = [&](const std::vector<double>& q) {
      std::vector<double> v = warm;
      for (std::size_t i = 0; i < idx.size(); ++i) v[idx[i]] = q[i];
      v[j] = xj;
      return v;
    };
    const FitResult r =
        fit_least_squares([&](const std::vector<double>& q) { return pb.residual(pb.model(c, full(q))); }, fp, inner);
    out.runs += r.evaluations;
    trace.push_back({t, full(r.value)});
    out.lowest = std::min(out.lowest, r.chi2);
    return std::sqrt(std::max(0.0, r.chi2 - chi_min) / s2);
  };
  const double target = 1.96;
  double t = std::abs(to_u(p, fit[j] + side * 1.96 * sigma) - u0);
  if (!(t > 1e-6)) t = 0.02;
  double a = 0.0, za = 0.0, b = std::min(t, room), zb = z_at(b);
  while (zb < target) {
    if (b >= room) {
      out.bound = from_u(p, u0 + side * room);
      out.at_range = true;
      return out;
    }
    a = b;
    za = zb;
    b = std::min(room, 2.0 * b);
    zb = z_at(b);
  }
  for (int it = 0; it < 4 && b - a > 1e-4; ++it) {
    if (std::abs(zb - target) < 0.02 * target) break;
    // safeguarded: the new point at least a tenth of the bracket from either end
    const double m = std::clamp(a + (target - za) * (b - a) / (zb - za), a + 0.1 * (b - a), b - 0.1 * (b - a));
    const double zm = z_at(m);
    if (zm < target) {
      a = m;
      za = zm;
    } else {
      b = m;
      zb = zm;
    }
  }
  out.bound = from_u(p, u0 + side * (a + (target - za) * (b - a) / (zb - za)));
  return out;
}
}  // namespace

Diagnosis diagnose(const Recording& rec, const Scenario& s, const DiagnosisSettings& settings,
                   const Progress& progress) {
  DiagnosisSettings st = settings;
  if (!s.thread_safe()) st.jobs = 1;
  auto say = [&](const std::string& m) {
    if (progress) progress(m);
  };
  Diagnosis d;
  d.test = s.test_name();
  d.recording = rec.file;
  d.control_scale = s.control_scale();
  d.control_unit = s.control_unit();
  const auto [x0, x1] = s.compared_range(rec);
  d.x0 = x0;
  d.x1 = x1;
  for (const auto& c : rec.channels) d.channels.push_back(observe(rec, c, x0, x1));
  for (const auto& c : d.channels) {
    d.x0 = std::max(d.x0, c.x.front());  // the compared range as far as it is recorded
    d.x1 = std::min(d.x1, c.x.back());
  }
  double xmax = 0.0;
  for (const auto& c : d.channels) {
    xmax = std::max(xmax, c.x.back());
    d.points += static_cast<int>(c.x.size());
  }
  const std::vector<ParameterSpec> base = s.baseline_parameters();
  std::vector<double> nominal;
  for (const auto& p : base) nominal.push_back(p.nominal);
  // a chaotic model's roughness, measured: the baseline against its perturbed rerun
  std::map<std::string, double> roughness;
  const int probes = std::max(1, st.roughness_probes);
  {
    // a rough model's probes and baseline side by side (a scenario that caches its runs
    // reuses the baseline's below); a smooth one's one probe first (it tells whether the
    // model is rough at all), its baseline only if it has one
    const bool rough = s.rough_response();
    const int n_probes = rough ? probes : 1;
    std::vector<Simulated> runs(static_cast<std::size_t>(n_probes) + 1);  // the baseline, then the probes
    parallel_for(rough ? n_probes + 1 : 1, st.jobs, [&](int q) {
      if (q < n_probes) runs[static_cast<std::size_t>(q) + 1] = s.perturbed_baseline(nominal, xmax, q);
      else runs[0] = s.simulate(-1, nominal, xmax);
    });
    if (!rough && !runs[1].x.empty()) runs[0] = s.simulate(-1, nominal, xmax);
    bool measured = true;
    for (std::size_t k = 1; k < runs.size(); ++k) measured = measured && !runs[k].x.empty();
    if (measured) {
      say("baseline: measuring the model's roughness (" + s.perturbation() +
          (runs.size() > 2 ? ", " + std::to_string(runs.size() - 1) + " probes" : std::string()) + ")");
      for (const auto& c : d.channels) {
        bool all_have = true;
        for (const auto& r : runs) all_have = all_have && r.y.count(c.name);
        if (!all_have) continue;
        // twice the sample variance between the runs at each point, averaged over the
        // points: the mean squared difference of two realisations (two runs: (u - v)^2)
        double ss = 0.0;
        int n = 0;
        std::vector<double> y(runs.size());
        for (double x : c.x) {
          bool finite = true;
          for (std::size_t k = 0; k < runs.size(); ++k) {
            y[k] = interpolate(runs[k].x, runs[k].y.at(c.name), x);
            finite = finite && std::isfinite(y[k]);
          }
          if (!finite) continue;
          ss += y.size() == 2 ? (y[0] - y[1]) * (y[0] - y[1]) : 2.0 * sample_variance(y);
          ++n;
        }
        if (n) roughness[c.name] = s.roughness_scale() * std::sqrt(ss / n);
      }
    }
  }
  d.roughness = roughness;
  // the channels before any model discrepancy, and the discrepancy each then gets (its
  // standard deviation and correlation length): a candidate with a scatter of its own is
  // judged against that instead, where larger (Scenario::own_scatter)
  const std::vector<ObservedChannel> raw_channels = d.channels;
  std::map<std::string, std::pair<double, double>> discrepancy;
  for (auto& c : d.channels) {
    // the model's own scatter, a fraction of the channel's recorded range and an absolute
    // part, or its measured roughness where larger: independent per point (in
    // quadrature) or correlated along the control (residual_analysis.hpp)
    const auto [lo, hi] = std::minmax_element(c.y.begin(), c.y.end());
    double m = std::hypot(s.model_scatter(c.name) * (*hi - *lo), s.model_scatter_absolute(c.name));
    std::string what = "model scatter";
    const auto r = roughness.find(c.name);
    if (r != roughness.end()) {
      d.notes.push_back("model roughness in " + c.name + ": the baseline rerun with " + s.perturbation() +
                        " differs from it by " + fmt("%.3g", r->second) + " RMS (" +
                        fmt("%.1f", *hi > *lo ? 100.0 * r->second / (*hi - *lo) : 0.0) +
                        " % of the recorded range) against a model scatter of " + fmt("%.3g", m) +
                        (r->second > m ? ": the roughness is taken" : ": the scatter is kept"));
      if (r->second > m) {
        m = r->second;
        what = "model roughness (measured)";
      }
    }
    const double l = s.model_scatter_correlation() * (c.x.back() - c.x.front());
    discrepancy[c.name] = {std::max(m, 0.0), l};
    if (!(m > 0)) continue;
    set_model_discrepancy(c, m, l);
    c.noise_source += (l > 0 ? " + correlated " : " + ") + what;
  }
  Problem pb{s, d.channels, xmax, d.points, {}, {}, {}};

  // 2. the baseline as given, and refitted
  say("baseline: the parameter file's model");
  d.nominal.key = d.refit.key = "baseline";
  d.nominal.title = "baseline, parameter file's values";
  d.refit.title = "baseline, own parameters refitted";
  d.nominal.model = pb.model(-1, nominal);
  fill(d.nominal, pb, base, nominal, {}, 0, st);
  d.nominal.evaluations = 1;
  say("baseline: refitting its own parameters");
  FitSettings fs = st.fit;
  fs.jobs = st.jobs;
  fs.fd_step = s.finite_difference_step();
  const FitResult rf = fit_least_squares(
      [&](const std::vector<double>& v) { return pb.residual(pb.model(-1, v)); }, fit_parameters(base, nominal, 0), fs);
  d.refit.model = pb.model(-1, rf.value);
  fill(d.refit, pb, base, rf.value, rf.sigma, static_cast<int>(base.size()), st);
  d.refit.evaluations = rf.evaluations;
  d.refit.fitted = true;
  d.refit.rms_located = rms_in(d.channels, d.refit.model, d.refit.located);
  d.nominal.rms_located = rms_in(d.channels, d.nominal.model, d.refit.located);
  // a chaotic model: the refitted baseline on fresh replicates (Scenario::replicate), for
  // the replicate check of a candidate about to be named (5.); run when the first
  // candidate reaches that check (none does on a recording the baseline explains: those
  // runs are saved)
  const bool check_replicates = st.replicates > 0 && s.replicable();
  std::vector<double> base_chi;  // the refitted baseline's chi^2 per replicate
  std::vector<Curves> base_reps;  // and its curves
  auto baseline_replicates = [&]() {
    if (!base_reps.empty()) return;
    say("replicates: the refitted baseline on " + std::to_string(st.replicates) + " fresh realisations");
    base_reps.resize(st.replicates);
    parallel_for(st.replicates, st.jobs, [&](int k) { base_reps[k] = pb.replicate(-1, d.refit.raw, k); });
    for (const auto& c : base_reps) base_chi.push_back(chi2_of(pb.residual(c)));
  };

  // 3. screening
  const std::vector<CandidateSpec> cands = s.candidates();
  auto index_of = [&](const std::string& key) {  // in the scenario's candidate list
    for (int c = 0; c < static_cast<int>(cands.size()); ++c)
      if (cands[c].key == key) return c;
    throw std::logic_error("diagnosis: no candidate '" + key + "'");
  };
  auto specs_of = [&](int c) {  // the baseline's parameters, then candidate c's
    std::vector<ParameterSpec> specs = base;
    specs.insert(specs.end(), cands[c].parameters.begin(), cands[c].parameters.end());
    return specs;
  };
  const std::vector<double> r0 = pb.residual(d.refit.model);
  const int n = static_cast<int>(r0.size());
  const double logn = std::log(static_cast<double>(n));
  Eigen::MatrixXd Jb(n, static_cast<long>(base.size()));
  const double h = s.finite_difference_step();
  std::vector<double> jb_step(base.size(), h);  // the step in u of Jb's column (inwards at the upper bound)
  parallel_for(static_cast<int>(base.size()), st.jobs, [&](int j) {
    std::vector<double> v = rf.value;
    const auto& p = base[j];
    const double up = p.log_scale ? std::pow(p.upper / p.lower, h) : 0.0;
    v[j] = p.log_scale ? v[j] * up : v[j] + h * (p.upper - p.lower);
    if (v[j] > p.upper) {
      v[j] = p.log_scale ? rf.value[j] / up : rf.value[j] - h * (p.upper - p.lower);
      jb_step[j] = -h;
    }
    const std::vector<double> r1 = pb.residual(pb.model(-1, v));
    for (int i = 0; i < n; ++i) Jb(i, j) = std::isfinite(r1[i]) && std::isfinite(r0[i]) ? r1[i] - r0[i] : 0.0;
  });
  Eigen::MatrixXd Jb_unit = Jb;  // per unit of u
  for (long j = 0; j < Jb.cols(); ++j) Jb_unit.col(j) /= jb_step[j];
  // A candidate's setting with the baseline's parameters moved along their valley: one
  // Gauss-Newton step from the refitted baseline's, with the screening's Jb, absorbing
  // what of the residual r (at v) they can. Where a candidate and a baseline parameter
  // trade off (a restraint and a friction both raise the force), a grid or a slice that
  // held the baseline at its refit would see only the valley's wall.
  auto valley = [&](std::vector<double> v, const std::vector<double>& r) {
    if (base.empty()) return v;
    Eigen::VectorXd rr(n);
    for (int i = 0; i < n; ++i) rr[i] = std::isfinite(r[i]) ? r[i] : 0.0;
    const Eigen::VectorXd t = Jb_unit.colPivHouseholderQr().solve(-rr);
    for (std::size_t j = 0; j < base.size(); ++j)
      if (std::isfinite(t[static_cast<long>(j)])) v[j] = from_u(base[j], to_u(base[j], v[j]) + t[static_cast<long>(j)]);
    return v;
  };
  Eigen::VectorXd rv(n);
  for (int i = 0; i < n; ++i) rv[i] = std::isfinite(r0[i]) ? r0[i] : 0.0;
  auto project = [&](const Eigen::MatrixXd& A) {  // min |r + A t|^2 and t
    Eigen::VectorXd t = A.colPivHouseholderQr().solve(-rv);
    return std::make_pair((rv + A * t).squaredNorm(), t);
  };
  const double base_proj = base.empty() ? rv.squaredNorm() : project(Jb).first;
  std::vector<std::pair<int, std::vector<double>>> jobs;  // (candidate, point)
  for (int c = 0; c < static_cast<int>(cands.size()); ++c)
    for (const auto& pt : cands[c].screening_points) jobs.push_back({c, pt});
  std::vector<double> screen_gain(cands.size(), -1e300);
  std::vector<double> job_gain(jobs.size(), -1e300);
  say("screening " + std::to_string(cands.size()) + " candidates (" + std::to_string(jobs.size()) + " runs)");
  parallel_for(static_cast<int>(jobs.size()), st.jobs, [&](int q) {
    const auto& [c, pt] = jobs[q];
    std::vector<double> v = rf.value;
    v.insert(v.end(), pt.begin(), pt.end());
    const std::vector<double> r1 = pb.residual(pb.model(c, v));
    Eigen::MatrixXd A(n, Jb.cols() + 1);
    A.leftCols(Jb.cols()) = Jb;
    for (int i = 0; i < n; ++i) A(i, Jb.cols()) = std::isfinite(r1[i]) && std::isfinite(r0[i]) ? r1[i] - r0[i] : 0.0;
    const auto [res, t] = project(A);
    const double a = t[Jb.cols()];
    const double removed = a > 0 ? base_proj - res : 0.0;
    job_gain[q] = removed - static_cast<double>(pt.size()) * logn;
  });
  for (std::size_t q = 0; q < jobs.size(); ++q)
    screen_gain[jobs[q].first] = std::max(screen_gain[jobs[q].first], job_gain[q]);
  std::vector<int> order(cands.size());
  for (std::size_t c = 0; c < cands.size(); ++c) order[c] = static_cast<int>(c);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return screen_gain[a] > screen_gain[b]; });
  std::vector<int> full;
  {
    // the full_fits best physical candidates, any with a predicted gain, every control and
    // every grid-only one (its response from one value to the next is another sample's:
    // a linearised screening of it says nothing, and its fit is its grid)
    int physical = 0;
    for (std::size_t q = 0; q < order.size(); ++q) {
      const bool control = cands[order[q]].control;
      if (control || cands[order[q]].grid_only || physical < st.full_fits || screen_gain[order[q]] > 0)
        full.push_back(order[q]);
      if (!control) ++physical;
    }
  }

  // 4. full fits of the promoted candidates, side by side
  std::vector<ModelFit> fits(cands.size());
  for (std::size_t c = 0; c < cands.size(); ++c) {
    fits[c].key = cands[c].key;
    fits[c].title = cands[c].title;
    fits[c].physics = cands[c].physics;
    fits[c].screen_gain = screen_gain[c];
    fits[c].control = cands[c].control;
  }
  // a rough one-parameter candidate's profile-scan points (the replicate check's
  // sensitivity, 5.), and a rough candidate's evaluated points (its interval), per candidate
  std::vector<std::vector<std::vector<double>>> scans(cands.size());
  std::vector<Profile> profiles(cands.size());
  // a candidate with a scatter of its own: its channels' problem, and the log-determinant
  // its likelihood adds to its BIC (against the model's discrepancy's; its chi^2, the
  // goodness of fit, is the one under its own covariance)
  struct OwnScatter {
    std::vector<ObservedChannel> channels;  // the recording's, with the candidate's discrepancy
    std::unique_ptr<Problem> problem;       // on them; none: the model's
    double logdet = 0.0;
    std::string note;
  };
  std::vector<OwnScatter> own(cands.size());  // (sized once: each problem refers to its channels)
  auto problem_of = [&](int ci) -> const Problem& { return own[ci].problem ? *own[ci].problem : pb; };
  auto chi2_with = [&](int ci, const Curves& m) { return chi2_of(problem_of(ci).residual(m)); };
  say("fitting " + std::to_string(full.size()) + " candidates with real simulations");
  FitSettings cfs = fs;
  cfs.jobs = std::max(1, st.jobs / std::max<int>(1, static_cast<int>(full.size())));
  parallel_for(static_cast<int>(full.size()), st.jobs, [&](int q) {
    const int c = full[q];
    const std::vector<ParameterSpec> specs = specs_of(c);
    std::vector<double> start = rf.value;
    for (const auto& p : cands[c].parameters) start.push_back(p.nominal);
    // every point the fit evaluates, for a rough model's profile interval
    std::vector<std::pair<std::vector<double>, double>> seen;
    std::mutex seen_mutex;
    const bool rough = s.rough_response();
    FitSettings cf = cfs;
    // the fit's starting grid of the candidate's parameters, the baseline at its refit
    // (fit_least_squares' own: its points run first and are cached), a one-parameter
    // candidate's profile when there is no separate scan
    std::vector<std::vector<double>> grid;
    if (cf.grid_points > 1 && !cands[c].parameters.empty()) {
      int total = 1;
      for (std::size_t q2 = 0; q2 < cands[c].parameters.size(); ++q2) total *= cf.grid_points;
      grid.resize(total);
      for (int q2 = 0; q2 < total; ++q2) {
        grid[q2] = rf.value;
        int rest = q2;
        for (const auto& p : cands[c].parameters) {
          grid[q2].push_back(from_u(p, (rest % cf.grid_points + 0.5) / cf.grid_points));
          rest /= cf.grid_points;
        }
      }
    }
    if (!base.empty() && !grid.empty()) {
      // the grid again, each point with the baseline moved along its valley
      std::vector<std::vector<double>> pts = grid;
      parallel_for(static_cast<int>(pts.size()), cf.jobs, [&](int q2) {
        std::vector<double> r = pb.residual(pb.model(c, pts[q2]));
        if (rough) {
          std::lock_guard<std::mutex> l(seen_mutex);
          seen.push_back({pts[q2], chi2_of(r)});
        }
        pts[q2] = valley(pts[q2], r);
      });
      cf.extra_starts = pts;
    }
    if (cands[c].grid_only) {  // the best of its grid (and its valley's points)
      cf.max_iterations = 0;
      cf.covariance = false;
    }
    const FitResult f = fit_least_squares(
        [&](const std::vector<double>& v) {
          std::vector<double> r = pb.residual(pb.model(c, v));
          if (rough) {
            std::lock_guard<std::mutex> l(seen_mutex);
            seen.push_back({v, chi2_of(r)});
          }
          return r;
        },
        fit_parameters(specs, start, base.size()), cf);
    std::vector<double> value = f.value, sigma = f.sigma;
    double fit_chi2 = f.chi2;
    if (const auto scatter = s.own_scatter(c); !scatter.empty()) {
      // judged against its own scatter where larger than the model's: the channels
      // again with that discrepancy, every evaluated point rescored (from the cache)
      OwnScatter& o = own[c];
      o.channels = raw_channels;
      std::string what;
      for (auto& oc : o.channels) {
        const auto [m0, l] = discrepancy.at(oc.name);
        const auto it = scatter.find(oc.name);
        const double so = it != scatter.end() ? it->second : 0.0;
        if (std::max(so, m0) > 0) set_model_discrepancy(oc, std::max(so, m0), l);
        what += (what.empty() ? "" : ", ") + oc.name + " " + fmt("%.3g", so) + " (the model's " + fmt("%.3g", m0) + ")";
      }
      for (const auto& oc : o.channels) o.logdet += log_det(oc);
      for (const auto& oc : d.channels) o.logdet -= log_det(oc);
      o.problem.reset(new Problem{s, o.channels, xmax, d.points, {}, {}, {}});
      for (auto& [v, chi] : seen) chi = chi2_with(c, problem_of(c).model(c, v));
      fit_chi2 = chi2_with(c, problem_of(c).model(c, f.value));
      o.note = cands[c].title + ": judged against its own scatter, between the samples of its ballast at each "
                    "value tried (one sample about their mean, and the recording's sample against the mean): " +
                    what + "; its likelihood's log-determinant adds " + fmt("%.1f", o.logdet) + " to its BIC";
    }
    std::atomic<int> scan_runs{0};  // the profile scan's runs, beside the fit's
    if (rough && st.profile_scan == 0 && cands[c].parameters.size() == 1) scans[c] = grid;
    std::vector<std::pair<double, double>> interval;  // a rough model's 95 % intervals
    if (rough && st.profile_scan > 0 && cands[c].parameters.size() == 1) {
      // a slice across the candidate's range through the fit: where the response is flat
      // or saturates (a restraint that already carries the whole block) the fit's own
      // steps stay near its optimum and the interval would claim a precision it lacks
      const std::size_t j = base.size();
      const ParameterSpec& p = cands[c].parameters[0];
      std::vector<std::vector<double>> scan;
      for (int k = 0; k < st.profile_scan; ++k) {
        const double u = (k + 0.5) / st.profile_scan;
        std::vector<double> v = f.value;
        v[j] = from_u(p, u);
        scan.push_back(v);
      }
      scans[c] = scan;
      // and each with the baseline moved along its valley: the profile, not a slice
      parallel_for(static_cast<int>(scan.size()), cfs.jobs, [&](int k) {
        const std::vector<double> r = pb.residual(pb.model(c, scan[k]));
        const std::vector<double> w = valley(scan[k], r);
        scan_runs += w == scan[k] ? 1 : 2;
        const double chi_w = w == scan[k] ? chi2_of(r) : chi2_of(pb.residual(pb.model(c, w)));
        std::lock_guard<std::mutex> l(seen_mutex);
        seen.push_back({scan[k], chi2_of(r)});
        seen.push_back({w, chi_w});
      });
    }
    if (rough && cands[c].free_scan > 0 && cands[c].parameters.size() == 1) {
      // a remapping of one run: its whole profile at no simulation's cost (the other
      // parameters at their fit)
      const std::size_t j = base.size();
      const ParameterSpec& p = cands[c].parameters[0];
      const int N = cands[c].free_scan;
      std::vector<std::pair<std::vector<double>, double>> dense(N);
      parallel_for(N, cfs.jobs, [&](int k) {
        std::vector<double> v = f.value;
        v[j] = from_u(p, (k + 0.5) / N);
        dense[k] = {v, chi2_of(pb.residual(pb.model(c, v)))};
      });
      std::lock_guard<std::mutex> l(seen_mutex);
      seen.insert(seen.end(), dense.begin(), dense.end());
    }
    if (rough && !seen.empty()) {
      const auto best = std::min_element(seen.begin(), seen.end(),
                                         [](const auto& a, const auto& b) { return a.second < b.second; });
      if (best->second < fit_chi2) value = best->first;
      const double chi_min = std::min(best->second, fit_chi2);
      const double dof = std::max(1, pb.n - static_cast<int>(specs.size()));
      const int interp = cands[c].parameters.size() == 1 ? static_cast<int>(base.size()) : -1;
      // The curvature's standard errors are the Jacobian's at the fit's own optimum. Where a
      // better evaluated point took its place (the fit stuck on a rough curve, or on a flat
      // stretch where the Jacobian vanishes and the parameter looks undetermined, and its
      // profile found the minimum elsewhere), they describe another point: the one-parameter
      // candidate's own interval is then its profile's alone.
      std::vector<double> curvature = f.sigma;
      if (value != f.value && interp >= 0) curvature[static_cast<std::size_t>(interp)] = 0.0;
      sigma = curvature;
      // Delta chi^2 of a 95 % interval, plus the chi^2's own fluctuation between values a
      // rough model cannot tell apart (the standard deviation of a chi^2 variable; the
      // replicate check measures it for the candidate it checks)
      const double delta = 3.84 * std::max(1.0, chi_min / dof) + std::sqrt(2.0 * dof);
      interval = profile_intervals(specs, value, sigma, seen, chi_min + delta, interp, cands[c].grid_only);
      profiles[c] = {seen,   curvature, chi_min, 3.84 * std::max(1.0, chi_min / dof), std::sqrt(2.0 * dof),
                     interp, cands[c].grid_only};
    }
    ModelFit& m = fits[c];
    m.model = pb.model(c, value);
    fill(m, problem_of(c), specs, value, sigma, static_cast<int>(specs.size()), st, interval);
    m.bic += own[c].logdet;
    m.evaluations = f.evaluations + scan_runs;
    m.covariance = f.covariance;
    m.fitted = true;
    m.gain = d.refit.bic - m.bic;
    m.rms_located = rms_in(d.channels, m.model, d.refit.located);
    say("  " + cands[c].key + ": chi2 " + fmt("%.1f", m.chi2) + ", BIC gain " + fmt("%.1f", m.gain) + " (" +
        std::to_string(m.evaluations) + " runs)");
  });
  std::sort(fits.begin(), fits.end(), [](const ModelFit& a, const ModelFit& b) {
    if (a.fitted != b.fitted) return a.fitted;
    return a.fitted ? a.gain > b.gain : a.screen_gain > b.screen_gain;
  });
  d.candidates = fits;

  for (const OwnScatter& o : own)
    if (!o.note.empty()) d.notes.push_back(o.note);
  if (pb.failed > 0)
    d.notes.push_back(std::to_string(pb.failed.load()) + " simulation(s) failed and counted as misses; the first: " +
                      pb.first_failure);
  // 5. verdict
  bool refit_ranges = false;
  std::string where;
  for (const auto& c : d.channels)
    for (const auto& r : d.refit.located.at(c.name)) {
      refit_ranges = true;
      where += (where.empty() ? "" : "; ") + describe(r, c.name, d.control_scale, d.control_unit);
    }
  // what the roughness control gained, and the fitted physical candidates by gain
  double control_gain = 0.0;
  bool have_control = false;
  std::vector<int> physical;
  for (int c = 0; c < static_cast<int>(d.candidates.size()); ++c) {
    const ModelFit& m = d.candidates[c];
    if (!m.fitted) continue;
    if (m.control) {
      control_gain = std::max(control_gain, m.gain);
      have_control = true;
    } else {
      physical.push_back(c);
    }
  }
  // a chaotic model: the candidate about to be named rerun with the refitted baseline on
  // fresh replicates; one whose gain does not hold there is set aside and the next
  // (if it too gains `strong` over the control) checked in its place
  std::string not_held;
  {
    for (std::size_t q = 0; q < physical.size() && check_replicates; ++q) {
      ModelFit& m = d.candidates[physical[q]];
      if (m.gain - control_gain < st.strong) break;
      baseline_replicates();
      say("replicates: " + m.key + " at its fit on the same realisations");
      std::vector<double> chi(st.replicates, 0.0);
      std::vector<Curves> reps(st.replicates);
      parallel_for(st.replicates, st.jobs, [&](int k) {
        reps[k] = pb.replicate(index_of(m.key), m.raw, k);
        chi[k] = chi2_with(index_of(m.key), reps[k]);
      });
      // replicates whose run failed (NaN curves) left out, of both
      auto finite = [](const Curves& c) {
        for (const auto& [name, y] : c)
          for (double v : y)
            if (!std::isfinite(v)) return false;
        return true;
      };
      std::vector<Curves> B, C;
      for (int k = 0; k < st.replicates; ++k)
        if (finite(base_reps[k]) && finite(reps[k])) {
          B.push_back(base_reps[k]);
          C.push_back(reps[k]);
        }
      const int R = static_cast<int>(B.size());
      if (R < 2) {
        not_held += (not_held.empty() ? "" : "; ") + m.title + ": its replicates failed, so its gain is unchecked";
        physical.erase(physical.begin() + static_cast<long>(q));
        --q;
        continue;
      }
      // the ensemble statistic: the recording against the mean curve of the replicates
      // (the model's expected response; its chaos shrinks as 1/sqrt(R)), the candidate's
      // against the baseline's; jackknife standard error
      auto mean_of = [&](const std::vector<Curves>& v, int skip) {
        Curves out;
        for (const auto& [name, y] : v[0]) out[name].assign(y.size(), 0.0);
        const double w = 1.0 / (static_cast<double>(v.size()) - (skip >= 0 ? 1.0 : 0.0));
        for (int k = 0; k < static_cast<int>(v.size()); ++k)
          if (k != skip)
            for (const auto& [name, y] : v[k])
              for (std::size_t i = 0; i < y.size(); ++i) out[name][i] += w * y[i];
        return out;
      };
      const double penalty = (m.parameters - d.refit.parameters) * std::log(static_cast<double>(pb.n));
      auto ens = [&](int skip) {
        return chi2_of(pb.residual(mean_of(B, skip))) - chi2_with(index_of(m.key), mean_of(C, skip)) -
               own[index_of(m.key)].logdet - penalty;
      };
      const double eg = ens(-1);
      std::vector<double> jk(R);
      double jm = 0.0;
      for (int k = 0; k < R; ++k) {
        jk[k] = ens(k);
        jm += jk[k] / R;
      }
      double jv = 0.0;
      for (int k = 0; k < R; ++k) jv += (jk[k] - jm) * (jk[k] - jm);
      const double ee = std::sqrt((R - 1.0) / R * jv);
      m.replicated = R;
      m.replicated_gain = eg;
      m.replicated_error = ee;
      const Profile& pr = profiles[index_of(m.key)];
      {
        // how far the candidate's chi^2 moves between realisations at its fit, measured:
        // the standard deviation of its replicates', x sqrt(2) for two values' difference,
        // x 1.96; where it exceeds the allowance its interval was found with, the interval
        // reaches every evaluated point within the measured allowance
        std::vector<double> cc;
        for (double x : chi)
          if (x < 1e11) cc.push_back(x);  // a failed run is a large miss, not a realisation
        const double var = sample_variance(cc);
        const double moves = cc.size() >= 2 ? 1.96 * std::sqrt(2.0 * var) : 0.0;
        if (!pr.seen.empty() && moves > pr.chaos && m.values.size() == pr.curvature_sigma.size()) {
          std::vector<double> sig = pr.curvature_sigma;
          const std::vector<ParameterSpec> specs = specs_of(index_of(m.key));
          const auto iv = profile_intervals(specs, m.raw, sig, pr.seen, pr.chi_min + pr.statistical + moves, pr.interpolate,
                                            pr.to_neighbours);
          for (std::size_t j = 0; j < iv.size(); ++j) {
            m.values[j].low95 = iv[j].first;
            m.values[j].high95 = iv[j].second;
            m.values[j].sigma = sig[j];
          }
          const std::string note = m.title + ": its chi2 moves by " + fmt("%.1f", std::sqrt(var)) +
                                   " (standard deviation) between " + std::to_string(cc.size()) +
                                   " realisations at its fit, so its 95 % interval reaches every evaluated point "
                                   "within " + fmt("%.1f", pr.statistical + moves) + " of the best chi2 (" +
                                   fmt("%.1f", pr.statistical + pr.chaos) + " before: sqrt(2 dof) for the chaos)";
          d.notes.push_back(note);
          say("  " + note);
        }
      }
      {
        const std::string w = widen_for_realisations(m, problem_of(index_of(m.key)), cands[index_of(m.key)], base.size(),
                                                     scans[index_of(m.key)], index_of(m.key), C, Jb_unit);
        if (!w.empty()) {
          d.notes.push_back(w);
          say("  " + w);
        }
      }
      std::string list;
      for (int k = 0; k < st.replicates; ++k) list += fmt(" %.1f", base_chi[k]) + "/" + fmt("%.1f", chi[k]);
      say("  " + m.key + ": BIC gain " + fmt("%.1f", eg) + " +- " + fmt("%.1f", ee) + " on the replicates (" +
          fmt("%.1f", m.gain) + " at its fit; each replicate's chi2, baseline/candidate:" + list + ")");
      // held: the gain exceeds `strong` by twice its standard error (a chaotic model's chi^2
      // moves between realisations by tens: a few correlated modes, not n independent points)
      m.held = m.replicated_gain - 2.0 * m.replicated_error >= st.strong;
      if (!m.held) {
        not_held += (not_held.empty() ? "" : "; ") + m.title + " gains " + fmt("%.1f", m.gain) + " at its fit but " +
                    fmt("%.1f", m.replicated_gain) + " +- " + fmt("%.1f", m.replicated_error) + " on " +
                    std::to_string(R) + " fresh realisations of the model (" + fmt("%.0f", st.strong) +
                    " + 2 standard errors needed)";
        physical.erase(physical.begin() + static_cast<long>(q));
        --q;
      } else {
        break;
      }
    }
  }
  const int ib = physical.size() > 0 ? physical[0] : -1, i2 = physical.size() > 1 ? physical[1] : -1;
  const ModelFit* b = ib >= 0 ? &d.candidates[ib] : nullptr;
  const ModelFit* second = i2 >= 0 ? &d.candidates[i2] : nullptr;
  const std::string over_control =
      have_control ? " over the roughness control's " + fmt("%.1f", control_gain) : std::string();
  if (!b || b->gain - control_gain < st.strong) {
    d.verdict = refit_ranges ? Verdict::unexplained : Verdict::no_mismatch;
    const std::string best_gain = "best BIC gain " + fmt("%.1f", b ? b->gain : 0.0) +
                                  (have_control ? ", the roughness control's " + fmt("%.1f", control_gain) : "");
    d.statement = refit_ranges
                      ? "mismatch that no candidate explains (" + best_gain + "; " + fmt("%.0f", st.strong) +
                            " needed" + (have_control ? " beyond the control" : "") + "): " + where
                      : "no significant mismatch: the baseline with its own parameters refitted agrees with the "
                        "recording within its noise" +
                            std::string(have_control ? " and roughness" : "") + " (" + best_gain + "; " +
                            fmt("%.0f", st.strong) + " needed" + (have_control ? " beyond the control" : "") + ")";
    if (!not_held.empty()) d.statement += "; " + not_held;
  } else {
    d.best = ib;
    bool left = false;
    std::string left_where;
    for (const auto& c : d.channels)
      for (const auto& r : b->located.at(c.name)) {
        left = true;
        left_where += (left_where.empty() ? "" : "; ") + describe(r, c.name, d.control_scale, d.control_unit);
      }
    const double dof = std::max(1, d.points - b->parameters);
    const double red = b->chi2 / dof;
    d.improvement = d.refit.rms_located > 0 ? 1.0 - b->rms_located / d.refit.rms_located : 0.0;
    // where the refitted baseline leaves located ranges, an explanation removes at least
    // `explained_improvement` of their RMS misfit (without them the misfit is spread
    // over the whole curve, mostly noise, and the BIC alone decides)
    const bool little = refit_ranges && d.improvement < st.explained_improvement;
    if (left || red > st.explained_chi2 || little) {
      d.verdict = Verdict::partly_explained;
      d.statement = b->title + " improves the fit (BIC gain " + fmt("%.1f", b->gain) +
                    ") but does not explain all of it (chi2/dof " + fmt("%.2f", red) +
                    (little ? "; the located ranges' misfit reduced by only " + fmt("%.0f", 100.0 * d.improvement) +
                                  " %, " + fmt("%.0f", 100.0 * st.explained_improvement) + " % asked"
                            : std::string()) +
                    ")" + (left ? "; what remains: " + left_where : std::string()) + "; no confident identification";
    } else if (second && b->gain - second->gain < st.ambiguity) {
      d.verdict = Verdict::ambiguous;
      d.statement = "ambiguous: " + b->title + " (BIC gain " + fmt("%.1f", b->gain) + ") or " + second->title +
                    " (" + fmt("%.1f", second->gain) + ") explain the recording about equally well";
    } else {
      d.verdict = Verdict::explained;
      d.statement = "explained by " + b->title + " (BIC gain " + fmt("%.1f", b->gain) + " over the refitted baseline" +
                    over_control;
      if (second) d.statement += ", " + fmt("%.1f", b->gain - second->gain) + " over the runner-up";
      d.statement += ")";
    }
  }
  // 6. a smooth model: the named candidate's own parameters get profile-likelihood intervals
  if (d.best >= 0 && st.profile_likelihood && !s.rough_response()) {
    ModelFit& m = d.candidates[d.best];
    const int c = index_of(m.key);
    const std::vector<ParameterSpec> specs = specs_of(c);
    if (m.raw.size() == specs.size() && m.values.size() == specs.size()) {
      say("profile likelihood: " + m.key);
      const double dof = std::max(1, pb.n - static_cast<int>(specs.size()));
      const double s2 = std::max(1.0, m.chi2 / dof);
      const int np = static_cast<int>(specs.size() - base.size());
      std::vector<ProfileEnd> ends(2 * static_cast<std::size_t>(np));
      parallel_for(2 * np, st.jobs, [&](int q) {
        const std::size_t j = base.size() + static_cast<std::size_t>(q / 2);
        ends[q] = profile_end(pb, c, specs, m.raw, m.covariance, j, m.values[j].sigma, q % 2 ? 1 : -1, m.chi2, s2, fs);
      });
      int runs = 0;
      double lowest = m.chi2;
      std::string list;
      for (int k = 0; k < np; ++k) {
        FittedValue& v = m.values[base.size() + k];
        const ProfileEnd &lo = ends[2 * k], &hi = ends[2 * k + 1];
        runs += lo.runs + hi.runs;
        lowest = std::min({lowest, lo.lowest, hi.lowest});
        auto g = [&](double x) { return fmt("%.3g", x * v.display_scale); };
        list += (list.empty() ? "" : "; ") + v.name + " " + g(lo.bound) + (lo.at_range ? " (range)" : "") + " to " +
                g(hi.bound) + (hi.at_range ? " (range)" : "") + " " + v.display_unit + " (the curvature's " +
                g(v.low95) + " to " + g(v.high95) + ")";
        v.low95 = std::min(lo.bound, v.value);
        v.high95 = std::max(hi.bound, v.value);
      }
      std::string note = m.title + ": 95 % intervals from its profile likelihood (chi2 up by " +
                         fmt("%.1f", 3.84 * s2) + ", the other parameters refitted at each point; " +
                         std::to_string(runs) + " runs): " + list;
      if (lowest < m.chi2 - 1e-3 * std::max(1.0, m.chi2))
        note += "; the profile met a lower chi2 (" + fmt("%.2f", lowest) + " against the fit's " +
                fmt("%.2f", m.chi2) + "): the fit stopped short of the minimum, the interval spans both";
      d.notes.push_back(note);
      say("  " + note);
    }
  }
  return d;
}

}  // namespace bg::diagnosis
