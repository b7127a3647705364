#include "pullout_scenario.hpp"

#include "dem/atomic_file.hpp"
#include "fem/product_file.hpp"
#include "residual_analysis.hpp"
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace bg::diagnosis {

namespace fs = std::filesystem;

namespace {
std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
// Appends run g's row i to `out` at displacement x where x moves on (a remapped axis that
// folds back, as a force drop under a series spring does, skips the row).
void append_row(Simulated& out, const Simulated& g, std::size_t i, double x) {
  if (!out.x.empty() && !(x > out.x.back())) return;
  out.x.push_back(x);
  for (const auto& [name, y] : g.y) out.y[name].push_back(i < y.size() ? y[i] : NAN);
}
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}
// The last non-empty line of a file (a failed run's error), "" if none.
std::string last_line(const fs::path& file) {
  std::ifstream log(file);
  std::string line, last;
  while (std::getline(log, line))
    if (!line.empty()) last = line;
  return last;
}
// The app's size and modification time, for a cache key: a rebuilt coupled_pullout may
// simulate otherwise (a fixed bug)
std::string app_stamp(const std::string& app) {
  std::error_code ec;
  return "# app " + std::to_string(fs::file_size(app, ec)) + " " +
         std::to_string(fs::last_write_time(app, ec).time_since_epoch().count()) + "\n";
}
// coupled_pullout on `text` + its output folder dir/out, written to dir/<name>.prm, its
// log in dir/<name>.log; unless `product` then exists: dir/out removed (not a cached
// result) and an error naming `what` with the log's last line
void run_app(const std::string& app, const fs::path& dir, const std::string& name, const std::string& text,
             const fs::path& product, const std::string& what);
// "subsection/entry" = value lines as .prm text, one subsection block each
std::string prm_text(const std::vector<std::pair<std::string, std::string>>& e) {
  std::ostringstream o;
  for (const auto& [key, value] : e) {
    const auto slash = key.find('/');
    o << "subsection " << key.substr(0, slash) << "\n  set " << key.substr(slash + 1) << " = " << value << "\nend\n";
  }
  return o.str();
}
void run_app(const std::string& app, const fs::path& dir, const std::string& name, const std::string& text,
             const fs::path& product, const std::string& what) {
  fs::create_directories(dir);
  {
    std::ofstream p(dir / (name + ".prm"));
    p << text << prm_text({{"Output/directory", (dir / "out").string()}});
  }
  const std::string cmd = "'" + app + "' '" + (dir / (name + ".prm")).string() + "' > '" +
                          (dir / (name + ".log")).string() + "' 2>&1";
  const int st = std::system(cmd.c_str());
  if (st != 0 || !fs::exists(product)) {
    const std::string last = last_line(dir / (name + ".log"));
    fs::remove_all(dir / "out");
    throw std::runtime_error("pull-out diagnosis: " + what + " in " + dir.string() + " failed (" +
                             std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) + "): " + last);
  }
}
// The value of `entry` in `subsection` of a .prm (the last set wins), or "".
std::string prm_value(const std::string& file, const std::string& subsection, const std::string& entry) {
  std::ifstream in(file);
  std::string line, section, value;
  auto trim = [](const std::string& t) {
    const auto a = t.find_first_not_of(" \t"), b = t.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
  };
  while (std::getline(in, line)) {
    std::string t = trim(line.substr(0, line.find('#')));
    if (t.rfind("subsection ", 0) == 0) section = trim(t.substr(11));
    else if (t == "end") section.clear();
    else if (t.rfind("set ", 0) == 0 && section == subsection) {
      const auto eq = t.find('=');
      if (eq != std::string::npos && trim(t.substr(4, eq - 4)) == entry) value = trim(t.substr(eq + 1));
    }
  }
  return value;
}
// The mean of runs (see its definition); `variance`, if given, gets each channel's mean
// variance between them.
Simulated mean_of(const std::vector<Simulated>& runs, std::map<std::string, double>* variance = nullptr);
}  // namespace

