// HDF5 checkpoints holding the full state of a System: bodies, spheres, templates,
// walls (with servo state and carried force), contact history of every listed pair,
// gravity schedule, time, step count and the RNG state, plus application key/values
// (e.g. the phase of a sample preparation). Loading into a System that has the same
// contact models set up continues the run bitwise as if uninterrupted (the force
// sums do not depend on when the neighbour list is rebuilt; see system.hpp).
// Files are written to a temporary name and renamed.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "system.hpp"

namespace bg::dem {

struct CheckpointExtras {
  std::map<std::string, double> values;
  std::map<std::string, std::string> strings;
  std::map<std::string, std::vector<double>> arrays;
};

class Checkpoint {
 public:
  static void save(const System& sys, const std::string& path,
                   const CheckpointExtras& extras = {});
  /// Replaces the state of `sys` (its contact models and settings are kept, except
  /// dt, skin and damping, which are restored). Throws with the file name on error.
  static void load(System& sys, const std::string& path, CheckpointExtras* extras = nullptr);
};

}  // namespace bg::dem
