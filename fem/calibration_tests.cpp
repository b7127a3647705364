#include "calibration_tests.hpp"

#include "elasto_plastic.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>

namespace bg::fem {

namespace {
constexpr double kPi = 3.14159265358979323846;

struct Setup {
  GridDescription g;
  SpecimenLabels lab;
  std::vector<PrescribedDof> bc;
  int control_node = -1, control_dof = 0;
  double gauge = 1.0;  // strain = displacement / gauge; for rotation: radians -> degrees
};

int add_junction(GridDescription& g, SpecimenLabels& lab, const Vec3& x) {
  lab.junction_nodes.push_back(static_cast<int>(g.nodes.size()));
  g.nodes.push_back({x, "junction"});
  return lab.junction_nodes.back();
}
void grip(std::vector<PrescribedDof>& bc, int node, int moving_dof = -1, double value = 0.0) {
  for (int c = 0; c < 6; ++c) bc.push_back({node, c, c == moving_dof ? value : 0.0});
}

Setup build(CalibrationTest t, const Product& p, const CalibrationSettings& s) {
  Setup u;
  u.g.sections = product_sections(p);
  const int n = s.elements_per_rib;
  const double px = p.pitch_x, py = p.pitch_y;
  switch (t) {
    case CalibrationTest::single_rib: {
      // the rib alone, cut at the junction edges and gripped there (as a single-rib
      // tensile test), thicker near both ends
      const double lr = px - p.junction_size;
      u.g.nodes.push_back({Vec3::Zero(), "grip"});
      const int b = add_rib_elements(u.g, u.lab, p, 0, Vec3(lr, 0, 0), true, n, true);
      u.gauge = lr;
      grip(u.bc, 0);
      grip(u.bc, b, 0, s.max_strain * lr);
      u.control_node = b;
      break;
    }
    case CalibrationTest::single_junction: {
      const int a = add_junction(u.g, u.lab, Vec3::Zero());
      const int m = add_junction(u.g, u.lab, Vec3(px, 0, 0));
      const int b = add_junction(u.g, u.lab, Vec3(2 * px, 0, 0));
      add_rib(u.g, u.lab, p, a, m, Vec3(px, 0, 0), true, n);
      add_rib(u.g, u.lab, p, m, b, Vec3(2 * px, 0, 0), true, n);
      add_rib(u.g, u.lab, p, m, -1, Vec3(px, 0.5 * py, 0), false, n);
      add_rib(u.g, u.lab, p, m, -1, Vec3(px, -0.5 * py, 0), false, n);
      u.gauge = 2 * px;
      grip(u.bc, a);
      grip(u.bc, b, 0, s.max_strain * 2 * px);
      u.control_node = b;
      break;
    }
    case CalibrationTest::in_plane_rotation: {
      const int j = add_junction(u.g, u.lab, Vec3::Zero());
      std::vector<std::pair<Vec3, bool>> ends;
      const double gf = s.rotation_grip_fraction;
      if (!(gf > 0.5 * p.junction_size / std::min(px, py)) || gf > 1.0)
        throw std::invalid_argument("rotation test: the grip fraction must lie between the junction edge and 1");
      if (p.aperture == Aperture::square) {
        ends = {{Vec3(gf * px, 0, 0), true}, {Vec3(-gf * px, 0, 0), true},
                {Vec3(0, gf * py, 0), false}, {Vec3(0, -gf * py, 0), false}};
      } else {  // transverse ribs along y, diagonal ribs at +-60 degrees to them
        for (int k = 0; k < 6; ++k) {
          const double ang = kPi / 6 + k * kPi / 3;  // 30, 90, 150, ... degrees from x
          ends.push_back({gf * px * Vec3(std::cos(ang), std::sin(ang), 0), k % 3 != 1});
        }
      }
      for (const auto& [x, lon] : ends) {
        const int tip = add_rib(u.g, u.lab, p, j, -1, x, lon, n);
        grip(u.bc, tip);
      }
      grip(u.bc, j, 5, s.max_angle_deg * kPi / 180.0);
      u.control_node = j;
      u.control_dof = 5;
      u.gauge = kPi / 180.0;
      break;
    }
  }
  return u;
}

std::vector<std::shared_ptr<const BeamMaterial>> materials(const Product& p, const CalibrationSettings& s,
                                                           bool rupture) {
  ElasticBrittleParameters r = p.rib_material, j = p.junction_material;
  if (!rupture) r.rupture_strain = j.rupture_strain = r.rupture_force = j.rupture_force = 1e300;
  return {s.rib_law ? s.rib_law(r) : make_beam_material(r, p.rib_yield), make_beam_material(j, p.junction_yield)};
}

// least-squares slope through the origin over the loading branch
void set_slope(CalibrationCurve& c) {
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < c.x.size(); ++k)
    if (!c.ruptured || c.x[k] <= c.x_at_peak) {
      sxy += c.x[k] * c.y[k];
      sxx += c.x[k] * c.x[k];
    }
  c.slope = sxx > 0 ? sxy / sxx : 0.0;
}

void max_fibre(const BeamModel& m, const SpecimenLabels& lab, double& rib, double& junction) {
  rib = junction = 0.0;
  for (int e : lab.rib_elements) rib = std::max(rib, m.fibre_strain(e));
  for (int e : lab.junction_elements) junction = std::max(junction, m.fibre_strain(e));
}
}  // namespace

