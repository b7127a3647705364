// Reading .prm files through deal.II's ParameterHandler with one clear error message
// for bad input: a missing file, an unknown entry, a malformed line or a value outside
// its pattern. Errors are reported as InputError (message names the parameter, the
// value and what is allowed); apps print it and exit with status 2.
#pragma once
#include <cstdio>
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
/// prm.get_double(entry) of the current subsection, checked as above.
double get_positive(dealii::ParameterHandler& prm, const std::string& entry);
double get_nonnegative(dealii::ParameterHandler& prm, const std::string& entry);

/// Runs an app's body: bad input (InputError) prints one "error: ..." line and gives
/// exit status 2, any other failure status 1.
template <class Body>
int run_guarded(Body&& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace bg::apps
