// The FE geogrid (fem/) laid in the pull-out box and coupled to the ballast through
// GridCoupling (grid_coupling.hpp). The generator's grid frame (x towards the clamp,
// y across, z up) is turned into the box frame: grid x -> box +y, grid y -> box -x,
// centred across the box; the rear junction row `back_gap` in front of the back wall,
// the clamp row `clamp_outside` beyond the front wall, as many apertures as fit.
// The clamp row is held in place (translations; rotations free) while the sample is
// prepared, as the slot and the clamp hold it; for the pull all six degrees of freedom
// are held except the pull along y. Rupture checks are off until set_rupture(true).
// Cundall local damping on the nodes: `local_damping` (the pull's; 0 by default, it
// drags a pulled grid), `settling_local_damping` in the equilibrium phases
// (PulloutGrid::set_settling).
// Optional mass scaling of the grid (density_scale > 1) lengthens its stable step: its
// inertia is a few grams against 140 kg of ballast, so its dynamics are irrelevant to a
// quasi-static pull as long as it stays light against the particles (a test checks the
// pull-out curve does not change).
#pragma once
#include <memory>

#include "dem/linear_contact.hpp"
#include "fem/grid_generator.hpp"
#include "grid_coupling.hpp"
#include "pullout_box.hpp"
#include "pullout_grid.hpp"

namespace bg::coupling {

struct FeGridSettings : GridPlacement {
  int elements_per_rib = 4;
  double density_scale = 1.0;   ///< grid mass scaling factor [-]
  double damping_rate = 20.0;   ///< mass-proportional damping of the grid [1/s]
  double stiffness_damping = 0.0;  ///< stiffness-proportional (Rayleigh) damping beta [s]
  double local_damping = 0.0;   ///< Cundall's local damping on the grid's nodes [-]
  double settling_local_damping = 0.0;  ///< the same in the equilibrium phases (PulloutGrid::set_settling) [-]
  double safety = 0.5;          ///< FE sub-step over its stable step [-]
  bool rupture = true;          ///< elements rupture (elastic-brittle) [-]
};

class FePulloutGrid final : public PulloutGrid {
 public:
  /// The specimen laid flat at height z (grid mid-plane), as it would be installed.
  static fem::GridDescription lay(const fem::Product& p, const PulloutBox& box, const FeGridSettings& s,
                                  double z, fem::SpecimenLabels& labels);
  /// Its rib footprints, for installation_height().
  static std::vector<FlatRib> footprint(const fem::GridDescription& g);

  /// Installs the grid at height z in `sys` (registered as its external forces) with the
  /// sphere-rib contact law `law` (kn, ks, friction; grid friction).
  FePulloutGrid(dem::System& sys, const fem::Product& p, const PulloutBox& box, const FeGridSettings& s,
                double z, const dem::LinearContactParameters& law);
  ~FePulloutGrid() override;

  std::string model() const override { return "fem"; }
  void set_clamp_velocity(double v) override;
  double clamp_displacement() const override;
  double pull_force() const override;
  std::array<Vec3, 5> observation_points() const override;
  std::array<Vec3, 5> observation_reference() const override { return reference_; }
  void hold(bool on) override { coupling_->set_frozen(on); }
  bool held() const override { return coupling_->frozen(); }
  void set_rupture(bool on) override;
  void set_settling(bool on) override;
  bool settling() const override { return settling_; }
  double max_fibre_strain() const override;
  std::array<double, 2> junction_rotation() const override;
  double mass() const override;
  double half_thickness() const override;
  std::string summary_line() const override;
  int substeps() const override { return coupling_->substeps(); }
  int broken() const override;
  double length_inside() const override { return length_inside_; }
  double height() const override { return z_; }
  std::vector<std::array<Vec3, 2>> segments() const override;
  Vec3 contact_force() const override;
  int contacts() const override { return static_cast<int>(coupling_->contact().contacts().size()); }
  void write_vtu(const std::string& path) const override;
  void save(dem::CheckpointExtras& ex) const override;
  void load(const dem::CheckpointExtras& ex) override;

  GridCoupling& coupling() { return *coupling_; }
  const fem::BeamModel& beam_model() const { return *model_; }
  const fem::GridDescription& description() const { return grid_; }
  const fem::SpecimenLabels& labels() const { return labels_; }

 private:
  fem::SpecimenLabels labels_;  // before grid_: lay() fills it
  fem::GridDescription grid_;
  std::unique_ptr<fem::BeamModel> model_;
  std::unique_ptr<fem::ExplicitBeamDynamics> dyn_;
  std::unique_ptr<GridCoupling> coupling_;
  std::vector<std::vector<int>> node_elements_;  // the elements at each node
  std::array<Vec3, 5> reference_;
  double length_inside_ = 0.0, z_ = 0.0;
  bool rupture_ = true;
  double local_damping_ = 0.0, settling_local_damping_ = 0.0;
  bool settling_ = false;
};

}  // namespace bg::coupling
