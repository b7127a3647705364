#include "bonded_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <stdexcept>
#include <tuple>

#include "dem/checkpoint.hpp"
#include "dem/linear_contact.hpp"

namespace bg::coupling {

namespace {
// Pulls `moving` away from `held` along x at `speed` to the maximum strain over `gauge`
// and records the held grip's reaction.
BondedCurve pull(dem::System& sys, const std::vector<int>& held, const std::vector<int>& moving,
                 double gauge, const BondedTestSettings& s) {
  for (int b : held) sys.set_fixed(b, true);
  const double v = s.strain_rate * gauge;
  for (int b : moving) {
    sys.set_fixed(b, true);
    sys.set_body_velocity(b, Eigen::Vector3d(v, 0, 0), Eigen::Vector3d::Zero());
  }
  BondedCurve out;
  out.balls = static_cast<int>(sys.n_bodies());
  out.bonds = static_cast<int>(sys.bonds().size());
  const double x0 = sys.body_position()[moving.front()].x();
  int k0 = 0;
  if (s.resume && !s.checkpoint.empty() && std::filesystem::exists(s.checkpoint)) {
    dem::CheckpointExtras ex;
    dem::Checkpoint::load(sys, s.checkpoint, &ex);
    if (!ex.arrays.count("bonded_test_strain") || !ex.values.count("bonded_test_sample") ||
        static_cast<int>(sys.n_bodies()) != out.balls || static_cast<int>(sys.bonds().size()) != out.bonds)
      throw std::runtime_error("bonded test: checkpoint " + s.checkpoint + " is not of this test");
    out.strain = ex.arrays["bonded_test_strain"];
    out.force = ex.arrays["bonded_test_force"];
    out.peak = ex.values["bonded_test_peak"];
    out.strain_at_peak = ex.values["bonded_test_strain_at_peak"];
    k0 = static_cast<int>(ex.values["bonded_test_sample"]);
    out.resumed = true;
  } else {
    sys.step();  // contacts and bonds in place for the stability analysis
    // the network's step, and no longer than the single-contact bound: balls that do not
    // touch yet (a rib's rows, a few 1e-7 m apart where the radius changes) come into
    // contact as the specimen deforms, and with bonds much softer than the ball contact
    // (Table 2's TD set, kn A = 1.3e4 N/m against 1e6) the network's step alone is then
    // unstable
    sys.settings().dt = s.dt_safety * std::min(sys.stable_time_step(), sys.critical_time_step());
    out.strain.push_back(0.0);
    out.force.push_back(0.0);
  }
  const double dt = sys.settings().dt;
  out.dt = dt;
  const double t_end = s.max_strain / s.strain_rate;
  const long per_sample = std::max(1L, static_cast<long>(t_end / s.samples / dt));
  // x0: the pulled grip's start; on resume, from the first recorded strain (zero) it is
  // the build position, which the checkpointed run also started from
  bool failed = !out.force.empty() && sys.n_intact_bonds() < sys.bonds().size() && out.force.back() < 0.02 * out.peak;
  for (int k = k0; k < s.samples && !failed; ++k) {
    if (s.stop_after > 0 && k >= s.stop_after) break;
    sys.run(per_sample);
    double f = 0.0;
    for (int b : held) f += sys.body_force()[b].x();
    const double strain = (sys.body_position()[moving.front()].x() - x0) / gauge;
    out.strain.push_back(strain);
    out.force.push_back(f);
    if (f > out.peak) {
      out.peak = f;
      out.strain_at_peak = strain;
    }
    failed = sys.n_intact_bonds() < sys.bonds().size() && f < 0.02 * out.peak;
    if (!s.checkpoint.empty() && s.checkpoint_every > 0 && (k + 1) % s.checkpoint_every == 0) {
      dem::CheckpointExtras ex;
      ex.arrays["bonded_test_strain"] = out.strain;
      ex.arrays["bonded_test_force"] = out.force;
      ex.values["bonded_test_peak"] = out.peak;
      ex.values["bonded_test_strain_at_peak"] = out.strain_at_peak;
      ex.values["bonded_test_sample"] = k + 1;
      dem::Checkpoint::save(sys, s.checkpoint, ex);
    }
  }
  out.broken_bonds = static_cast<int>(sys.bonds().size() - sys.n_intact_bonds());
  out.steps = sys.step_count();
  return out;
}

std::unique_ptr<dem::System> test_system(const BondedGridOptions& o, const BondedTestSettings& s) {
  if (!(s.max_strain > 0) || !(s.strain_rate > 0) || s.samples < 1 || !(s.dt_safety > 0 && s.dt_safety <= 1))
    throw std::invalid_argument("bonded test: strain, rate, samples and dt safety must be > 0");
  dem::SystemSettings st;
  st.dt = 1e-9;  // set from the stable step once the grid is built
  st.skin = 0.05 * o.mid_radius;
  st.local_damping = s.local_damping;
  auto sys = std::make_unique<dem::System>(st);
  dem::LinearContactParameters c;
  c.kn = c.ks = s.contact_stiffness;
  c.friction = s.friction;
  sys->add_contact_model(std::make_unique<dem::LinearContact>(c));
  sys->gravity() = dem::GravitySchedule::constant(0.0);
  return sys;
}
}  // namespace

BondedCurve bonded_single_rib_test(const BondedGridOptions& o, const BondedTestSettings& s) {
  if (!(s.rib_length > 0)) throw std::invalid_argument("bonded rib test: rib length must be > 0");
  auto sys = test_system(o, s);
  const auto types = add_bond_types(*sys, o);
  const BondedRib rib = add_bonded_rib(*sys, Eigen::Vector3d::Zero(),
                                       Eigen::Vector3d(s.rib_length, 0, 0), o, types.ld, types.z);
  return pull(*sys, rib.start_balls, rib.end_balls, s.rib_length, s);
}

BondedCurve bonded_single_junction_test(const BondedGridOptions& o, const BondedTestSettings& s,
                                        double pitch) {
  if (!(pitch > 2 * o.junction_rows * o.end_radius + 4 * o.end_radius))
    throw std::invalid_argument("bonded junction test: pitch too small for the junction blocks");
  auto sys = test_system(o, s);
  const auto types = add_bond_types(*sys, o);
  std::vector<std::vector<int>> block;
  for (int k = 0; k < 3; ++k)
    block.push_back(add_bonded_junction(*sys, Eigen::Vector3d(k * pitch, 0, 0), o, types.junction, types.z));
  const Eigen::Vector3d ex = Eigen::Vector3d::UnitX(), ey = Eigen::Vector3d::UnitY();
  for (int k = 0; k < 2; ++k) {
    const auto [a, b] = place_rib(*sys, block[k], k * pitch * ex, block[k + 1], (k + 1) * pitch * ex, o);
    const BondedRib rib = add_bonded_rib(*sys, a, b, o, types.ld, types.z);
    bond_rib_to_block(*sys, rib.start_balls, block[k], types.junction);
    bond_rib_to_block(*sys, rib.end_balls, block[k + 1], types.junction);
  }
  for (double side : {1.0, -1.0}) {  // the middle junction's cut transverse ribs
    const Eigen::Vector3d c = pitch * ex;
    const auto [a, b] = place_rib(*sys, block[1], c, {}, c + side * 0.5 * pitch * ey, o);
    const BondedRib rib = add_bonded_rib(*sys, a, b, o, types.td, types.z);
    bond_rib_to_block(*sys, rib.start_balls, block[1], types.junction);
  }
  return pull(*sys, block[0], block[2], 2 * pitch, s);
}

BondedGridOptions transverse_rib_options(const BondedGridOptions& o) {
  BondedGridOptions t = o;
  t.ld = o.td;
  return t;
}

BondRecalibration recalibrate_ld_bonds(const BondedGridOptions& o, const BondedTestSettings& s,
                                       double target_force, double target_strain) {
  if (!(target_force > 0) || !(target_strain > 0))
    throw std::invalid_argument("bond recalibration: targets must be > 0");
  BondRecalibration r;
  r.options = o;
  BondedTestSettings run = s;
  run.max_strain = std::max(s.max_strain, 2.5 * target_strain);  // past the published set's failure
  r.before = bonded_single_rib_test(o, run);
  // secant stiffness at the target strain (interpolated on the recorded curve)
  const auto& e = r.before.strain;
  const auto& f = r.before.force;
  double secant = 0.0;
  for (std::size_t k = 1; k < e.size(); ++k)
    if (e[k] >= target_strain && e[k - 1] < target_strain && f[k] > 0) {
      const double w = (target_strain - e[k - 1]) / (e[k] - e[k - 1]);
      secant = (f[k - 1] + w * (f[k] - f[k - 1])) / target_strain;
      break;
    }
  if (!(secant > 0)) throw std::runtime_error("bond recalibration: the rib broke before the target strain");
  if (!(r.before.peak > 0) || r.before.broken_bonds == 0)
    throw std::runtime_error("bond recalibration: the rib did not fail within the maximum strain; raise it");
  r.options.ld.kn = o.ld.kn * (target_force / target_strain) / secant;
  r.options.ld.tensile_strength = o.ld.tensile_strength * target_force / r.before.peak;
  r.check = bonded_single_rib_test(r.options, run);
  return r;
}

BondedRotationCurve bonded_in_plane_rotation_test(const BondedGridOptions& o, const BondedTestSettings& s,
                                                  double px, double py, double gf, double max_deg,
                                                  double rate) {
  if (!(gf * std::min(px, py) > (o.junction_rows + 3) * o.end_radius) || !(max_deg > 0) || !(rate > 0))
    throw std::invalid_argument("bonded rotation test: grip beyond the block, angle and rate > 0");
  auto sys = test_system(o, s);
  const auto types = add_bond_types(*sys, o);
  const std::vector<int> block = add_bonded_junction(*sys, Eigen::Vector3d::Zero(), o, types.junction, types.z);
  std::vector<int> grips;
  const Eigen::Vector3d dirs[4] = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                   Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY()};
  for (int k = 0; k < 4; ++k) {
    const double len = gf * (k < 2 ? px : py);
    const int type = k < 2 ? types.ld : types.td;
    const auto [a, b] = place_rib(*sys, block, Eigen::Vector3d::Zero(), {}, len * dirs[k], o);
    const BondedRib rib = add_bonded_rib(*sys, a, b, o, type, types.z);
    bond_rib_to_block(*sys, rib.start_balls, block, types.junction);
    grips.insert(grips.end(), rib.end_balls.begin(), rib.end_balls.end());
  }
  for (int b : grips) sys->set_fixed(b, true);
  for (int b : block) sys->set_fixed(b, true);
  std::vector<Eigen::Vector3d> x0;
  for (int b : block) x0.push_back(sys->body_position()[b]);
  sys->step();
  const double dt = s.dt_safety * std::min(sys->stable_time_step(), sys->critical_time_step());  // as in pull()
  sys->settings().dt = dt;
  constexpr double kRadiansPerDegree = 3.14159265358979323846 / 180.0;
  const double t_end = max_deg * kRadiansPerDegree / rate;
  const long per_sample = std::max(1L, static_cast<long>(t_end / s.samples / dt));
  BondedRotationCurve out;
  out.balls = static_cast<int>(sys->n_bodies());
  out.bonds = static_cast<int>(sys->bonds().size());
  out.dt = dt;
  out.strain.push_back(0.0);
  out.force.push_back(0.0);
  double angle = 0.0, sxy = 0.0, sxx = 0.0;
  for (int k = 0; k < s.samples; ++k) {
    // rigid rotation: each block ball follows the circle through the next sample point
    const double next = angle + rate * per_sample * dt;
    for (std::size_t q = 0; q < block.size(); ++q) {
      const Eigen::Vector3d target = Eigen::AngleAxisd(next, Eigen::Vector3d::UnitZ()) * x0[q];
      const Eigen::Vector3d v = (target - sys->body_position()[block[q]]) / (per_sample * dt);
      sys->set_body_velocity(block[q], v, Eigen::Vector3d(0, 0, rate));
    }
    sys->run(per_sample);
    angle = next;
    double m = 0.0;  // moment about z on the block from the bonds and contacts
    for (int b : block) {
      const Eigen::Vector3d r = sys->body_position()[b];
      m += r.x() * sys->body_force()[b].y() - r.y() * sys->body_force()[b].x() + sys->body_torque()[b].z();
    }
    const double deg = angle / kRadiansPerDegree;
    out.strain.push_back(deg);
    out.force.push_back(-m);  // the moment the block applies = - the grid's reaction on it
    if (sys->n_intact_bonds() < sys->bonds().size()) {
      if (!(out.angle_at_first_break >= 0)) out.angle_at_first_break = deg;
    } else {
      sxy += deg * (-m);
      sxx += deg * deg;
    }
    if (out.force.back() > out.peak) {
      out.peak = out.force.back();
      out.strain_at_peak = deg;
    }
  }
  out.slope = sxx > 0 ? sxy / sxx : 0.0;
  out.broken_bonds = static_cast<int>(sys->bonds().size() - sys->n_intact_bonds());
  out.steps = sys->step_count();
  return out;
}

