#include "synthetic_recording.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <random>
#include <stdexcept>

#include "dem/atomic_file.hpp"
#include "diagnosis/pullout_scenario.hpp"
#include "fem/strain_stiffening.hpp"

namespace bg::diagnosis {

namespace {
std::string pullout_effects_text() {
  std::string t;
  for (const auto& e : synthetic_pullout_effects()) t += (t.empty() ? "" : ", ") + e;
  return t;
}
// uniform in [0, 1) from 53 bits and a normal by Box-Muller: the same numbers on every
// platform (the std distributions are implementation-defined)
double uniform(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * (1.0 / 9007199254740992.0); }
double normal(std::mt19937_64& g) {
  const double u1 = 1.0 - uniform(g), u2 = uniform(g);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.28318530717958647692 * u2);
}
}  // namespace

std::vector<std::string> synthetic_effects() {
  return {"none", "rib plasticity", "grip slack", "strain stiffening", "junction rotation yield"};
}
std::vector<std::string> synthetic_pullout_effects() {
  return {"none", "clamp compliance", "clamp slack", "rolling resistance", "surcharge restraint", "front wall friction",
          "junction rotation yield", "rib plasticity", "ballast shape", "ballast friction"};
}

Recording make_calibration_recording(fem::CalibrationTest t, const fem::Product& p0,
                                     const fem::CalibrationSettings& s0, const SyntheticSettings& g,
                                     SyntheticTruth& truth) {
  const bool tension = t != fem::CalibrationTest::in_plane_rotation;
  if (g.repeats < 1 || g.points < 5 || !(g.noise >= 0) || !(g.modulus_variation >= 0) || !(g.rupture_variation >= 0))
    throw std::invalid_argument("synthetic recording: repeats >= 1, points >= 5, noise and variations >= 0");
  bool known = false;
  for (const auto& e : synthetic_effects()) known = known || e == g.effect;
  if (!known) throw std::invalid_argument("synthetic recording: unknown effect '" + g.effect + "'");
  if (!tension && (g.effect == "rib plasticity" || g.effect == "strain stiffening"))
    throw std::invalid_argument("synthetic recording: effect '" + g.effect + "' needs a tension test");
  if (tension && g.effect == "junction rotation yield")
    throw std::invalid_argument("synthetic recording: effect '" + g.effect + "' needs the in-plane rotation test");
  std::mt19937_64 rng(g.seed);
  auto pick = [&](double lo, double hi) {
    const double u = g.magnitude >= 0 ? std::min(1.0, g.magnitude) : uniform(rng);
    return lo + u * (hi - lo);
  };
  truth = {};
  truth.effect = g.effect;
  truth.seed = g.seed;
  fem::Product p = p0;
  fem::CalibrationSettings s = s0;
  s.allow_rupture = true;
  s.output_prefix.clear();
  double stiffening = 0.0;
  if (g.effect == "rib plasticity") {
    p.rib_yield.yield_strain = pick(0.015, 0.06);
    p.rib_yield.post_yield_ratio = pick(0.15, 0.6);
    truth.values = {{"yield strain", p.rib_yield.yield_strain},
                    {"post-yield stiffness ratio", p.rib_yield.post_yield_ratio}};
  } else if (g.effect == "grip slack") {
    s.grip_slack = tension ? pick(0.2e-3, 1.5e-3) : pick(0.1, 0.6);
    truth.values = {{tension ? "grip slack" : "grip play", s.grip_slack}};
  } else if (g.effect == "junction rotation yield") {
    const double deg = pick(0.5, 2.2);  // the connector's share: the test's curve bends at ~1.7x that
    p.junction_rotation_yield.yield_angle = deg * 3.14159265358979323846 / 180.0;
    p.junction_rotation_yield.post_yield_ratio = pick(0.15, 0.6);
    truth.values = {{"rotation yield angle", deg},
                    {"rotation post-yield ratio", p.junction_rotation_yield.post_yield_ratio}};
  } else if (g.effect == "strain stiffening") {
    stiffening = pick(4.0, 12.0);
    truth.values = {{"stiffening coefficient", stiffening}};
  }
  if (stiffening > 0)
    s.rib_law = [stiffening](const fem::ElasticBrittleParameters& e) {
      return std::make_shared<fem::StrainStiffening>(e, stiffening);
    };
  Recording r;
  r.file = "synthetic";
  r.control = tension ? "strain" : "angle";
  const std::string ch = tension ? "force" : "moment";
  r.channels = {ch};
  double sigma = -1.0;
  for (int k = 0; k < g.repeats; ++k) {
    fem::Product q = p;
    const double fe = std::max(0.5, 1.0 + g.modulus_variation * normal(rng));
    const double fr = std::max(0.5, 1.0 + g.rupture_variation * normal(rng));
    fem::CalibrationSettings sk = s;
    switch (t) {
      case fem::CalibrationTest::single_rib:
        q.rib_material.youngs_modulus *= fe;
        q.rib_material.rupture_strain *= fr;
        break;
      case fem::CalibrationTest::single_junction:
        q.junction_material.youngs_modulus *= fe;
        q.junction_material.rupture_strain *= fr;
        q.rib_material.rupture_strain *= fr;
        break;
      case fem::CalibrationTest::in_plane_rotation: q.junction_rotation_stiffness *= fe; break;
    }
    if (tension) {
      sk.max_strain = 0.25;
      sk.increments = 500;
    } else {
      sk.increments = 200;
    }
    const fem::CalibrationCurve c = fem::run_calibration_test(t, q, sk);
    if (tension && !c.ruptured)
      throw std::runtime_error("synthetic recording: the specimen did not fail by 25 % strain");
    if (sigma < 0) sigma = g.noise * c.peak;
    // sample the curve: up to the last point before failure, then a few past it
    const double xf = tension ? c.x_at_peak : c.x.back();
    std::vector<double> cx, cy;  // the loading branch only (the drop excluded)
    for (std::size_t i = 0; i < c.x.size(); ++i) {
      if (tension && c.x[i] > xf) break;
      if (!cx.empty() && !(c.x[i] > cx.back())) continue;
      cx.push_back(c.x[i]);
      cy.push_back(c.y[i]);
    }
    Repeat rep;
    auto& y = rep.y[ch];
    for (int i = 1; i <= g.points; ++i) {
      const double x = xf * i / g.points;
      const auto it = std::upper_bound(cx.begin(), cx.end(), x);
      double v = cy.back();
      if (it != cx.end() && it != cx.begin()) {
        const std::size_t j = static_cast<std::size_t>(it - cx.begin());
        v = cy[j - 1] + (x - cx[j - 1]) / (cx[j] - cx[j - 1]) * (cy[j] - cy[j - 1]);
      }
      rep.x.push_back(x);
      y.push_back(v + sigma * normal(rng));
    }
    if (tension)
      for (int i = 1; i <= 3; ++i) {
        rep.x.push_back(xf + 0.002 * i);
        y.push_back(sigma * normal(rng));
      }
    r.repeats.push_back(rep);
  }
  return r;
}