PulloutScenario::PulloutScenario(const PulloutScenarioSettings& s) : s_(s) {
  if (!fs::exists(s.app)) throw std::invalid_argument("pull-out diagnosis: coupled_pullout '" + s.app + "' not found");
  if (!fs::exists(s.base_prm))
    throw std::invalid_argument("pull-out diagnosis: model parameter file '" + s.base_prm + "' not found");
  if (!fs::exists(s.sample_file))
    throw std::invalid_argument("pull-out diagnosis: sample file '" + s.sample_file +
                                "' not found (every run starts from one prepared sample: a coupled_pullout run's sample.h5)");
  if (!(s.model_scatter >= 0)) throw std::invalid_argument("pull-out diagnosis: model scatter must be >= 0");
  if (s.realisations < 1)
    throw std::invalid_argument("pull-out diagnosis: realisations = " + std::to_string(s.realisations) +
                                " is not allowed: at least 1");
  if (s.shape_samples < 1)
    throw std::invalid_argument("pull-out diagnosis: shape samples = " + std::to_string(s.shape_samples) +
                                " is not allowed: at least 1");
  const std::string seed = prm_value(s.base_prm, "Preparation", "seed");
  if (!seed.empty()) model_seed_ = std::stoi(seed);
  const std::string f = prm_value(s.base_prm, "Grid", "friction");
  if (!f.empty()) nominal_friction_ = std::stod(f);
  const std::string fb = prm_value(s.base_prm, "Contact", "friction");  // coupled_pullout's default: 0.6
  if (!fb.empty()) nominal_ballast_friction_ = std::stod(fb);
  const std::string w = prm_value(s.base_prm, "Pull-out", "surcharge");  // coupled_pullout's default: 500 N
  has_block_ = w.empty() || std::stod(w) > 0;
  const std::string fw = prm_value(s.base_prm, "Pull-out", "front wall friction");  // default 0: the paper's
  smooth_front_wall_ = fw.empty() || !(std::stod(fw) > 0);
  // the product file, relative to the model's .prm (coupled_pullout's default otherwise):
  // every run names it absolutely, as its .prm is written in the work folder
  const std::string pf = prm_value(s.base_prm, "Grid", "product file");
  product_file_ =
      (fs::absolute(s.base_prm).parent_path() / (pf.empty() ? "../../meshes/SSLA30.prm" : pf)).lexically_normal().string();
  // (a product that cannot be read offers no junction yield; its runs then fail with
  // coupled_pullout's own error naming it)
  const std::string model = prm_value(s.base_prm, "Grid", "model");  // default: fem
  if ((s.junction_yield || s.rib_plasticity) && model != "bonded") try {
      const fem::Product p = fem::read_product(product_file_);
      yielding_junction_ = s.junction_yield && !p.junction_rotation_yield.yields();
      yielding_ribs_ = s.rib_plasticity && !p.rib_yield.yields();
    } catch (const std::exception&) {
      yielding_junction_ = yielding_ribs_ = false;
    }
}

std::string PulloutScenario::product_with(const std::vector<std::pair<std::string, std::string>>& overrides) const {
  std::ifstream in(product_file_);
  std::stringstream text;
  text << in.rdbuf();
  for (const auto& [k, v] : overrides) text << k << " = " << v << "\n";
  char name[48];
  std::snprintf(name, sizeof name, "product_%016llx.prm", static_cast<unsigned long long>(fnv1a(text.str())));
  const fs::path dir = fs::path(s_.work_dir) / "products";
  const fs::path out = fs::absolute(dir / name);
  if (fs::exists(out)) return out.string();
  fs::create_directories(dir);
  // side-by-side runs may write the same copy: each through its own temporary
  static std::atomic<int> serial{0};
  const fs::path tmp = dir / ("part_" + std::to_string(::getpid()) + "_" + std::to_string(serial++) + ".prm");
  fem::write_product_with(product_file_, tmp.string(), overrides, "written by diagnose: the model's product file " +
                                                                      product_file_ + " with a candidate's entries");
  fs::rename(tmp, out);
  return out.string();
}

RecordingSchema PulloutScenario::schema() const {
  return {"displacement", {"force", "porosity", "strain AB", "strain BC", "strain CD", "strain DE"}, "", 1.0};
}

