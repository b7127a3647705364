// What the diagnosis writes (plain C++): a Markdown report for the engineer, a
// machine-readable diagnosis.json, and the curves (CSV) its figure is drawn from. Each
// file is written to a temporary name and renamed when complete.
#pragma once
#include <string>
#include <vector>

#include "diagnosis.hpp"

namespace bg::diagnosis {

/// recording, refitted baseline, best candidate (if any) per channel: one CSV
/// (control in display units, then per channel: recorded, sigma, nominal, refit, best).
void write_curves_csv(const Diagnosis& d, const std::string& path);

/// `lines`: what the scenario said when writing the parameter file; `figure`: the PNG's
/// file name (empty: none).
void write_report(const Diagnosis& d, const std::vector<std::string>& lines, const std::string& figure,
                  const std::string& path);

void write_json(const Diagnosis& d, const std::vector<std::string>& lines, double wall_seconds,
                const std::string& path);

}  // namespace bg::diagnosis
