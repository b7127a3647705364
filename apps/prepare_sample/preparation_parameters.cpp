#include "preparation_parameters.hpp"

#include <deal.II/base/parameter_handler.h>

#include <cstdint>
#include <cmath>
#include <fstream>
#include <sstream>

#include "apps/common/prm_input.hpp"
#include "dem/angular_clump.hpp"

namespace bg::apps {

using dealii::ParameterHandler;
using dealii::Patterns::Bool;
using dealii::Patterns::Double;
using dealii::Patterns::Integer;
using dealii::Patterns::Anything;
using dealii::Patterns::Selection;

void declare_preparation_parameters(ParameterHandler& prm, const std::string& default_directory) {
  prm.enter_subsection("Box");
  prm.declare_entry("size x", "0.4", Double(), "Inner width of the box along x [m]");
  prm.declare_entry("size y", "0.6", Double(), "Inner length of the box along y (pull direction) [m]");
  prm.declare_entry("size z", "0.4", Double(), "Inner depth of the box along z [m]");
  prm.declare_entry("wall height", "1.2", Double(),
                    "Height of the side walls while filling: the loose fill stands above the box [m]");
  prm.leave_subsection();

  prm.enter_subsection("Ballast");
  prm.declare_entry("equivalent diameter", "0.04", Double(),
                    "Diameter of the sphere each clump replaces (same volume) [m]");
  prm.declare_entry("clump shape", "two-ball", Selection("two-ball|sphere|angular"),
                    "two-ball: the paper's clump; sphere: one ball of the equivalent diameter; angular: "
                    "irregular multi-ball clumps, flaky and elongated, a few shapes drawn from the seed "
                    "(dem/angular_clump.hpp) [-]");
  prm.declare_entry("angular balls", "8", Integer(3, 64), "Angular clumps: balls per clump (a core and corners) [-]");
  prm.declare_entry("angular shapes", "8", Integer(1, 1000),
                    "Angular clumps: different shapes, each clump one of them at random [-]");
  prm.declare_entry("elongation", "0.7", Double(),
                    "Angular clumps: intermediate over longest dimension I/L, in (0, 1] (ballast ~0.7) [-]");
  prm.declare_entry("flatness", "0.7", Double(),
                    "Angular clumps: shortest over intermediate dimension S/I, in (0, 1] (ballast ~0.7) [-]");
  prm.declare_entry("grading", "", Anything(),
                    "Particle sizes by a sieve curve: 'size:passing' pairs, sieve size [mm] and the mass passing "
                    "it [%], ascending from 0 to 100 %, e.g. '22.4:0, 31.5:12.5, 40:47.5, 50:85, 63:100' "
                    "(railway ballast, the middle of BS EN 13450's band); sizes drawn by number so the mass "
                    "follows the curve; the nominal size is then the curve's d50 and the equivalent diameter "
                    "is not used; empty: single-sized [mm:%]");
  prm.declare_entry("ball spacing ratio", "1.0", Double(),
                    "Two-ball clump: distance between the ball centres over the ball radius (1 in DESIGN.md) [-]");
  prm.declare_entry("density", "2600", Double(), "Particle density [kg/m^3]");
  prm.leave_subsection();

  prm.enter_subsection("Contact");
  prm.declare_entry("normal stiffness", "1e8", Double(), "kn of particle-particle and particle-wall contacts [N/m]");
  prm.declare_entry("shear stiffness", "1e8", Double(), "ks [N/m]");
  prm.declare_entry("friction", "0.6", Double(), "Particle-particle friction coefficient [-]");
  prm.declare_entry("wall friction", "0.6", Double(), "Particle-box friction coefficient [-]");
  prm.declare_entry("normal damping ratio", "0.0", Double(), "Viscous normal damping, fraction of critical [-]");
  prm.declare_entry("shear damping ratio", "0.0", Double(), "Viscous shear damping, fraction of critical [-]");
  prm.declare_entry("rolling friction", "0.0", Double(), "EPSD rolling resistance coefficient mu_r; 0 = off [-]");
  prm.leave_subsection();

  prm.enter_subsection("Solver");
  prm.declare_entry("time step", "5e-6", Double(),
                    "Explicit DEM time step; 1e-5 passes the single-contact critical estimate but a "
                    "dense bed of two-ball clumps then vibrates at the stability limit [s]");
  prm.declare_entry("allow time step above critical", "false", Bool(),
                    "Run even if the time step exceeds the critical estimate (logged) [-]");
  prm.declare_entry("local damping", "0.7", Double(), "Cundall local non-viscous damping alpha, in [0,1) [-]");
  prm.declare_entry("skin", "0.004", Double(), "Verlet neighbour-list skin [m]");
  prm.declare_entry("skin radius ratio", "0.5", Double(),
                    "Each sphere's share of the skin is at most this times its radius (the list is "
                    "rebuilt when a sphere has moved its share): the ballast keeps skin / 2, a "
                    "bonded grid's 1 mm balls list only their near neighbours; 0: every sphere "
                    "skin / 2 [-]");
  prm.declare_entry("threads", "2", Integer(1), "Threads for the force and integration loops [-]");
  prm.declare_entry("spatial sort interval", "1000", Integer(0),
                    "Re-sort the clumps into spatial order every this many steps, so that each "
                    "thread works on one region of space; 0: never [steps]");
  prm.leave_subsection();

  prm.enter_subsection("Preparation");
  prm.declare_entry("generation radius factor", "0.8", Double(),
                    "Spheres are generated without overlap at this fraction of their size, then expanded [-]");
  prm.declare_entry("expansion stages", "10", Integer(1), "Number of radius increments [-]");
  prm.declare_entry("steps per expansion stage", "200", Integer(1), "Cycles after each increment [-]");
  prm.declare_entry("gravity start", "98.1", Double(), "Gravity at the start of settling [m/s^2]");
  prm.declare_entry("gravity end", "9.81", Double(), "Gravity after the ramp [m/s^2]");
  prm.declare_entry("gravity ramp time", "0.2", Double(), "Duration of the linear gravity ramp [s]");
  prm.declare_entry("settle max time", "1.0", Double(), "Longest settling or equilibration phase [s]");
  prm.declare_entry("equilibrium ratio", "1e-2", Double(),
                    "Equilibrium when the mean unbalanced force over the mean contact force falls below this [-]");
  prm.declare_entry("compaction stress", "20000", Double(), "Plate stress while loading [Pa]");
  prm.declare_entry("compaction load time", "0.05", Double(), "Loading half of a compaction cycle [s]");
  prm.declare_entry("compaction unload time", "0.05", Double(), "Unloading half of a compaction cycle [s]");
  prm.declare_entry("plate max speed", "0.5", Double(), "Speed limit of the servo-controlled plate [m/s]");
  prm.declare_entry("seed", "12345", Integer(0), "Random seed (positions and orientations) [-]");
  prm.declare_entry("friction while preparing", "0.25", Double(),
                    "Particle-particle friction during generation, settling and compaction; the "
                    "Contact friction is restored at the end and the sample cycled to equilibrium "
                    "(a lower value packs denser; the paper does not say how its density was reached) [-]");
  prm.declare_entry("wall friction while preparing", "0.0", Double(),
                    "Particle-wall friction during the preparation [-]");
  prm.leave_subsection();

  for (int L = 1; L <= 2; ++L) {
    prm.enter_subsection("Layer " + std::to_string(L));
    const bool lower = L == 1;
    prm.declare_entry("count", lower ? "860" : "900", Integer(0), "Clumps generated for this layer; 0 = no layer [-]");
    prm.declare_entry("fill bottom", "0.005", Double(), "Fill region bottom above the current bed surface [m]");
    prm.declare_entry("fill height", lower ? "0.45" : "0.47", Double(), "Height of the fill region [m]");
    prm.declare_entry("trim height", lower ? "0.2" : "0.4",
                      Double(), "Clumps whose centre is above this z are deleted after settling [m]");
    prm.declare_entry("compaction cycles", "5", Integer(0), "Plate load/unload cycles after trimming [-]");
    prm.declare_entry("compact before trim", lower ? "false" : "true", Bool(),
                      "Also compact before trimming (the paper's upper half: compact, trim, compact) [-]");
    prm.leave_subsection();
  }

  prm.enter_subsection("Output");
  prm.declare_entry("directory", default_directory, Anything(), "Where results go (created) [-]");
  prm.declare_entry("checkpoint interval", "20000", Integer(0), "Steps between HDF5 checkpoints; 0 = only at phase ends [-]");
  prm.declare_entry("measurement sphere centre", "0.2, 0.3, 0.2", Anything(), "x, y, z of the porosity sphere [m]");
  prm.declare_entry("measurement sphere radius", "0.1", Double(), "Radius of the porosity sphere [m]");
  prm.declare_entry("lab bulk density", "1458", Double(), "Laboratory bulk density for comparison [kg/m^3]");
  prm.leave_subsection();
}

namespace {
dem::Vec3 parse_vec3(const std::string& name, const std::string& s) {
  std::istringstream in(s);
  dem::Vec3 v;
  char comma;
  if (!(in >> v.x() >> comma >> v.y() >> comma >> v.z()) || comma != ',')
    throw InputError("parameter '" + name + "' = '" + s +
                     "' is not allowed: it must be three numbers 'x, y, z'");
  return v;
}

}  // namespace

PreparationConfig read_preparation_config(const std::string& file) {
  ParameterHandler prm;
  declare_preparation_parameters(prm, "output/prepare_sample");
  parse_prm(prm, file);
  return get_preparation_config(prm);
}

PreparationConfig get_preparation_config(ParameterHandler& prm) {
  PreparationConfig c;
  auto pos = [&](const std::string& entry) { return get_positive(prm, entry); };
  auto nonneg = [&](const std::string& entry) { return get_nonnegative(prm, entry); };
  auto& p = c.prep;
  prm.enter_subsection("Box");
  p.box_lo = dem::Vec3::Zero();
  p.box_hi = {pos("size x"), pos("size y"), pos("size z")};
  p.wall_height = pos("wall height");
  prm.leave_subsection();

  prm.enter_subsection("Ballast");
  const double d = pos("equivalent diameter");
  p.equivalent_radius = 0.5 * d;
  p.density = pos("density");
  const std::string grading = prm.get("grading");
  if (!grading.empty()) {
    std::vector<std::pair<double, double>> sieves;
    std::stringstream in(grading);
    for (std::string item; std::getline(in, item, ',');) {
      std::stringstream one(item);
      double d = NAN, passing = NAN;
      char colon = 0;
      std::string rest;
      if (!(one >> d >> colon >> passing) || colon != ':' || (one >> rest))
        throw InputError("parameter 'grading' = '" + grading + "' is not allowed: '" + item +
                         "' is not 'size:passing' (sieve size [mm], mass passing [%])");
      sieves.push_back({1e-3 * d, 1e-2 * passing});
    }
    try {
      p.grading = dem::Grading(sieves);
    } catch (const std::invalid_argument& e) {
      throw InputError("parameter 'grading' = '" + grading + "' is not allowed: " + e.what() +
                       " (pairs 'size [mm]:passing [%]', sizes ascending, passing from 0 to 100)");
    }
    p.equivalent_radius = 0.5 * p.grading.size_passing(0.5);
  }
  const std::string shape = prm.get("clump shape");
  if (shape == "two-ball") {
    const double ratio = pos("ball spacing ratio");
    if (ratio >= 2)
      throw InputError("parameter 'ball spacing ratio' = " + prm.get("ball spacing ratio") +
                       " is not allowed: it must be in (0, 2) so the balls overlap");
    const double r = dem::ClumpTemplate::two_ball_radius_for_volume(p.equivalent_radius, ratio);
    p.clump = dem::ClumpTemplate::two_ball(r, ratio * r);
  } else if (shape == "angular") {
    dem::AngularClumpSettings a;
    a.balls = static_cast<int>(prm.get_integer("angular balls"));
    a.elongation = pos("elongation");
    a.flatness = pos("flatness");
    for (const char* e : {"elongation", "flatness"})
      if (prm.get_double(e) > 1)
        throw InputError(std::string("parameter '") + e + "' = " + prm.get(e) +
                         " is not allowed: it must be in (0, 1] (a ratio of the shorter to the longer dimension)");
    prm.leave_subsection();
    prm.enter_subsection("Preparation");
    const auto seed = static_cast<std::uint64_t>(prm.get_integer("seed"));
    prm.leave_subsection();
    prm.enter_subsection("Ballast");
    auto shapes = dem::angular_clumps(static_cast<int>(prm.get_integer("angular shapes")), p.equivalent_radius, a,
                                      seed + 7919);
    p.clump = shapes.front();
    p.more_clumps.assign(shapes.begin() + 1, shapes.end());
  } else {
    p.clump.centers = {dem::Vec3::Zero()};
    p.clump.radii = {p.equivalent_radius};
  }
  prm.leave_subsection();

  prm.enter_subsection("Contact");
  auto& pc = c.particle_contact;
  pc.kn = pos("normal stiffness");
  pc.ks = nonneg("shear stiffness");
  pc.friction = nonneg("friction");
  pc.damping_normal = nonneg("normal damping ratio");
  pc.damping_shear = nonneg("shear damping ratio");
  pc.rolling_friction = nonneg("rolling friction");
  c.wall_contact = pc;
  c.wall_contact.friction = nonneg("wall friction");
  prm.leave_subsection();

  prm.enter_subsection("Solver");
  c.solver.dt = pos("time step");
  c.solver.allow_dt_above_critical = prm.get_bool("allow time step above critical");
  c.solver.local_damping = nonneg("local damping");
  if (c.solver.local_damping >= 1)
    throw InputError("parameter 'local damping' = " + prm.get("local damping") +
                     " is not allowed: it must be in [0, 1)");
  c.solver.skin = pos("skin");
  c.solver.skin_radius_ratio = nonneg("skin radius ratio");
  c.solver.threads = prm.get_integer("threads");
  c.solver.sort_interval = prm.get_integer("spatial sort interval");
  prm.leave_subsection();

  prm.enter_subsection("Preparation");
  p.generation_radius_factor = pos("generation radius factor");
  if (p.generation_radius_factor > 1)
    throw InputError("parameter 'generation radius factor' = " +
                     prm.get("generation radius factor") + " is not allowed: it must be in (0, 1]");
  p.expansion_stages = prm.get_integer("expansion stages");
  p.steps_per_expansion_stage = prm.get_integer("steps per expansion stage");
  p.gravity_start = nonneg("gravity start");
  p.gravity_end = nonneg("gravity end");
  p.gravity_ramp_time = nonneg("gravity ramp time");
  p.settle_max_time = pos("settle max time");
  p.equilibrium_ratio = pos("equilibrium ratio");
  p.compaction_stress = nonneg("compaction stress");
  p.compaction_load_time = pos("compaction load time");
  p.compaction_unload_time = pos("compaction unload time");
  p.plate_max_speed = pos("plate max speed");
  p.seed = static_cast<unsigned long long>(prm.get_integer("seed"));
  c.preparation_friction = nonneg("friction while preparing");
  c.preparation_wall_friction = nonneg("wall friction while preparing");
  prm.leave_subsection();

  for (int L = 1; L <= 2; ++L) {
    prm.enter_subsection("Layer " + std::to_string(L));
    dem::LayerSpec s;
    s.count = prm.get_integer("count");
    s.fill_bottom = nonneg("fill bottom");
    s.fill_height = pos("fill height");
    s.trim_height = pos("trim height");
    s.compaction_cycles = prm.get_integer("compaction cycles");
    s.compact_before_trim = prm.get_bool("compact before trim");
    if (s.count > 0) p.layers.push_back(s);
    prm.leave_subsection();
  }
  if (p.layers.empty()) throw InputError("parameter 'count' is 0 in every layer: nothing to prepare");

  prm.enter_subsection("Output");
  c.output_directory = prm.get("directory");
  c.checkpoint_interval = prm.get_integer("checkpoint interval");
  c.measurement.center = parse_vec3("measurement sphere centre", prm.get("measurement sphere centre"));
  c.measurement.radius = pos("measurement sphere radius");
  c.lab_bulk_density = pos("lab bulk density");
  prm.leave_subsection();
  return c;
}

void write_default_preparation_prm(const std::string& file) {
  ParameterHandler prm;
  declare_preparation_parameters(prm, "output/prepare_sample");
  std::ofstream out(file);
  prm.print_parameters(out, ParameterHandler::PRM);
}

void add_preparation_models(dem::System& sys, const PreparationConfig& c) {
  sys.set_particle_model(sys.add_contact_model(std::make_unique<dem::LinearContact>(c.particle_contact)));
  sys.add_contact_model(std::make_unique<dem::LinearContact>(c.wall_contact));
  dem::LinearContactParameters pp = c.particle_contact, pw = c.wall_contact;
  pp.friction = c.preparation_friction;
  pw.friction = c.preparation_wall_friction;
  sys.add_contact_model(std::make_unique<dem::LinearContact>(pp));
  sys.add_contact_model(std::make_unique<dem::LinearContact>(pw));
}

dem::PreparationParameters with_preparation_models(dem::PreparationParameters p) {
  p.final_models = {0, 1};
  p.preparation_models = {2, 3};
  return p;
}

void check_preparation_time_step(const PreparationConfig& c) {
  dem::System probe(c.solver);
  add_preparation_models(probe, c);
  // graded: the smallest size drawn, every shape at it
  const double small = c.prep.grading.empty() ? 1.0 : 0.5 * c.prep.grading.smallest() / c.prep.equivalent_radius;
  probe.add_sphere(dem::Vec3::Zero(), c.prep.generation_radius_factor * c.prep.equivalent_radius * small,
                   c.prep.density);
  double x = 1.0;
  for (std::size_t k = 0; k <= c.prep.more_clumps.size(); ++k, x += 1.0) {
    const int t = probe.add_template(k == 0 ? c.prep.clump : c.prep.more_clumps[k - 1], c.prep.density);
    probe.add_body(small == 1.0 ? t : probe.add_scaled_template(t, small), dem::Vec3(x, 1, 1));
  }
  try {
    probe.check_time_step();
  } catch (const std::invalid_argument& e) {
    throw InputError(std::string("parameter 'time step': ") + e.what() +
                     " (or set 'allow time step above critical = true')");
  }
}

}  // namespace bg::apps