std::vector<ParameterSpec> PulloutScenario::baseline_parameters() const {
  std::vector<ParameterSpec> p;
  if (s_.refit_friction) p.push_back({"ballast-grid friction", "-", 0.3, 0.9, nominal_friction_, false, 1.0, "-"});
  if (s_.refit_ballast_friction)
    p.push_back({"ballast friction", "-", 0.3, 1.0, nominal_ballast_friction_, false, 1.0, "-"});
  return p;
}

std::vector<CandidateSpec> PulloutScenario::candidates() const {
  std::vector<CandidateSpec> c = {{"clamp_compliance", "clamp compliance (the load train stretches in series)",
           "the clamp, the load cell and the grid outside the box stretch under the pull-out force, so the "
           "recorded clamp displacement runs ahead of the grid's and the curve is stretched along the "
           "displacement, more at high force",
           {{"clamp stiffness", "N/m", 2e4, 2e6, 2e5, true, 1e-3, "kN/m"}},
           {{5e4}, {3e5}},
           false,
           97},  // the remapping of one run: a factor 1.05 apart over its factor 100
          {"clamp_slack", "clamp slack (the clamp travels before it pulls the grid)",
           "the grid sits loose in the clamp, or the clamping bars and the load train seat, so the clamp "
           "travels some distance before it pulls the grid: the recorded curve is the model's shifted along "
           "the displacement by the slack, with no force and no movement of the ballast over its first part",
           {{"clamp slack", "m", 1e-4, 1e-2, 1e-3, true, 1e3, "mm"}},
           {{5e-4}, {3e-3}},
           false,
           97},  // (a remapping of one run too: a factor 1.05 apart over its factor 100)
          {"rolling_resistance", "particle angularity (rolling resistance)",
           "angular ballast interlocks and resists rolling more than the paper's round two-ball clumps: "
           "modelled as EPSD rolling resistance at every ballast contact (on force and porosity alone it is "
           "hard to tell from a higher inter-particle friction, which strengthens the ballast in much the same "
           "way)",
           {{"rolling friction", "-", 0.01, 0.3, 0.1, true, 1.0, "-"}},
           {{0.05}, {0.2}}}};
  if (has_block_)
    c.push_back({"surcharge_restraint", "surcharge restraint (a stiff load train instead of a dead weight)",
                 "the surcharge is held by a loading frame or jack rather than resting as a dead weight, so the "
                 "vertical load on the ballast follows its height: it drops while the ballast contracts and "
                 "grows while it dilates (Palmeira & Milligan's boundary effect of a rigid top platen), "
                 "modelled as a spring on the block from the start of the pull",
                 {{"restraint stiffness", "N/m", 1e4, 1e6, 1e5, true, 1e-3, "kN/m"}},
                 {{3e4}, {3e5}}});
  if (smooth_front_wall_)
    c.push_back({"front_wall_friction", "front-wall friction (a rough front wall restrains the ballast)",
                 "the front wall of the box is rough or unlubricated, not frictionless as modelled: the ballast "
                 "the grid drags against it is held by shear on the wall, which restrains its movement and "
                 "dilation next to the slot (Palmeira & Milligan's front-wall effect), modelled as Coulomb "
                 "friction of the particles on the two walls around the slot during the pull",
                 {{"front wall friction", "-", 0.05, 0.9, 0.3, false, 1.0, "-"}},
                 {{0.2}, {0.6}}});
  if (yielding_junction_)
    c.push_back({"junction_rotation_yield", "junction yield in rotation (elasto-plastic junction)",
                 "the polymer at the junctions yields when the ribs turn against them in plane, as the transverse "
                 "ribs do where the ballast bears on them: each rib end's rotation spring yields at an angle and "
                 "then hardens at a fraction of its stiffness (the bent-over moment-angle curve of the paper's "
                 "in-plane rotation test), so the transverse ribs swing back more easily and bear less",
                 {{"rotation yield angle", "degree", 0.3, 3.0, 1.2, true, 1.0, "degree"},
                  {"rotation post-yield ratio", "-", 0.1, 0.9, 0.5, false, 1.0, "-"}},
                 {{1.5, 0.5}, {0.5, 0.15}}});
  if (yielding_ribs_)
    c.push_back({"rib_plasticity", "rib material nonlinearity (elasto-plastic polypropylene ribs)",
                 "the grid's polypropylene yields and hardens instead of staying linear to rupture (drawn "
                 "polypropylene ribs soften from a few per cent strain, less at the pull-out's slow rate): the "
                 "ribs near the clamp, which carry the most of the pull, stretch more, so less of the "
                 "clamp's movement reaches the ribs in the ballast, the rib strains grow at the front and "
                 "the force rises more slowly; modelled as the calibration candidate's bilinear law in every "
                 "rib element",
                 {{"yield strain", "-", 0.003, 0.04, 0.012, true, 100.0, "%"},
                  {"post-yield stiffness ratio", "-", 0.1, 0.9, 0.5, false, 1.0, "-"}},
                 {{0.005, 0.2}, {0.01, 0.3}}});
  if (s_.ballast_shape) {
    CandidateSpec shape{"ballast_shape", "ballast shape and grading (angular, graded ballast)",
                        "the laboratory's ballast is angular and graded (31.5-63 mm), not the model's clumps: its "
                        "particles interlock, pack otherwise and dilate more where the grid drags them (the paper's "
                        "own suspicion of its round, single-sized two-ball clumps); modelled as a sample of "
                        "irregular 8-ball clumps, elongated and flat by the aspect ratio (0.7: railway ballast's typical "
                        "I/L and S/I; 1: equant), graded "
                        "31.5-63 mm, prepared by the model's procedure; one preparation per value tried",
                        {{"clump aspect ratio", "-", 0.7, 1.0, 0.85, false, 1.0, "-"}},
                        {{0.79}, {0.91}}};  // (values of the default starting grid's: no more preparations)
    shape.grid_only = true;
    c.push_back(shape);
  }
  if (s_.measure_roughness) {
    CandidateSpec control{"roughness_control", "none: the model's roughness alone (a control)",
                          "not physics: the ballast-grid friction changed by one to two parts in a million, "
                          "fitted like the candidates, so that its gain shows what a fit of a chaotic DEM wins "
                          "by chance (the best of its many runs); a candidate counts only by its gain over this",
                          {{"perturbation", "-", 0.0, 1.0, 0.5, false, 1.0, "-"}},
                          {{0.25}, {0.75}}};
    control.control = true;
    c.push_back(control);
  }
  return c;
}

