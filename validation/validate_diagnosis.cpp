// validate_diagnosis: the full concealed-effect set of the mismatch diagnosis
// (diagnosis/synthetic/concealed_effect_set.hpp) on the paper's calibration tests.
//   validate_diagnosis [--seeds N] [--seed-from K] [--out DIR] [--product FILE] [--test NAME] [--pullout [--effects E1,E2,...] [--pull MM] [--realisations N] [--recorded-on A|B] [--shape-samples N] [--strains]] [--roughness N [--pull MM]]
// --test: only that calibration test ("single rib", "single junction", "in-plane rotation");
// --seed-from: only the seeds K..N-1 of the calibration set (to split it between processes).
// For each test (single rib, single junction, in-plane rotation), each effect the
// generator can conceal there (none, rib plasticity, grip slack, strain stiffening: not
// in the library), N seeds (magnitudes drawn from the seed; load-cell noise 0.5, 1, 2 %
// of the peak and specimen modulus scatter 3, 10 % in turn), 1 and 3 repeats. Prints
// and writes (DIR/confusion.md, DIR/cases.csv) the confusion table, the identification
// rate, the magnitude recovery and the fit improvement (the pull-out set: rewritten after
// every case, so a set stopped part-way keeps the table of its finished cases).
// --pullout: the pull-out set on the reduced box instead (tests/data/tiny_pullout.prm,
// 5 mm of pull; two samples prepared once, from two seeds): every effect the pull-out
// generator conceals (none, clamp compliance, clamp slack, rolling resistance, surcharge restraint,
// front wall friction, junction rotation yield and rib plasticity (their candidates then
// offered), ballast friction: not in the library; ballast shape only when named
// in --effects, its six preparations a case, the candidate then offered) x N seeds, force and
// porosity noise 0.5, 1, 2 % in turn; the recording made on sample A (the model's) and,
// for the realism the same-sample cases lack, on sample B (another contact network), the
// model scatter then taken from the two samples' baseline curves. --effects: only these
// of the generator's effects (comma-separated, e.g. "none,front wall friction"). --pull:
// the pull distance in mm (5 by default; the chaos of one sample is 12 % of the force's
// range over 5 mm and 2.6 % over 20 mm, where effects of the same size stand out more).
// --realisations N: every simulation of the pull-out set's diagnoses the mean of N runs
// (the recordings stay single runs). --recorded-on A|B: only the recordings of that sample.
// --shape-samples N: the ballast-shape candidate's samples per value (Pull-out/shape samples).
// --strains: the recordings carry the rib strains A-B .. D-E too (make_recording's record
// strains), with the same noise times their range. --roughness N [--pull MM]: the chaos on the reduced box with every simulation the mean
// of 1 and of N realisations (the diagnosis's Pull-out/realisations), and the scatter
// between the two samples, which realisations do not average.
#include <deal.II/base/multithread_info.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "diagnosis/pullout_scenario.hpp"
#include "diagnosis/residual_analysis.hpp"
#include "diagnosis/synthetic/concealed_effect_set.hpp"

using namespace bg::diagnosis;