namespace {
// The recording of a simulated pull-out curve: its rows up to pull_distance, every
// every-th, noise of g.noise times the curve's peak force and porosity range.
Recording record_curve(const Simulated& sim, double pull_distance, const SyntheticSettings& g, std::mt19937_64& rng,
                       int every) {
  Recording r;
  r.file = "synthetic";
  r.control = "displacement";
  r.channels = {"force", "porosity"};
  Repeat rep;
  const auto& F = sim.y.at("force");
  const auto& P = sim.y.at("porosity");
  double fmax = 0, pmin = 1e300, pmax = -1e300;
  for (std::size_t i = 0; i < F.size(); ++i) {
    fmax = std::max(fmax, std::abs(F[i]));
    pmin = std::min(pmin, P[i]);
    pmax = std::max(pmax, P[i]);
  }
  for (std::size_t i = 0; i < sim.x.size(); i += static_cast<std::size_t>(every)) {
    if (sim.x[i] > pull_distance + 1e-12) break;
    rep.x.push_back(sim.x[i]);
    rep.y["force"].push_back(F[i] + g.noise * fmax * normal(rng));
    rep.y["porosity"].push_back(P[i] + g.noise * (pmax - pmin) * normal(rng));
  }
  if (g.strains)
    for (const char* name : {"strain AB", "strain BC", "strain CD", "strain DE"}) {
      const auto it = sim.y.find(name);
      if (it == sim.y.end() || it->second.size() != sim.x.size()) continue;
      const auto [lo, hi] = std::minmax_element(it->second.begin(), it->second.end());
      const double range = *hi - *lo;
      auto& out = rep.y[name];
      for (std::size_t i = 0; i < sim.x.size() && out.size() < rep.x.size(); i += static_cast<std::size_t>(every))
        out.push_back(it->second[i] + g.noise * range * normal(rng));
      r.channels.push_back(name);
    }
  r.repeats.push_back(rep);
  return r;
}
}  // namespace

