// compare_runs: overlays and measures two or more pull-out runs, or a run and a
// recording (e.g. FEM grid vs bonded grid on the same sample, a run vs the lab).
//   compare_runs [--out DIR] [--split MM] [LABEL=]RUN_OR_CSV [LABEL=]RUN_OR_CSV ...
// RUN_OR_CSV: a coupled_pullout output directory (its pullout.csv and summary.json) or a
// CSV with columns displacement_mm and force_kN (optional: porosity, strain_AB ..
// strain_DE); or mean:RUN_OR_CSV,RUN_OR_CSV,... , the mean of those runs (each column
// they all have, linearly interpolated at the first one's displacements inside the range
// they share; written to DIR/mean_LABEL.csv): one DEM run is one realisation of the ballast,
// and the mean of a few (other seeds, other thread counts) is the steadier reference.
// The first is the reference. For each of the others, against it:
//   peak force and the displacement at the peak, RMS and largest difference of the
//   force over 0..split mm and split..end (default 20 mm: the paper's DEM agrees with
//   the lab up to ~20 mm), the same as a fraction of the reference's peak, and the RMS
//   difference of porosity and of the A-B strain where both have them.
// Outputs in DIR (default ./comparison): compare_force.png, compare_porosity.png,
// compare_strain.png, comparison.csv (one row per run), comparison.json.

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "apps/common/curve_compare.hpp"
#include "apps/common/plot.hpp"
#include "apps/common/prm_input.hpp"
#include "dem/atomic_file.hpp"

namespace fs = std::filesystem;
using bg::apps::Curve;
using bg::apps::InputError;

namespace {

struct Run {
  std::string label, csv;
  std::map<std::string, std::vector<double>> columns;
  bool derived = false;  // a mean of runs: its CSV is written once every run has been read
  bool has(const std::string& c) const { return columns.count(c) > 0; }
  Curve curve(const std::string& y) const {
    Curve c;
    const auto& x = columns.at("displacement_mm");
    const auto& v = columns.at(y);
    for (std::size_t k = 0; k < x.size(); ++k)
      if (std::isfinite(x[k]) && std::isfinite(v[k])) {
        c.x.push_back(x[k]);
        c.y.push_back(v[k]);
      }
    return c;
  }
};

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.8g", v);
  return b;
}

std::string summary_label(const fs::path& dir) {
  std::ifstream in(dir / "summary.json");
  if (!in) return dir.filename().string();
  std::stringstream s;
  s << in.rdbuf();
  const std::string t = s.str();
  auto field = [&](const std::string& k) {
    const auto p = t.find("\"" + k + "\":");
    if (p == std::string::npos) return std::string();
    std::string v = t.substr(p + k.size() + 3);
    v = v.substr(0, v.find_first_of(",\n}"));
    v.erase(std::remove(v.begin(), v.end(), '"'), v.end());
    v.erase(0, v.find_first_not_of(' '));
    return v;
  };
  return field("product") + " " + field("grid_model") + " " + field("surcharge_kN") + " kN";
}

Run read_run(const std::string& arg, const std::string& out);

/// The mean of the runs listed in `list` (comma-separated), as a Run whose CSV is written
/// to out/mean_label.csv: every column all members have, at the first member's displacements
/// inside the range all of them recorded.
Run mean_run(const std::string& label, const std::string& list, const std::string& out) {
  std::vector<Run> members;
  std::stringstream ls(list);
  for (std::string m; std::getline(ls, m, ',');)
    if (!m.empty()) members.push_back(read_run(m, out));
  if (members.size() < 2) throw InputError("'mean:" + list + "' needs at least two runs, comma-separated");
  double lo = -1e300, hi = 1e300;
  for (const Run& m : members) {
    const Curve c = m.curve("force_kN");
    lo = std::max(lo, c.x.front());
    hi = std::min(hi, c.x.back());
  }
  std::vector<std::string> cols;
  for (const auto& [name, v] : members.front().columns) {
    if (name == "displacement_mm" || name == "time_s") continue;
    bool all = true;
    for (const Run& m : members) all = all && m.has(name) && !m.curve(name).x.empty();
    if (all) cols.push_back(name);
  }
  std::vector<std::vector<Curve>> curves(cols.size());  // [column][member], formed once
  for (std::size_t c = 0; c < cols.size(); ++c)
    for (const Run& m : members) curves[c].push_back(m.curve(cols[c]));
  Run r;
  r.label = label.empty() ? "mean of " + std::to_string(members.size()) + " runs" : label;
  for (double x : members.front().curve("force_kN").x) {
    if (x < lo - 1e-9 || x > hi + 1e-9) continue;
    r.columns["displacement_mm"].push_back(x);
    for (std::size_t c = 0; c < cols.size(); ++c) {
      double sum = 0;
      for (const Curve& m : curves[c]) sum += bg::apps::interpolate(m, x);
      r.columns[cols[c]].push_back(sum / static_cast<double>(members.size()));
    }
  }
  if (r.columns["displacement_mm"].size() < 2)
    throw InputError("the runs of 'mean:" + list + "' share fewer than two recorded displacements");
  std::string file = r.label;
  for (char& ch : file)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '.') ch = '_';
  r.csv = (fs::path(out) / ("mean_" + file + ".csv")).string();
  r.derived = true;
  return r;
}

