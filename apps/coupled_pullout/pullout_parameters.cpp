#include "pullout_parameters.hpp"

#include <deal.II/base/parameter_handler.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "apps/common/bonded_grid_parameters.hpp"
#include "apps/common/prm_input.hpp"
#include "fem/product_file.hpp"

namespace bg::apps {

using dealii::ParameterHandler;
namespace Patterns = dealii::Patterns;

namespace {

void declare(ParameterHandler& prm) {
  declare_preparation_parameters(prm, "output/coupled_pullout");
  prm.enter_subsection("Grid");
  prm.declare_entry("model", "fem", Patterns::Selection("fem|bonded"),
                    "fem: the deal.II beam grid coupled to the ballast; bonded: the paper's grid of "
                    "parallel-bonded balls (section Bonded grid) [-]");
  prm.declare_entry("product file", "../../meshes/SSLA30.prm", Patterns::FileName(),
                    "Geogrid product (meshes/*.prm), relative to this file's folder [-]");
  prm.declare_entry("elements per rib", "4", Patterns::Integer(1), "FE beam elements per rib [-]");
  prm.declare_entry("back gap", "0.03", Patterns::Double(),
                    "Back wall to the rear junction row (as many apertures as fit) [m]");
  prm.declare_entry("clamp outside", "0.02", Patterns::Double(),
                    "Front wall to the clamped junction row outside the box [m]");
  prm.declare_entry("side gap", "0.005", Patterns::Double(), "Least gap between grid and side walls [m]");
  prm.declare_entry("friction", "0.6", Patterns::Double(),
                    "Ballast-grid friction coefficient, either grid model (kn, ks as Contact) [-]");
  prm.declare_entry("density scale", "100", Patterns::Double(),
                    "Mass scaling of the grid (>= 1): its stable step grows as the square root; 100 gives "
                    "one FE sub-step per DEM step of 5e-6 s (the grid's ~0.1 kg become ~10 kg against 140 kg "
                    "of ballast; a test shows 4x more leaves the pull-out curve) [-]");
  prm.declare_entry("damping rate", "20", Patterns::Double(),
                    "Mass-proportional damping of the grid's motion (drags a pulled grid: c M v) [1/s]");
  prm.declare_entry("stiffness damping", "0", Patterns::Double(),
                    "Stiffness-proportional (Rayleigh) damping beta of the grid's deformation, not of its "
                    "motion: a mode of angular frequency omega gets the damping ratio beta omega / 2 (1e-5 s: "
                    "5 % at 1e4 rad/s, 0.4 % at the scaled rib's first bending mode, ~750 rad/s); it lowers the "
                    "elements' stable step, to 2.3e-5 s for SSLA30 (still above the contact's bound); 0: off, "
                    "the grid then vibrates under the ballast and breaks ribs; the paper-size parameter file "
                    "sets 1e-5, the reduced test box leaves it off (see README) [s]");
  prm.declare_entry("local damping", "0", Patterns::Double(),
                    "Cundall local damping alpha on the grid's nodes, in [0, 1); its drag on a pulled grid "
                    "(alpha |F| of the vibrating nodes, all moving forward) was measured at ~70 % of the "
                    "pull-out force at alpha = 0.7: off by default [-]");
  prm.declare_entry("local damping while settling", "-1", Patterns::Double(),
                    "Cundall local damping alpha on the grid (FE nodes or bonded balls) in the equilibrium "
                    "phases where it is free and not pulled: the upper half's preparation once the grid is "
                    "released, and the settling under the block, in [0, 1); -1: Solver/local damping, the "
                    "ballast's while it is prepared. At 0 an FE grid keeps a vibration on its ballast "
                    "contacts that holds the ballast's unbalanced-force ratio above 1e-2, and those phases "
                    "run to their time limits (README) [-]");
  prm.declare_entry("safety factor", "0.5", Patterns::Double(),
                    "FE sub-step over the grid's stable step, in (0, 1] [-]");
  prm.declare_entry("rupture", "true", Patterns::Bool(), "Ribs and junctions rupture (elastic-brittle) [-]");
  prm.declare_entry("installation clearance", "0.0005", Patterns::Double(),
                    "Gap between the grid and the highest particle under it when laid [m]");
  prm.declare_entry("contact stiffness", "0", Patterns::Double(),
                    "Ballast - FE rib contact kn = ks; 0: the Contact section's (the ballast's own, 1e8: "
                    "granite on granite). A polypropylene rib is far softer: Hertz with E = 1.5 GPa gives "
                    "~3e6 N/m for a 17 mm ball at 100 N, near the bonded grid's series rule (1.98e6) [N/m]");
  prm.leave_subsection();

  prm.enter_subsection("Bonded grid");
  declare_bonded_grid_parameters(prm);
  prm.declare_entry("density scale", "100", Patterns::Double(),
                    "Mass scaling of the grid balls (>= 1), their weight kept real; the critical step of a "
                    "0.8 mm ball against the ~2e6 N/m ballast contact, 6.2e-7 s x sqrt(scale), passes the "
                    "DEM step of 5e-6 s from about 65 (the FE grid's default scale, 100, here too) [-]");
  prm.declare_entry("contact stiffness", "1e6", Patterns::Double(),
                    "Grid ball - grid ball linear contact kn = ks (the bonded calibration's) [N/m]");
  prm.declare_entry("ballast contact stiffness", "0", Patterns::Double(),
                    "Ballast - grid ball (and wall - grid ball) contact kn = ks; 0: PFC's linear model with "
                    "the ball stiffnesses in series, 1 / (1 / (2 kn_ballast) + 1 / (2 kn_grid)) with kn_ballast "
                    "the ballast's contact stiffness and kn_grid the grid's above (1e8, 1e6: 1.98e6) [N/m]");
  prm.declare_entry("contact friction", "0.6", Patterns::Double(), "Grid ball - grid ball friction [-]");
  prm.declare_entry("damping rate", "20", Patterns::Double(),
                    "Mass-proportional damping of the grid balls, as the FE grid's (drag c m v) [1/s]");
  prm.declare_entry("stiffness damping", "0", Patterns::Double(),
                    "Stiffness-proportional damping beta of every bond (a dashpot beta k beside each of its "
                    "springs, dem/parallel_bond.hpp), the FE grid's Grid/stiffness damping for the bonded "
                    "grid: it damps the balls' vibration against each other and the stones (a mode of "
                    "angular frequency omega gets the ratio beta omega / 2), not their common motion; it "
                    "shortens the balls' stable step by sqrt(1 + zeta^2) - zeta (1e-5 s: ~0.7 for the "
                    "FE-sections grid's junction bonds at density scale 1500); 0: off [s]");
  prm.declare_entry("local damping", "0", Patterns::Double(),
                    "Cundall local damping of the grid balls in [0, 1) (the ballast keeps Solver/local "
                    "damping; on a pulled grid it drags by a share of the pull force: off) [-]");
  prm.declare_entry("rupture", "true", Patterns::Bool(), "Bonds break at their strengths during the pull [-]");
  prm.leave_subsection();

  prm.enter_subsection("Pull-out");
  prm.declare_entry("surcharge", "500", Patterns::Double(),
                    "Weight of the surcharge block (paper: 0, 500, 1000); 0: no block [N]");
  prm.declare_entry("block ball radius", "0.01", Patterns::Double(), "Balls of the block (one layer) [m]");
  prm.declare_entry("block bottom", "-1", Patterns::Double(),
                    "Height of the block's underside; -1: just above the highest particle [m]");
  prm.declare_entry("surcharge restraint", "0", Patterns::Double(),
                    "The block held by a stiff load train from the start of the pull (a loading frame or jack "
                    "instead of a dead weight): stiffness k of an upward force k (z0 - z) on it, at most its "
                    "weight, so the load on the ballast falls as the ballast contracts and grows as it "
                    "dilates; 0: dead weight, as in the paper [N/m]");
  prm.declare_entry("front wall friction", "0", Patterns::Double(),
                    "Particle friction on the front wall (the two walls around the slot) from the moment the "
                    "slot is cut, when the grid is laid; 0: frictionless, as in the paper (a rough or "
                    "unlubricated front wall adds Palmeira & Milligan's front-wall restraint) [-]");
  prm.declare_entry("local damping", "-1", Patterns::Double(),
                    "Cundall local damping alpha of the ballast (and the block) from the block's placement to "
                    "the end of the pull, in [0, 1); -1: Solver/local damping, the preparation's. It acts on "
                    "each particle's own velocity, so it also drags ballast that the grid carries forward: "
                    "at 0.7 the SSLA30 box's force over 2-20 mm was 80 % above that with contact dashpots "
                    "instead, and rose 22 % per doubling of the pull rate (README, 'ballast damping') [-]");
  prm.declare_entry("contact damping ratio", "-1", Patterns::Double(),
                    "Viscous normal and shear damping of the ballast's contacts (with each other, the block "
                    "and the box walls) from the block's placement to the end of the pull, fraction of "
                    "critical, in [0, 1); it damps relative motion only (restitution 0.37 at 0.3); -1: "
                    "Contact/normal and shear damping ratio, the preparation's [-]");
  prm.declare_entry("slot height", "0.012", Patterns::Double(), "Opening of the front wall at the grid [m]");
  prm.declare_entry("pull rate", "0.005", Patterns::Double(), "Clamp speed after the ramp (paper: 5 mm/s) [m/s]");
  prm.declare_entry("ramp time", "0.2", Patterns::Double(), "Linear ramp of the clamp speed from zero [s]");
  prm.declare_entry("pull distance", "0.06", Patterns::Double(), "Clamp displacement at the end (paper: 60 mm) [m]");
  prm.declare_entry("record interval", "0.0002", Patterns::Double(), "Clamp displacement between recorded rows [m]");
  prm.declare_entry("settle max time", "0.5", Patterns::Double(), "Longest settling under the block [s]");
  prm.declare_entry("more measurement spheres", "", Patterns::Anything(),
                    "Porosity recorded in these spheres too, beside Preparation/measurement sphere centre and "
                    "radius: 'x, y, z, R' each, separated by ';' (pullout.csv's columns porosity_2, "
                    "porosity_3, ...; e.g. over the grid's back half and above and below it); empty: none [m]");
  prm.declare_entry("equilibrium ratio", "0.01", Patterns::Double(),
                    "Settling ends below this mean unbalanced-force ratio [-]");
  prm.leave_subsection();

  prm.enter_subsection("Sample");
  prm.declare_entry("lower half file", "", Patterns::Anything(),
                    "A lower_half.h5 of an earlier run to start from (grid not yet laid); empty: prepare [-]");
  prm.declare_entry("sample file", "", Patterns::Anything(),
                    "A sample.h5 of an earlier run with the same grid (laid and covered); empty: prepare [-]");
  prm.declare_entry("sample grid", "same", Patterns::Selection("same|conform"),
                    "same: the sample file's grid is this run's grid model, and is pulled as it is; conform: "
                    "a sample prepared with the FE grid is pulled with this run's bonded grid (Grid/model = "
                    "bonded) in its place, its balls where the FE grid carried them (its nodes and rotations, "
                    "the beams' cubic centre lines), bonds stretched as the FE ribs are: the two grid models on "
                    "the very same ballast (the Grid section's FE entries, such as elements per rib, must be "
                    "the sample run's) [-]");
  prm.leave_subsection();

  prm.enter_subsection("Output");
  prm.declare_entry("snapshot interval", "0.01", Patterns::Double(),
                    "Clamp displacement between VTU snapshots (particles, contacts, grid) [m]");
  prm.declare_entry("plots", "true", Patterns::Bool(),
                    "Draw the PNG figures with gnuplot; false: the CSV, VTU and summary.json only (a "
                    "scripted study, such as the diagnosis's runs) [-]");
  prm.leave_subsection();
}

std::filesystem::path relative_to(const std::string& prm_file, const std::string& value) {
  std::filesystem::path p(value);
  if (p.is_relative()) p = std::filesystem::absolute(prm_file).parent_path() / p;
  return p;
}

}  // namespace

PulloutConfig read_pullout_config(const std::string& file) {
  ParameterHandler prm;
  declare(prm);
  parse_prm(prm, file);
  PulloutConfig c;
  c.preparation = get_preparation_config(prm);
  auto pos = [&](const std::string& entry) { return get_positive(prm, entry); };
  auto nonneg = [&](const std::string& entry) { return get_nonnegative(prm, entry); };
  const auto& prep = c.preparation.prep;
  c.box.lo = prep.box_lo;
  c.box.hi = prep.box_hi;

  prm.enter_subsection("Grid");
  c.grid_model = prm.get("model");
  c.product_path = relative_to(file, prm.get("product file"));
  try {
    c.product = fem::read_product(c.product_path.string());
  } catch (const std::exception& e) {
    throw InputError("parameter 'Grid/product file' = '" + prm.get("product file") + "': " + e.what());
  }
  auto& g = c.fe_grid;
  g.elements_per_rib = prm.get_integer("elements per rib");
  g.back_gap = nonneg("back gap");
  g.clamp_outside = pos("clamp outside");
  g.side_gap = nonneg("side gap");
  c.grid_friction = nonneg("friction");
  g.density_scale = prm.get_double("density scale");
  if (!(g.density_scale >= 1))
    throw InputError("parameter 'density scale' = " + prm.get("density scale") + " is not allowed: it must be >= 1");
  g.damping_rate = nonneg("damping rate");
  g.stiffness_damping = nonneg("stiffness damping");
  g.local_damping = nonneg("local damping");
  if (g.local_damping >= 1)
    throw InputError("parameter 'Grid/local damping' = " + prm.get("local damping") + " is not allowed: it must be in [0, 1)");
  g.settling_local_damping = prm.get_double("local damping while settling");
  if (g.settling_local_damping == -1.0) g.settling_local_damping = c.preparation.solver.local_damping;
  else if (!(g.settling_local_damping >= 0.0 && g.settling_local_damping < 1.0))
    throw InputError("parameter 'Grid/local damping while settling' = " + prm.get("local damping while settling") +
                     " is not allowed: it must be in [0, 1), or -1 for Solver/local damping");
  g.safety = pos("safety factor");
  if (g.safety > 1)
    throw InputError("parameter 'safety factor' = " + prm.get("safety factor") + " is not allowed: it must be in (0, 1]");
  g.rupture = prm.get_bool("rupture");
  c.installation_clearance = nonneg("installation clearance");
  c.grid_contact_stiffness = nonneg("contact stiffness");
  prm.leave_subsection();

  prm.enter_subsection("Bonded grid");
  auto& b = c.bonded_grid;
  static_cast<coupling::GridPlacement&>(b) = g;
  b.options = get_bonded_grid_options(prm, "Bonded grid/");
  b.density_scale = prm.get_double("density scale");
  if (!(b.density_scale >= 1))
    throw InputError("parameter 'Bonded grid/density scale' = " + prm.get("density scale") +
                     " is not allowed: it must be >= 1");
  b.rupture = prm.get_bool("rupture");
  b.damping_rate = nonneg("damping rate");
  for (int k = 0; k < 4; ++k) coupling::bond_set(b.options, k).damping = nonneg("stiffness damping");
  b.local_damping = nonneg("local damping");
  b.settling_local_damping = g.settling_local_damping;
  if (b.local_damping >= 1)
    throw InputError("parameter 'Bonded grid/local damping' = " + prm.get("local damping") +
                     " is not allowed: it must be in [0, 1)");
  c.bonded_grid_contact = c.preparation.particle_contact;
  c.bonded_grid_contact.kn = c.bonded_grid_contact.ks = pos("contact stiffness");
  c.bonded_grid_contact.friction = nonneg("contact friction");
  c.bonded_ballast_contact = c.preparation.particle_contact;
  c.bonded_ballast_contact.friction = c.grid_friction;
  const double kb = nonneg("ballast contact stiffness");
  c.bonded_ballast_contact.kn = kb > 0 ? kb : 1.0 / (1.0 / (2 * c.preparation.particle_contact.kn) +
                                                     1.0 / (2 * c.bonded_grid_contact.kn));
  c.bonded_ballast_contact.ks = kb > 0 ? kb : 1.0 / (1.0 / (2 * c.preparation.particle_contact.ks) +
                                                     1.0 / (2 * c.bonded_grid_contact.ks));
  prm.leave_subsection();

  prm.enter_subsection("Pull-out");
  c.block.force = nonneg("surcharge");
  c.block.ball_radius = pos("block ball radius");
  c.block.bottom = prm.get_double("block bottom");
  c.pull.block_restraint = nonneg("surcharge restraint");
  c.front_wall_friction = nonneg("front wall friction");
  for (auto [entry, target] : {std::pair{"local damping", &c.pull_local_damping},
                               std::pair{"contact damping ratio", &c.pull_contact_damping}}) {
    *target = prm.get_double(entry);
    if (*target != -1.0 && !(*target >= 0.0 && *target < 1.0))
      throw InputError("parameter 'Pull-out/" + std::string(entry) + "' = " + prm.get(entry) +
                       " is not allowed: it must be in [0, 1), or -1 for the preparation's");
  }
  if (c.pull.block_restraint > 0 && !(c.block.force > 0))
    throw InputError("parameter 'surcharge restraint' = " + prm.get("surcharge restraint") +
                     " is not allowed without a surcharge block ('surcharge' = 0): it must be 0 then");
  c.box.slot_height = pos("slot height");
  const double smallest_ball = [&] {
    double r = 1e300;
    for (double x : prep.clump.radii) r = std::min(r, x);
    for (const auto& t : prep.more_clumps)
      for (double x : t.radii) r = std::min(r, x);
    // graded: the smallest size
    if (!prep.grading.empty()) r *= 0.5 * prep.grading.smallest() / prep.equivalent_radius;
    return r;
  }();
  if (c.box.slot_height >= 2 * smallest_ball)
    throw InputError("parameter 'slot height' = " + prm.get("slot height") +
                     " is not allowed: it must be less than a ballast ball's diameter (" +
                     std::to_string(2 * smallest_ball) + " m), or particles leave through the slot");
  auto& pl = c.pull;
  pl.pull_rate = pos("pull rate");
  pl.ramp_time = nonneg("ramp time");
  pl.pull_distance = pos("pull distance");
  pl.record_interval = pos("record interval");
  pl.settle_max_time = pos("settle max time");
  pl.equilibrium_ratio = pos("equilibrium ratio");
  {
    const std::string list = prm.get("more measurement spheres");
    std::istringstream all(list);
    for (std::string one; std::getline(all, one, ';');) {
      if (one.find_first_not_of(" \t") == std::string::npos) continue;
      std::istringstream in(one);
      dem::MeasurementSphere m;
      char c1 = 0, c2 = 0, c3 = 0;
      std::string rest;
      if (!(in >> m.center.x() >> c1 >> m.center.y() >> c2 >> m.center.z() >> c3 >> m.radius) || c1 != ',' ||
          c2 != ',' || c3 != ',' || (in >> rest))
        throw InputError("parameter 'Pull-out/more measurement spheres' = '" + list + "': '" + one +
                         "' is not allowed: each sphere must be four numbers 'x, y, z, R' [m], spheres separated "
                         "by ';'");
      bool inside = m.radius > 0;
      for (int d = 0; d < 3; ++d)
        inside = inside && m.center[d] > prep.box_lo[d] && m.center[d] < prep.box_hi[d];
      if (!inside)
        throw InputError("parameter 'Pull-out/more measurement spheres' = '" + list + "': '" + one +
                         "' is not allowed: the radius must be positive and the centre inside the box");
      pl.more_measurements.push_back(m);
    }
  }
  prm.leave_subsection();
  pl.measurement = c.preparation.measurement;
  pl.particle_size = 2 * prep.equivalent_radius;
  pl.box_area = (prep.box_hi.x() - prep.box_lo.x()) * (prep.box_hi.y() - prep.box_lo.y());

  prm.enter_subsection("Sample");
  for (auto [entry, target] : {std::pair{"lower half file", &c.lower_half_file}, std::pair{"sample file", &c.sample_file}}) {
    const std::string v = prm.get(entry);
    if (v.empty()) continue;
    *target = relative_to(file, v);
    if (!std::filesystem::exists(*target))
      throw InputError(std::string("parameter 'Sample/") + entry + "' = '" + v + "': file not found (" +
                       target->string() + ")");
  }
  c.conform_sample_grid = prm.get("sample grid") == "conform";
  if (c.conform_sample_grid && (c.sample_file.empty() || c.grid_model != "bonded"))
    throw InputError("parameter 'Sample/sample grid' = 'conform' needs a 'Sample/sample file' (prepared with the FE "
                     "grid) and 'Grid/model' = bonded (here: sample file '" + c.sample_file.string() +
                     "', grid model " + c.grid_model + "); allowed otherwise: same");
  prm.leave_subsection();

  prm.enter_subsection("Output");
  c.snapshot_interval = pos("snapshot interval");
  c.plots = prm.get_bool("plots");
  prm.leave_subsection();

  if (c.grid_model == "bonded" && !c.preparation.solver.allow_dt_above_critical) {
    // the grid balls' critical step (scaled masses, their laws, the bonds' rotational
    // stiffness) against the DEM step: a probe of two bonded balls of the smallest radius
    dem::System probe(c.preparation.solver);
    probe.add_contact_model(std::make_unique<dem::LinearContact>(c.bonded_ballast_contact));
    const int gg = probe.add_contact_model(std::make_unique<dem::LinearContact>(c.bonded_grid_contact));
    coupling::BondedPulloutGrid::set_pair_laws(probe, {0, gg, 0}, c.bonded_grid);
    const auto& o = c.bonded_grid.options;
    const double r = std::min(o.end_radius, o.mid_radius), rho = o.density * c.bonded_grid.density_scale;
    for (int k = 0; k < 2; ++k)
      probe.set_body_group(probe.add_sphere(dem::Vec3(2 * r * k, 0, 0), r, rho), coupling::BondedPulloutGrid::kGridGroup);
    for (int k = 0; k < 4; ++k) probe.add_bond(0, 1, probe.add_bond_type(bond_set(o, k)));
    const double dtc = probe.critical_time_step(), dt = c.preparation.solver.dt;
    if (dt > dtc) {
      char b[400];
      std::snprintf(b, sizeof b,
                    "parameter 'Bonded grid/density scale' = %g is not allowed with 'time step' = %g s: the grid "
                    "balls' critical step is %.3g s; allowed: a density scale of at least %.0f or a time step of at "
                    "most %.3g s",
                    c.bonded_grid.density_scale, dt, dtc, std::ceil(c.bonded_grid.density_scale * (dt / dtc) * (dt / dtc)),
                    dtc);
      throw InputError(b);
    }
  }

  // the grid must fit the box, leave A..E inside, and be longer in the box than the pull
  fem::SpecimenLabels lab;
  fem::GridDescription flat;
  try {
    flat = coupling::FePulloutGrid::lay(c.product, c.box, c.fe_grid, 0.0, lab);
  } catch (const std::invalid_argument& e) {
    throw InputError("parameter 'Grid/product file' = '" + c.product_path.string() + "': " + e.what());
  }
  for (int k = 0; k < 5; ++k)
    if (lab.observation[k] < 0)
      throw InputError("parameter 'Grid/product file' = '" + c.product_path.string() + "': the grid " + c.product.name +
                       " has fewer than five junctions along its central rib inside the box (observation points A..E); "
                       "make the box longer ('Box/size y') or use a finer product");
  double back = 1e300;
  for (const auto& n : flat.nodes) back = std::min(back, n.x.y());
  const double inside = c.box.hi.y() - back;
  if (pl.pull_distance >= inside)
    throw InputError("parameter 'pull distance' = " + std::to_string(pl.pull_distance) +
                     " m is not allowed: the grid reaches only " + std::to_string(inside) +
                     " m into the box (allowed: less than that)");
  return c;
}

void write_default_pullout_prm(const std::string& file) {
  ParameterHandler prm;
  declare(prm);
  std::ofstream out(file);
  prm.print_parameters(out, ParameterHandler::PRM);
}

}  // namespace bg::apps
