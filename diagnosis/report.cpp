#include "report.hpp"

#include "dem/atomic_file.hpp"
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace bg::diagnosis {

namespace {
std::string g(double v, int digits = 4) {
  if (!std::isfinite(v)) return "null";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}
std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') {
      o += "\\n";
      continue;
    }
    o += c;
  }
  return o;
}
void commit(const std::string& text, const std::string& path) {
  dem::AtomicOfstream o(path);
  o << text;
  o.commit();
}
std::string value_text(const FittedValue& v) {
  const double d = v.display_scale;
  if (std::abs(v.low95 + v.high95 - 2 * v.value) <= 1e-9 * (std::abs(v.high95 - v.low95) + std::abs(v.value)))
    return g(v.value * d) + " ± " + g(1.96 * v.sigma * d, 2) + " " + v.display_unit;  // symmetric
  return g(v.value * d) + " " + v.display_unit + " (95 %: " + g(v.low95 * d, 4) + " to " + g(v.high95 * d, 4) + ")";
}
const ModelFit* best_of(const Diagnosis& d) { return d.best >= 0 ? &d.candidates[d.best] : nullptr; }
}  // namespace

void write_curves_csv(const Diagnosis& d, const std::string& path) {
  std::ostringstream o;
  const ModelFit* b = best_of(d);
  for (std::size_t c = 0; c < d.channels.size(); ++c) {
    const ObservedChannel& ch = d.channels[c];
    if (c == 0) {
      o << "control [" << d.control_unit << "]";
      for (const auto& k : d.channels)
        o << "," << k.name << " recorded," << k.name << " sigma," << k.name << " baseline," << k.name << " refit,"
          << k.name << " best";
      o << "\n";
    }
    (void)ch;
  }
  const ObservedChannel& first = d.channels.front();
  for (std::size_t i = 0; i < first.x.size(); ++i) {
    o << g(first.x[i] * d.control_scale, 8);
    for (const auto& k : d.channels) {
      // channels may keep different points (missing values): each at the first's control
      const double x = first.x[i];
      auto at = [&](const std::vector<double>& v) { return interpolate(k.x, v, x); };
      o << "," << g(at(k.y), 8) << "," << g(at(k.sigma), 6) << "," << g(at(d.nominal.model.at(k.name)), 8) << ","
        << g(at(d.refit.model.at(k.name)), 8) << "," << (b ? g(at(b->model.at(k.name)), 8) : std::string());
    }
    o << "\n";
  }
  commit(o.str(), path);
}