namespace {
template <class... A>
std::string fmt(const char* f, A... a) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a...);
  return buf;
}
}  // namespace

FullBondRecalibration recalibrate_bonds(const BondedGridOptions& o, const BondedTestSettings& s,
                                        const BondedTargets& t, const BondedTestGeometry& g, double tol,
                                        const std::function<void(const std::string&)>& log) {
  if (!(o.ld.kn > 0) || !(tol > 0) || !(t.junction_force > 0) || !(t.junction_strain > 0) ||
      !(t.rotation_stiffness > 0))
    throw std::invalid_argument("bond recalibration: targets and tolerance must be > 0");
  FullBondRecalibration r;
  r.published = o;
  BondedTestSettings run = s;
  const bool transverse_target = t.transverse_force > 0 && t.transverse_strain > 0;
  run.max_strain = std::max(s.max_strain, 2.5 * std::max({t.rib_strain, t.junction_strain, t.transverse_strain}));
  auto rib = [&](const BondedGridOptions& b) {
    ++r.runs;
    return bonded_single_rib_test(b, run);
  };
  BondedTestSettings run_t = run;
  run_t.rib_length = g.transverse_rib_length;
  auto transverse = [&](const BondedGridOptions& b) {
    ++r.runs;
    return bonded_single_rib_test(transverse_rib_options(b), run_t);
  };
  auto junction = [&](const BondedGridOptions& b) {
    ++r.runs;
    return bonded_single_junction_test(b, run, g.pitch_x);
  };
  auto rotation = [&](const BondedGridOptions& b) {
    ++r.runs;
    return bonded_in_plane_rotation_test(b, s, g.pitch_x, g.pitch_y, g.grip_fraction, g.max_angle_deg,
                                         g.angular_rate);
  };
  auto close = [&](double v, double target) { return std::abs(v / target - 1.0) < tol; };
  r.rib_published = rib(o);
  r.junction_published = junction(o);
  r.rotation_published = rotation(o);
  if (transverse_target) r.transverse_published = transverse(o);
  BondedGridOptions b = o;
  double ratio = o.ld.ks / o.ld.kn;  // the ks/kn of step 3
  double junction_x_prev = 0.0, junction_c_prev = 0.0;
  bool rib_ok = false, junction_ok = false, rotation_ok = false, transverse_ok = !transverse_target;
  // the junction specimen failing in its rib below the junction target: its peak is the
  // rib's, which no junction bond set raises (step 2 stops, with a note)
  bool junction_capped = false;
  double capped_peak = 0.0, capped_strain = 0.0;
  // The three steps decouple to first order; their small interaction (ks acts on the
  // tension tests' breakage through the bonds' shear stress) is closed by repeating them.
  // a rib's bond set to a failure point (F, eps): F is linear in kn (the secant F/eps at
  // the peak goes to the target's) and the failure load in sigma_c; ks keeps the ratio
  auto rescale = [&](dem::ParallelBondParameters& p, const BondedCurve& c, double F, double eps) {
    p.kn *= (F / eps) / (c.peak / c.strain_at_peak);
    p.tensile_strength *= F / c.peak;
    p.ks = ratio * p.kn;
  };
  for (int pass = 0; pass < 4 && !(rib_ok && (junction_ok || junction_capped) && rotation_ok && transverse_ok);
       ++pass) {
    // 1. LD bonds to the single rib: F is linear in kn and the failure load in sigma_c
    rib_ok = false;
    for (int it = 0; it < 4; ++it) {
      const BondedCurve c = pass == 0 && it == 0 ? r.rib_published : rib(b);
      if (log) log(fmt("LD bonds: kn %.4g Pa/m, sigma_c %.4g Pa -> single rib %.4g N at %.4g", b.ld.kn, b.ld.tensile_strength, c.peak, c.strain_at_peak));
      if (!(c.peak > 0) || c.broken_bonds == 0)
        throw std::runtime_error("bond recalibration: the rib did not fail within the maximum strain; raise it");
      if (close(c.peak, t.rib_force) && close(c.strain_at_peak, t.rib_strain)) {
        rib_ok = true;
        break;
      }
      rescale(b.ld, c, t.rib_force, t.rib_strain);
      if (pass == 0 && it == 0) {  // start: the junction bonds as LD, weaker by the targets' ratio
        b.junction = b.ld;
        b.junction.tensile_strength = b.ld.tensile_strength * t.junction_force / t.rib_force;
      }
    }
    // 1b. TD bonds to the transverse rib, as the LD bonds to the single rib
    for (int it = 0; transverse_target && it < 4; ++it) {
      transverse_ok = false;
      const BondedCurve c = pass == 0 && it == 0 ? r.transverse_published : transverse(b);
      if (log) log(fmt("TD bonds: kn %.4g Pa/m, sigma_c %.4g Pa -> transverse rib %.4g N at %.4g", b.td.kn, b.td.tensile_strength, c.peak, c.strain_at_peak));
      if (!(c.peak > 0) || c.strain.size() < 2)
        throw std::runtime_error("bond recalibration: the transverse rib carried no force");
      if (c.broken_bonds == 0) {
        // it did not fail (Table 2's TD set fails at ~2 strain): the stiffness from the
        // secant at the last point, the strength next run, when the stiffer rib fails
        if (it == 3)
          throw std::runtime_error("bond recalibration: the transverse rib did not fail within the maximum strain; raise it");
        b.td.kn *= (t.transverse_force / t.transverse_strain) / (c.force.back() / c.strain.back());
        b.td.ks = ratio * b.td.kn;
        continue;
      }
      if (close(c.peak, t.transverse_force) && close(c.strain_at_peak, t.transverse_strain)) {
        transverse_ok = true;
        break;
      }
      rescale(b.td, c, t.transverse_force, t.transverse_strain);
    }
    // 2. junction bonds to the single junction test
    const double c_target = t.junction_strain / t.junction_force;
    junction_ok = false;
    junction_capped = false;  // judged again on each pass (step 3's ks moves the rib's failure)
    double peak_prev = 0.0;
    for (int it = 0; it < 8 && !junction_capped; ++it) {
      const BondedCurve c = junction(b);
      if (!(c.peak > 0) || c.broken_bonds == 0)
        throw std::runtime_error("bond recalibration: the junction specimen did not fail; raise the maximum strain");
      const double comp = c.strain_at_peak / c.peak, x = 1.0 / b.junction.kn;
      if (log) log(fmt("junction bonds: kn %.4g Pa/m, sigma_c %.4g Pa -> single junction %.4g N at %.4g", b.junction.kn, b.junction.tensile_strength, c.peak, c.strain_at_peak));
      const double ec = comp / c_target - 1.0;
      if (close(c.peak, t.junction_force) && close(c.strain_at_peak, t.junction_strain)) {
        junction_ok = true;
        break;
      }
      if (it > 0 && c.peak < t.junction_force && std::abs(c.peak - peak_prev) < 1e-3 * c.peak) {
        junction_capped = true;  // stronger junction bonds left the peak where it was
        capped_peak = c.peak;
        capped_strain = c.strain_at_peak;
        break;
      }
      peak_prev = c.peak;
      b.junction.tensile_strength *= t.junction_force / c.peak;
      if (std::abs(ec) >= 0.5 * tol) {
        double x_next;
        if (junction_x_prev == 0.0 || std::abs(comp - junction_c_prev) < 1e-6 * comp)
          x_next = x * (1.0 - 10.0 * ec);  // first step: the junction taken as ~10 % of the compliance
        else
          x_next = x + (c_target - comp) * (x - junction_x_prev) / (comp - junction_c_prev);
        x_next = std::clamp(x_next, 0.1 * x, 10.0 * x);
        junction_x_prev = x;
        junction_c_prev = comp;
        b.junction.kn = 1.0 / x_next;
        b.junction.ks = ratio * b.junction.kn;
      }
    }
    // 3. one ks/kn ratio for all bond types to the rotation target, in logs: the slope
    // grows with ks, proportionally where the bonds carry the moment and hardly at all
    // where the ball contacts do (the published ks/kn ~ 1e-6), so the secant's log-log
    // slope is taken no flatter than 0.1 (a flat or, by the contacts' noise, inverted
    // secant steps far out instead of back), and once the target is bracketed a step
    // leaving the bracket bisects it
    rotation_ok = false;
    double lx_prev = 0.0, ly_prev = 0.0;
    double lo = -1e300, hi = 1e300;  // log ks/kn with the slope below / above the target
    for (int it = 0; it < 10; ++it) {
      const BondedRotationCurve c = rotation(b);
      if (log) log(fmt("ks/kn %.4g -> rotation %.4g N m/degree (first break at %.3g degree)", ratio, c.slope, c.angle_at_first_break));
      if (!(c.slope > 0))
        throw std::runtime_error("bond recalibration: the rotation test gave no stiffness (bonds broke at once)");
      if (close(c.slope, t.rotation_stiffness)) {
        rotation_ok = true;
        break;
      }
      const double lx = std::log(ratio), ly = std::log(c.slope), ly_t = std::log(t.rotation_stiffness);
      if (ly < ly_t) lo = std::max(lo, lx);
      else hi = std::min(hi, lx);
      double step = ly_t - ly;  // first step: slope proportional to ks
      if (it > 0 && std::abs(lx - lx_prev) > 1e-12) step = (ly_t - ly) / std::max(0.1, (ly - ly_prev) / (lx - lx_prev));
      step = std::clamp(step, -std::log(1e3), std::log(1e3));
      if (ratio >= 1.0 && step > 0) break;  // ks = kn and still too soft
      double next = std::min(0.0, lx + step);
      if (lo > -1e300 && hi < 1e300 && !(next > lo && next < hi)) next = 0.5 * (lo + hi);
      lx_prev = lx;
      ly_prev = ly;
      ratio = std::exp(next);
      for (dem::ParallelBondParameters* p : {&b.ld, &b.td, &b.z, &b.junction}) p->ks = ratio * p->kn;
    }
    // the steps after the first are checked again on the next pass
    if (rotation_ok && pass + 1 < 4) {
      const BondedCurve cr = rib(b), cj = junction(b);
      rib_ok = close(cr.peak, t.rib_force) && close(cr.strain_at_peak, t.rib_strain);
      junction_ok = close(cj.peak, t.junction_force) && close(cj.strain_at_peak, t.junction_strain);
      if (junction_capped) {  // still the rib's failure with this pass's ks, or step 2 again
        junction_capped = close(cj.peak, capped_peak);
        capped_peak = cj.peak;
        capped_strain = cj.strain_at_peak;
      }
      if (transverse_target) {
        r.transverse = transverse(b);
        transverse_ok = close(r.transverse.peak, t.transverse_force) &&
                        close(r.transverse.strain_at_peak, t.transverse_strain);
      }
      if (rib_ok && (junction_ok || junction_capped)) {
        r.rib = cr;
        r.junction = cj;
      }
    }
  }
  r.options = b;
  r.reached = rib_ok && junction_ok && rotation_ok && transverse_ok;
  if (!rib_ok) r.notes.push_back("LD bonds: the single rib target was not met within the tolerance");
  if (!transverse_ok) r.notes.push_back("TD bonds: the transverse rib target was not met within the tolerance");
  if (junction_capped)
    r.notes.push_back(fmt("junction bonds: the single junction specimen fails in its rib at %.4g N (strain %.4g), "
                          "below the target: no junction bond set raises that (the LD bonds set the rib)",
                          capped_peak, capped_strain));
  else if (!junction_ok)
    r.notes.push_back("junction bonds: the single junction target was not met within the tolerance");
  if (!rotation_ok)
    r.notes.push_back(fmt("ks/kn: the rotation target was not met within the tolerance (ks/kn = %.3g)", ratio));
  if (!(rib_ok && (junction_ok || junction_capped) && rotation_ok && transverse_ok) || r.rib.strain.empty()) {
    r.rib = rib(b);  // the final set's curves (the last pass's check holds them otherwise)
    r.junction = junction(b);
    if (transverse_target) r.transverse = transverse(b);
  }
  r.rotation = rotation(b);
  if (transverse_target && r.transverse.strain.empty()) r.transverse = transverse(b);
  if (r.rotation.angle_at_first_break >= 0)
    r.notes.push_back(fmt("rotation test: with the recalibrated set the first bond breaks at %.2f degree", r.rotation.angle_at_first_break));
  return r;
}

}  // namespace bg::coupling
