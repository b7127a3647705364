// The "Bonded grid" parameters shared by the apps that build the paper's bonded-ball
// grid (calibrate_grid, coupled_pullout): ball layout and the four parallel-bond sets
// (Table 2 of the paper by default; coupling/bonded_grid.hpp).
#pragma once
#include <deal.II/base/parameter_handler.h>

#include "coupling/bonded_grid.hpp"

namespace bg::apps {

/// Declares the layout and bond-set entries in the current subsection.
void declare_bonded_grid_parameters(dealii::ParameterHandler& prm);
/// Reads them (current subsection `where`, e.g. "Bonded grid/", for the messages);
/// junction_rows 0 means "as wide as the product's junction" (junction_rows_for).
/// Throws InputError on a non-positive value.
coupling::BondedGridOptions get_bonded_grid_options(dealii::ParameterHandler& prm, const std::string& where);

/// The k-th bond set (0 LD, 1 TD, 2 Z, 3 junction) and its subsection name.
extern const char* const kBondSets[4];
dem::ParallelBondParameters& bond_set(coupling::BondedGridOptions& o, int k);
const dem::ParallelBondParameters& bond_set(const coupling::BondedGridOptions& o, int k);

}  // namespace bg::apps
