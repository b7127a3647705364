// Reads a geogrid product description (meshes/<name>.prm) through deal.II's
// ParameterHandler: aperture, pitch, rib sections (rectangle or concave polygon), junction
// block and rotation stiffness, rib and junction materials. Every entry documents its
// unit; an unknown or malformed entry, or a non-physical value, is an error naming the
// parameter and the value (std::invalid_argument).
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "grid_generator.hpp"

namespace bg::fem {

/// Reads the product file at `path`.
Product read_product(const std::string& path);
/// The product file format with every entry, its default and its unit.
std::string product_file_template();

/// Writes a copy of the product file `in` to `out` with some entries replaced:
/// overrides maps "Subsection/entry" (or "entry" at the top level) to the new value;
/// comment lines and layout are kept, `note` is added as a comment at the top. An entry
/// the file leaves at its default is added to its subsection. Throws (writing nothing)
/// if the result is not a valid product file (e.g. an override names no product entry).
/// Written to a temporary name, checked by reading it back, and renamed.
void write_product_with(const std::string& in, const std::string& out,
                        const std::vector<std::pair<std::string, std::string>>& overrides,
                        const std::string& note);

}  // namespace bg::fem