void write_report(const Diagnosis& d, const std::vector<std::string>& lines, const std::string& figure,
                  const std::string& path) {
  std::ostringstream o;
  o << "# Mismatch diagnosis: " << d.test << "\n\n";
  o << "Recording `" << d.recording << "`, compared over " << g(d.x0 * d.control_scale) << " to "
    << g(d.x1 * d.control_scale) << " " << d.control_unit << " (" << d.points << " points).\n\n";
  o << "## Verdict: " << verdict_name(d.verdict) << "\n\n" << d.statement << ".\n\n";
  const ModelFit* b = best_of(d);
  if (b) {
    o << "**" << b->title << "**: " << b->physics << ".\n\n";
    for (std::size_t j = d.refit.values.size(); j < b->values.size(); ++j) {
      const std::string t = value_text(b->values[j]);
      o << "- " << b->values[j].name << ": " << t << (t.find("(95 %") == std::string::npos ? " (95 %)" : "") << "\n";
    }
    o << "\nFit in the located range: RMS " << g(d.refit.rms_located, 3) << " -> " << g(b->rms_located, 3)
      << " noise units (" << g(100 * d.improvement, 3) << " % better).\n\n";
  }
  if (!figure.empty()) o << "![recording, baseline and improved model](" << figure << ")\n\n";
  o << "## Noise\n\n";
  for (const auto& c : d.channels) {
    o << "- " << c.name << ": sigma " << g(c.noise, 3) << " (" << c.noise_source;
    if (c.correlation_length > 0)
      o << "; model scatter " << g(c.model_sigma, 3) << " correlated over "
        << g(c.correlation_length * d.control_scale, 3) << " " << d.control_unit;
    o << ")\n";
  }
  o << "\n## Where the baseline differs\n\n";
  auto ranges = [&](const ModelFit& m) {
    bool any = false;
    for (const auto& c : d.channels)
      for (const auto& r : m.located.at(c.name)) {
        o << "- " << describe(r, c.name, d.control_scale, d.control_unit) << "\n";
        any = true;
      }
    if (!any) o << "- nowhere beyond the noise\n";
  };
  o << "With the parameter file's values (chi2 " << g(d.nominal.chi2) << "):\n\n";
  ranges(d.nominal);
  o << "\nWith its own parameters refitted (";
  for (std::size_t j = 0; j < d.refit.values.size(); ++j)
    o << (j ? ", " : "") << d.refit.values[j].name << " " << g(d.refit.values[j].nominal * d.refit.values[j].display_scale)
      << " -> " << value_text(d.refit.values[j]);
  o << "; chi2 " << g(d.refit.chi2) << ", BIC " << g(d.refit.bic) << "):\n\n";
  ranges(d.refit);
  o << "\n## Candidates\n\n| candidate | fitted values (95 %) | chi2 | BIC gain | screening gain | RMS in range | runs |\n"
       "|---|---|---|---|---|---|---|\n";
  for (const auto& c : d.candidates) {
    o << "| " << c.title << " | ";
    if (c.fitted)
      for (std::size_t j = d.refit.values.size(); j < c.values.size(); ++j)
        o << (j > d.refit.values.size() ? "; " : "") << c.values[j].name << " " << value_text(c.values[j]);
    else
      o << "not fitted (screened out)";
    o << " | " << (c.fitted ? g(c.chi2) : "") << " | " << (c.fitted ? g(c.gain, 3) : "") << " | "
      << g(c.screen_gain, 3) << " | " << (c.fitted ? g(c.rms_located, 3) : "") << " | " << c.evaluations << " |\n";
  }
  o << "\nBIC = chi2 + k ln n; a gain above 10 over the refitted baseline is very strong evidence "
       "(Kass & Raftery 1995). Screening gain: the chi2 a linearised candidate would remove, less its BIC penalty.\n";
  for (const auto& c : d.candidates)
    if (c.control && c.fitted) {
      o << "The roughness control (" << c.title << ") gains " << g(c.gain, 3)
        << " by chance alone: a candidate counts by its gain over that.\n";
      break;
    }
  for (const auto& c : d.candidates)
    if (c.replicated > 0)
      o << "Replicates: " << c.title << " gains " << g(c.replicated_gain, 3) << " +- " << g(c.replicated_error, 2)
        << " over the refitted baseline on "
        << c.replicated << " fresh realisations of the model, both at their fitted values (" << g(c.gain, 3)
        << " at its fit)" << (c.held ? ": it holds" : ": set aside, the fit's luck rather than the model's gain")
        << ".\n";
  if (!d.notes.empty()) {
    o << "\n## Notes\n\n";
    for (const auto& l : d.notes) o << "- " << l << "\n";
  }
  if (!lines.empty()) {
    o << "\n## Improved parameter file\n\n";
    for (const auto& l : lines) o << "- " << l << "\n";
  }
  commit(o.str(), path);
}