namespace {
namespace fs = std::filesystem;
const std::string kApp = std::string(BG_BINARY_DIR) + "/apps/coupled_pullout";

std::string slurp(const std::string& f) {
  std::ifstream in(f);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The reduced box's model file and a sample prepared from `seed` (made once: a
// coupled_pullout run of 0.5 mm whose sample.h5 every diagnosis run starts from).
// narrow_slot: the slot narrowed to 8 mm (the junctions are 6.5 mm thick), as the angular
// clumps' smallest corner balls (11.6 mm in a sample of the generator's) would pass the
// 12 mm one, which coupled_pullout refuses (validation/paper_case/common.prm)
std::string reduced_box(const std::string& dir, bool narrow_slot = false) {
  const std::string p = dir + "/base.prm";
  std::ofstream(p) << slurp(std::string(BG_SOURCE_DIR) + "/tests/data/tiny_pullout.prm")
                   << "subsection Grid\n  set product file = " << BG_SOURCE_DIR
                   << "/meshes/SSLA30.prm\nend\nsubsection Pull-out\n  set record interval = 0.0001\nend\n"
                   << (narrow_slot ? "subsection Pull-out\n  set slot height = 0.008\nend\n" : "");
  return p;
}
std::string prepared_sample(const std::string& dir, const std::string& base, int seed) {
  const std::string out = dir + "/sample_" + std::to_string(seed);
  if (!fs::exists(out + "/sample.h5")) {
    const std::string prm = out + ".prm";
    std::ofstream(prm) << slurp(base) << "subsection Output\n  set directory = " << out
                       << "\nend\nsubsection Pull-out\n  set pull distance = 0.0005\nend\n"
                       << "subsection Preparation\n  set seed = " << seed << "\nend\n";
    std::printf("preparing sample %d ...\n", seed);
    std::fflush(stdout);
    if (std::system((kApp + " " + prm + " > " + out + ".log 2>&1").c_str()) != 0)
      throw std::runtime_error("the preparation in " + out + " failed: see " + out + ".log");
  }
  return out + "/sample.h5";
}

// The totals over the in-library and all cases of a table.
struct Totals {
  int right = 0, ident = 0, ident_n = 0, mag = 0, imp = 0;
};

// One row of a confusion table: `lead` (the first cells), the group's cases by outcome
// column, right, magnitude and improvement; added to `t`.
void table_row(std::ostringstream& md, const std::string& lead, const std::string& effect,
               const std::vector<const CaseOutcome*>& group, const std::vector<std::string>& cols, Totals& t) {
  std::map<std::string, int> n;
  int ok = 0, m = 0, im = 0;
  for (const CaseOutcome* o : group) {
    ++n[o->verdict == "explained" ? o->named : o->verdict];
    ok += o->correct;
    m += o->magnitude_ok;
    im += o->improved;
  }
  const int cases = static_cast<int>(group.size());
  md << "| " << lead << " | " << cases;
  for (const auto& c : cols) md << " | " << n[c];
  md << " | " << ok << "/" << cases << " | ";
  const bool in_library = !expected_candidate(effect).empty();
  if (in_library) md << m << "/" << ok << " | " << im << "/" << ok;
  else md << "- | -";
  md << " |\n";
  t.right += ok;
  if (in_library) {
    t.ident += ok;
    t.ident_n += cases;
    t.mag += m;
    t.imp += im;
  }
}

// "name=value;..." for the CSV
std::string value_list(const std::vector<std::pair<std::string, double>>& v) {
  std::ostringstream s;
  for (std::size_t k = 0; k < v.size(); ++k) s << (k ? ";" : "") << v[k].first << "=" << v[k].second;
  return s.str();
}

// RMS of b - a in a channel over a's points (b interpolated), relative: over a's range
double rms_difference(const Simulated& a, const Simulated& b, const std::string& ch, bool relative) {
  const auto& ya = a.y.at(ch);
  const auto& yb = b.y.at(ch);
  double ss = 0, lo = 1e300, hi = -1e300;
  int n = 0;
  for (std::size_t i = 0; i < a.x.size(); ++i) {
    const double v = interpolate(b.x, yb, a.x[i]);  // NaN outside b's range
    if (!std::isfinite(v)) continue;
    ss += (ya[i] - v) * (ya[i] - v);
    lo = std::min(lo, ya[i]);
    hi = std::max(hi, ya[i]);
    ++n;
  }
  if (!n) return 0.0;
  return relative ? (hi > lo ? std::sqrt(ss / n) / (hi - lo) : 0.0) : std::sqrt(ss / n);
}

// The reduced box's model on samples A and B (work folders out/runs_A, out/runs_B), one
// thread per run, the ballast-grid friction not refitted.
std::pair<PulloutScenarioSettings, PulloutScenarioSettings> two_samples(const std::string& out, const std::string& base,
                                                                      const std::string& a, const std::string& b) {
  PulloutScenarioSettings sa;
  sa.app = kApp;
  sa.base_prm = base;
  sa.sample_file = a;
  sa.work_dir = out + "/runs_A";
  sa.threads = 1;
  sa.refit_friction = false;
  PulloutScenarioSettings sb = sa;
  sb.sample_file = b;
  sb.work_dir = out + "/runs_B";
  return {sa, sb};
}

// --roughness N: the reduced box's chaos with every simulation the mean of 1 and of N
// realisations (PulloutScenarioSettings::realisations): the roughness probe against the
// baseline on sample A (one sample's chaos), and sample B's baseline against A's (the
// scatter between samples, which the realisations do not average).
int measure_roughness(const std::string& out, int n_max, double pull) {
  const std::string base = reduced_box(out);
  const std::string a = prepared_sample(out, base, 12345), b = prepared_sample(out, base, 4242);
  std::printf("reduced box, %.0f mm of pull\nrealisations | probe - baseline on A: force [%% of its range], porosity "
              "| B - A: force [%%], porosity\n",
              1e3 * pull);
  for (int n : {1, n_max}) {
    auto [sa, sb] = two_samples(out, base, a, b);
    sa.realisations = sb.realisations = n;
    const PulloutScenario model_a(sa), model_b(sb);
    const Simulated fa = model_a.simulate(-1, {}, pull), pa = model_a.perturbed_baseline({}, pull, 0),
                    fb = model_b.simulate(-1, {}, pull);
    std::printf("%d | %.1f, %.5f | %.1f, %.5f\n", n, 100 * rms_difference(fa, pa, "force", true),
                rms_difference(fa, pa, "porosity", false), 100 * rms_difference(fa, fb, "force", true),
                rms_difference(fa, fb, "porosity", false));
    std::fflush(stdout);
  }
  return 0;
}

int validate_pullout(int seeds, const std::string& out, const std::vector<std::string>& effects, double pull,
                     int realisations, const std::vector<std::string>& samples, const DiagnosisSettings& economy,
                     int shape_samples, bool strains) {
  const bool shape = std::find(effects.begin(), effects.end(), "ballast shape") != effects.end();
  const std::string base = reduced_box(out, shape);
  const int seed_b = 4242;  // sample B's (A's: the model file's 12345)
  const std::string a = prepared_sample(out, base, 12345), b = prepared_sample(out, base, seed_b);
  // the model: sample A, model scatter 3 % (the roughness of one sample's curve in its
  // parameters, as in tests/diagnosis/test_pullout_diagnosis.cpp)
  auto [sa, sb] = two_samples(out, base, a, b);
  sa.model_scatter = sb.model_scatter = 0.03;
  // junction yield in the library when its effect is in the set (diagnose's default: off)
  sa.junction_yield = sb.junction_yield =
      std::find(effects.begin(), effects.end(), "junction rotation yield") != effects.end();
  sa.rib_plasticity = sb.rib_plasticity = std::find(effects.begin(), effects.end(), "rib plasticity") != effects.end();
  // the ballast shape likewise (named in --effects only: six preparations a case, the
  // recording's and the grid's); B's recordings on samples of B's seed
  sa.ballast_shape = sb.ballast_shape = shape;
  sb.shape_seed = seed_b;
  sa.shape_samples = sb.shape_samples = shape_samples;  // (--shape-samples)
  const PulloutScenario model_a(sa), model_b(sb);
  // the scatter between samples, as a user takes it from the baseline on two samples:
  // RMS of the difference, the force's over its range on A, the porosity's as a porosity
  const Simulated fa = model_a.simulate(-1, {}, pull), fb = model_b.simulate(-1, {}, pull);
  const double scatter = rms_difference(fa, fb, "force", true), porosity_scatter = rms_difference(fa, fb, "porosity", false);
  PulloutScenarioSettings sc = sa;
  sc.model_scatter = std::max(0.03, scatter);
  sc.channel_scatter["porosity"] = porosity_scatter;
  sc.work_dir = out + "/runs_A_scatter";
  sc.realisations = realisations;
  const PulloutScenario model_wide(sc);
  // the diagnosis's model on sample A: the mean of `realisations` runs (the recordings
  // are single runs of model_a)
  PulloutScenarioSettings sm = sa;
  sm.realisations = realisations;
  const PulloutScenario model_mean(sm);
  std::printf("scatter between samples A and B: force %.0f %% of its range on A, porosity %.4f\n", 100 * scatter,
              porosity_scatter);
  DiagnosisSettings ds = economy;  // full fits 1 unless asked (--full-fits)
  std::vector<CaseOutcome> all;
  std::vector<std::string> source;
  // the confusion table and the cases' CSV of the cases so far (DIR/confusion.md, DIR/cases.csv)
  std::string table;
  auto write_tables = [&](bool done) {
    std::ostringstream md;
    char head[2048];
    std::snprintf(head, sizeof head,
                  "Reduced box, %.0f mm of pull; model on sample A; model scatter 3 %% of a channel's range or the "
                  "model's measured roughness where larger (recordings from A), or the A-B scatter, force %.0f %% "
                  "of its range, porosity %.4f (recordings from B), correlated over a quarter of the pull; a "
                  "candidate counts by its BIC gain over the roughness control's and is named only if its gain "
                  "holds on %d fresh realisations (its mean curve's gain over the baseline's, less twice its "
                  "jackknife error, at least 10); every simulation of the diagnosis the mean of %d run(s); "
                  "starting grid %d, profile scan %d, full fits %d.\n\n",
                  1e3 * pull, 100 * sc.model_scatter, sc.channel_scatter["porosity"], ds.replicates, realisations,
                  ds.fit.grid_points, ds.profile_scan, ds.full_fits);
    md << head
       << "| recorded on | concealed effect | cases | named: clamp compliance | named: clamp slack | named: rolling resistance "
          "| named: surcharge restraint | named: front-wall friction | named: junction yield | named: rib plasticity "
          "| named: ballast shape | ambiguous | partly explained | not explained | no mismatch | right | magnitude in 95 % "
          "| improved >= half |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    const std::vector<std::string> cols = {"clamp_compliance", "clamp_slack", "rolling_resistance", "surcharge_restraint",
                                           "front_wall_friction", "junction_rotation_yield", "rib_plasticity",
                                           "ballast_shape", "ambiguous",
                                           "partly explained", "mismatch not explained", "no significant mismatch"};
    std::ofstream csv(out + "/cases.csv.part");
    csv << "recorded_on,effect,seed,noise,verdict,named,correct,magnitude_ok,improvement,truth,fitted,sigma,low95,high95,"
           "best_at_fit,best_at_fit_values,replicated_gain,replicated_error,seconds\n";
    for (std::size_t i = 0; i < all.size(); ++i) {
      const auto& o = all[i];
      csv << source[i] << "," << o.c.effect << "," << o.c.seed << "," << o.c.noise << "," << o.verdict << ","
          << o.named << "," << o.correct << "," << o.magnitude_ok << "," << o.improvement << "," << value_list(o.truth)
          << "," << value_list(o.fitted) << "," << value_list(o.sigma) << ","
          << (o.interval.empty() ? std::string() : std::to_string(o.interval[0].first)) << ","
          << (o.interval.empty() ? std::string() : std::to_string(o.interval[0].second)) 
          << "," << o.best_at_fit << "," << value_list(o.best_at_fit_values) << ","
          << (o.replicated ? std::to_string(o.replicated_gain) : std::string()) << ","
          << (o.replicated ? std::to_string(o.replicated_error) : std::string()) << "," << o.seconds << "\n";
    }
    csv.close();
    std::filesystem::rename(out + "/cases.csv.part", out + "/cases.csv");
    Totals tot;
    for (const std::string recorded_on : {"A", "B"})
      for (const auto& e : effects) {
        std::vector<const CaseOutcome*> group;
        for (std::size_t i = 0; i < all.size(); ++i)
          if (source[i] == recorded_on && all[i].c.effect == e) group.push_back(&all[i]);
        if (!group.empty()) table_row(md, recorded_on + " | " + e, e, group, cols, tot);
      }
    const int right = tot.right, ident = tot.ident, ident_n = tot.ident_n, mag = tot.mag, imp = tot.imp;
    double seconds = 0;
    for (const auto& o : all) seconds += o.seconds;
    char sum[512];
    std::snprintf(sum, sizeof sum,
                  "\n%d cases, %d right. In-library effects identified: %d/%d; of those, magnitude inside the 95 %% "
                  "interval %d/%d, fit in the located range improved by at least half %d/%d. %d coupled_pullout runs, "
                  "%.0f s per case on average.\n",
                  static_cast<int>(all.size()), right, ident, ident_n, mag, ident, imp, ident,
                  model_a.runs_made() + model_b.runs_made() + model_wide.runs_made() + model_mean.runs_made(),
                  seconds / all.size());
    md << sum;
    if (!done) md << "\n(part of the set: " << all.size() << " cases finished)\n";
    {
      std::ofstream f(out + "/confusion.md.part");
      f << md.str();
    }
    std::filesystem::rename(out + "/confusion.md.part", out + "/confusion.md");
    table = md.str();
  };
  for (const std::string& recorded_on : samples)
    for (const auto& e : effects)
      for (int k = 0; k < seeds; ++k) {
        const double noise = k % 3 == 0 ? 0.005 : k % 3 == 1 ? 0.01 : 0.02;
        ConcealedCase c{"pull-out", e, static_cast<std::uint64_t>(2000 + 97 * k), 1, noise, 0.0, strains};
        std::string d = out + "/cases/" + recorded_on + "_" + e + "_s" + std::to_string(c.seed);
        for (char& ch : d)
          if (ch == ' ') ch = '_';
        const bool same = recorded_on == "A";
        CaseOutcome o;
        try {
          o = run_pullout_case(c, same ? model_a : model_b, same ? model_mean : model_wide, pull, ds, d);
        } catch (const std::exception& ex) {  // (a recording that could not be made: reported, the set goes on)
          std::printf("recorded on %s %-19s seed %4llu: the case failed: %s\n", recorded_on.c_str(), e.c_str(),
                      static_cast<unsigned long long>(c.seed), ex.what());
          std::fflush(stdout);
          continue;
        }
        std::printf("recorded on %s %-19s seed %4llu noise %.3f: %-24s %-19s %s%s (%.0f s)\n", recorded_on.c_str(),
                    e.c_str(), static_cast<unsigned long long>(c.seed), noise, o.verdict.c_str(), o.named.c_str(),
                    o.correct ? "right" : "WRONG",
                    o.correct && !expected_candidate(e).empty()
                        ? (std::string(o.magnitude_ok ? ", magnitude in 95 %" : ", magnitude OUT") +
                           (o.improved ? ", improved" : ", NOT improved by half")).c_str()
                        : "",
                    o.seconds);
        std::fflush(stdout);
        all.push_back(o);
        source.push_back(recorded_on);
        write_tables(false);  // a set stopped part-way keeps the table of its finished cases
      }
  write_tables(true);
  std::printf("\n%s", table.c_str());
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  dealii::MultithreadInfo::set_thread_limit(1);  // deal.II's own task threads off (ours are explicit)
  int seeds = 10, seed_from = 0;
  bool pullout = false;
  int roughness = 0, realisations = 1, shape_samples = 1;
  bool strains = false;  // --strains: the pull-out recordings carry the rib strains A-B .. D-E too
  std::vector<std::string> samples = {"A", "B"};
  double pull_mm = 5.0;
  std::string out = "validation_diagnosis", product = std::string(BG_SOURCE_DIR) + "/meshes/SSLA20.prm";
  std::vector<std::string> effects = effects_for("pull-out");
  // (the ballast shape only when named in --effects: each of its cases prepares ~7 samples)
  effects.erase(std::remove(effects.begin(), effects.end(), "ballast shape"), effects.end());
  std::vector<std::string> tests = {"single rib", "single junction", "in-plane rotation"};
  DiagnosisSettings economy;  // the pull-out set's run counts (--full-fits, --profile-scan, --replicates, --starting-grid)
  economy.full_fits = 1;
  // an integer option's value, in [lo, hi] (else one error naming it, exit 2)
  auto count_option = [&](int& a, const char* name, int lo, int hi, int& to, const char* what = "") {
    to = std::atoi(argv[++a]);
    if (to < lo || to > hi) {
      std::fprintf(stderr, "error: %s %s: %s%sallowed %d to %d\n", name, argv[a], what, *what ? ", " : "", lo, hi);
      std::exit(2);
    }
  };
  for (int a = 1; a < argc; ++a) {
    const std::string s = argv[a];
    if (s == "--seeds" && a + 1 < argc) seeds = std::atoi(argv[++a]);
    else if (s == "--seed-from" && a + 1 < argc) seed_from = std::atoi(argv[++a]);
    else if (s == "--out" && a + 1 < argc) out = argv[++a];
    else if (s == "--product" && a + 1 < argc) product = argv[++a];
    else if (s == "--pullout") pullout = true;
    else if (s == "--recorded-on" && a + 1 < argc) {
      const std::string w = argv[++a];
      if (w == "A" || w == "B") samples = {w};
      else {
        std::fprintf(stderr, "error: --recorded-on %s: A (the model's sample) or B (another)\n", w.c_str());
        return 2;
      }
    }
    else if (s == "--realisations" && a + 1 < argc)
      count_option(a, "--realisations", 1, 64, realisations, "the runs each simulation of the diagnosis averages");
    else if (s == "--full-fits" && a + 1 < argc) count_option(a, "--full-fits", 1, 20, economy.full_fits);
    else if (s == "--shape-samples" && a + 1 < argc)
      count_option(a, "--shape-samples", 1, 10, shape_samples, "the ballast-shape candidate's samples per value");
    else if (s == "--profile-scan" && a + 1 < argc) count_option(a, "--profile-scan", 0, 50, economy.profile_scan);
    else if (s == "--starting-grid" && a + 1 < argc) count_option(a, "--starting-grid", 1, 20, economy.fit.grid_points);
    else if (s == "--replicates" && a + 1 < argc) {
      count_option(a, "--replicates", 0, 20, economy.replicates);
      if (economy.replicates == 1) {
        std::fprintf(stderr, "error: --replicates 1: one replicate has no spread; allowed 0 (no check) or 2 to 20\n");
        return 2;
      }
    }
    else if (s == "--roughness" && a + 1 < argc)
      count_option(a, "--roughness", 2, 64, roughness, "the realisations to compare with one");
    else if (s == "--test" && a + 1 < argc) {
      const std::string t = argv[++a];
      if (std::find(tests.begin(), tests.end(), t) == tests.end()) {
        std::fprintf(stderr, "error: --test '%s': one of single rib, single junction, in-plane rotation\n", t.c_str());
        return 2;
      }
      tests = {t};
    }
    else if (s == "--pull" && a + 1 < argc) {
      pull_mm = std::atof(argv[++a]);
      if (!(pull_mm >= 1.0 && pull_mm <= 60.0)) {
        std::fprintf(stderr, "error: --pull %s: the pull distance in mm, 1 to 60\n", argv[a]);
        return 2;
      }
    }
    else if (s == "--strains") strains = true;
    else if (s == "--effects" && a + 1 < argc) {
      effects.clear();
      std::stringstream list(argv[++a]);
      for (std::string e; std::getline(list, e, ',');) {
        const auto all = effects_for("pull-out");
        if (std::find(all.begin(), all.end(), e) == all.end()) {
          std::fprintf(stderr, "error: --effects: '%s' is not a pull-out effect of the generator (", e.c_str());
          for (std::size_t k = 0; k < all.size(); ++k) std::fprintf(stderr, "%s%s", k ? ", " : "", all[k].c_str());
          std::fprintf(stderr, ")\n");
          return 2;
        }
        effects.push_back(e);
      }
    } else {
      std::fprintf(stderr,
                   "usage: validate_diagnosis [--seeds N] [--out DIR] [--product FILE] [--test NAME] [--seed-from K] [--pullout "
                   "[--effects E1,E2,...] [--pull MM] [--realisations N] [--recorded-on A|B] [--full-fits N] [--profile-scan N] "
                   "[--replicates N] [--starting-grid N] [--shape-samples N] [--strains]] [--roughness N [--pull MM]]\n");
      return 2;
    }
  }
  if (seeds < 1) {
    std::fprintf(stderr, "error: --seeds must be >= 1\n");
    return 2;
  }
  std::filesystem::create_directories(out);
  if (roughness) return measure_roughness(out, roughness, 1e-3 * pull_mm);
  if (pullout)
    return validate_pullout(seeds, out, effects, 1e-3 * pull_mm, realisations, samples, economy, shape_samples, strains);
  bg::fem::CalibrationSettings cs;
  cs.rotation_grip_fraction = 0.2;
  DiagnosisSettings ds;
  std::vector<CaseOutcome> all;
  for (const auto& t : tests)
    for (const auto& e : effects_for(t))
      for (int rep : {1, 3})
        for (int k = seed_from; k < seeds; ++k) {
          // load-cell noise 0.5, 1 or 2 % of the peak; specimen modulus scatter 3 or 10 %
          const double noise = k % 3 == 0 ? 0.005 : k % 3 == 1 ? 0.01 : 0.02;
          const double mv = k % 2 == 0 ? 0.03 : 0.10;
          ConcealedCase c{t, e, static_cast<std::uint64_t>(1000 + 97 * k + rep), rep, noise, mv};
          std::ostringstream dir;
          dir << out << "/cases/" << t << "_" << e << "_r" << rep << "_s" << c.seed;
          std::string d = dir.str();
          for (char& ch : d)
            if (ch == ' ') ch = '_';
          CaseOutcome o = run_concealed_case(c, product, cs, ds, d);
          std::printf("%-17s %-17s r%d seed %4llu noise %.3f: %-24s %-15s %s%s (%.1f s)\n", t.c_str(), e.c_str(),
                      rep, static_cast<unsigned long long>(c.seed), noise, o.verdict.c_str(), o.named.c_str(),
                      o.correct ? "right" : "WRONG", o.correct && !expected_candidate(e).empty()
                          ? (std::string(o.magnitude_ok ? ", magnitude in 95 %" : ", magnitude OUT") +
                             (o.improved ? ", improved" : ", NOT improved by half")).c_str() : "",
                      o.seconds);
          std::fflush(stdout);
          all.push_back(o);
        }
  // confusion table: true effect (per test) x outcome
  const std::vector<std::string> cols = {"rib_plasticity", "grip_slack", "junction_rotation_yield", "ambiguous",
                                         "partly explained", "mismatch not explained", "no significant mismatch"};
  std::ostringstream md;
  md << "| test | concealed effect | cases | named: rib plasticity | named: grip slack | named: junction rotation "
        "yield | ambiguous | partly explained | not explained | no mismatch | right | magnitude in 95 % | improved >= "
        "half |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::ofstream csv(out + "/cases.csv");
  csv << "test,effect,repeats,seed,verdict,named,correct,magnitude_ok,improvement,truth,fitted,sigma\n";
  Totals tot;
  for (const auto& t : tests)
    for (const auto& e : effects_for(t)) {
      std::vector<const CaseOutcome*> group;
      for (const auto& o : all)
        if (o.c.test == t && o.c.effect == e) group.push_back(&o);
      table_row(md, t + " | " + e + (expected_candidate(e).empty() && e != "none" ? " (not in library)" : ""), e,
                group, cols, tot);
    }
  const int right = tot.right, ident = tot.ident, ident_n = tot.ident_n, mag = tot.mag, imp = tot.imp;
  for (const auto& o : all)
    csv << o.c.test << "," << o.c.effect << "," << o.c.repeats << "," << o.c.seed << "," << o.verdict << ","
        << o.named << "," << o.correct << "," << o.magnitude_ok << "," << o.improvement << "," << value_list(o.truth)
        << "," << value_list(o.fitted) << "," << value_list(o.sigma) << "\n";
  char sum[512];
  std::snprintf(sum, sizeof sum,
                "\n%d cases, %d right (%.1f %%). In-library effects identified: %d/%d (%.1f %%); of those, "
                "magnitude inside the 95 %% interval %d/%d, fit in the located range improved by at least half "
                "%d/%d.\n",
                static_cast<int>(all.size()), right, 100.0 * right / all.size(), ident, ident_n,
                ident_n ? 100.0 * ident / ident_n : 0.0, mag, ident, imp, ident);
  md << sum;
  std::ofstream(out + "/confusion.md") << md.str();
  std::printf("\n%s", md.str().c_str());
  return 0;
}
