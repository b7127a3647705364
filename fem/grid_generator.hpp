// Geogrid products and the generator of FE specimens (plain C++ + Eigen).
//
// A product (meshes/<name>.prm, read by product_file.hpp) gives the aperture shape and
// pitch, the rib sections (a thinner mid-rib and a thicker part near the junctions), the
// junction block (size in plan, thickness), the junction in-plane rotation stiffness, and
// the material. The generator lays the product out in the grid frame (x: pull direction,
// from the back of the box towards the clamp; y: across; z: up, the grid plane z = 0):
// - square apertures: junctions on a pitch_x x pitch_y lattice, longitudinal ribs (LD,
//   along x) and transverse ribs (TD, along y);
// - triangular apertures: junctions on a triangular lattice of side `pitch`, transverse
//   ribs along y and diagonal ribs at +-60 degrees to them (three rib directions).
// Each junction is a centre node with short arms (the junction section, length
// junction_size/2) to the rib starts; between an arm end and its rib start a connector
// carries the in-plane rotation spring (beam_model.hpp). Ribs have `elements_per_rib`
// elements; the outer `end_fraction` of the rib length on each side takes the end
// section. The row of junctions at the front end (largest x) is the clamp; the
// observation points A..E are consecutive junctions on the longitudinal line nearest to
// y = width/2, A the frontmost inside the box (x <= box_length), spaced
// `observation_step` junctions apart (triangular: every other row, on A's line; where the
// specimen is too short for that, as in TX130/TG1's 75 mm lattice in the paper's box,
// every row along the diagonal ribs, a zig-zag half a pitch to either side).
#pragma once
#include <array>
#include <string>
#include <vector>

#include "beam_model.hpp"
#include "beam_section.hpp"
#include "elastic_brittle.hpp"
#include "elasto_plastic.hpp"

namespace bg::fem {

enum class Aperture { square, triangular };

struct RibProfile {
  SectionProperties mid, end;  ///< mid-rib and near-junction sections
  double end_fraction = 0.25;  ///< part of the rib length, at each end, with `end` [-]
};

struct Product {
  std::string name;
  Aperture aperture = Aperture::square;
  double pitch_x = 0.065;  ///< square: junction spacing along x; triangular: lattice side [m]
  double pitch_y = 0.065;  ///< square: junction spacing along y [m]
  RibProfile longitudinal;  ///< LD ribs (square) / diagonal ribs (triangular)
  RibProfile transverse;    ///< TD ribs
  double junction_size = 0.01;       ///< plan size of the junction block [m]
  double junction_thickness = 0.004; ///< [m]
  double junction_rotation_stiffness = 45.26;  ///< in-plane, per rib end [N m/rad]
  RotationYieldParameters junction_rotation_yield;  ///< its yield (junction_rotation_yield.hpp; default: none)
  ElasticBrittleParameters rib_material, junction_material;
  YieldParameters rib_yield, junction_yield;  ///< elasto_plastic.hpp (default: no yield)
};

struct SpecimenSize {
  double length = 0.7;       ///< along x: box length plus the part through the slot [m]
  double width = 0.4;        ///< along y [m]
  double box_length = 0.6;   ///< the part inside the box (for the observation points) [m]
  int elements_per_rib = 4;
  int observation_step = 1;  ///< junctions between consecutive observation points
};

struct SpecimenLabels {
  std::vector<int> junction_nodes;  ///< centre node of every junction
  std::vector<int> clamp_nodes;     ///< junction centres of the front row
  std::array<int, 5> observation{{-1, -1, -1, -1, -1}};  ///< A..E (junction centres)
  std::vector<int> rib_elements, junction_elements;
};

/// The five sections of a product, in the order elements refer to them: longitudinal
/// mid, longitudinal end, transverse mid, transverse end, junction block.
std::vector<SectionProperties> product_sections(const Product& p);

/// Adds one rib from the junction centre node `ja` towards `xb`: the junction arm, a
/// connector, `elements_per_rib` rib elements and, when `jb` >= 0 (the junction centre
/// at xb), the far connector and arm; with jb < 0 the rib ends free at xb (a cut rib, as
/// in the calibration specimens). Returns the last rib node.
int add_rib(GridDescription& g, SpecimenLabels& labels, const Product& p, int ja, int jb,
            const Vec3& xb, bool longitudinal, int elements_per_rib);

/// Adds `elements_per_rib` rib elements from the existing node `first` to a new node at
/// `end` (sections: the end section on the first `end_fraction`, and on the last one
/// too if `thick_far_end`). Returns the last node.
int add_rib_elements(GridDescription& g, SpecimenLabels& labels, const Product& p, int first,
                     const Vec3& end, bool longitudinal, int elements_per_rib, bool thick_far_end);

/// Builds the FE description of a specimen. Sections: index 0.. as listed in the
/// returned description (mid/end of each rib family, then the junction section).
GridDescription generate_specimen(const Product& p, const SpecimenSize& s, SpecimenLabels& labels);

/// Moves a grid rigidly: x -> R x + t for the nodes, R applied to the elements' `across`
/// directions and the connectors' normals (e.g. from the grid frame into a box).
void transform_grid(GridDescription& g, const Mat3& R, const Vec3& t);

/// Translational penalty of the junction connectors: 1e3 times the stiffest rib
/// element's EA / L_e, so that they add ~1e-3 of a rib's compliance (the rotational
/// penalty is 1e3 times its largest EI / L_e or GJ / L_e).
double connector_penalty(const Product& p, double element_length);

}  // namespace bg::fem
