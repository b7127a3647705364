#include "neighbor_list.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace bg::dem {

namespace {

struct CellGrid {
  Vec3 lo;
  double h = 1.0;
  int nx = 1, ny = 1, nz = 1;
  std::vector<int> start, items;  // CSR: spheres per cell in ascending index

  int coord(double v, double l, int n) const {
    int c = static_cast<int>(std::floor((v - l) / h));
    return std::clamp(c, 0, n - 1);
  }
  int cell_of(const Vec3& p) const {
    return (coord(p.z(), lo.z(), nz) * ny + coord(p.y(), lo.y(), ny)) * nx +
           coord(p.x(), lo.x(), nx);
  }
};

/// Cell geometry covering the points x[idx] with cells of side at least h (fewer,
/// larger cells when that would give more than a few cells per sphere).
CellGrid grid_geometry(const std::vector<Vec3>& x, const std::vector<int>& idx, double h) {
  CellGrid g;
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  for (int i : idx) {
    lo = lo.cwiseMin(x[i]);
    hi = hi.cwiseMax(x[i]);
  }
  if (idx.empty()) lo = hi = Vec3::Zero();
  g.lo = lo;
  g.h = std::max(h, 1e-12);
  const Vec3 ext = hi - lo;
  auto dim = [&](double e) { return std::max(1, static_cast<int>(e / g.h) + 1); };
  g.nx = dim(ext.x());
  g.ny = dim(ext.y());
  g.nz = dim(ext.z());
  // Cap the cell count at a few per sphere (sparse, widely spread systems).
  while (static_cast<double>(g.nx) * g.ny * g.nz > 8.0 * idx.size() + 64) {
    g.h *= 1.5;
    g.nx = dim(ext.x());
    g.ny = dim(ext.y());
    g.nz = dim(ext.z());
  }
  return g;
}

/// Bins the spheres idx (ascending) into g's cells: each cell lists them in ascending index.
void bin(CellGrid& g, const std::vector<Vec3>& x, const std::vector<int>& idx) {
  const int ncell = g.nx * g.ny * g.nz;
  std::vector<int> cell(idx.size());
  g.start.assign(ncell + 1, 0);
  for (std::size_t k = 0; k < idx.size(); ++k) {
    cell[k] = g.cell_of(x[idx[k]]);
    ++g.start[cell[k] + 1];
  }
  for (int c = 0; c < ncell; ++c) g.start[c + 1] += g.start[c];
  g.items.resize(idx.size());
  std::vector<int> fill(g.start.begin(), g.start.end() - 1);
  for (std::size_t k = 0; k < idx.size(); ++k) g.items[fill[cell[k]]++] = idx[k];
}

/// Carries the history and the touching flag of persisting contacts to the new list.
template <class Key>
void transfer_history(const std::vector<Key>& old_keys, const std::vector<ContactHistory>& old_h,
                      const std::vector<unsigned char>& old_touch,
                      const std::vector<Key>& new_keys, std::vector<ContactHistory>& new_h,
                      std::vector<unsigned char>& new_touch) {
  new_h.assign(new_keys.size(), ContactHistory{});
  new_touch.assign(new_keys.size(), 0);
  std::size_t a = 0;
  for (std::size_t b = 0; b < new_keys.size() && a < old_keys.size(); ++b) {
    while (a < old_keys.size() && old_keys[a] < new_keys[b]) ++a;
    if (a < old_keys.size() && old_keys[a] == new_keys[b]) {
      new_h[b] = old_h[a];
      if (a < old_touch.size()) new_touch[b] = old_touch[a];
    }
  }
}

}  // namespace

