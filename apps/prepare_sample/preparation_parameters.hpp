// Parameters of the sample-preparation app (read from a .prm; see
// prepare_sample.prm beside this file for every entry with its unit).
#pragma once
#include <string>

#include "dem/linear_contact.hpp"
#include "dem/measurement_sphere.hpp"
#include "dem/sample_preparation.hpp"
#include "dem/system.hpp"

namespace bg::apps {

struct PreparationConfig {
  dem::SystemSettings solver;
  dem::LinearContactParameters particle_contact, wall_contact;
  double preparation_friction = 0.6;       ///< particle-particle, while preparing
  double preparation_wall_friction = 0.6;  ///< particle-wall, while preparing
  dem::PreparationParameters prep;
  dem::MeasurementSphere measurement;
  std::string output_directory = "output";
  long checkpoint_interval = 20000;
  double lab_bulk_density = 1458.0;
};

/// Reads `file`; throws InputError (see common/prm_input.hpp) on bad input.
PreparationConfig read_preparation_config(const std::string& file);
/// Writes a .prm with every entry at its default value and documentation.
void write_default_preparation_prm(const std::string& file);

}  // namespace bg::apps