Recording make_pullout_recording(const PulloutScenario& model, double pull_distance, const SyntheticSettings& g,
                                 SyntheticTruth& truth, int every) {
  if (!(g.noise >= 0) || every < 1) throw std::invalid_argument("synthetic pull-out recording: noise >= 0, every >= 1");
  std::mt19937_64 rng(g.seed);
  auto pick = [&](double lo, double hi, bool log) {
    const double u = g.magnitude >= 0 ? std::min(1.0, g.magnitude) : uniform(rng);
    return log ? lo * std::pow(hi / lo, u) : lo + u * (hi - lo);
  };
  truth = {};
  truth.effect = g.effect;
  truth.seed = g.seed;
  std::vector<double> v;
  const auto base = model.baseline_parameters();
  for (const auto& p : base) v.push_back(p.nominal);
  int cand = -1;
  std::vector<std::pair<std::string, std::string>> extra;  // out-of-library .prm entries
  const auto cands = model.candidates();
  auto index = [&](const std::string& key) {
    for (std::size_t c = 0; c < cands.size(); ++c)
      if (cands[c].key == key) return static_cast<int>(c);
    throw std::invalid_argument("synthetic pull-out recording: the model offers no candidate " + key +
                                " (surcharge restraint needs a model with a surcharge block, front wall "
                                "friction one with a frictionless front wall, junction rotation yield and rib "
                                "plasticity an FE grid whose junctions or ribs do not yield already, ballast "
                                "shape a model asked to "
                                "offer it)");
  };
  if (g.effect == "clamp compliance") {
    cand = index("clamp_compliance");
    v.push_back(pick(5e4, 5e5, true));
    truth.values = {{"clamp stiffness", v.back()}};
  } else if (g.effect == "clamp slack") {
    cand = index("clamp_slack");
    v.push_back(pick(3e-4, 3e-3, true));
    truth.values = {{"clamp slack", v.back()}};
  } else if (g.effect == "rolling resistance") {
    cand = index("rolling_resistance");
    v.push_back(pick(0.05, 0.25, false));
    truth.values = {{"rolling friction", v.back()}};
  } else if (g.effect == "surcharge restraint") {
    cand = index("surcharge_restraint");
    v.push_back(pick(3e4, 5e5, true));
    truth.values = {{"restraint stiffness", v.back()}};
  } else if (g.effect == "front wall friction") {
    cand = index("front_wall_friction");
    v.push_back(pick(0.2, 0.7, false));
    truth.values = {{"front wall friction", v.back()}};
  } else if (g.effect == "junction rotation yield") {  // the calibration generator's ranges
    cand = index("junction_rotation_yield");
    v.push_back(pick(0.5, 2.2, false));
    v.push_back(pick(0.15, 0.6, false));
    truth.values = {{"rotation yield angle", v[v.size() - 2]}, {"rotation post-yield ratio", v.back()}};
  } else if (g.effect == "rib plasticity") {  // within the pull-out's rib strains (~1 % by 20 mm)
    cand = index("rib_plasticity");
    v.push_back(pick(0.004, 0.012, true));
    v.push_back(pick(0.1, 0.5, false));
    truth.values = {{"yield strain", v[v.size() - 2]}, {"post-yield stiffness ratio", v.back()}};
  } else if (g.effect == "ballast shape") {  // angular graded clumps, a sample of their own
    cand = index("ballast_shape");
    v.push_back(pick(0.72, 0.98, false));
    truth.values = {{"clump aspect ratio", v.back()}};
  } else if (g.effect == "ballast friction") {  // NOT in the library: the ballast's own friction
    char mu[32];
    std::snprintf(mu, sizeof mu, "%.4f", pick(0.8, 1.0, false));
    extra.push_back({"Contact/friction", mu});
    truth.values = {{"ballast friction", std::stod(mu)}};
  } else if (g.effect != "none") {
    throw std::invalid_argument("synthetic pull-out recording: unknown effect '" + g.effect + "' (" +
                                pullout_effects_text() + ")");
  }
  return record_curve(model.simulate_with(cand, v, pull_distance, extra), pull_distance, g, rng, every);
}

