// Parameters of the coupled pull-out app (see coupled_pullout.prm beside this file for
// every entry with its unit): the sample preparation's sections (as prepare_sample),
// plus Grid, Pull-out and Sample.
#pragma once
#include <filesystem>
#include <string>

#include "apps/prepare_sample/preparation_parameters.hpp"
#include "coupling/bonded_pullout_grid.hpp"
#include "coupling/fe_pullout_grid.hpp"
#include "coupling/pullout_box.hpp"
#include "coupling/pullout_test.hpp"
#include "fem/grid_generator.hpp"

namespace bg::apps {

struct PulloutConfig {
  PreparationConfig preparation;
  std::string grid_model = "fem";
  std::filesystem::path product_path;
  fem::Product product;
  coupling::FeGridSettings fe_grid;          ///< and the placement of either grid
  coupling::BondedPulloutSettings bonded_grid;
  dem::LinearContactParameters bonded_grid_contact;    ///< grid ball - grid ball
  dem::LinearContactParameters bonded_ballast_contact; ///< ballast - grid ball (walls: frictionless)
  double grid_friction = 0.6;
  double grid_contact_stiffness = 0.0;  ///< FE rib contact kn = ks; 0: the ballast's (Contact section)
  double front_wall_friction = 0.0;  ///< the slot walls (the front wall), from the slot's cutting on
  /// The ballast's damping from the block's placement on (Cundall alpha; the dashpots' ratio
  /// of its particle and wall contacts); -1: the preparation's (Solver, Contact)
  double pull_local_damping = -1.0, pull_contact_damping = -1.0;
  double installation_clearance = 0.0005;
  coupling::PulloutBox box;
  coupling::SurchargeBlock block;  ///< block.force 0: no block
  coupling::PulloutSettings pull;
  std::filesystem::path lower_half_file, sample_file;  ///< empty: prepare
  /// The sample file's FE grid replaced by this run's bonded grid in its shape (Sample/sample grid).
  bool conform_sample_grid = false;
  double snapshot_interval = 0.01;
  bool plots = true;  ///< the PNG figures (gnuplot)
};

/// Reads `file`; throws InputError (common/prm_input.hpp) on bad input.
PulloutConfig read_pullout_config(const std::string& file);
void write_default_pullout_prm(const std::string& file);

}  // namespace bg::apps
