// Reading .prm files through deal.II's ParameterHandler with one clear error message
// for bad input: a missing file, an unknown entry, a malformed line or a value outside
// its pattern. Errors are reported as InputError (message names the parameter, the
// value and what is allowed); apps print it and exit with status 2.
#pragma once
#include <stdexcept>
#include <string>

namespace dealii {
class ParameterHandler;
}

namespace bg::apps {

struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Parses `file` into `prm` (entries must be declared). Throws InputError.
void parse_prm(dealii::ParameterHandler& prm, const std::string& file);

/// Throws InputError naming `name` and `value` unless value > 0.
void require_positive(const std::string& name, double value);
void require_nonnegative(const std::string& name, double value);

}  // namespace bg::apps