Recording record_pullout_curve(const std::string& curve_file, double pull_distance, const SyntheticSettings& g,
                               SyntheticTruth& truth, int every) {
  if (!(g.noise >= 0) || every < 1) throw std::invalid_argument("synthetic pull-out recording: noise >= 0, every >= 1");
  if (g.effect != "none")
    throw std::invalid_argument("synthetic pull-out recording: a curve already run ('" + curve_file +
                                "') is recorded as it is: effect must be none, not '" + g.effect + "'");
  const Simulated all = read_pullout_curve(curve_file);
  Simulated sim;  // the rows a run to pull_distance would have made (the noise scales with their peak)
  for (std::size_t i = 0; i < all.x.size() && all.x[i] <= pull_distance + 1e-12; ++i) {
    sim.x.push_back(all.x[i]);
    for (const auto& [name, y] : all.y)
      if (i < y.size()) sim.y[name].push_back(y[i]);
  }
  if (sim.x.size() < 2 || !sim.y.count("force") || !sim.y.count("porosity") ||
      sim.y.at("force").size() != sim.x.size() || sim.y.at("porosity").size() != sim.x.size())
    throw std::invalid_argument("pull-out curve '" + curve_file +
                                "': not a coupled_pullout pullout.csv (needs displacement_mm, force_kN and "
                                "porosity on two rows or more)");
  if (all.x.back() < pull_distance - 1e-9)
    throw std::invalid_argument("pull-out curve '" + curve_file + "' ends at " + std::to_string(all.x.back() * 1e3) +
                                " mm, short of the pull distance " + std::to_string(pull_distance * 1e3) + " mm");
  truth = {};
  truth.effect = "none (the curve of " + curve_file + ")";
  truth.seed = g.seed;
  std::mt19937_64 rng(g.seed);
  return record_curve(sim, pull_distance, g, rng, every);
}

void write_truth(const std::string& path, const SyntheticTruth& t) {
  dem::AtomicOfstream o(path);
  o << "{\n  \"effect\": \"" << t.effect << "\",\n  \"seed\": " << t.seed << ",\n  \"values\": {";
  char b[64];
  for (std::size_t k = 0; k < t.values.size(); ++k) {
    std::snprintf(b, sizeof b, "%.9g", t.values[k].second);
    o << (k ? ", " : "") << "\"" << t.values[k].first << "\": " << b;
  }
  o << "}\n}\n";
  o.commit();
}

}  // namespace bg::diagnosis
