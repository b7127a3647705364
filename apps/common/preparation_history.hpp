// The sample preparation's time series (dem::SamplePreparation::history) as a CSV and a
// PNG: bed height, kinetic energy and the mean unbalanced-force ratio that ends the
// settling phases, per phase, so a user sees which phases reached equilibrium and which
// ran to their time limit ('Preparation/settle max time').
#pragma once
#include <string>

#include "dem/sample_preparation.hpp"

namespace bg::apps {

/// Writes `csv` (time_s, phase, phase_name, kinetic_energy_J, unbalanced_ratio,
/// bed_height_m, plate_stress_Pa, contacts; atomically) and, when `png` is not empty, its
/// plot. `title` heads the plot.
void write_preparation_history(const dem::SamplePreparation& prep, const std::string& csv, const std::string& png,
                               const std::string& title);

}  // namespace bg::apps