void write_csv(const Run& r) {
  bg::dem::AtomicOfstream o(r.csv);  // (10 digits)
  o << "displacement_mm";
  for (const auto& [name, v] : r.columns)
    if (name != "displacement_mm") o << ',' << name;
  o << '\n';
  const auto& x = r.columns.at("displacement_mm");
  for (std::size_t k = 0; k < x.size(); ++k) {
    o << x[k];
    for (const auto& [name, v] : r.columns)
      if (name != "displacement_mm") o << ',' << v[k];
    o << '\n';
  }
  o.commit();
}

Run read_run(const std::string& arg, const std::string& out) {
  Run r;
  std::string path = arg;
  const auto eq = arg.find('=');
  if (eq != std::string::npos && !fs::exists(arg)) {
    r.label = arg.substr(0, eq);
    path = arg.substr(eq + 1);
  }
  if (path.rfind("mean:", 0) == 0) return mean_run(r.label, path.substr(5), out);
  if (!fs::exists(path)) throw InputError("run '" + path + "' not found (a coupled_pullout output directory or a CSV)");
  if (fs::is_directory(path)) {
    r.csv = (fs::path(path) / "pullout.csv").string();
    if (!fs::exists(r.csv)) throw InputError("run directory '" + path + "' has no pullout.csv");
    if (r.label.empty()) r.label = summary_label(path);
  } else {
    r.csv = path;
    if (r.label.empty()) r.label = fs::path(path).stem().string();
  }
  std::ifstream in(r.csv);
  std::string line;
  if (!std::getline(in, line)) throw InputError("'" + r.csv + "' is empty");
  std::vector<std::string> head;
  std::stringstream hs(line);
  for (std::string h; std::getline(hs, h, ',');) {
    h.erase(std::remove(h.begin(), h.end(), '\r'), h.end());
    head.push_back(h);
  }
  for (const char* need : {"displacement_mm", "force_kN"})
    if (std::find(head.begin(), head.end(), need) == head.end())
      throw InputError("'" + r.csv + "' has no column '" + need + "' (needed: displacement_mm, force_kN)");
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    std::stringstream ls(line);
    std::size_t k = 0;
    for (std::string v; std::getline(ls, v, ',') && k < head.size(); ++k) {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (end == v.c_str()) throw InputError("'" + r.csv + "' line " + std::to_string(row) + ": '" + v + "' is not a number");
      r.columns[head[k]].push_back(x);
    }
    for (; k < head.size(); ++k) r.columns[head[k]].push_back(NAN);
  }
  if (r.columns["displacement_mm"].size() < 2) throw InputError("'" + r.csv + "' has fewer than two rows");
  return r;
}

void plot(const std::vector<Run>& runs, const std::string& column, const std::string& ylabel, double scale,
          const std::string& png) {
  std::string body = "set datafile separator ','\nset xlabel 'displacement [mm]'\nset ylabel '" + ylabel +
                     "'\nset grid\nset key top left\nplot ";
  bool any = false;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (!runs[k].has(column)) continue;
    // column index in the CSV (1-based for gnuplot)
    std::ifstream in(runs[k].csv);
    std::string head;
    std::getline(in, head);
    std::stringstream hs(head);
    int ix = 0, iy = 0, i = 0;
    for (std::string h; std::getline(hs, h, ',');) {
      ++i;
      h.erase(std::remove(h.begin(), h.end(), '\r'), h.end());
      if (h == "displacement_mm") ix = i;
      if (h == column) iy = i;
    }
    body += std::string(any ? ", " : "") + "'" + runs[k].csv + "' every ::1 using " + std::to_string(ix) + ":($" +
            std::to_string(iy) + "*" + json_number(scale) + ") with lines lw 2 title '" + runs[k].label + "' noenhanced";  // (a label's _ is not a subscript)
    any = true;
  }
  if (any) bg::apps::gnuplot_png(body, png);
}

