#include "bonded_grid_parameters.hpp"
#include "dem/number_text.hpp"

#include <cstdio>

#include "prm_input.hpp"

namespace bg::apps {

using dealii::Patterns::Double;
using dealii::Patterns::Integer;

namespace {
std::string g(double v) { return dem::number_text(v, 6); }
}  // namespace

void declare_bonded_grid_parameters(dealii::ParameterHandler& prm) {
  prm.declare_entry("end radius", "1.0e-3", Double(), "Ball radius near the junctions [m]");
  prm.declare_entry("mid radius", "0.8e-3", Double(), "Ball radius at the rib centre [m]");
  prm.declare_entry("rows", "2", Integer(1), "Balls across a rib [-]");
  prm.declare_entry("junction rows", "0", Integer(0),
                    "Balls along a junction block's side; 0: as wide as the product's junction [-]");
  prm.declare_entry("layers", "2", Integer(1), "Ball layers [-]");
  prm.declare_entry("junction layers", "0", Integer(0),
                    "Ball layers of a junction block, centred on the ribs' layers (deeper junctions, as "
                    "a product's thicker junctions); 0: as the ribs' layers [-]");
  prm.declare_entry("density", "900", Double(), "Ball density [kg/m^3]");
  const coupling::BondedGridOptions t2 = coupling::table2_options();
  for (int k = 0; k < 4; ++k) {
    const dem::ParallelBondParameters& b = bond_set(t2, k);
    const std::string src = k < 2 ? "Table 2" : k == 2 ? "not in Table 2: its TD set" : "not in Table 2: its LD set";
    prm.enter_subsection(std::string(kBondSets[k]) + " bonds");
    prm.declare_entry("radius", g(b.radius), Double(), "Bond radius (" + src + ") [m]");
    prm.declare_entry("normal stiffness", g(b.kn), Double(), "kn, stress per displacement (" + src + ") [Pa/m]");
    prm.declare_entry("shear stiffness", g(b.ks), Double(), "ks (" + src + ") [Pa/m]");
    prm.declare_entry("normal strength", g(b.tensile_strength), Double(), "sigma_c (" + src + ") [Pa]");
    prm.declare_entry("shear strength", g(b.shear_strength), Double(), "tau_c (" + src + ") [Pa]");
    prm.leave_subsection();
  }
}

coupling::BondedGridOptions get_bonded_grid_options(dealii::ParameterHandler& prm, const std::string& where) {
  auto pos = [&](const std::string& w, const std::string& key) {
    const double v = prm.get_double(key);
    require_positive(w + key, v);
    return v;
  };
  coupling::BondedGridOptions o = coupling::table2_options();
  o.end_radius = pos(where, "end radius");
  o.mid_radius = pos(where, "mid radius");
  o.rows = prm.get_integer("rows");
  o.junction_rows = prm.get_integer("junction rows");
  o.layers = prm.get_integer("layers");
  o.junction_layers = prm.get_integer("junction layers");
  o.density = pos(where, "density");
  for (int k = 0; k < 4; ++k) {
    prm.enter_subsection(std::string(kBondSets[k]) + " bonds");
    const std::string w = where + kBondSets[k] + " bonds/";
    dem::ParallelBondParameters& b = bond_set(o, k);
    b.radius = pos(w, "radius");
    b.kn = pos(w, "normal stiffness");
    b.ks = pos(w, "shear stiffness");
    b.tensile_strength = pos(w, "normal strength");
    b.shear_strength = pos(w, "shear strength");
    prm.leave_subsection();
  }
  return o;
}

}  // namespace bg::apps
