#include "checkpoint.hpp"

#include <hdf5.h>

#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "atomic_file.hpp"

namespace bg::dem {

namespace {

constexpr int kFormatVersion = 1;

void check(herr_t e, const std::string& what) {
  if (e < 0) throw std::runtime_error("HDF5 error: " + what);
}

class H5File {
 public:
  H5File(const std::string& path, bool write) : path_(path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    id_ = write ? H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT)
                : H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    if (id_ < 0)
      throw std::runtime_error("cannot " + std::string(write ? "create" : "open") +
                               " HDF5 checkpoint '" + path + "'");
  }
  ~H5File() {
    if (id_ >= 0) H5Fclose(id_);
  }
  hid_t id() const { return id_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  hid_t id_ = -1;
};

template <class T> hid_t h5type();
template <> hid_t h5type<double>() { return H5T_NATIVE_DOUBLE; }
template <> hid_t h5type<int>() { return H5T_NATIVE_INT; }
template <> hid_t h5type<long long>() { return H5T_NATIVE_LLONG; }
template <> hid_t h5type<char>() { return H5T_NATIVE_CHAR; }
template <> hid_t h5type<unsigned char>() { return H5T_NATIVE_UCHAR; }

template <class T>
void write_array(hid_t loc, const std::string& name, const T* data, hsize_t rows,
                 hsize_t cols) {
  hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(cols > 1 ? 2 : 1, dims, nullptr);
  const hid_t ds = H5Dcreate2(loc, name.c_str(), h5type<T>(), space, H5P_DEFAULT,
                              H5P_DEFAULT, H5P_DEFAULT);
  if (ds < 0) throw std::runtime_error("HDF5: cannot create dataset " + name);
  if (rows * cols > 0) check(H5Dwrite(ds, h5type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), name);
  H5Dclose(ds);
  H5Sclose(space);
}

template <class T>
std::vector<T> read_array(hid_t loc, const std::string& name, hsize_t cols,
                          const std::string& file) {
  const hid_t ds = H5Dopen2(loc, name.c_str(), H5P_DEFAULT);
  if (ds < 0) throw std::runtime_error("checkpoint '" + file + "': missing dataset " + name);
  const hid_t space = H5Dget_space(ds);
  hsize_t dims[2] = {0, 1};
  const int nd = H5Sget_simple_extent_dims(space, dims, nullptr);
  if (nd == 1) dims[1] = 1;
  if (dims[1] != cols) throw std::runtime_error("checkpoint '" + file + "': bad shape of " + name);
  std::vector<T> out(dims[0] * dims[1]);
  if (!out.empty()) check(H5Dread(ds, h5type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), name);
  H5Sclose(space);
  H5Dclose(ds);
  return out;
}

void write_vec3(hid_t loc, const std::string& name, const std::vector<Vec3>& v) {
  std::vector<double> flat(3 * v.size());
  for (std::size_t k = 0; k < v.size(); ++k)
    for (int a = 0; a < 3; ++a) flat[3 * k + a] = v[k][a];
  write_array(loc, name, flat.data(), v.size(), 3);
}
std::vector<Vec3> read_vec3(hid_t loc, const std::string& name, const std::string& file) {
  const auto flat = read_array<double>(loc, name, 3, file);
  std::vector<Vec3> v(flat.size() / 3);
  for (std::size_t k = 0; k < v.size(); ++k) v[k] = {flat[3 * k], flat[3 * k + 1], flat[3 * k + 2]};
  return v;
}
void write_quat(hid_t loc, const std::string& name, const std::vector<Quat>& v) {
  std::vector<double> flat(4 * v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    flat[4 * k] = v[k].w();
    flat[4 * k + 1] = v[k].x();
    flat[4 * k + 2] = v[k].y();
    flat[4 * k + 3] = v[k].z();
  }
  write_array(loc, name, flat.data(), v.size(), 4);
}
std::vector<Quat> read_quat(hid_t loc, const std::string& name, const std::string& file) {
  const auto flat = read_array<double>(loc, name, 4, file);
  std::vector<Quat> v(flat.size() / 4);
  for (std::size_t k = 0; k < v.size(); ++k)
    v[k] = Quat(flat[4 * k], flat[4 * k + 1], flat[4 * k + 2], flat[4 * k + 3]);
  return v;
}
template <class T>
void write_vec(hid_t loc, const std::string& name, const std::vector<T>& v) {
  write_array(loc, name, v.data(), v.size(), 1);
}
void write_string(hid_t loc, const std::string& name, const std::string& s) {
  write_array(loc, name, s.data(), s.size(), 1);
}
std::string read_string(hid_t loc, const std::string& name, const std::string& file) {
  const auto c = read_array<char>(loc, name, 1, file);
  return std::string(c.begin(), c.end());
}

hid_t make_group(hid_t loc, const std::string& name) {
  const hid_t g = H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  if (g < 0) throw std::runtime_error("HDF5: cannot create group " + name);
  return g;
}
hid_t open_group(hid_t loc, const std::string& name, const std::string& file) {
  const hid_t g = H5Gopen2(loc, name.c_str(), H5P_DEFAULT);
  if (g < 0) throw std::runtime_error("checkpoint '" + file + "': missing group " + name);
  return g;
}
bool has_link(hid_t loc, const std::string& name) { return H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0; }

// Split a history vector into two Vec3 arrays.
void split_history(const std::vector<ContactHistory>& h, std::vector<Vec3>& fs,
                   std::vector<Vec3>& mr) {
  fs.resize(h.size());
  mr.resize(h.size());
  for (std::size_t k = 0; k < h.size(); ++k) {
    fs[k] = h[k].fs;
    mr[k] = h[k].mr;
  }
}
std::vector<ContactHistory> join_history(const std::vector<Vec3>& fs, const std::vector<Vec3>& mr) {
  std::vector<ContactHistory> h(fs.size());
  for (std::size_t k = 0; k < h.size(); ++k) h[k] = {fs[k], mr[k]};
  return h;
}

}  // namespace

void Checkpoint::save(const System& s, const std::string& path, const CheckpointExtras& extras) {
  const std::string tmp = temporary_name(path);
  try {
    H5File f(tmp, true);
    const hid_t root = f.id();
    {
      const double scalars[] = {s.time_, s.settings_.dt, s.settings_.skin,
                                s.settings_.local_damping, s.settings_.skin_radius_ratio};
      write_array(root, "scalars", scalars, 5, 1);
      const long long ints[] = {kFormatVersion, s.step_, s.particle_model_,
                                static_cast<long long>(s.models_.size()), s.next_body_id_,
                                s.last_sort_step_};
      write_array(root, "integers", ints, 6, 1);
      std::ostringstream rng;
      rng << s.rng_;
      write_string(root, "rng", rng.str());
      std::string names;
      for (const auto& m : s.models_) names += m->name() + ";";
      write_string(root, "contact_models", names);
    }
    {
      const hid_t g = make_group(root, "gravity");
      write_vec3(g, "direction", {s.gravity_.direction});
      std::vector<double> tab;
      for (const auto& [t, v] : s.gravity_.table) { tab.push_back(t); tab.push_back(v); }
      write_array(g, "table", tab.data(), s.gravity_.table.size(), 2);
      H5Gclose(g);
    }
    {
      const hid_t g = make_group(root, "templates");
      for (std::size_t k = 0; k < s.templates_.size(); ++k) {
        const BodyTemplate& t = s.templates_[k];
        const hid_t tg = make_group(g, std::to_string(k));
        write_vec3(tg, "local", t.local);
        write_vec(tg, "radius", t.radius);
        const double sc[] = {t.mass, t.volume, t.density};
        write_array(tg, "scalars", sc, 3, 1);
        write_vec3(tg, "inertia_com", {t.inertia, t.com});
        write_quat(tg, "principal", {t.principal});
        H5Gclose(tg);
      }
      H5Gclose(g);
    }
    {
      const hid_t g = make_group(root, "bodies");
      write_vec3(g, "x", s.body_x_);
      write_vec3(g, "v", s.body_v_);
      write_vec3(g, "L", s.body_l_);
      write_vec3(g, "w", s.body_w_);
      write_vec3(g, "f", s.body_f_);
      write_vec3(g, "t", s.body_t_);
      write_quat(g, "q", s.body_q_);
      write_vec(g, "m", s.body_m_);
      write_vec3(g, "inertia", s.body_i_);
      write_vec(g, "first", s.body_first_);
      write_vec(g, "count", s.body_count_);
      write_vec(g, "template", s.body_template_);
      write_vec(g, "fixed", s.body_fixed_);
      write_vec(g, "group", s.body_group_);
      write_vec(g, "id", s.body_id_);
      H5Gclose(g);
    }
    {
      const hid_t g = make_group(root, "spheres");
      write_vec3(g, "x", s.sph_x_);
      write_vec3(g, "v", s.sph_v_);
      write_vec3(g, "local", s.sph_local_);
      write_vec(g, "r", s.sph_r_);
      write_vec(g, "body", s.sph_body_);
      write_vec3(g, "x_ref", s.sph_x_ref_);
      H5Gclose(g);
    }
    {
      const hid_t g = make_group(root, "walls");
      for (std::size_t k = 0; k < s.walls_.size(); ++k) {
        const Wall& w = s.walls_[k];
        const hid_t wg = make_group(g, std::to_string(k));
        write_string(wg, "name", w.name);
        write_vec3(wg, "vectors", {w.center, w.e1, w.e2, w.velocity, w.force,
                                   w.displacement_since_build});
        const double sc[] = {w.half_a, w.half_b, w.servo.target_force, w.servo.relaxation,
                             w.servo.max_speed};
        write_array(wg, "scalars", sc, 5, 1);
        const int fl[] = {w.one_sided ? 1 : 0, w.model, w.servo.enabled ? 1 : 0, w.contacts};
        write_array(wg, "flags", fl, 4, 1);
        H5Gclose(wg);
      }
      H5Gclose(g);
    }
    {
      // Parallel bonds: parameter sets and the full state of every bond.
      const hid_t g = make_group(root, "bonds");
      std::vector<double> types;
      for (const auto& p : s.bond_types_)
        for (double v : {p.radius, p.radius_multiplier, p.kn, p.ks, p.tensile_strength, p.shear_strength})
          types.push_back(v);
      write_array(g, "types", types.data(), s.bond_types_.size(), 6);
      std::vector<double> damping;
      for (const auto& p : s.bond_types_) damping.push_back(p.damping);
      write_array(g, "type_damping", damping.data(), s.bond_types_.size(), 1);
      std::vector<long long> ints;
      std::vector<double> state;
      for (const auto& b : s.bonds_) {
        for (long long v : {static_cast<long long>(b.i), static_cast<long long>(b.j),
                            static_cast<long long>(b.type), b.broken ? 1LL : 0LL,
                            static_cast<long long>(b.broke_at_step)})
          ints.push_back(v);
        for (double v : {b.radius, b.fn, b.fs.x(), b.fs.y(), b.fs.z(), b.mt, b.mb.x(), b.mb.y(), b.mb.z()})
          state.push_back(v);
      }
      write_array(g, "ints", ints.data(), s.bonds_.size(), 5);
      write_array(g, "state", state.data(), s.bonds_.size(), 9);
      std::vector<double> lengths;
      for (const auto& b : s.bonds_) lengths.push_back(b.length);
      write_array(g, "lengths", lengths.data(), s.bonds_.size(), 1);
      H5Gclose(g);
    }
    {
      const hid_t g = make_group(root, "contacts");
      const NeighborList& nl = s.nl_;
      std::vector<Vec3> fs, mr;
      write_vec(g, "pi", nl.pi);
      write_vec(g, "pj", nl.pj);
      split_history(nl.ph, fs, mr);
      write_vec3(g, "pfs", fs);
      write_vec3(g, "pmr", mr);
      write_vec(g, "ws", nl.ws);
      write_vec(g, "ww", nl.ww);
      split_history(nl.wh, fs, mr);
      write_vec3(g, "wfs", fs);
      write_vec3(g, "wmr", mr);
      write_vec(g, "ptouch", nl.ptouch);
      write_vec(g, "wtouch", nl.wtouch);
      const int valid = s.nl_valid_ ? 1 : 0;
      write_array(g, "valid", &valid, 1, 1);
      H5Gclose(g);
    }
    {
      const hid_t g = make_group(root, "extras");
      std::vector<double> vals;
      std::string keys;
      for (const auto& [k, v] : extras.values) { keys += k + "\n"; vals.push_back(v); }
      write_string(g, "value_keys", keys);
      write_vec(g, "values", vals);
      std::string skeys, svals;
      for (const auto& [k, v] : extras.strings) { skeys += k + "\n"; svals += v + '\x1f'; }
      write_string(g, "string_keys", skeys);
      write_string(g, "strings", svals);
      const hid_t ag = make_group(g, "arrays");
      for (const auto& [k, v] : extras.arrays) write_vec(ag, k, v);
      H5Gclose(ag);
      H5Gclose(g);
    }
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  commit_file(tmp, path);
}

void Checkpoint::load(System& s, const std::string& path, CheckpointExtras* extras) {
  H5File f(path, false);
  const hid_t root = f.id();
  const std::string& file = f.path();
  const auto sc = read_array<double>(root, "scalars", 1, file);
  const auto in = read_array<long long>(root, "integers", 1, file);
  if (sc.size() < 4 || in.size() < 4 || in[0] != kFormatVersion)
    throw std::runtime_error("checkpoint '" + file + "': unknown format version");
  std::string names;
  for (const auto& m : s.models_) names += m->name() + ";";
  if (read_string(root, "contact_models", file) != names)
    throw std::runtime_error("checkpoint '" + file +
                             "': contact models differ from the ones set up (" + names + ")");
  s.time_ = sc[0];
  s.settings_.dt = sc[1];
  s.settings_.skin = sc[2];
  s.settings_.local_damping = sc[3];
  s.settings_.skin_radius_ratio = sc.size() > 4 ? sc[4] : 0.0;  // files before it: equal shares
  s.step_ = in[1];
  s.particle_model_ = static_cast<int>(in[2]);
  s.next_body_id_ = in.size() > 4 ? static_cast<int>(in[4]) : -1;  // -1: set below
  s.last_sort_step_ = in.size() > 5 ? in[5] : 0;
  {
    std::istringstream rng(read_string(root, "rng", file));
    rng >> s.rng_;
  }
  {
    const hid_t g = open_group(root, "gravity", file);
    s.gravity_.direction = read_vec3(g, "direction", file).at(0);
    const auto tab = read_array<double>(g, "table", 2, file);
    s.gravity_.table.clear();
    for (std::size_t k = 0; k + 1 < tab.size(); k += 2) s.gravity_.table.emplace_back(tab[k], tab[k + 1]);
    H5Gclose(g);
  }
  {
    const hid_t g = open_group(root, "templates", file);
    s.templates_.clear();
    s.template_axis_.clear();
    for (int k = 0; has_link(g, std::to_string(k)); ++k) {
      const hid_t tg = open_group(g, std::to_string(k), file);
      BodyTemplate t;
      t.local = read_vec3(tg, "local", file);
      t.radius = read_array<double>(tg, "radius", 1, file);
      const auto ts = read_array<double>(tg, "scalars", 1, file);
      t.mass = ts.at(0);
      t.volume = ts.at(1);
      t.density = ts.at(2);
      const auto ic = read_vec3(tg, "inertia_com", file);
      t.inertia = ic.at(0);
      t.com = ic.at(1);
      t.principal = read_quat(tg, "principal", file).at(0);
      s.push_template(t);
      H5Gclose(tg);
    }
    H5Gclose(g);
  }
  {
    const hid_t g = open_group(root, "bodies", file);
    s.body_x_ = read_vec3(g, "x", file);
    s.body_v_ = read_vec3(g, "v", file);
    s.body_l_ = read_vec3(g, "L", file);
    s.body_w_ = read_vec3(g, "w", file);
    s.body_f_ = read_vec3(g, "f", file);
    s.body_t_ = read_vec3(g, "t", file);
    s.body_q_ = read_quat(g, "q", file);
    s.body_m_ = read_array<double>(g, "m", 1, file);
    s.body_i_ = read_vec3(g, "inertia", file);
    s.body_first_ = read_array<int>(g, "first", 1, file);
    s.body_count_ = read_array<int>(g, "count", 1, file);
    s.body_template_ = read_array<int>(g, "template", 1, file);
    s.body_fixed_ = read_array<char>(g, "fixed", 1, file);
    if (has_link(g, "group"))
      s.body_group_ = read_array<int>(g, "group", 1, file);
    else  // written before body groups existed
      s.body_group_.assign(s.body_m_.size(), 0);
    if (has_link(g, "id")) {
      s.body_id_ = read_array<int>(g, "id", 1, file);
    } else {  // written before ids existed: ids are the indices
      s.body_id_.resize(s.body_m_.size());
      for (std::size_t b = 0; b < s.body_id_.size(); ++b) s.body_id_[b] = static_cast<int>(b);
    }
    if (s.next_body_id_ < 0) s.next_body_id_ = static_cast<int>(s.body_m_.size());
    H5Gclose(g);
  }
  {
    const hid_t g = open_group(root, "spheres", file);
    s.sph_x_ = read_vec3(g, "x", file);
    s.sph_v_ = read_vec3(g, "v", file);
    s.sph_local_ = read_vec3(g, "local", file);
    s.sph_r_ = read_array<double>(g, "r", 1, file);
    s.sph_body_ = read_array<int>(g, "body", 1, file);
    s.sph_x_ref_ = read_vec3(g, "x_ref", file);
    H5Gclose(g);
  }
  {
    const hid_t g = open_group(root, "walls", file);
    s.walls_.clear();
    for (int k = 0; has_link(g, std::to_string(k)); ++k) {
      const hid_t wg = open_group(g, std::to_string(k), file);
      Wall w;
      w.name = read_string(wg, "name", file);
      const auto v = read_vec3(wg, "vectors", file);
      w.center = v.at(0);
      w.e1 = v.at(1);
      w.e2 = v.at(2);
      w.velocity = v.at(3);
      w.force = v.at(4);
      w.displacement_since_build = v.at(5);
      const auto ws = read_array<double>(wg, "scalars", 1, file);
      w.half_a = ws.at(0);
      w.half_b = ws.at(1);
      w.servo.target_force = ws.at(2);
      w.servo.relaxation = ws.at(3);
      w.servo.max_speed = ws.at(4);
      const auto fl = read_array<int>(wg, "flags", 1, file);
      w.one_sided = fl.at(0) != 0;
      w.model = fl.at(1);
      w.servo.enabled = fl.at(2) != 0;
      w.contacts = fl.at(3);
      s.walls_.push_back(w);
      H5Gclose(wg);
    }
    H5Gclose(g);
  }
  s.bond_types_.clear();
  s.bonds_.clear();
  if (has_link(root, "bonds")) {
    const hid_t g = open_group(root, "bonds", file);
    const auto types = read_array<double>(g, "types", 6, file);
    for (std::size_t k = 0; k + 5 < types.size(); k += 6) {
      ParallelBondParameters p;
      p.radius = types[k];
      p.radius_multiplier = types[k + 1];
      p.kn = types[k + 2];
      p.ks = types[k + 3];
      p.tensile_strength = types[k + 4];
      p.shear_strength = types[k + 5];
      s.bond_types_.push_back(p);
    }
    // the types' damping (files before session 34 have none: undamped)
    if (has_link(g, "type_damping")) {
      const auto damping = read_array<double>(g, "type_damping", 1, file);
      if (damping.size() != s.bond_types_.size())
        throw std::runtime_error("checkpoint '" + file + "': inconsistent bond type arrays");
      for (std::size_t k = 0; k < damping.size(); ++k) s.bond_types_[k].damping = damping[k];
    }
    const auto ints = read_array<long long>(g, "ints", 5, file);
    const auto st = read_array<double>(g, "state", 9, file);
    if (ints.size() / 5 != st.size() / 9)
      throw std::runtime_error("checkpoint '" + file + "': inconsistent bond arrays");
    // the distance at each bond's last update (files before session 33 have none: 0, the
    // next update then takes v . n dt once)
    const auto lengths = has_link(g, "lengths") ? read_array<double>(g, "lengths", 1, file) : std::vector<double>();
    if (!lengths.empty() && lengths.size() != ints.size() / 5)
      throw std::runtime_error("checkpoint '" + file + "': inconsistent bond arrays");
    for (std::size_t k = 0; k < ints.size() / 5; ++k) {
      BondState b;
      b.i = static_cast<int>(ints[5 * k]);
      b.j = static_cast<int>(ints[5 * k + 1]);
      b.type = static_cast<int>(ints[5 * k + 2]);
      b.broken = ints[5 * k + 3] != 0;
      b.broke_at_step = static_cast<long>(ints[5 * k + 4]);
      const double* v = &st[9 * k];
      b.radius = v[0];
      b.fn = v[1];
      b.fs = Vec3(v[2], v[3], v[4]);
      b.mt = v[5];
      b.mb = Vec3(v[6], v[7], v[8]);
      b.length = lengths.empty() ? 0.0 : lengths[k];
      if (b.i < 0 || b.j < 0 || b.i >= static_cast<int>(s.sph_r_.size()) ||
          b.j >= static_cast<int>(s.sph_r_.size()) || b.type < 0 ||
          b.type >= static_cast<int>(s.bond_types_.size()))
        throw std::runtime_error("checkpoint '" + file + "': a bond refers to an unknown sphere or type");
      s.bonds_.push_back(b);
    }
    H5Gclose(g);
  }
  {
    const hid_t g = open_group(root, "contacts", file);
    NeighborList nl;
    nl.pi = read_array<int>(g, "pi", 1, file);
    nl.pj = read_array<int>(g, "pj", 1, file);
    nl.ph = join_history(read_vec3(g, "pfs", file), read_vec3(g, "pmr", file));
    nl.ws = read_array<int>(g, "ws", 1, file);
    nl.ww = read_array<int>(g, "ww", 1, file);
    nl.wh = join_history(read_vec3(g, "wfs", file), read_vec3(g, "wmr", file));
    reset_contact_outputs(nl);
    nl.ptouch = read_array<unsigned char>(g, "ptouch", 1, file);
    nl.wtouch = read_array<unsigned char>(g, "wtouch", 1, file);
    if (nl.ptouch.size() != nl.pi.size() || nl.wtouch.size() != nl.ws.size() ||
        nl.ph.size() != nl.pi.size() || nl.wh.size() != nl.ws.size())
      throw std::runtime_error("checkpoint '" + file + "': inconsistent contact lists");
    // The list and its rebuild reference are restored as they were, so the run goes on
    // with the same list (and the same rebuild steps) as an uninterrupted one.
    s.nl_ = std::move(nl);
    s.nl_valid_ = read_array<int>(g, "valid", 1, file).at(0) != 0;
    H5Gclose(g);
  }
  if (extras) {
    const hid_t g = open_group(root, "extras", file);
    extras->values.clear();
    extras->strings.clear();
    std::istringstream keys(read_string(g, "value_keys", file));
    const auto vals = read_array<double>(g, "values", 1, file);
    std::string key;
    for (std::size_t k = 0; std::getline(keys, key) && k < vals.size(); ++k) extras->values[key] = vals[k];
    std::istringstream skeys(read_string(g, "string_keys", file));
    std::istringstream svals(read_string(g, "strings", file));
    std::string val;
    while (std::getline(skeys, key) && std::getline(svals, val, '\x1f')) extras->strings[key] = val;
    extras->arrays.clear();
    const hid_t ag = open_group(g, "arrays", file);
    hsize_t n = 0;
    H5Gget_num_objs(ag, &n);
    for (hsize_t k = 0; k < n; ++k) {
      char name[256];
      H5Gget_objname_by_idx(ag, k, name, sizeof(name));
      extras->arrays[name] = read_array<double>(ag, name, 1, file);
    }
    H5Gclose(ag);
    H5Gclose(g);
  }
}

}  // namespace bg::dem
