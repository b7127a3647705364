#include "product_file.hpp"

#include <deal.II/base/parameter_handler.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace bg::fem {

using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace {
void declare_rib(ParameterHandler& prm, const std::string& name) {
  prm.enter_subsection(name);
  prm.declare_entry("shape", "rectangle", Patterns::Selection("rectangle|concave"),
                    "rectangle: flat sides; concave: vertical rib with sides bowed in [-]");
  prm.declare_entry("mid width", "2.2e-3", Patterns::Double(), "Width b at mid-rib, in the grid plane [m]");
  prm.declare_entry("mid depth", "1.1e-3", Patterns::Double(), "Depth h at mid-rib, vertical [m]");
  prm.declare_entry("end width", "2.2e-3", Patterns::Double(), "Width b near the junctions [m]");
  prm.declare_entry("end depth", "1.1e-3", Patterns::Double(), "Depth h near the junctions [m]");
  prm.declare_entry("end fraction", "0.25", Patterns::Double(),
                    "Part of the rib length at each end with the end section [-]");
  prm.declare_entry("concave bow", "0", Patterns::Double(),
                    "Concave shape: inward bow of each side at mid-depth [m]");
  prm.leave_subsection();
}
void declare_material(ParameterHandler& prm, const std::string& name) {
  prm.enter_subsection(name);
  prm.declare_entry("Young's modulus", "3.3e9", Patterns::Double(), "E [Pa]");
  prm.declare_entry("Poisson's ratio", "0.4", Patterns::Double(), "nu [-]");
  prm.declare_entry("density", "900", Patterns::Double(), "[kg/m^3]");
  prm.declare_entry("rupture strain", "0.105", Patterns::Double(),
                    "Largest fibre strain at rupture (elastic-brittle) [-]");
  prm.declare_entry("rupture force", "1e30", Patterns::Double(), "Axial force at rupture [N]");
  prm.declare_entry("yield strain", "1e30", Patterns::Double(),
                    "Axial strain at first yield (elasto-plastic); 1e30: no yield [-]");
  prm.declare_entry("post-yield stiffness ratio", "1", Patterns::Double(),
                    "Tangent after yield / Young's modulus, in (0, 1] [-]");
  prm.leave_subsection();
}
void declare(ParameterHandler& prm) {
  prm.declare_entry("name", "", Patterns::Anything(), "Product name [-]");
  prm.declare_entry("aperture", "square", Patterns::Selection("square|triangular"),
                    "Aperture shape [-]");
  prm.declare_entry("pitch along", "0.065", Patterns::Double(),
                    "Junction spacing along the pull direction; triangular: lattice side [m]");
  prm.declare_entry("pitch across", "0.065", Patterns::Double(),
                    "Square: junction spacing across the pull direction [m]");
  declare_rib(prm, "Longitudinal rib");
  declare_rib(prm, "Transverse rib");
  prm.enter_subsection("Junction");
  prm.declare_entry("size", "0.01", Patterns::Double(), "Plan size of the junction block [m]");
  prm.declare_entry("thickness", "4.1e-3", Patterns::Double(), "Junction thickness [m]");
  prm.declare_entry("rotation stiffness", "11.3", Patterns::Double(),
                    "In-plane rotation spring between each rib end and the junction [N m/rad]");
  prm.declare_entry("rotation yield angle", "1e30", Patterns::Double(),
                    "Relative in-plane rotation at which that spring yields (elasto-plastic, linear "
                    "hardening; the calibration tests and the pull-out's explicit grid); 1e30: no yield [degree]");
  prm.declare_entry("rotation post-yield ratio", "1", Patterns::Double(),
                    "The spring's tangent after yield / its rotation stiffness, in (0, 1] [-]");
  prm.leave_subsection();
  declare_material(prm, "Rib material");
  declare_material(prm, "Junction material");
}

double positive(ParameterHandler& prm, const std::string& key, const std::string& where) {
  const double v = prm.get_double(key);
  if (!(v > 0))
    throw std::invalid_argument("parameter '" + where + key + "' = " + prm.get(key) +
                                " is not allowed: it must be > 0");
  return v;
}
RibProfile read_rib(ParameterHandler& prm, const std::string& name) {
  prm.enter_subsection(name);
  const std::string w = name + "/";
  const bool concave = prm.get("shape") == "concave";
  const double bow = prm.get_double("concave bow");
  auto section = [&](double b, double h) {
    if (!concave) return rectangle_section(b, h);
    if (!(bow >= 0) || 2 * bow >= b)
      throw std::invalid_argument("parameter '" + w + "concave bow' = " + prm.get("concave bow") +
                                  " is not allowed: it must be in [0, width/2)");
    return polygon_section(concave_rib_outline(b, h, bow, 32));
  };
  RibProfile r;
  r.mid = section(positive(prm, "mid width", w), positive(prm, "mid depth", w));
  r.end = section(positive(prm, "end width", w), positive(prm, "end depth", w));
  r.end_fraction = prm.get_double("end fraction");
  if (!(r.end_fraction >= 0 && r.end_fraction <= 0.5))
    throw std::invalid_argument("parameter '" + w + "end fraction' = " + prm.get("end fraction") +
                                " is not allowed: it must be in [0, 0.5]");
  prm.leave_subsection();
  return r;
}
ElasticBrittleParameters read_material(ParameterHandler& prm, const std::string& name, YieldParameters& y) {
  prm.enter_subsection(name);
  const std::string w = name + "/";
  ElasticBrittleParameters m;
  m.youngs_modulus = positive(prm, "Young's modulus", w);
  m.poisson_ratio = prm.get_double("Poisson's ratio");
  if (!(m.poisson_ratio > -1 && m.poisson_ratio < 0.5))
    throw std::invalid_argument("parameter '" + w + "Poisson's ratio' = " + prm.get("Poisson's ratio") +
                                " is not allowed: it must be in (-1, 0.5)");
  m.density = positive(prm, "density", w);
  m.rupture_strain = positive(prm, "rupture strain", w);
  m.rupture_force = positive(prm, "rupture force", w);
  y.yield_strain = positive(prm, "yield strain", w);
  y.post_yield_ratio = prm.get_double("post-yield stiffness ratio");
  if (!(y.post_yield_ratio > 0 && y.post_yield_ratio <= 1))
    throw std::invalid_argument("parameter '" + w + "post-yield stiffness ratio' = " +
                                prm.get("post-yield stiffness ratio") + " is not allowed: it must be in (0, 1]");
  prm.leave_subsection();
  return m;
}
}  // namespace

