#include "rib_contact.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <omp.h>

#include "common/omp_team.hpp"

namespace bg::coupling {

namespace {
constexpr double kPi = 3.14159265358979323846;

// The element's frame: e1 along the chord, e2 across (orthogonalised), e3 = e1 x e2.
void frame(const RibElement& e, Vec3& e1, Vec3& e2, Vec3& e3, double& L) {
  const Vec3 d = e.x2 - e.x1;
  L = d.norm();
  e1 = d / L;
  e2 = e.across - e.across.dot(e1) * e1;
  if (e2.norm() < 1e-12 * std::max(1.0, e.across.norm())) {  // degenerate: any normal
    e2 = std::abs(e1.z()) < 0.9 ? Vec3::UnitZ().cross(e1) : Vec3::UnitX().cross(e1);
  }
  e2.normalize();
  e3 = e1.cross(e2);
}

struct Candidate {
  int element;
  double overlap, xi;
  Vec3 normal, point;
};
}  // namespace

double element_overlap(const RibElement& e, const Vec3& x, double r, Vec3& normal, Vec3& point, double& xi) {
  Vec3 e1, e2, e3;
  double L;
  frame(e, e1, e2, e3, L);
  const Vec3 c = 0.5 * (e.x1 + e.x2);
  const Vec3 d = x - c;
  const double half[3] = {0.5 * L, 0.5 * e.width, 0.5 * e.depth};
  const Vec3 axes[3] = {e1, e2, e3};
  double l[3], q[3];
  bool inside = true;
  for (int k = 0; k < 3; ++k) {
    l[k] = d.dot(axes[k]);
    q[k] = std::clamp(l[k], -half[k], half[k]);
    if (std::abs(l[k]) >= half[k]) inside = false;
  }
  xi = L > 0 ? (q[0] + half[0]) / L : 0.5;
  if (!inside) {
    const Vec3 qv = c + q[0] * e1 + q[1] * e2 + q[2] * e3;
    const Vec3 gap = x - qv;
    const double dist = gap.norm();
    point = qv;
    normal = dist > 0 ? Vec3(gap / dist) : e3;
    return r - dist;
  }
  // centre inside the box: out through the nearest face
  int k = 0;
  double depth = half[0] - std::abs(l[0]);
  for (int j = 1; j < 3; ++j)
    if (half[j] - std::abs(l[j]) < depth) {
      depth = half[j] - std::abs(l[j]);
      k = j;
    }
  const double sgn = l[k] >= 0 ? 1.0 : -1.0;
  normal = sgn * axes[k];
  point = x + depth * normal;
  return r + depth;
}

std::uint64_t RibHistory::key(int body_id, int sphere_in_body, int surface) {
  return (static_cast<std::uint64_t>(body_id) << 32) | (static_cast<std::uint64_t>(sphere_in_body) << 24) |
         static_cast<std::uint64_t>(surface);
}

const dem::ContactHistory* RibHistory::find(std::uint64_t key) const {
  const auto it = std::lower_bound(items_.begin(), items_.end(), key,
                                   [](const Item& a, std::uint64_t k) { return a.first < k; });
  return it != items_.end() && it->first == key ? &it->second : nullptr;
}

void RibHistory::set(std::uint64_t key, const dem::ContactHistory& h) {
  const auto it = std::lower_bound(items_.begin(), items_.end(), key,
                                   [](const Item& a, std::uint64_t k) { return a.first < k; });
  if (it != items_.end() && it->first == key) it->second = h;
  else items_.insert(it, {key, h});
}

void RibHistory::assign_unsorted(std::vector<Item>& items) {
  std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.first < b.first; });
  items_.clear();
  for (const Item& it : items)
    if (!items_.empty() && items_.back().first == it.first) items_.back().second = it.second;  // the last stays
    else items_.push_back(it);
}

RibContact::RibContact(std::unique_ptr<dem::ContactModel> law, const RibContactSettings& s)
    : law_(std::move(law)), settings_(s) {
  if (!law_) throw std::invalid_argument("rib contact: a contact law is required");
  if (!(s.merge_angle_deg >= 0 && s.merge_angle_deg < 90))
    throw std::invalid_argument("rib contact: merge angle must be in [0, 90) degrees");
}

