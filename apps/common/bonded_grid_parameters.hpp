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

using coupling::bond_set;  // the k-th bond set and its subsection name (coupling/bonded_grid.hpp)
using coupling::kBondSets;

}  // namespace bg::apps
