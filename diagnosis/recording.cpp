#include "recording.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace bg::diagnosis {

namespace {
std::string trim(const std::string& t) {
  const auto a = t.find_first_not_of(" \t\r"), b = t.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
}
std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream is(line);
  while (std::getline(is, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}
// The kind of a quantity: what units it may be given in.
std::string kind_of(const std::string& q) {
  if (q == "force") return "force";
  if (q == "moment") return "moment";
  if (q == "angle") return "angle";
  if (q == "displacement" || q == "extension") return "length";
  if (q == "repeat") return "count";
  return "ratio";  // strain, porosity, strain A..E
}
// Factor to the diagnosis's unit of that kind; NaN if the unit does not fit.
double unit_factor(const std::string& kind, const std::string& u) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (kind == "force") return u == "N" ? 1.0 : u == "kN" ? 1e3 : nan;
  if (kind == "moment") return u == "N m" || u == "Nm" ? 1.0 : u == "N mm" || u == "Nmm" ? 1e-3 : nan;
  if (kind == "angle") return u == "degree" || u == "deg" ? 1.0 : u == "rad" ? 180.0 / 3.14159265358979323846 : nan;
  if (kind == "length") return u == "m" ? 1.0 : u == "mm" ? 1e-3 : nan;
  if (kind == "count") return u == "-" || u.empty() ? 1.0 : nan;
  return u == "-" ? 1.0 : u == "%" ? 1e-2 : nan;
}
std::string allowed_units(const std::string& kind) {
  if (kind == "force") return "N, kN";
  if (kind == "moment") return "N m, N mm";
  if (kind == "angle") return "degree, rad";
  if (kind == "length") return "m, mm";
  if (kind == "count") return "-";
  return "-, %";
}
}  // namespace

std::string base_unit(const std::string& q) {
  const std::string k = kind_of(q);
  if (k == "force") return "N";
  if (k == "moment") return "N m";
  if (k == "angle") return "degree";
  if (k == "length") return "m";
  return "-";
}