int PulloutScenario::runs_made() const { return runs_.load(); }

Simulated PulloutScenario::run(const std::vector<std::pair<std::string, std::string>>& entries, double x_max) const {
  if (s_.realisations <= 1) return run_one(entries, x_max);
  // realisation k: the ballast-grid friction in force (the last set wins) times 1 + 1e-5 k,
  // outside the 1-2 ppm of the roughness control and the 3-8 ppm of the replicates
  double f = nominal_friction_;
  for (const auto& [key, value] : entries)
    if (key == "Grid/friction") f = std::stod(value);
  std::vector<Simulated> runs;
  for (int k = 0; k < s_.realisations; ++k) {
    auto e = entries;
    if (k > 0) e.push_back({"Grid/friction", num(f * (1.0 + 1e-5 * k))});
    runs.push_back(run_one(e, x_max));
  }
  return mean_of(runs);
}

namespace {
Simulated mean_of(const std::vector<Simulated>& runs, std::map<std::string, double>* variance) {
  // their mean on the first's displacements, as far as every run reaches (linear
  // interpolation; a NaN in any run makes the mean's point NaN); and the mean over the
  // points of the variance between the runs (n - 1 in the denominator)
  double reach = 1e300;
  for (const auto& r : runs) reach = std::min(reach, r.x.empty() ? -1e300 : r.x.back());
  Simulated out;
  for (std::size_t i = 0; i < runs[0].x.size() && runs[0].x[i] <= reach; ++i) out.x.push_back(runs[0].x[i]);
  for (const auto& [name, y0] : runs[0].y) {
    std::vector<double> m(out.x.size(), 0.0);
    for (const auto& r : runs) {
      const auto it = r.y.find(name);
      for (std::size_t i = 0; i < out.x.size(); ++i) {
        if (it == r.y.end()) {
          m[i] = NAN;
          continue;
        }
        // (a point before a run's first recorded one takes that run's first value)
        const double xq = std::clamp(out.x[i], r.x.front(), r.x.back());
        m[i] += interpolate(r.x, it->second, xq) / static_cast<double>(runs.size());
      }
    }
    out.y[name] = m;
    if (variance && runs.size() >= 2) {
      double sum = 0.0;
      int points = 0;
      for (std::size_t i = 0; i < out.x.size(); ++i) {
        if (!std::isfinite(m[i])) continue;
        double ss = 0.0;
        for (const auto& r : runs) {
          const double d =
              interpolate(r.x, r.y.at(name), std::clamp(out.x[i], r.x.front(), r.x.back())) - m[i];
          ss += d * d;
        }
        sum += ss / (static_cast<double>(runs.size()) - 1.0);
        ++points;
      }
      if (points) (*variance)[name] = sum / points;
    }
  }
  return out;
}

}  // namespace

