#include "sample_preparation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <tuple>
#include <unordered_map>

#include "random.hpp"

namespace bg::dem {


SamplePreparation::SamplePreparation(System& sys, PreparationParameters p)
    : sys_(sys), p_(std::move(p)) {
  if (p_.layers.empty()) throw std::invalid_argument("sample preparation: no layers given");
  if (!(p_.equivalent_radius > 0))
    throw std::invalid_argument("sample preparation: equivalent radius must be > 0");
  if (!(p_.generation_radius_factor > 0 && p_.generation_radius_factor <= 1))
    throw std::invalid_argument("sample preparation: generation radius factor must be in (0, 1]");
  sys_.rng().seed(p_.seed);
  build_phases();
}

void SamplePreparation::initialise() {
  template_id_ = sys_.add_template(p_.clump, p_.density);
  register_shapes();
  sys_.set_particle_model(p_.preparation_models.particle);
  const int wall_model = p_.preparation_models.wall;
  std::vector<Wall> walls;
  Vec3 hi = p_.box_hi;
  hi.z() = p_.wall_height;
  // With a lid: replacing spheres by the longer clumps makes overlaps that can throw a
  // clump upwards at tens of m/s; the lid keeps it in the box.
  make_box_walls(p_.box_lo, hi, true, wall_model, walls);
  for (auto& w : walls) sys_.add_wall(w);
}

void SamplePreparation::initialise_on_existing() {
  template_id_ = -1;
  for (int t : sys_.body_template())
    if (t >= 0) {
      template_id_ = t;
      break;
    }
  if (template_id_ < 0 || !uniform()) template_id_ = sys_.add_template(p_.clump, p_.density);
  register_shapes();
  if (sys_.walls().empty())
    throw std::invalid_argument("sample preparation: no box walls to continue in");
  sys_.set_particle_model(p_.preparation_models.particle);
  for (auto& w : sys_.walls()) w.model = p_.preparation_models.wall;
}

void SamplePreparation::resume(const CheckpointExtras& e) {
  phase_ = static_cast<int>(e.values.at("prep_phase"));
  local_step_ = static_cast<long>(e.values.at("prep_local_step"));
  phase_t0_ = e.values.at("prep_phase_t0");
  template_id_ = static_cast<int>(e.values.at("prep_template"));
  shape_templates_ = {template_id_};
  const auto st = e.arrays.find("prep_shape_templates");
  if (st != e.arrays.end()) {
    shape_templates_.clear();
    for (double t : st->second) shape_templates_.push_back(static_cast<int>(t));
  }
  scaled_.clear();
  const auto it = e.arrays.find("prep_history");
  history_.clear();
  if (it != e.arrays.end())
    for (std::size_t k = 0; k + 7 <= it->second.size(); k += 7) {
      const double* r = &it->second[k];
      history_.push_back({r[0], static_cast<int>(r[1]), r[2], r[3], r[4], r[5],
                          static_cast<long>(r[6])});
    }
}

std::vector<std::string> SamplePreparation::phase_names() const {
  std::vector<std::string> n;
  for (const auto& ph : phases_) n.push_back(ph.name);
  return n;
}

double SamplePreparation::bed_height() const {
  const auto& x = sys_.sphere_position();
  const auto& r = sys_.sphere_radius();
  if (x.empty()) return p_.box_lo.z();
  const double h = 2.0 * p_.equivalent_radius;
  const int nx = std::max(1, static_cast<int>((p_.box_hi.x() - p_.box_lo.x()) / h));
  const int ny = std::max(1, static_cast<int>((p_.box_hi.y() - p_.box_lo.y()) / h));
  std::vector<double> top(nx * ny, -1e300);
  for (std::size_t s = 0; s < x.size(); ++s) {
    const int i = std::clamp(static_cast<int>((x[s].x() - p_.box_lo.x()) / h), 0, nx - 1);
    const int j = std::clamp(static_cast<int>((x[s].y() - p_.box_lo.y()) / h), 0, ny - 1);
    top[j * nx + i] = std::max(top[j * nx + i], x[s].z() + r[s]);
  }
  double sum = 0;
  int n = 0;
  for (double t : top)
    if (t > -1e299) { sum += t; ++n; }
  return n ? sum / n : p_.box_lo.z();
}

int SamplePreparation::plate_wall() {
  auto& walls = sys_.walls();
  for (std::size_t k = 0; k < walls.size(); ++k)
    if (walls[k].name == "plate") return static_cast<int>(k);
  Wall w;
  w.name = "plate";
  w.center = {0.5 * (p_.box_lo.x() + p_.box_hi.x()), 0.5 * (p_.box_lo.y() + p_.box_hi.y()),
              p_.wall_height + 1.0};
  w.e1 = Vec3::UnitY();
  w.e2 = Vec3::UnitX();  // normal -z: faces the sample below
  w.half_a = 0.5 * (p_.box_hi.y() - p_.box_lo.y());
  w.half_b = 0.5 * (p_.box_hi.x() - p_.box_lo.x());
  w.model = walls.empty() ? 0 : walls.front().model;
  return sys_.add_wall(w);
}

void SamplePreparation::record() {
  // an instability (a body's position no longer finite) stops the preparation here, not
  // after the phases that follow have worked on it (a trim then deletes what flew off)
  if (const int b = sys_.first_non_finite_body(); b >= 0) {
    char m[320];
    std::snprintf(m, sizeof m,
                  "instability in the sample preparation, phase '%s', at step %ld (t = %.6g s): body %d "
                  "(id %d, group %d) has a non-finite position; likely cause: a time step above the stable "
                  "one of the particles or of a bonded grid's ball network (lower 'time step', or raise "
                  "'Bonded grid/density scale')",
                  phase_ < static_cast<int>(phases_.size()) ? phases_[phase_].name.c_str() : "?",
                  sys_.step_count(), sys_.time(), b, sys_.body_id()[b], sys_.body_group()[b]);
    throw std::runtime_error(m);
  }
  const auto& walls = sys_.walls();
  double plate = 0.0;
  for (const auto& w : walls)
    if (w.name == "plate") plate = w.normal_load() / w.area();
  history_.push_back({sys_.time(), phase_, sys_.kinetic_energy(),
                      sys_.mean_unbalanced_force_ratio(0), bed_height(), plate,
                      static_cast<long>(sys_.n_contacts())});
}

void SamplePreparation::register_shapes() {
  shape_templates_ = {template_id_};
  for (const auto& c : p_.more_clumps) shape_templates_.push_back(sys_.add_template(c, p_.density));
}

std::pair<int, double> SamplePreparation::shape_template(int k, double r) {
  const int base = shape_templates_.at(static_cast<std::size_t>(k));
  if (p_.grading.empty()) return {base, 1.0};
  // sizes binned at 1 %: a template per shape and bin
  const long long bin = std::llround(std::log(r / p_.equivalent_radius) / std::log(1.01));
  const double scale = std::pow(1.01, static_cast<double>(bin));
  const long long key = static_cast<long long>(k) * 1000000 + bin;
  for (const auto& [kk, id] : scaled_)
    if (kk == key) return {id, scale};
  const int id = sys_.add_scaled_template(base, scale);
  scaled_.push_back({key, id});
  return {id, scale};
}

void SamplePreparation::build_phases() {
  const double R = p_.equivalent_radius;
  auto settle_phase = [this](const std::string& name, bool ramp) {
    Phase ph;
    ph.name = name;
    ph.begin = [this, ramp] {
      sys_.gravity() = ramp ? GravitySchedule::ramp(sys_.time(), p_.gravity_start,
                                                    p_.gravity_end, p_.gravity_ramp_time)
                            : GravitySchedule::constant(p_.gravity_end);
    };
    ph.advance = [this, ramp](long k) {
      sys_.step();
      const double tau = sys_.time() - phase_t0_;
      if (tau >= p_.settle_max_time) return true;
      if (k % 100 != 99 || (ramp && tau < p_.gravity_ramp_time)) return false;
      return sys_.mean_unbalanced_force_ratio(0) < p_.equilibrium_ratio;
    };
    ph.fraction = [this](long) {
      return std::min(1.0, (sys_.time() - phase_t0_) / p_.settle_max_time);
    };
    return ph;
  };

  auto compact_phase = [this](const std::string& name, int cycles) {
    Phase ph;
    ph.name = name;
    const double period = p_.compaction_load_time + p_.compaction_unload_time;
    ph.begin = [this] {
      sys_.gravity() = GravitySchedule::constant(p_.gravity_end);
      double top = p_.box_lo.z();
      for (std::size_t s = 0; s < sys_.n_spheres(); ++s)
        top = std::max(top, sys_.sphere_position()[s].z() + sys_.sphere_radius()[s]);
      Wall& w = sys_.walls()[plate_wall()];
      w.center.z() = top + 0.002;
      w.velocity.setZero();
      w.servo.enabled = true;
      w.servo.max_speed = p_.plate_max_speed;
      w.servo.target_force = p_.compaction_stress * w.area();
    };
    ph.advance = [this, cycles, period](long) {
      const double tau = sys_.time() - phase_t0_;
      Wall& w = sys_.walls()[plate_wall()];
      const bool loading = std::fmod(tau, period) < p_.compaction_load_time;
      w.servo.target_force = loading ? p_.compaction_stress * w.area() : 0.0;
      sys_.step();
      if (sys_.time() - phase_t0_ < cycles * period) return false;
      w.servo.enabled = false;  // park the plate out of the way
      w.velocity.setZero();
      w.center.z() = p_.wall_height + 1.0;
      return true;
    };
    ph.fraction = [this, cycles, period](long) {
      return std::min(1.0, (sys_.time() - phase_t0_) / (cycles * period));
    };
    return ph;
  };

  for (std::size_t L = 0; L < p_.layers.size(); ++L) {
    const LayerSpec spec = p_.layers[L];
    const std::string tag = " (layer " + std::to_string(L + 1) + ")";

    phases_.push_back({"generate spheres" + tag,
                       [this, spec, R] {
                         // Random sequential addition at the reduced radius, checked
                         // against a hash grid of the spheres placed so far.
                         // Sizes: all R, or drawn from the grading (then the margins and
                         // the hash cells are those of the largest).
                         const bool graded = !p_.grading.empty();
                         const double rmax = graded ? 0.5 * p_.grading.largest() : R;
                         const double rg = p_.generation_radius_factor * rmax;
                         const double z0 = std::max(bed_height() + spec.fill_bottom, p_.floor_height);
                         const Vec3 lo(p_.box_lo.x() + rmax, p_.box_lo.y() + rmax, z0 + rmax);
                         const Vec3 hi(p_.box_hi.x() - rmax, p_.box_hi.y() - rmax,
                                       z0 + spec.fill_height - rmax);
                         if (!(hi.array() > lo.array()).all())
                           throw std::invalid_argument("sample preparation: fill region too small");
                         const double cell = 2 * rg;
                         std::unordered_map<long long, std::vector<std::pair<Vec3, double>>> grid;
                         auto key = [&](int i, int j, int k) {
                           return (static_cast<long long>(i) * 100003 + j) * 100003 + k;
                         };
                         auto& rng = sys_.rng();
                         int placed = 0;
                         double ri = rg;  // the next sphere's generation radius
                         if (graded) ri = p_.generation_radius_factor * 0.5 * p_.grading.draw(rng);
                         const long max_tries = 1000L * spec.count + 100000;
                         for (long t = 0; t < max_tries && placed < spec.count; ++t) {
                           const Vec3 c(lo.x() + (hi.x() - lo.x()) * uniform01(rng),
                                        lo.y() + (hi.y() - lo.y()) * uniform01(rng),
                                        lo.z() + (hi.z() - lo.z()) * uniform01(rng));
                           const int ci = static_cast<int>(std::floor(c.x() / cell));
                           const int cj = static_cast<int>(std::floor(c.y() / cell));
                           const int ck = static_cast<int>(std::floor(c.z() / cell));
                           bool ok = true;
                           for (int a = -1; a <= 1 && ok; ++a)
                             for (int b = -1; b <= 1 && ok; ++b)
                               for (int d = -1; d <= 1 && ok; ++d) {
                                 const auto it = grid.find(key(ci + a, cj + b, ck + d));
                                 if (it == grid.end()) continue;
                                 for (const auto& [o, ro] : it->second)
                                   if ((o - c).squaredNorm() < (ri + ro) * (ri + ro)) { ok = false; break; }
                               }
                           if (!ok) continue;
                           grid[key(ci, cj, ck)].push_back({c, ri});
                           sys_.add_sphere(c, ri, p_.density);
                           ++placed;
                           if (graded) ri = p_.generation_radius_factor * 0.5 * p_.grading.draw(rng);
                         }
                         if (placed < spec.count)
                           throw std::runtime_error(
                               "sample preparation: could place only " + std::to_string(placed) +
                               " of " + std::to_string(spec.count) +
                               " spheres in the fill region; make 'fill height' larger");
                       },
                       [](long) { return true; }, [](long) { return 1.0; }});

    const long expand_steps = p_.expansion_stages * p_.steps_per_expansion_stage;
    phases_.push_back({"expand spheres" + tag,
                       [this] { sys_.gravity() = GravitySchedule::constant(0.0); },
                       [this, R, expand_steps](long k) {
                         if (k % p_.steps_per_expansion_stage == 0) {
                           const long stage = k / p_.steps_per_expansion_stage + 1;
                           const double f = p_.generation_radius_factor +
                                            (1 - p_.generation_radius_factor) * stage /
                                                p_.expansion_stages;
                           // graded: each sphere grows by f / f_previous from its own size
                           const double fp = p_.generation_radius_factor +
                                             (1 - p_.generation_radius_factor) * (stage - 1) /
                                                 p_.expansion_stages;
                           for (std::size_t b = 0; b < sys_.n_bodies(); ++b)
                             if (sys_.body_template()[b] == -1 && sys_.body_group()[b] == 0) {
                               const int bi = static_cast<int>(b);
                               const double r = sys_.sphere_radius()[sys_.body_first_sphere()[b]];
                               sys_.set_sphere_radius(bi, p_.grading.empty() ? f * R : r * (f / fp));
                             }
                         }
                         sys_.step();
                         return k + 1 >= expand_steps;
                       },
                       [expand_steps](long k) { return double(k) / expand_steps; }});

    phases_.push_back({"replace spheres by clumps" + tag,
                       [this] {
                         std::vector<char> remove(sys_.n_bodies(), 0);
                         std::vector<Vec3> centres;
                         std::vector<double> radii;
                         for (std::size_t b = 0; b < sys_.n_bodies(); ++b)
                           if (sys_.body_template()[b] == -1 && sys_.body_group()[b] == 0) {
                             remove[b] = 1;
                             centres.push_back(sys_.body_position()[b]);
                             radii.push_back(sys_.sphere_radius()[sys_.body_first_sphere()[b]]);
                           }
                         sys_.remove_bodies(remove);
                         const int shapes = 1 + static_cast<int>(p_.more_clumps.size());
                         for (std::size_t i = 0; i < centres.size(); ++i) {
                           const Vec3& c = centres[i];
                           int id = template_id_, k = 0;
                           double scale = 1.0;
                           if (!uniform()) {
                             if (shapes > 1)
                               k = std::min(shapes - 1, static_cast<int>(uniform01(sys_.rng()) * shapes));
                             std::tie(id, scale) = shape_template(k, radii[i]);
                           }
                           const ClumpTemplate& shape = k == 0 ? p_.clump : p_.more_clumps[k - 1];
                           const Vec3 com = sys_.templates()[id].com;
                           const Quat q = random_rotation(sys_.rng());
                           Vec3 origin = c - q * com;
                           double low = 1e300;
                           for (std::size_t j = 0; j < shape.centers.size(); ++j)
                             low = std::min(low, (origin + q * (scale * shape.centers[j])).z() - scale * shape.radii[j]);
                           if (low < p_.floor_height) origin.z() += p_.floor_height - low;
                           sys_.add_body(id, origin, q);
                         }
                       },
                       [](long) { return true; }, [](long) { return 1.0; }});

    phases_.push_back(settle_phase("settle under gravity ramp" + tag, true));
    if (spec.compact_before_trim && spec.compaction_cycles > 0) {
      phases_.push_back(compact_phase("compact" + tag, spec.compaction_cycles));
      phases_.push_back(settle_phase("equilibrate" + tag, false));
    }
    const double trim = spec.trim_height;
    phases_.push_back({"delete clumps above z = " + std::to_string(trim) + tag,
                       [this, trim] {
                         // Above the trim height, or (should one have escaped) not in the box.
                         std::vector<char> remove(sys_.n_bodies(), 0);
                         for (std::size_t b = 0; b < sys_.n_bodies(); ++b) {
                           const Vec3& x = sys_.body_position()[b];
                           const bool in_box = (x.array() >= p_.box_lo.array()).all() &&
                                               x.x() <= p_.box_hi.x() && x.y() <= p_.box_hi.y();
                           // (bodies of other groups, e.g. a bonded grid, are not the sample's)
                           remove[b] = sys_.body_group()[b] == 0 && (x.z() > trim || !in_box);
                         }
                         sys_.remove_bodies(remove);
                       },
                       [](long) { return true; }, [](long) { return 1.0; }});
    if (spec.compaction_cycles > 0)
      phases_.push_back(compact_phase("cyclic compaction" + tag, spec.compaction_cycles));
    phases_.push_back(settle_phase("cycle to equilibrium" + tag, false));
  }
  const ModelChoice fin = p_.final_models, prep = p_.preparation_models;
  if (p_.switch_to_final_models && (fin.particle != prep.particle || fin.wall != prep.wall)) {
    Phase restore = settle_phase("final friction: cycle to equilibrium", false);
    auto settle_begin = restore.begin;
    restore.begin = [this, fin, settle_begin] {
      sys_.set_particle_model(fin.particle);
      for (auto& w : sys_.walls()) w.model = fin.wall;
      settle_begin();
    };
    phases_.push_back(restore);
  }
}

bool SamplePreparation::run(const Reporter& report, const CheckpointHook& hook,
                            long checkpoint_interval, const std::function<bool()>& stop) {
  if (template_id_ < 0) throw std::logic_error("SamplePreparation: initialise() first");
  // What a checkpoint must hold to resume at (phase, local step).
  auto extras = [this](int phase, long local_step) {
    CheckpointExtras e;
    e.values["prep_phase"] = phase;
    e.values["prep_local_step"] = static_cast<double>(local_step);
    e.values["prep_phase_t0"] = phase_t0_;
    e.values["prep_template"] = template_id_;
    e.arrays["prep_shape_templates"] = std::vector<double>(shape_templates_.begin(), shape_templates_.end());
    std::vector<double> h;
    for (const Row& r : history_) {
      const double row[] = {r.time, double(r.phase), r.kinetic, r.ratio, r.bed,
                            r.plate_stress, double(r.contacts)};
      h.insert(h.end(), row, row + 7);
    }
    e.arrays["prep_history"] = h;
    return e;
  };
  const int n = static_cast<int>(phases_.size());
  for (; phase_ < n; ++phase_, local_step_ = 0) {
    Phase& ph = phases_[phase_];
    if (local_step_ == 0) {
      phase_t0_ = sys_.time();
      ph.begin();
    }
    while (true) {
      const bool done = ph.advance(local_step_);
      ++local_step_;
      if (local_step_ % 500 == 0) record();
      if (report && (done || local_step_ % 200 == 0))
        report({ph.name, phase_, n, done ? 1.0 : ph.fraction(local_step_),
                local_step_ % 200 == 0 ? sys_.mean_unbalanced_force_ratio(0) : 0.0});
      if (done) break;
      if (stop && stop()) {
        if (hook) hook(extras(phase_, local_step_));
        return false;
      }
      if (hook && checkpoint_interval > 0 && local_step_ % checkpoint_interval == 0)
        hook(extras(phase_, local_step_));
    }
    record();
    if (hook) hook(extras(phase_ + 1, 0));  // resume at the start of the next phase
  }
  return true;
}

}  // namespace bg::dem