void write_json(const Diagnosis& d, const std::vector<std::string>& lines, double wall, const std::string& path) {
  std::ostringstream o;
  auto ranges = [&](const ModelFit& m) {
    std::ostringstream r;
    r << "{";
    for (std::size_t c = 0; c < d.channels.size(); ++c) {
      r << (c ? ", " : "") << "\"" << d.channels[c].name << "\": [";
      const auto it = m.located.find(d.channels[c].name);  // none for a candidate not fitted
      const std::vector<LocatedRange> none;
      const auto& v = it == m.located.end() ? none : it->second;
      for (std::size_t k = 0; k < v.size(); ++k)
        r << (k ? ", " : "") << "{\"from\": " << g(v[k].x0, 8) << ", \"to\": " << g(v[k].x1, 8)
          << ", \"sign\": " << v[k].sign << ", \"relative\": " << g(v[k].relative) << ", \"z\": " << g(v[k].z) << "}";
      r << "]";
    }
    r << "}";
    return r.str();
  };
  auto model = [&](const ModelFit& m) {
    std::ostringstream r;
    r << "{\"key\": \"" << m.key << "\", \"title\": \"" << esc(m.title) << "\", \"fitted\": " << (m.fitted ? "true" : "false")
      << ", \"control\": " << (m.control ? "true" : "false") << ", \"chi2\": " << g(m.chi2, 8) << ", \"bic\": " << g(m.bic, 8) << ", \"bic_gain\": " << g(m.gain, 6)
      << ", \"screening_gain\": " << g(m.screen_gain, 6) << ", \"parameters\": " << m.parameters
      << ", \"runs\": " << m.evaluations << ", \"rms_located\": " << g(m.rms_located, 6);
    if (m.replicated > 0)
      r << ", \"replicates\": " << m.replicated << ", \"replicated_error\": " << g(m.replicated_error, 6) << ", \"replicated_bic_gain\": " << g(m.replicated_gain, 6)
        << ", \"held\": " << (m.held ? "true" : "false");
    r << ", \"values\": [";
    for (std::size_t j = 0; j < m.values.size(); ++j)
      r << (j ? ", " : "") << "{\"name\": \"" << esc(m.values[j].name) << "\", \"unit\": \"" << m.values[j].unit
        << "\", \"value\": " << g(m.values[j].value, 8) << ", \"sigma\": " << g(m.values[j].sigma, 6)
        << ", \"low95\": " << g(m.values[j].low95, 8) << ", \"high95\": " << g(m.values[j].high95, 8) << "}";
    r << "], \"located\": " << ranges(m) << "}";
    return r.str();
  };
  o << "{\n  \"test\": \"" << d.test << "\",\n  \"recording\": \"" << esc(d.recording) << "\",\n";
  o << "  \"compared_range\": [" << g(d.x0, 8) << ", " << g(d.x1, 8) << "],\n  \"points\": " << d.points << ",\n";
  o << "  \"noise\": {";
  for (std::size_t c = 0; c < d.channels.size(); ++c)
    o << (c ? ", " : "") << "\"" << d.channels[c].name << "\": {\"sigma\": " << g(d.channels[c].noise, 6)
      << ", \"model_scatter\": " << g(d.channels[c].model_sigma, 6)
      << ", \"correlation_length\": " << g(d.channels[c].correlation_length, 6) << ", \"source\": \""
      << d.channels[c].noise_source << "\"}";
  o << "},\n  \"verdict\": \"" << verdict_name(d.verdict) << "\",\n  \"statement\": \"" << esc(d.statement) << "\",\n";
  o << "  \"named\": " << (d.best >= 0 ? "\"" + d.candidates[d.best].key + "\"" : std::string("null")) << ",\n";
  o << "  \"confident\": " << (d.verdict == Verdict::explained ? "true" : "false") << ",\n";
  o << "  \"improvement_in_located_range\": " << g(d.improvement, 6) << ",\n";
  o << "  \"baseline\": " << model(d.nominal) << ",\n  \"refitted_baseline\": " << model(d.refit) << ",\n";
  o << "  \"candidates\": [";
  for (std::size_t c = 0; c < d.candidates.size(); ++c) o << (c ? ",\n    " : "\n    ") << model(d.candidates[c]);
  o << "\n  ],\n  \"parameter_file\": [";
  for (std::size_t k = 0; k < lines.size(); ++k) o << (k ? ", " : "") << "\"" << esc(lines[k]) << "\"";
  o << "],\n  \"notes\": [";
  for (std::size_t k = 0; k < d.notes.size(); ++k) o << (k ? ", " : "") << "\"" << esc(d.notes[k]) << "\"";
  o << "],\n  \"wall_time_s\": " << g(wall, 6) << "\n}\n";
  commit(o.str(), path);
}

}  // namespace bg::diagnosis