Simulated read_pullout_curve(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("pull-out curve '" + path + "' cannot be opened (missing or unreadable)");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> head;
  {
    std::stringstream h(line);
    for (std::string c; std::getline(h, c, ',');) head.push_back(c);
  }
  const std::map<std::string, std::pair<std::string, double>> want = {
      {"displacement_mm", {"x", 1e-3}},      {"force_kN", {"force", 1e3}},       {"porosity", {"porosity", 1.0}},
      {"strain_AB", {"strain AB", 1.0}}, {"strain_BC", {"strain BC", 1.0}}, {"strain_CD", {"strain CD", 1.0}},
      {"strain_DE", {"strain DE", 1.0}}};
  Simulated out;
  while (std::getline(in, line)) {
    std::stringstream l(line);
    std::string c;
    double x = NAN;
    std::map<std::string, double> row;
    for (std::size_t k = 0; k < head.size() && std::getline(l, c, ','); ++k) {
      const auto it = want.find(head[k]);
      if (it == want.end()) continue;
      const double v = c.empty() ? NAN : std::stod(c) * it->second.second;
      if (it->second.first == "x") x = v;
      else row[it->second.first] = v;
    }
    if (!std::isfinite(x) || (!out.x.empty() && !(x > out.x.back()))) continue;
    out.x.push_back(x);
    for (const auto& [name, v] : row) out.y[name].push_back(v);
  }
  return out;
}

Simulated PulloutScenario::run_one(const std::vector<std::pair<std::string, std::string>>& entries,
                                   double x_max) const {
  std::vector<std::pair<std::string, std::string>> e = entries;
  e.insert(e.begin(), {"Grid/product file", product_file_});  // (a candidate's copy, set later, wins)
  std::string sample = s_.sample_file;  // (or a candidate's: the ballast shape's)
  for (const auto& [key, value] : entries)
    if (key == "Sample/sample file") sample = value;
  if (sample == s_.sample_file) e.push_back({"Sample/sample file", fs::absolute(s_.sample_file).string()});
  e.push_back({"Pull-out/pull distance", num(std::ceil(x_max * 1e4) / 1e4)});
  e.push_back({"Solver/threads", std::to_string(s_.threads)});
  e.push_back({"Output/plots", "false"});  // its curves are read from pullout.csv
  std::ifstream base(s_.base_prm);
  std::stringstream text;
  text << base.rdbuf() << "\n# diagnosis run\n" << prm_text(e);
  // the key also holds the sample's size and modification time: a sample regenerated in
  // place is another sample, not the cached runs' one;
  std::error_code ec;
  const auto size = fs::file_size(sample, ec);
  const auto mtime = fs::last_write_time(sample, ec).time_since_epoch().count();
  // and the app's
  const std::string keyed =
      text.str() + "# sample " + std::to_string(size) + " " + std::to_string(mtime) + "\n" + app_stamp(s_.app);
  char key[32];
  std::snprintf(key, sizeof key, "run_%016llx", static_cast<unsigned long long>(fnv1a(keyed)));
  const fs::path dir = fs::path(s_.work_dir) / key;
  const fs::path csv = dir / "out" / "pullout.csv";
  if (!fs::exists(dir / "out" / "summary.json")) {
    ++runs_;
    run_app(s_.app, dir, "run", text.str(), csv, "the run");
  }
  return read_pullout_curve(csv.string());
}