void build_neighbor_list(const NeighborBuildInput& in, NeighborList& nl) {
  const auto& x = *in.x;
  const auto& r = *in.r;
  const auto& body = *in.body;
  const auto& walls = *in.walls;
  const int n = static_cast<int>(x.size());
  const double skin = in.skin, ratio = in.skin_radius_ratio;

  // Old keys, for the history transfer.
  std::vector<std::pair<int, int>> old_pairs(nl.pi.size()), old_wall(nl.ws.size());
  for (std::size_t p = 0; p < nl.pi.size(); ++p) old_pairs[p] = {nl.pi[p], nl.pj[p]};
  for (std::size_t c = 0; c < nl.ws.size(); ++c) old_wall[c] = {nl.ws[c], nl.ww[c]};
  std::vector<ContactHistory> old_ph = std::move(nl.ph), old_wh = std::move(nl.wh);
  std::vector<unsigned char> old_pt = std::move(nl.ptouch), old_wt = std::move(nl.wtouch);

  std::vector<std::pair<int, int>> pairs, wpairs;
  if (n > 0) {
    // Two radius classes when the sizes are far apart (a bonded grid's 1 mm balls among
    // 17 mm ballast balls): "large" spheres binned in cells sized by the largest pair
    // cut, "small" ones (r < rmax / 4) in those and in cells sized by the largest
    // small-small cut, so a small sphere tests its small neighbours in a few mm-sized
    // cells instead of the hundreds of small balls in a ballast-sized cell. A pair
    // (i, j > i) is found by i's scan of j's class: once, and i's list comes out sorted.
    double rmax = 0.0;
    for (int i = 0; i < n; ++i) rmax = std::max(rmax, r[i]);
    const double split = 0.25 * rmax;
    std::vector<int> every(n), large, small;
    for (int i = 0; i < n; ++i) {
      every[i] = i;
      (r[i] < split ? small : large).push_back(i);
    }
    const bool two = !small.empty();  // (the largest sphere is always "large")
    // Coarse cells: side >= r_i + r_j + h_i + h_j for any pair (shares <= skin / 2).
    CellGrid coarse_l = grid_geometry(x, every, 2.0 * rmax + skin);
    CellGrid coarse_s = coarse_l, fine;
    bin(coarse_l, x, large);
    if (two) {
      bin(coarse_s, x, small);
      double cut_ss = 0.0;  // half the largest small-small cut
      for (int i : small) cut_ss = std::max(cut_ss, r[i] + skin_share(skin, ratio, r[i]));
      fine = grid_geometry(x, small, 2.0 * cut_ss);
      bin(fine, x, small);
    }
    const int threads = std::max(1, in.threads);
    std::vector<std::vector<std::pair<int, int>>> part(threads), wpart(threads);
#pragma omp parallel num_threads(threads)
    {
      const int tid = omp_get_thread_num();
      auto& mine = part[tid];
      auto& wmine = wpart[tid];
      std::vector<int> js;
      // Candidates j > i of i among the spheres binned in g.
      auto scan = [&](const CellGrid& g, int i, double hi) {
        if (g.items.empty()) return;
        const int cx = g.coord(x[i].x(), g.lo.x(), g.nx);
        const int cy = g.coord(x[i].y(), g.lo.y(), g.ny);
        const int cz = g.coord(x[i].z(), g.lo.z(), g.nz);
        for (int dz = -1; dz <= 1; ++dz) {
          const int z = cz + dz;
          if (z < 0 || z >= g.nz) continue;
          for (int dy = -1; dy <= 1; ++dy) {
            const int y = cy + dy;
            if (y < 0 || y >= g.ny) continue;
            for (int dx = -1; dx <= 1; ++dx) {
              const int xx = cx + dx;
              if (xx < 0 || xx >= g.nx) continue;
              const int c = (z * g.ny + y) * g.nx + xx;
              for (int k = g.start[c]; k < g.start[c + 1]; ++k) {
                const int j = g.items[k];
                if (j <= i || body[j] == body[i]) continue;
                const double cut = r[i] + r[j] + (hi + skin_share(skin, ratio, r[j]));  // equal shares: skin
                if ((x[j] - x[i]).squaredNorm() < cut * cut) js.push_back(j);
              }
            }
          }
        }
      };
#pragma omp for schedule(static)
      for (int i = 0; i < n; ++i) {
        js.clear();
        const double hi = skin_share(skin, ratio, r[i]);
        scan(coarse_l, i, hi);
        if (two) scan(r[i] < split ? fine : coarse_s, i, hi);
        std::sort(js.begin(), js.end());
        for (int j : js) mine.emplace_back(i, j);
        for (int w = 0; w < static_cast<int>(walls.size()); ++w)
          if (walls[w].distance(x[i]) < r[i] + 2.0 * hi) wmine.emplace_back(i, w);
      }
    }
    for (int t = 0; t < threads; ++t) {
      pairs.insert(pairs.end(), part[t].begin(), part[t].end());
      wpairs.insert(wpairs.end(), wpart[t].begin(), wpart[t].end());
    }
  }

  const std::size_t np = pairs.size(), nw = wpairs.size();
  nl.pi.resize(np);
  nl.pj.resize(np);
  for (std::size_t p = 0; p < np; ++p) {
    nl.pi[p] = pairs[p].first;
    nl.pj[p] = pairs[p].second;
  }
  nl.ws.resize(nw);
  nl.ww.resize(nw);
  for (std::size_t c = 0; c < nw; ++c) {
    nl.ws[c] = wpairs[c].first;
    nl.ww[c] = wpairs[c].second;
  }
  reset_contact_outputs(nl);
  transfer_history(old_pairs, old_ph, old_pt, pairs, nl.ph, nl.ptouch);
  transfer_history(old_wall, old_wh, old_wt, wpairs, nl.wh, nl.wtouch);
}