Product read_product(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("product file '" + path + "' cannot be opened");
  ParameterHandler prm;
  declare(prm);
  try {
    prm.parse_input(path, "", false, false);
  } catch (dealii::ExceptionBase& e) {
    // deal.II's text carries file/line context over several lines: one line of it.
    std::ostringstream info;
    e.print_info(info);
    std::istringstream lines(info.str());
    std::string line, msg;
    while (std::getline(lines, line)) {
      const auto k = line.find_first_not_of(" \t");
      if (k != std::string::npos) msg += (msg.empty() ? "" : " ") + line.substr(k);
    }
    throw std::invalid_argument("in product file '" + path + "': " + msg);
  }
  Product p;
  p.name = prm.get("name");
  p.aperture = prm.get("aperture") == "square" ? Aperture::square : Aperture::triangular;
  p.pitch_x = positive(prm, "pitch along", "");
  p.pitch_y = p.aperture == Aperture::square ? positive(prm, "pitch across", "") : p.pitch_x;
  p.longitudinal = read_rib(prm, "Longitudinal rib");
  p.transverse = read_rib(prm, "Transverse rib");
  prm.enter_subsection("Junction");
  p.junction_size = positive(prm, "size", "Junction/");
  p.junction_thickness = positive(prm, "thickness", "Junction/");
  p.junction_rotation_stiffness = positive(prm, "rotation stiffness", "Junction/");
  {
    const double a = positive(prm, "rotation yield angle", "Junction/");
    p.junction_rotation_yield.yield_angle = a >= 1e30 ? 1e300 : a * 3.14159265358979323846 / 180.0;
    p.junction_rotation_yield.post_yield_ratio = prm.get_double("rotation post-yield ratio");
    check_rotation_yield(p.junction_rotation_yield);  // names the entry and its range
  }
  prm.leave_subsection();
  p.rib_material = read_material(prm, "Rib material", p.rib_yield);
  p.junction_material = read_material(prm, "Junction material", p.junction_yield);
  return p;
}