std::vector<std::pair<std::string, std::string>> PulloutScenario::prm_entries(int candidate,
                                                                             const std::vector<double>& v,
                                                                             std::string& key, std::size_t& k) const {
  std::vector<std::pair<std::string, std::string>> e;
  k = 0;
  if (s_.refit_friction) e.push_back({"Grid/friction", num(v[k++])});
  if (s_.refit_ballast_friction) e.push_back({"Contact/friction", num(v[k++])});
  key = candidate >= 0 ? candidates().at(static_cast<std::size_t>(candidate)).key : "";
  if (key == "rolling_resistance") e.push_back({"Contact/rolling friction", num(v[k])});
  if (key == "surcharge_restraint") e.push_back({"Pull-out/surcharge restraint", num(v[k])});
  if (key == "front_wall_friction") e.push_back({"Pull-out/front wall friction", num(v[k])});
  if (const auto pe = product_entries(key, v, k); !pe.empty()) e.push_back({"Grid/product file", product_with(pe)});
  if (key == "ballast_shape") e.push_back({"Sample/sample file", shape_sample(v[k])});
  if (key == "roughness_control")  // (a later set wins over the refitted Grid/friction)
    e.push_back({"Grid/friction", num((s_.refit_friction ? v[0] : nominal_friction_) * (1.0 + 1e-6 * (1.0 + v[k])))});
  return e;
}

std::vector<std::pair<std::string, std::string>> PulloutScenario::product_entries(const std::string& key,
                                                                                const std::vector<double>& v,
                                                                                std::size_t k) {
  if (key == "junction_rotation_yield")
    return {{"Junction/rotation yield angle", num(v[k])}, {"Junction/rotation post-yield ratio", num(v[k + 1])}};
  if (key == "rib_plasticity")
    return {{"Rib material/yield strain", num(v[k])}, {"Rib material/post-yield stiffness ratio", num(v[k + 1])}};
  return {};
}

std::vector<std::pair<std::string, std::string>> PulloutScenario::shape_entries(double e) {
  return {{"Ballast/clump shape", "angular"},
          {"Ballast/angular balls", "8"},
          {"Ballast/angular shapes", "8"},
          {"Ballast/elongation", num(e)},
          {"Ballast/flatness", num(e)},
          {"Ballast/grading", "31.5:0, 40:40, 50:85, 63:100"},
          {"Preparation/friction while preparing", "0.02"},
          {"Layer 1/compaction cycles", "5"},
          {"Layer 2/compaction cycles", "5"}};
}

std::string PulloutScenario::shape_sample(double e, int k) const {
  std::vector<std::pair<std::string, std::string>> en = shape_entries(e);
  en.insert(en.begin(), {"Grid/product file", product_file_});
  // sample 0 the seed's own (the model's unless shape_seed), sample k that seed + 1000 k
  const int seed0 = s_.shape_seed > 0 ? s_.shape_seed : model_seed_;
  if (s_.shape_seed > 0 || k > 0) en.push_back({"Preparation/seed", std::to_string(seed0 + 1000 * k)});
  // prepared from scratch (not from a sample or a lower half the model's file may name),
  // with the 0.5 mm pull after which coupled_pullout has written its sample.h5
  for (const char* k : {"Sample/sample file", "Sample/lower half file"}) en.push_back({k, ""});
  en.push_back({"Pull-out/pull distance", "0.0005"});
  en.push_back({"Solver/threads", std::to_string(s_.threads)});
  en.push_back({"Output/plots", "false"});
  std::ifstream base(s_.base_prm);
  std::stringstream text;
  text << base.rdbuf() << "\n# diagnosis: a sample of the ballast-shape candidate\n" << prm_text(en);
  const std::string keyed = text.str() + app_stamp(s_.app);
  char key[40];
  std::snprintf(key, sizeof key, "sample_%016llx", static_cast<unsigned long long>(fnv1a(keyed)));
  const fs::path dir = fs::absolute(fs::path(s_.work_dir) / key);
  const fs::path sample = dir / "out" / "sample.h5";
  // one preparation per sample, whichever run asks first; the others wait for it
  static std::mutex table;
  static std::map<std::string, std::unique_ptr<std::mutex>> locks;
  std::mutex* m = nullptr;
  {
    std::lock_guard<std::mutex> l(table);
    auto& p = locks[dir.string()];
    if (!p) p = std::make_unique<std::mutex>();
    m = p.get();
  }
  std::lock_guard<std::mutex> l(*m);
  if (fs::exists(dir / "out" / "summary.json") && fs::exists(sample)) return sample.string();
  ++runs_;
  run_app(s_.app, dir, "prepare", text.str(), sample, "the ballast-shape sample");
  return sample.string();
}