const char* calibration_test_name(CalibrationTest t) {
  switch (t) {
    case CalibrationTest::single_rib: return "single_rib";
    case CalibrationTest::single_junction: return "single_junction";
    case CalibrationTest::in_plane_rotation: return "in_plane_rotation";
  }
  return "?";
}

Product transverse_rib_product(const Product& p) {
  Product q = p;
  q.name = p.name + " (transverse rib)";
  q.longitudinal = p.transverse;
  if (p.aperture == Aperture::square) q.pitch_x = p.pitch_y;
  return q;
}

double calibration_gauge(CalibrationTest t, const Product& p) {
  switch (t) {
    case CalibrationTest::single_rib: return p.pitch_x - p.junction_size;
    case CalibrationTest::single_junction: return 2 * p.pitch_x;
    case CalibrationTest::in_plane_rotation: return 1.0;
  }
  return 1.0;
}

CalibrationCurve run_calibration_test(CalibrationTest t, const Product& p,
                                      const CalibrationSettings& s) {
  if (s.elements_per_rib < 1 || s.increments < 1 || !(s.max_strain > 0) || !(s.max_angle_deg > 0))
    throw std::invalid_argument("calibration test: elements, increments, maximum strain and angle must be > 0");
  if (!(s.grip_slack >= 0)) throw std::invalid_argument("calibration test: grip slack must be >= 0");
  if (s.grip_slack > 0) {
    // The grip travels `slack` before it takes up the specimen: the specimen's curve,
    // shifted by the slack (in control units), after a stretch at zero force.
    const double shift = s.grip_slack / calibration_gauge(t, p);
    const bool rot = t == CalibrationTest::in_plane_rotation;
    const double xmax = rot ? s.max_angle_deg : s.max_strain;
    CalibrationSettings q = s;
    q.grip_slack = 0.0;
    if (shift >= xmax) {
      CalibrationCurve c;
      c.test = t;
      c.gauge = calibration_gauge(t, p);
      c.x = {0.0, xmax};
      c.y = {0.0, 0.0};
      return c;
    }
    (rot ? q.max_angle_deg : q.max_strain) = xmax - shift;
    q.increments = std::max(1, static_cast<int>(std::lround(s.increments * (xmax - shift) / xmax)));
    if (q.grid_point > 0) q.grid_point = std::max(0.0, q.grid_point - shift);
    CalibrationCurve c = run_calibration_test(t, p, q);
    for (double& x : c.x) x += shift;
    c.x.insert(c.x.begin(), 0.0);
    c.y.insert(c.y.begin(), 0.0);
    c.x_at_peak += shift;
    set_slope(c);
    return c;
  }
  int increments = s.increments;
  if (s.grid_point > 0 && t != CalibrationTest::in_plane_rotation && s.grid_point < s.max_strain) {
    const double step = s.max_strain / s.increments;
    const int k = std::max(1, static_cast<int>(std::lround(s.grid_point / step)));
    increments = static_cast<int>(std::ceil(s.max_strain / (s.grid_point / k) - 1e-9));
    CalibrationSettings q = s;
    q.max_strain = increments * (s.grid_point / k);  // a whole number of steps to the point
    q.grid_point = 0.0;
    q.increments = increments;
    return run_calibration_test(t, p, q);
  }
  Setup u = build(t, p, s);
  BeamModel m(u.g, materials(p, s, s.allow_rupture));
  m.set_prescribed(u.bc);
  CalibrationCurve c;
  c.test = t;
  c.gauge = calibration_gauge(t, p);
  c.x.push_back(0.0);
  c.y.push_back(0.0);
  std::vector<std::pair<double, std::string>> snapshots;
  auto snapshot = [&](BeamModel& model, double x) {
    char name[32];
    std::snprintf(name, sizeof name, "_%04zu.vtu", snapshots.size());
    const std::string file = s.output_prefix + name;
    model.write_vtu(file);
    snapshots.push_back({x, file.substr(file.find_last_of('/') + 1)});
  };
  if (!s.output_prefix.empty()) snapshot(m, 0.0);
  for (int k = 1; k <= s.increments; ++k) {
    const double lam = static_cast<double>(k) / s.increments;
    const auto rep = m.solve_to(lam, 1.0 / s.increments);
    for (const auto& r : rep)
      if (!r.ruptured.empty() && !c.ruptured) {
        c.ruptured = true;
        const int e = r.ruptured.front();
        c.failed_part = std::find(u.lab.rib_elements.begin(), u.lab.rib_elements.end(), e) !=
                                u.lab.rib_elements.end() ? "rib" : "junction";
      }
    if (rep.empty() || !rep.back().converged) {
      // After a rupture the specimen may fall apart (its pieces held only by the broken
      // elements' residual stiffness) and the solve stops: it carries no more force.
      if (c.ruptured) {
        c.x.push_back(c.x.back());
        c.y.push_back(0.0);
      }
      break;
    }
    const double xv = u.control_dof == 0 ? m.displacement(u.control_node)[0] / u.gauge
                                         : rotation_log(m.rotation(u.control_node)).z() / u.gauge;
    const double y = m.reaction(u.control_node, u.control_dof);
    c.x.push_back(xv);
    c.y.push_back(y);
    if (y > c.peak) {
      c.peak = y;
      c.x_at_peak = xv;
    }
    max_fibre(m, u.lab, c.rib_fibre_strain, c.junction_fibre_strain);
    if (!s.output_prefix.empty() && k % std::max(1, s.snapshot_every) == 0) snapshot(m, xv);
    if (c.ruptured && y < 0.02 * c.peak) break;
  }
  if (!s.output_prefix.empty()) {
    snapshot(m, c.x.back());
    m.write_reactions_csv(s.output_prefix + "_reactions.csv");
    write_pvd(s.output_prefix + ".pvd", snapshots);
  }
  set_slope(c);
  return c;
}

void fibre_strains_at(CalibrationTest t, const Product& p, const CalibrationSettings& s,
                      double x, double& rib, double& junction) {
  CalibrationSettings q = s;
  x -= s.grip_slack / calibration_gauge(t, p);  // the specimen's own strain (angle)
  if (!(x > 0)) {
    rib = junction = 0.0;
    return;
  }
  if (t == CalibrationTest::in_plane_rotation) q.max_angle_deg = x;
  else q.max_strain = x;
  Setup u = build(t, p, q);
  BeamModel m(u.g, materials(p, s, false));
  m.set_prescribed(u.bc);
  const auto rep = m.solve_to(1.0, 0.25);
  if (rep.empty() || !rep.back().converged)
    throw std::runtime_error(std::string("calibration test ") + calibration_test_name(t) +
                             ": the elastic solve did not converge");
  max_fibre(m, u.lab, rib, junction);
}

}  // namespace bg::fem