void RibContact::find_candidates(const dem::System& sys, const std::vector<RibElement>& elements, double margin) {
  candidates_ready_ = true;
  cand_start_.assign(1, 0);
  cand_items_.clear();
  const auto& sx = sys.sphere_position();
  const auto& sr = sys.sphere_radius();
  const std::size_t ns = sx.size();
  double rmax = 0.0;
  for (double r : sr) rmax = std::max(rmax, r);
  // inflated element boxes binned on a uniform grid
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  double mean_len = 0.0;
  int n_active = 0;
  std::vector<Vec3> blo(elements.size()), bhi(elements.size());
  for (std::size_t k = 0; k < elements.size(); ++k) {
    const RibElement& e = elements[k];
    if (!e.active) continue;
    const double pad = 0.5 * std::hypot(e.width, e.depth) + rmax + margin;
    blo[k] = e.x1.cwiseMin(e.x2) - Vec3::Constant(pad);
    bhi[k] = e.x1.cwiseMax(e.x2) + Vec3::Constant(pad);
    lo = lo.cwiseMin(blo[k]);
    hi = hi.cwiseMax(bhi[k]);
    mean_len += (e.x2 - e.x1).norm();
    ++n_active;
  }
  cand_start_.assign(ns + 1, 0);
  if (n_active == 0 || ns == 0) return;
  mean_len /= n_active;
  double h = std::max(2.0 * rmax, mean_len);
  int dims[3];
  for (;;) {
    long total = 1;
    for (int k = 0; k < 3; ++k) {
      dims[k] = std::max(1, static_cast<int>(std::ceil((hi[k] - lo[k]) / h)));
      total *= dims[k];
    }
    if (total <= 4000000) break;
    h *= 2.0;
  }
  const long ncell = static_cast<long>(dims[0]) * dims[1] * dims[2];
  auto cell_of = [&](const Vec3& x, int c[3]) {
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(static_cast<int>((x[k] - lo[k]) / h), 0, dims[k] - 1);
  };
  auto index = [&](int i, int j, int k) { return (static_cast<long>(k) * dims[1] + j) * dims[0] + i; };
  cell_start_.assign(ncell + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<int> fill;
    if (pass == 1) {
      for (long c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
      cell_items_.assign(cell_start_[ncell], 0);
      fill.assign(cell_start_.begin(), cell_start_.end() - 1);
    }
    for (std::size_t e = 0; e < elements.size(); ++e) {
      if (!elements[e].active) continue;
      int a[3], b[3];
      cell_of(blo[e], a);
      cell_of(bhi[e], b);
      for (int k = a[2]; k <= b[2]; ++k)
        for (int j = a[1]; j <= b[1]; ++j)
          for (int i = a[0]; i <= b[0]; ++i) {
            const long c = index(i, j, k);
            if (pass == 0) ++cell_start_[c + 1];
            else cell_items_[fill[c]++] = static_cast<int>(e);
          }
    }
  }
  // per sphere: the elements whose inflated box holds its centre (the box was inflated
  // by the largest radius; here the sphere's own radius + margin decides)
  for (std::size_t s = 0; s < ns; ++s) {
    const Vec3& x = sx[s];
    if (!((x.array() < lo.array()).any() || (x.array() > hi.array()).any())) {
      int c[3];
      cell_of(x, c);
      const long cell = index(c[0], c[1], c[2]);
      const Vec3 pad = Vec3::Constant(rmax - sr[s]);
      for (int q = cell_start_[cell]; q < cell_start_[cell + 1]; ++q) {
        const int e = cell_items_[q];
        if (!(((x - (blo[e] + pad)).array() >= 0).all() && (((bhi[e] - pad) - x).array() >= 0).all())) continue;
        Vec3 n, pt;
        double xi;
        if (element_overlap(elements[e], x, sr[s] + margin, n, pt, xi) > 0) cand_items_.push_back(e);
      }
    }
    cand_start_[s + 1] = static_cast<int>(cand_items_.size());
    // the history keys of the candidate contacts are in range (checked here, outside the
    // contact threads)
    if (cand_start_[s + 1] != cand_start_[s]) {
      const int b = sys.sphere_body()[s];
      if (sys.body_id()[b] < 0 || s - sys.body_first_sphere()[b] > 255)
        throw std::out_of_range("rib contact: a history key needs a body id >= 0 and at most 256 spheres in a body");
      for (int q = cand_start_[s]; q < cand_start_[s + 1]; ++q)
        if (elements[cand_items_[q]].surface < 0 || elements[cand_items_[q]].surface >= (1 << 24))
          throw std::out_of_range("rib contact: contact surface " + std::to_string(elements[cand_items_[q]].surface) +
                                  " of element " + std::to_string(cand_items_[q]) + " is not in [0, 2^24)");
    }
  }
}

void RibContact::compute(const dem::System& sys, const std::vector<RibElement>& elements, int n_nodes, double dt,
                         std::vector<Vec3>& f, std::vector<Vec3>& t, std::vector<Vec3>& node_f,
                         std::vector<Vec3>& node_m) {
  node_f.assign(n_nodes, Vec3::Zero());
  node_m.assign(n_nodes, Vec3::Zero());
  contacts_.clear();
  const auto& sx = sys.sphere_position();
  const auto& sr = sys.sphere_radius();
  const std::size_t ns = sx.size();
  if (!candidates_ready_ || cand_start_.size() != ns + 1) find_candidates(sys, elements, 0.0);
  if (!keep_candidates_) candidates_ready_ = false;  // one use unless kept
  // ---- narrow phase, merging, law, reactions ----------------------------------------
  // Per sphere in parallel (the histories of the last step only read); the threads'
  // results, each a contiguous run of the spheres (static schedule), are then applied in
  // sphere order: bitwise the serial result for any thread count.
  const double cos_merge = std::cos(settings_.merge_angle_deg * kPi / 180.0);
  const auto& sv = sys.sphere_velocity();
  const auto& body = sys.sphere_body();
  const auto& bw = sys.body_omega();
  const auto& bm = sys.body_mass();
  const auto& bi = sys.body_inertia();
  const auto& bid = sys.body_id();
  const auto& first = sys.body_first_sphere();
  touched_.clear();
  for (std::size_t s = 0; s < ns; ++s)
    if (cand_start_[s] != cand_start_[s + 1]) touched_.push_back(static_cast<int>(s));
  const int na = static_cast<int>(touched_.size());
  const int nt = std::max(1, std::min(sys.settings().threads, na / 16 + 1));
  hits_.resize(nt);
  for (auto& part : hits_) part.clear();  // (a team smaller than asked leaves some empty)
  omp_team(nt, [&] {
    std::vector<Hit>& out = hits_[omp_get_thread_num()];
    std::vector<Candidate> cand;
    std::vector<char> taken;
#pragma omp for schedule(static)
    for (int i = 0; i < na; ++i) {
      const int s = touched_[i];
      const Vec3& x = sx[s];
      cand.clear();
      for (int q = cand_start_[s]; q < cand_start_[s + 1]; ++q) {
        const int e = cand_items_[q];
        Candidate k;
        k.element = e;
        k.overlap = element_overlap(elements[e], x, sr[s], k.normal, k.point, k.xi);
        if (k.overlap > 0) cand.push_back(k);
      }
      if (cand.empty()) continue;
      // deepest first; ties by element index, so that the order (and the sums) do not
      // depend on the order in which the broad phase listed the candidates
      std::sort(cand.begin(), cand.end(), [](const Candidate& a, const Candidate& b) {
        return a.overlap != b.overlap ? a.overlap > b.overlap : a.element < b.element;
      });
      taken.assign(cand.size(), 0);
      const int b = body[s];
      auto key_of = [&](int surface) { return RibHistory::key(bid[b], s - first[b], surface); };
      for (std::size_t a = 0; a < cand.size(); ++a) {
        if (taken[a]) continue;
        const Candidate& k = cand[a];
        // the shallower candidates this one stands for (same face seen by neighbours);
        // the first of them with a history hands it on when the sphere slides across a
        // junction onto another surface (the spring moves with it)
        const dem::ContactHistory* from = nullptr;
        for (std::size_t o = a + 1; o < cand.size(); ++o)
          if (!taken[o] && cand[o].normal.dot(k.normal) > cos_merge && (cand[o].point - k.point).norm() < sr[s]) {
            taken[o] = 1;
            if (!from) from = history_.find(key_of(elements[cand[o].element].surface));
          }
        const RibElement& e = elements[k.element];
        Hit h;
        h.key = key_of(e.surface);
        if (const dem::ContactHistory* it = history_.find(h.key)) h.hist = *it;
        else if (from) h.hist = *from;
        const double N1 = 1.0 - k.xi, N2 = k.xi;
        const Vec3 axis = N1 * e.x1 + N2 * e.x2;
        const Vec3 w_rib = N1 * e.w1 + N2 * e.w2;
        const Vec3 v_rib = N1 * e.v1 + N2 * e.v2 + w_rib.cross(k.point - axis);
        dem::ContactKinematics kin;
        kin.n = -k.normal;  // from the sphere towards the rib
        kin.overlap = k.overlap;
        kin.v_rel = sv[s] + bw[b].cross(k.point - x) - v_rib;
        kin.w_rel = bw[b] - w_rib;
        kin.m_eff = bm[b];
        kin.i_eff = bi[b].minCoeff() + bm[b] * sr[s] * sr[s];
        kin.r_eff = sr[s];
        kin.dt = dt;
        dem::ContactResult res;
        law_->compute(kin, h.hist, res);
        h.torque = (k.point - x).cross(res.force) + res.moment;
        const Vec3 fr = -res.force;
        const Vec3 mr = (k.point - axis).cross(fr) - res.moment;
        h.n1 = e.n1;
        h.n2 = e.n2;
        h.f1 = N1 * fr;
        h.f2 = N2 * fr;
        h.m1 = N1 * mr;
        h.m2 = N2 * mr;
        h.record = {s, k.element, k.point, k.normal, res.force, k.overlap};
        out.push_back(h);
      }
    }
  });
  std::vector<RibHistory::Item>& next = next_history_;
  next.clear();
  for (const std::vector<Hit>& part : hits_)
    for (const Hit& h : part) {
      const int s = h.record.sphere;
      next.push_back({h.key, h.hist});
      f[s] += h.record.force;
      t[s] += h.torque;
      node_f[h.n1] += h.f1;
      node_f[h.n2] += h.f2;
      node_m[h.n1] += h.m1;
      node_m[h.n2] += h.m2;
      contacts_.push_back(h.record);
    }
  history_.assign_unsorted(next);
}

}  // namespace bg::coupling
