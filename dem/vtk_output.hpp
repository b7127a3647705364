// ParaView output: VTU (XML unstructured grid, ASCII) files for the particles (vertex
// cells with radius, velocity, clump id), the contact network (a line cell between the
// two sphere centres of each touching contact, with the force magnitude and normal
// force) and the walls (quads), and a PVD collection indexing them over time.
// Every file is written to a temporary name and renamed.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "system.hpp"

namespace bg::dem {

void write_particles_vtu(const System& sys, const std::string& path);
void write_contacts_vtu(const System& sys, const std::string& path);
void write_walls_vtu(const System& sys, const std::string& path);

/// A .pvd collection; add() rewrites the collection file each time.
class PvdCollection {
 public:
  explicit PvdCollection(std::string path) : path_(std::move(path)) {}
  void add(double time, const std::string& file);  ///< file relative to the .pvd
 private:
  std::string path_;
  std::vector<std::pair<double, std::string>> entries_;
};

}  // namespace bg::dem