Recording read_recording(const std::string& path, const RecordingSchema& schema) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("recording '" + path + "' cannot be opened");
  Recording r;
  r.file = path;
  std::string line;
  if (!std::getline(in, line) || trim(line).empty())
    throw std::invalid_argument("recording '" + path + "': no header row");
  const std::vector<std::string> head = split(line);
  std::string allowed = "'" + schema.control + "'" +
                        (schema.alternate_control.empty() ? "" : " or '" + schema.alternate_control + "'") +
                        " (the control), 'repeat'";
  for (const auto& c : schema.channels) allowed += ", '" + c + "'";
  std::vector<std::string> names;
  std::vector<double> factor;
  int repeat_col = -1, control_col = -1;
  for (std::size_t k = 0; k < head.size(); ++k) {
    const std::string& h = head[k];
    const auto a = h.find('['), b = h.rfind(']');
    if (a == std::string::npos || b == std::string::npos || b < a)
      throw std::invalid_argument("recording '" + path + "': column " + std::to_string(k + 1) + " '" + h +
                                  "' has no unit in brackets (e.g. 'force [kN]')");
    const std::string name = trim(h.substr(0, a)), unit = trim(h.substr(a + 1, b - a - 1));
    const bool alternate = !schema.alternate_control.empty() && name == schema.alternate_control;
    const bool known = name == "repeat" || name == schema.control || alternate ||
                       std::find(schema.channels.begin(), schema.channels.end(), name) != schema.channels.end();
    if (!known)
      throw std::invalid_argument("recording '" + path + "': unknown column '" + name + "'; allowed: " + allowed);
    if (std::find(names.begin(), names.end(), name) != names.end())
      throw std::invalid_argument("recording '" + path + "': column '" + name + "' appears twice");
    double f = unit_factor(kind_of(name), unit);
    if (!std::isfinite(f))
      throw std::invalid_argument("recording '" + path + "': column '" + name + "' has unit [" + unit +
                                  "]; allowed: " + allowed_units(kind_of(name)));
    if (alternate) f *= schema.alternate_factor;
    names.push_back(name);
    factor.push_back(f);
    if (name == "repeat") repeat_col = static_cast<int>(k);
    else if (name == schema.control || alternate) {
      if (control_col >= 0)
        throw std::invalid_argument("recording '" + path + "': two control columns ('" + names[control_col] +
                                    "' and '" + name + "'); give one");
      control_col = static_cast<int>(k);
    }
    else r.channels.push_back(name);
  }
  if (control_col < 0)
    throw std::invalid_argument("recording '" + path + "': no '" + schema.control + "' column (the control)" +
                                (schema.alternate_control.empty() ? "" : " nor '" + schema.alternate_control + "'"));
  if (r.channels.empty())
    throw std::invalid_argument("recording '" + path + "': no measured channel; allowed: " + allowed);
  r.control = schema.control;
  std::map<long, std::size_t> repeat_index;
  std::vector<long> ids;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != names.size())
      throw std::invalid_argument("recording '" + path + "', row " + std::to_string(row) + ": " +
                                  std::to_string(cells.size()) + " cells, the header has " + std::to_string(names.size()));
    std::vector<double> v(cells.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 0; k < cells.size(); ++k) {
      if (cells[k].empty()) {
        if (static_cast<int>(k) == control_col || static_cast<int>(k) == repeat_col)
          throw std::invalid_argument("recording '" + path + "', row " + std::to_string(row) + ": column '" +
                                      names[k] + "' is empty");
        continue;
      }
      char* end = nullptr;
      const double x = std::strtod(cells[k].c_str(), &end);
      if (end == cells[k].c_str() || *end != '\0' || !std::isfinite(x))
        throw std::invalid_argument("recording '" + path + "', row " + std::to_string(row) + ", column '" + names[k] +
                                    "': '" + cells[k] + "' is not a number");
      v[k] = x * factor[k];
    }
    const long id = repeat_col >= 0 ? std::lround(v[repeat_col]) : 0;
    auto it = repeat_index.find(id);
    if (it == repeat_index.end()) {
      it = repeat_index.emplace(id, r.repeats.size()).first;
      r.repeats.emplace_back();
      for (const auto& c : r.channels) r.repeats.back().y[c];
    }
    Repeat& rep = r.repeats[it->second];
    const double x = v[control_col];
    if (!rep.x.empty() && !(x > rep.x.back()))
      throw std::invalid_argument("recording '" + path + "', row " + std::to_string(row) + ": " + names[control_col] +
                                  " does not increase (" + std::to_string(x) + " after " + std::to_string(rep.x.back()) +
                                  "); the control of each repeat must increase strictly");
    rep.x.push_back(x);
    for (std::size_t k = 0; k < names.size(); ++k)
      if (static_cast<int>(k) != control_col && static_cast<int>(k) != repeat_col) rep.y[names[k]].push_back(v[k]);
  }
  if (r.repeats.empty()) throw std::invalid_argument("recording '" + path + "': no data rows");
  for (std::size_t k = 0; k < r.repeats.size(); ++k)
    if (r.repeats[k].x.size() < 5)
      throw std::invalid_argument("recording '" + path + "': repeat " + std::to_string(k + 1) + " has " +
                                  std::to_string(r.repeats[k].x.size()) + " rows; at least 5 are needed");
  return r;
}

void write_recording(const std::string& path, const Recording& r) {
  const std::string tmp = path + ".part";
  {
    std::ofstream o(tmp);
    if (r.repeats.size() > 1) o << "repeat [-],";
    o << r.control << " [" << base_unit(r.control) << "]";
    for (const auto& c : r.channels) o << "," << c << " [" << base_unit(c) << "]";
    o << "\n";
    char buf[64];
    for (std::size_t k = 0; k < r.repeats.size(); ++k) {
      const Repeat& rep = r.repeats[k];
      for (std::size_t i = 0; i < rep.x.size(); ++i) {
        if (r.repeats.size() > 1) o << k + 1 << ",";
        std::snprintf(buf, sizeof buf, "%.9g", rep.x[i]);
        o << buf;
        for (const auto& c : r.channels) {
          const double y = rep.y.at(c)[i];
          o << ",";
          if (std::isfinite(y)) {
            std::snprintf(buf, sizeof buf, "%.9g", y);
            o << buf;
          }
        }
        o << "\n";
      }
    }
    o.close();
    if (!o) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write '" + tmp + "'");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0)
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "'");
}

}  // namespace bg::diagnosis
