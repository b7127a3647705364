// A recording of one laboratory test, as the mismatch diagnosis reads it (plain C++).
//
// CSV with a header row; every column carries its unit in brackets, e.g.
//   displacement [mm],force [kN],porosity [-],strain A [%]
//   strain [%],force [N]
//   repeat [-],angle [degree],moment [N m]
// The first column is the control variable (or the schema's alternate, e.g. a tension
// test's "extension [mm]", converted by the gauge length); an optional "repeat" column (an integer id,
// any position) splits the rows into repeats of the same test, each in file order with
// a strictly increasing control. Empty cells are missing values. Values are converted to
// the diagnosis's units: strain [-], angle [degree], displacement [m], force [N],
// moment [N m], porosity [-]. An unknown column or unit, a non-numeric cell, a control
// that does not increase, or fewer than 5 rows in a repeat is an error naming the file,
// the row or column, and what is allowed (std::invalid_argument).
#pragma once
#include <map>
#include <string>
#include <vector>

namespace bg::diagnosis {

/// What a test's recording may hold: its control and the channels it can compare.
struct RecordingSchema {
  std::string control;                ///< e.g. "strain", "angle", "displacement"
  std::vector<std::string> channels;  ///< e.g. "force", "porosity", "strain A"
  /// Another control the recording may give instead, and the factor from its unit to
  /// the control's (e.g. "extension" in m, times 1 / gauge length, is the strain).
  std::string alternate_control;
  double alternate_factor = 1.0;
};

struct Repeat {
  std::vector<double> x;                          ///< control, in the diagnosis's units
  std::map<std::string, std::vector<double>> y;   ///< per channel (NaN: missing)
};

struct Recording {
  std::string file;
  std::string control;
  std::vector<std::string> channels;  ///< those present, in column order
  std::vector<Repeat> repeats;        ///< at least one
};

Recording read_recording(const std::string& path, const RecordingSchema& schema);

/// The unit the diagnosis uses for a quantity name ("strain" -> "-", "force" -> "N" ...).
std::string base_unit(const std::string& quantity);

/// Writes a recording in the same format, in the diagnosis's units (to a temporary
/// name, renamed when complete).
void write_recording(const std::string& path, const Recording& r);

}  // namespace bg::diagnosis
