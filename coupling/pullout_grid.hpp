// The geogrid in the pull-out box, whatever its model (FE beams or bonded balls): what
// the pull-out test (pullout_test.hpp) needs of it. Box frame as in pullout_box.hpp:
// the grid lies in a horizontal plane, its clamp row of junctions beyond the front wall
// (y > box.hi.y) is pulled along +y; A..E are junctions on the central longitudinal rib,
// A the frontmost inside the box.
#pragma once
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "dem/checkpoint.hpp"
#include "dem/types.hpp"

namespace bg::coupling {

using dem::Vec3;

class PulloutGrid {
 public:
  virtual ~PulloutGrid() = default;
  /// "fem" or "bonded".
  virtual std::string model() const = 0;
  /// The clamp moves along +y at v [m/s]; its other motions are held.
  virtual void set_clamp_velocity(double v) = 0;
  /// Mean displacement of the clamp along y since installation [m].
  virtual double clamp_displacement() const = 0;
  /// Force on the clamp along +y needed to pull the grid [N].
  virtual double pull_force() const = 0;
  /// Current and initial positions of A..E [m].
  virtual std::array<Vec3, 5> observation_points() const = 0;
  virtual std::array<Vec3, 5> observation_reference() const = 0;
  /// A held grid stands still where it was laid, a fixed obstacle to the particles: while
  /// the upper half is generated, settled at 10 g and compacted around it (particles hit
  /// it at metres per second, which would tangle a free 2 mm rib), as a grid laid in the
  /// lab is not struck; released, it deforms with the ballast.
  virtual void hold(bool on) = 0;
  virtual bool held() const = 0;
  /// Rupture of ribs and junctions (or bonds) on or off: off while the sample is prepared
  /// around the grid (its 10 g settling is a numerical device the grid must not feel as
  /// damage), on for the pull.
  virtual void set_rupture(bool on) = 0;
  /// Equilibrium phases (the upper half's preparation around the free grid, the settling
  /// under the block) on or off: while on, the grid takes its `settling_local_damping`
  /// (Cundall's, as the ballast has while it is prepared) instead of its pull damping.
  /// Without it an FE grid, damped by 20 /s of drag and its stiffness damping only, keeps a
  /// vibration on its ballast contacts that held the ballast's mean unbalanced-force
  /// ratio at 0.013-0.016 in a bed at rest (kinetic energy 6e-8 J), above the 1e-2 that
  /// ends those phases, so they ran to their time limits (README, "Equilibrium around the
  /// grid").
  virtual void set_settling(bool on) = 0;
  virtual bool settling() const = 0;
  /// Largest fibre strain (or bond stress over strength) in the grid now [-].
  virtual double max_fibre_strain() const = 0;
  /// In-plane rotation of the rib ends against their junctions now, the angle of the
  /// paper's in-plane rotation test (the FE grid: every connector's in-plane spring whose
  /// ribs are all intact): the largest and the root mean square [rad]. NaN where the grid
  /// model has no such angle (the bonded grid: its junction is a ball).
  virtual std::array<double, 2> junction_rotation() const { return {{NAN, NAN}}; }
  /// Broken elements or bonds so far.
  virtual int broken() const = 0;
  /// Length of grid inside the box along y at installation [m] (the pull must be less).
  virtual double length_inside() const = 0;
  /// Height of the grid plane at installation [m].
  virtual double height() const = 0;
  /// Half the grid's thickness about that plane [m].
  virtual double half_thickness() const = 0;
  /// Its (scaled) mass [kg].
  virtual double mass() const = 0;
  /// One line for the log: its size (elements, balls and bonds).
  virtual std::string summary_line() const = 0;
  /// Grid time steps per DEM step (the FE grid's sub-steps; 1 for the bonded grid).
  virtual int substeps() const { return 1; }
  /// The grid's current centre lines as segments (plots of the deformed grid) [m].
  virtual std::vector<std::array<Vec3, 2>> segments() const = 0;
  /// Total force of the particles on the grid, last step [N].
  virtual Vec3 contact_force() const = 0;
  /// Total force of the box walls on the grid, last step [N] (the bonded grid's balls
  /// touch the slot and side walls; the FE grid has no wall contact).
  virtual Vec3 wall_force() const { return Vec3::Zero(); }
  /// Grid-particle contacts of the last step.
  virtual int contacts() const = 0;
  /// ParaView file of the current grid (VTU).
  virtual void write_vtu(const std::string& path) const = 0;
  /// State into / from a DEM checkpoint's extras (with the DEM state, a run resumes).
  virtual void save(dem::CheckpointExtras& ex) const = 0;
  virtual void load(const dem::CheckpointExtras& ex) = 0;
};

/// Axial strains between consecutive observation points (AB, BC, CD, DE) [-].
std::array<double, 4> observation_strains(const PulloutGrid& g);

}  // namespace bg::coupling