void write_product_with(const std::string& in, const std::string& out,
                        const std::vector<std::pair<std::string, std::string>>& overrides,
                        const std::string& note) {
  std::ifstream f(in);
  if (!f) throw std::invalid_argument("product file '" + in + "' cannot be opened");
  std::vector<char> used(overrides.size(), 0);
  std::vector<std::string> lines;
  std::istringstream notes(note);
  for (std::string l; std::getline(notes, l);) lines.push_back("# " + l);
  std::string line, section;
  auto trim = [](std::string t) {
    const auto a = t.find_first_not_of(" \t"), b = t.find_last_not_of(" \t");
    return a == std::string::npos ? std::string() : t.substr(a, b - a + 1);
  };
  std::vector<std::pair<std::string, std::size_t>> section_end;  // subsection, its "end" line
  while (std::getline(f, line)) {
    const std::string t = trim(line);
    if (t.rfind("subsection ", 0) == 0) section = trim(t.substr(11));
    else if (t == "end") {
      section_end.push_back({section, lines.size()});
      section.clear();
    } else if (t.rfind("set ", 0) == 0 && t.find('=') != std::string::npos) {
      const std::string key = trim(t.substr(4, t.find('=') - 4));
      const std::string full = section.empty() ? key : section + "/" + key;
      for (std::size_t k = 0; k < overrides.size(); ++k)
        if (overrides[k].first == full) {
          line = line.substr(0, line.find('=') + 1) + " " + overrides[k].second;
          used[k] = 1;
        }
    }
    lines.push_back(line);
  }
  // Entries the file leaves at their defaults: added at the end of their subsection
  // (the file is re-read below, so a name that is no product entry is an error).
  for (std::size_t k = 0; k < overrides.size(); ++k) {
    if (used[k]) continue;
    const std::string& full = overrides[k].first;
    const auto slash = full.rfind('/');
    const std::string sec = slash == std::string::npos ? "" : full.substr(0, slash);
    const std::string set = "set " + full.substr(slash == std::string::npos ? 0 : slash + 1) + " = " +
                            overrides[k].second;
    auto it = std::find_if(section_end.begin(), section_end.end(), [&](const auto& e) { return e.first == sec; });
    if (sec.empty()) lines.push_back(set);
    else if (it != section_end.end()) {
      lines.insert(lines.begin() + static_cast<long>(it->second), "  " + set);
      for (auto& e : section_end)
        if (e.second >= it->second && &e != &*it) ++e.second;
      ++it->second;
    } else {
      lines.push_back("subsection " + sec);
      lines.push_back("  " + set);
      lines.push_back("end");
    }
  }
  // the temporary keeps the .prm extension (ParameterHandler reads by extension)
  const bool prm_ext = out.size() > 4 && out.compare(out.size() - 4, 4, ".prm") == 0;
  const std::string tmp = (prm_ext ? out.substr(0, out.size() - 4) : out) + ".part.prm";
  {
    std::ofstream o(tmp);
    for (const auto& l : lines) o << l << "\n";
    o.close();
    if (!o) {
      std::remove(tmp.c_str());
      throw std::runtime_error("cannot write '" + tmp + "'");
    }
  }
  try {
    read_product(tmp);
  } catch (const std::exception& e) {
    std::remove(tmp.c_str());
    throw std::invalid_argument("product file '" + in + "' with the overrides is not valid: " + e.what());
  }
  if (std::rename(tmp.c_str(), out.c_str()) != 0)
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + out + "'");
}

std::string product_file_template() {
  ParameterHandler prm;
  declare(prm);
  std::ostringstream os;
  prm.print_parameters(os, ParameterHandler::PRM);
  return os.str();
}

}  // namespace bg::fem