Simulated PulloutScenario::simulate_with(int candidate, const std::vector<double>& v, double x_max,
                                         const std::vector<std::pair<std::string, std::string>>& extra) const {
  std::string key;
  std::size_t k = 0;
  auto e = prm_entries(candidate, v, key, k);
  e.insert(e.end(), extra.begin(), extra.end());
  if (key == "ballast_shape" && s_.shape_samples > 1) {
    // the mean over its samples (each run as the model's: realisations included), and
    // the variance between them for own_scatter
    std::vector<Simulated> runs;
    for (int j = 0; j < s_.shape_samples; ++j) {
      auto ej = e;
      for (auto& [entry, value] : ej)
        if (entry == "Sample/sample file") value = shape_sample(v[k], j);
      runs.push_back(run(ej, x_max));
    }
    std::map<std::string, double> var;
    Simulated out = mean_of(runs, &var);
    std::lock_guard<std::mutex> l(spread_mutex_);
    shape_spread_[prm_text(e)] = var;
    return out;
  }
  if (key == "clamp_slack") {
    // clamp slack s: the grid at rest (the run's first row) while the clamp takes up the
    // slack, recorded at the run's own spacing (as a logger would), then the run with the
    // clamp's displacement s ahead of the grid's
    const double slack = v[k];
    Simulated g = run(e, x_max);
    Simulated out;
    for (std::size_t i = 0; i < g.x.size() && g.x[i] < slack; ++i) append_row(out, g, 0, g.x[i]);
    for (std::size_t i = 0; i < g.x.size(); ++i) append_row(out, g, i, g.x[i] + slack);
    return out;
  }
  if (key != "clamp_compliance") return run(e, x_max);
  // clamp compliance: the recorded displacement is the grid clamp's plus the series
  // spring's stretch since the test started, (F - F0) / k (F0 the force at the start: the
  // displacement is zeroed there, where the spring already carries it; a run whose first
  // row carries a force would otherwise start past the recording's zero); a run to x_max
  // of the grid covers the recording (the remapped curve only reaches further)
  const double kc = v[k];
  Simulated g = run(e, x_max);
  Simulated out;
  const auto& F = g.y.at("force");
  const double F0 = F.empty() || !std::isfinite(F[0]) ? 0.0 : F[0];
  for (std::size_t i = 0; i < g.x.size(); ++i) append_row(out, g, i, g.x[i] + (F[i] - F0) / kc);
  return out;
}

std::map<std::string, double> PulloutScenario::own_scatter(int candidate) const {
  if (s_.shape_samples < 2 || candidate < 0 || candidates().at(static_cast<std::size_t>(candidate)).key != "ballast_shape")
    return {};
  std::lock_guard<std::mutex> l(spread_mutex_);
  std::map<std::string, double> sum;
  std::map<std::string, int> count;
  for (const auto& [entries, var] : shape_spread_)
    for (const auto& [channel, v] : var) {
      sum[channel] += v;
      ++count[channel];
    }
  std::map<std::string, double> out;
  for (const auto& [channel, v] : sum)
    out[channel] = std::sqrt(v / count[channel] * (1.0 + 1.0 / s_.shape_samples));
  return out;
}

