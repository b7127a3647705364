#include "prm_input.hpp"

#include <deal.II/base/parameter_handler.h>

#include <fstream>
#include <sstream>

namespace bg::apps {

namespace {
// deal.II's exception text carries file/line context; keep its message lines only.
std::string clean(const std::string& info) {
  std::istringstream in(info);
  std::string line, out;
  while (std::getline(in, line)) {
    const auto b = line.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    if (!out.empty()) out += ' ';
    out += line.substr(b);
  }
  return out;
}
}  // namespace

void parse_prm(dealii::ParameterHandler& prm, const std::string& file) {
  std::ifstream in(file);
  if (!in)
    throw InputError("parameter file '" + file + "' cannot be opened (missing or unreadable)");
  try {
    prm.parse_input(file, "", false, false);
  } catch (dealii::ExceptionBase& e) {
    std::ostringstream info;
    e.print_info(info);
    throw InputError("in parameter file '" + file + "': " + clean(info.str()));
  }
}

void require_positive(const std::string& name, double value) {
  if (!(value > 0)) {
    std::ostringstream m;
    m << "parameter '" << name << "' = " << value << " is not allowed: it must be > 0";
    throw InputError(m.str());
  }
}

void require_nonnegative(const std::string& name, double value) {
  if (!(value >= 0)) {
    std::ostringstream m;
    m << "parameter '" << name << "' = " << value << " is not allowed: it must be >= 0";
    throw InputError(m.str());
  }
}

double get_positive(dealii::ParameterHandler& prm, const std::string& entry) {
  const double v = prm.get_double(entry);
  require_positive(entry, v);
  return v;
}

double get_nonnegative(dealii::ParameterHandler& prm, const std::string& entry) {
  const double v = prm.get_double(entry);
  require_nonnegative(entry, v);
  return v;
}

}  // namespace bg::apps