void reset_contact_outputs(NeighborList& nl) {
  const std::size_t np = nl.pi.size(), nw = nl.ws.size();
  nl.pf.resize(np);
  nl.ptouch.assign(np, 0);
  nl.pfn.assign(np, 0.0);
  nl.wf.resize(nw);
  nl.wtouch.assign(nw, 0);
  nl.wfn.assign(nw, 0.0);
}

std::vector<std::pair<int, int>> brute_force_pairs(const std::vector<Vec3>& x,
                                                   const std::vector<double>& r,
                                                   const std::vector<int>& body,
                                                   double skin, double skin_radius_ratio) {
  std::vector<std::pair<int, int>> out;
  const int n = static_cast<int>(x.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      if (body[i] == body[j]) continue;
      const double cut = r[i] + r[j] + skin_share(skin, skin_radius_ratio, r[i]) +
                         skin_share(skin, skin_radius_ratio, r[j]);
      if ((x[j] - x[i]).squaredNorm() < cut * cut) out.emplace_back(i, j);
    }
  return out;
}

namespace {
/// Sorts list entries by the key (a, b), the history and touching flags moved along.
void sort_entries(std::vector<int>& a, std::vector<int>& b, std::vector<ContactHistory>& h,
                  std::vector<unsigned char>& touch) {
  const std::size_t n = a.size();
  std::vector<int> order(n);
  for (std::size_t k = 0; k < n; ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(), [&](int x, int y) {
    return std::make_pair(a[x], b[x]) < std::make_pair(a[y], b[y]);
  });
  auto permute = [&](auto& v) {
    auto old = v;
    for (std::size_t k = 0; k < n; ++k) v[k] = old[order[k]];
  };
  permute(a);
  permute(b);
  permute(h);
  permute(touch);
}
}  // namespace

void remap_neighbor_list(const std::vector<int>& new_index, NeighborList& nl) {
  nl.ptouch.resize(nl.pi.size(), 0);
  nl.wtouch.resize(nl.ws.size(), 0);
  bool sorted = true;
  std::size_t k = 0;
  for (std::size_t p = 0; p < nl.pi.size(); ++p) {
    int a = new_index[nl.pi[p]], b = new_index[nl.pj[p]];
    if (a < 0 || b < 0) continue;
    ContactHistory h = nl.ph[p];
    if (a > b) {  // i and j trade places: the history is stored as seen from i
      std::swap(a, b);
      h.fs = -h.fs;
      h.mr = -h.mr;
    }
    if (k > 0 && std::make_pair(nl.pi[k - 1], nl.pj[k - 1]) > std::make_pair(a, b)) sorted = false;
    nl.pi[k] = a;
    nl.pj[k] = b;
    nl.ph[k] = h;
    nl.ptouch[k] = nl.ptouch[p];
    ++k;
  }
  nl.pi.resize(k);
  nl.pj.resize(k);
  nl.ph.resize(k);
  nl.ptouch.resize(k);
  if (!sorted) sort_entries(nl.pi, nl.pj, nl.ph, nl.ptouch);
  sorted = true;
  k = 0;
  for (std::size_t c = 0; c < nl.ws.size(); ++c) {
    const int a = new_index[nl.ws[c]];
    if (a < 0) continue;
    if (k > 0 && std::make_pair(nl.ws[k - 1], nl.ww[k - 1]) > std::make_pair(a, nl.ww[c]))
      sorted = false;
    nl.ws[k] = a;
    nl.ww[k] = nl.ww[c];
    nl.wh[k] = nl.wh[c];
    nl.wtouch[k] = nl.wtouch[c];
    ++k;
  }
  nl.ws.resize(k);
  nl.ww.resize(k);
  nl.wh.resize(k);
  nl.wtouch.resize(k);
  if (!sorted) sort_entries(nl.ws, nl.ww, nl.wh, nl.wtouch);
}

}  // namespace bg::dem