Simulated PulloutScenario::perturbed_baseline(const std::vector<double>& nominal, double x_max, int probe) const {
  // the roughness control at the low end of its perturbation (one part in a million), and
  // further probes at 1 + frac(0.618034 k) ppm (k = 1: 1.618, 2: 1.236, 3: 1.854 ...): none
  // at the control's starting grid or screening points (0.1, 0.3 ... 0.9; 0.25, 0.75)
  const auto c = candidates();
  for (std::size_t k = 0; k < c.size(); ++k)
    if (c[k].key == "roughness_control") {
      std::vector<double> v = nominal;
      const double u = 0.6180339887498949 * probe;
      v.push_back(u - std::floor(u));
      return simulate(static_cast<int>(k), v, x_max);
    }
  return {};  // not measured
}

Simulated PulloutScenario::replicate(int candidate, const std::vector<double>& v, int k, double x_max) const {
  // the ballast-grid friction (refitted or the model's) changed by 3 + k parts in a
  // million: outside the roughness control's 1-2, so a replicate is never one of its runs
  const double f = (s_.refit_friction ? v.at(0) : nominal_friction_) * (1.0 + 1e-6 * (3.0 + k));
  return simulate_with(candidate, v, x_max, {{"Grid/friction", num(f)}});
}

std::pair<double, double> PulloutScenario::compared_range(const Recording& r) const {
  double last = -1e300;
  for (const auto& rep : r.repeats) last = std::max(last, rep.x.back());
  if (!(last > 0))
    throw std::invalid_argument("recording '" + r.file + "': its displacement ends at " + num(last) +
                                " m, so it does not overlap the pull (from 0 up)");
  return {0.0, 1e300};
}

std::vector<std::string> PulloutScenario::write_parameter_file(int candidate, const std::vector<double>& v,
                                                               const Recording& r, const std::string& path) const {
  std::vector<std::string> lines;
  std::string key;
  std::size_t k = 0;
  auto e = prm_entries(candidate, v, key, k);
  e.insert(e.begin(), {"Grid/product file", product_file_});  // absolute: the file is written elsewhere
  if (const auto pe = product_entries(key, v, k); !pe.empty()) {
    // the yielding product next to the parameter file, which names it
    const bool ribs = key == "rib_plasticity";
    const fs::path out = fs::absolute(path);
    const fs::path copy = out.parent_path() / (out.stem().string() + "_product.prm");
    fem::write_product_with(product_file_, copy.string(), pe,
                            "written by diagnose against " + r.file + ": the model's product file " + product_file_ +
                                (ribs ? " with elasto-plastic ribs" : " with the junctions yielding in rotation"));
    e.back().second = copy.filename().string();
    lines.push_back("product file " + copy.string() +
                    (ribs ? ": the ribs yield at " + num(100.0 * v[k]) + " % axial strain, post-yield stiffness ratio "
                          : ": the junctions yield in rotation at " + num(v[k]) + " degree, post-yield ratio ") +
                    num(v[k + 1]));
  }
  if (key == "ballast_shape") {
    const auto sh = shape_entries(v[k]);
    e.insert(e.end() - 1, sh.begin(), sh.end());  // the ballast, before its sample
    lines.push_back("the ballast: irregular 8-ball clumps with elongation and flatness " + num(v[k]) +
                    ", graded 31.5-63 mm; Sample/sample file names the sample prepared with it (" + e.back().second +
                    "): clear that entry to prepare a new one");
  }
  if (key == "clamp_slack")
    lines.push_back("the clamp slack (" + num(v[k] * 1e3) +
                    " mm) belongs to the test rig: coupled_pullout's curve is the grid clamp's; shift its "
                    "displacement by the slack (no force before it) to compare with this recording");
  if (key == "clamp_compliance")
    lines.push_back("the clamp stiffness (" + num(v[k] * 1e-3) +
                    " kN/m) belongs to the test rig: coupled_pullout's curve is the grid clamp's; add F / k to "
                    "its displacement to compare with this recording");
  std::ifstream base(s_.base_prm);
  std::stringstream text;
  text << base.rdbuf() << "\n# Written by diagnose against " << r.file << ": the refitted entries (later sets win)\n"
       << prm_text(e);
  dem::AtomicOfstream o(path);
  o << text.str();
  o.commit();
  lines.push_back("parameter file " + path + ": rerun coupled_pullout with it");
  return lines;
}

}  // namespace bg::diagnosis
