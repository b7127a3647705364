// Parameters of the sample-preparation app (read from a .prm; see
// prepare_sample.prm beside this file for every entry with its unit).
#pragma once
#include <string>

#include "dem/linear_contact.hpp"
#include "dem/measurement_sphere.hpp"
#include "dem/sample_preparation.hpp"
#include "dem/system.hpp"

namespace dealii {
class ParameterHandler;
}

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

/// Declares the preparation's sections (Box, Ballast, Contact, Solver, Preparation,
/// Layer 1, Layer 2, Output) in `prm`; apps that prepare a sample as one of their
/// stages declare them too.
void declare_preparation_parameters(dealii::ParameterHandler& prm, const std::string& default_directory);
/// The configuration from a parsed `prm` (declared as above); throws InputError.
PreparationConfig get_preparation_config(dealii::ParameterHandler& prm);
/// Reads `file`; throws InputError (see common/prm_input.hpp) on bad input.
PreparationConfig read_preparation_config(const std::string& file);
/// Contact models in `sys`: 0, 1 particle and wall contacts of the finished sample;
/// 2, 3 the same with the friction used while preparing.
void add_preparation_models(dem::System& sys, const PreparationConfig& c);
/// `p` with those model indices.
dem::PreparationParameters with_preparation_models(dem::PreparationParameters p);
/// The smallest bodies the run will ever hold (a generation-size sphere and a clump)
/// against the time step: InputError naming 'time step' if it is above the critical one.
void check_preparation_time_step(const PreparationConfig& c);
/// Writes a .prm with every entry at its default value and documentation.
void write_default_preparation_prm(const std::string& file);

}  // namespace bg::apps