int run(const std::vector<std::string>& args, const std::string& out, double split) {
  if (args.size() < 2) throw InputError("compare_runs needs at least two runs (the first is the reference)");
  std::vector<Run> runs;
  for (const auto& a : args) runs.push_back(read_run(a, out));
  fs::create_directories(out);
  for (const Run& r : runs)
    if (r.derived) write_csv(r);
  const Run& ref = runs.front();
  const Curve fref = ref.curve("force_kN");
  auto peak = [](const Curve& c, double& at) {
    double p = -1e300;
    for (std::size_t k = 0; k < c.x.size(); ++k)
      if (c.y[k] > p) {
        p = c.y[k];
        at = c.x[k];
      }
    return p;
  };
  double ref_at = 0;
  const double ref_peak = peak(fref, ref_at);
  bg::dem::AtomicOfstream csv(out + "/comparison.csv");
  csv << "label,file,peak_force_kN,displacement_at_peak_mm,rms_0_split_kN,max_0_split_kN,rms_split_end_kN,"
         "max_split_end_kN,rms_0_split_of_ref_peak,rms_split_end_of_ref_peak,rms_porosity,rms_strain_AB\n";
  std::ostringstream js;
  js << "{\n  \"reference\": \"" << ref.label << "\",\n  \"split_mm\": " << json_number(split) << ",\n  \"runs\": [\n";
  for (std::size_t k = 0; k < runs.size(); ++k) {
    const Run& r = runs[k];
    const Curve f = r.curve("force_kN");
    double at = 0;
    const double p = peak(f, at);
    const double x_end = std::max(fref.x.back(), f.x.back());
    // a range the curves do not share (a run stopped at the split) is reported as null
    const auto over = bg::apps::compare_curves_where_shared;
    const auto lo = over(f, fref, 0.0, split);
    const auto hi = over(f, fref, split, x_end);
    const bool lo_ok = lo.x1 > lo.x0, hi_ok = hi.x1 > hi.x0;
    auto rms_of = [&](const std::string& c) {
      if (!r.has(c) || !ref.has(c)) return double(NAN);
      const auto d = over(r.curve(c), ref.curve(c), 0.0, x_end);
      return d.x1 > d.x0 ? d.rms : double(NAN);
    };
    const double rp = rms_of("porosity"), rs = rms_of("strain_AB");
    const double r_lo = lo_ok ? lo.rms : NAN, r_hi = hi_ok ? hi.rms : NAN;
    csv << '"' << r.label << "\"," << r.csv << ',' << p << ',' << at << ',' << r_lo << ',' << (lo_ok ? lo.max_abs : NAN)
        << ',' << r_hi << ',' << (hi_ok ? hi.max_abs : NAN) << ',' << r_lo / ref_peak << ',' << r_hi / ref_peak << ','
        << rp << ',' << rs << '\n';
    js << "    {\"label\": \"" << r.label << "\", \"file\": \"" << r.csv << "\", \"peak_force_kN\": " << json_number(p)
       << ", \"displacement_at_peak_mm\": " << json_number(at) << ", \"rms_0_split_kN\": " << json_number(r_lo)
       << ", \"rms_split_end_kN\": " << json_number(r_hi) << ", \"rms_0_split_of_reference_peak\": "
       << json_number(r_lo / ref_peak) << ", \"rms_split_end_of_reference_peak\": " << json_number(r_hi / ref_peak)
       << ", \"rms_porosity\": " << json_number(rp) << ", \"rms_strain_AB\": " << json_number(rs) << "}"
       << (k + 1 < runs.size() ? "," : "") << "\n";
    std::printf("%-32s peak %.3f kN at %.1f mm", r.label.c_str(), p, at);
    if (k > 0) {
      std::printf("; vs reference: RMS %.3f kN (%.1f %% of its peak) over 0-%g mm", r_lo, 100 * r_lo / ref_peak, split);
      if (hi_ok) std::printf(", %.3f kN (%.1f %%) beyond", r_hi, 100 * r_hi / ref_peak);
      else std::printf(" (no common range beyond)");
    }
    std::printf("\n");
  }
  js << "  ]\n}\n";
  csv.commit();
  {
    bg::dem::AtomicOfstream j(out + "/comparison.json");
    j << js.str();
    j.commit();
  }
  plot(runs, "force_kN", "pull-out force [kN]", 1.0, out + "/compare_force.png");
  plot(runs, "porosity", "porosity in the measurement sphere [-]", 1.0, out + "/compare_porosity.png");
  plot(runs, "strain_AB", "axial strain A-B [%]", 100.0, out + "/compare_strain.png");
  std::printf("results in %s/\n", out.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out = "comparison";
  double split = 20.0;
  std::vector<std::string> args;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--out" && k + 1 < argc) out = argv[++k];
    else if (a == "--split" && k + 1 < argc) {
      char* end = nullptr;
      split = std::strtod(argv[++k], &end);
      if (*end != '\0' || !(split > 0)) {
        std::fprintf(stderr, "error: --split needs a positive displacement in mm, got '%s'\n", argv[k]);
        return 2;
      }
    } else if (a == "-h" || a == "--help") {
      std::puts("usage: compare_runs [--out DIR] [--split MM] [LABEL=]RUN_OR_CSV [LABEL=]RUN_OR_CSV ...\n"
                "  RUN_OR_CSV: a coupled_pullout output directory, a CSV (displacement_mm, force_kN, ...),\n"
                "  or mean:RUN_OR_CSV,RUN_OR_CSV,... (their mean curve, written to DIR/mean_LABEL.csv)");
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "error: unknown option '%s' (allowed: --out DIR, --split MM)\n", a.c_str());
      return 2;
    } else args.push_back(a);
  }
  return bg::apps::run_guarded([&] { return run(args, out, split); });
}
