#pragma once
// Internals of segment/components.hpp: the flood fill as templates over the predicate,
// so the region modes (navigable_region.cpp) run it on plain lambdas without a
// std::function call per voxel. Same contract as components.hpp.

#include <algorithm>
#include <deque>
#include <stdexcept>
#include <vector>

#include "skelnav/segment/components.hpp"

namespace skelnav::detail {


struct Offset {
  int64_t di, dj, dk, linear;
};

inline std::vector<Offset> neighbour_offsets(const Geometry& g, int connectivity) {
  if (connectivity != 6 && connectivity != 26) throw std::invalid_argument("connectivity must be 6 or 26");
  std::vector<Offset> out;
  for (int64_t dk = -1; dk <= 1; ++dk)
    for (int64_t dj = -1; dj <= 1; ++dj)
      for (int64_t di = -1; di <= 1; ++di) {
        const int64_t order = (di != 0) + (dj != 0) + (dk != 0);
        if (order == 0 || (connectivity == 6 && order > 1)) continue;
        out.push_back({di, dj, dk, di + g.dims[0] * (dj + g.dims[1] * dk)});
      }
  return out;
}

class Bits {
 public:
  explicit Bits(int64_t n) : words_(static_cast<size_t>((n + 63) / 64), 0) {}
  bool test(int64_t i) const { return (words_[static_cast<size_t>(i >> 6)] >> (i & 63)) & 1u; }
  void set(int64_t i) { words_[static_cast<size_t>(i >> 6)] |= uint64_t{1} << (i & 63); }

 private:
  std::vector<uint64_t> words_;
};

// Breadth-first flood from `seed` (already marked), calling visit(linear) for every
// voxel of the component (seed included) in BFS order; push/pop through `queue`.
template <class Pred, class Queue, class Visit>
int64_t flood(const Geometry& g, const Pred& selected, const std::vector<Offset>& offsets, Bits& seen,
              int64_t seed, Queue& queue, Visit&& visit) {
  int64_t tested = 0;
  const int64_t nx = g.dims[0], ny = g.dims[1], nz = g.dims[2];
  queue.push_back(seed);
  while (!queue.empty()) {
    const int64_t l = queue.front();
    queue.pop_front();
    visit(l);
    const int64_t i = l % nx, j = (l / nx) % ny, k = l / (nx * ny);
    const bool interior = i > 0 && j > 0 && k > 0 && i < nx - 1 && j < ny - 1 && k < nz - 1;
    for (const Offset& o : offsets) {
      if (!interior) {
        const int64_t a = i + o.di, b = j + o.dj, c = k + o.dk;
        if (a < 0 || b < 0 || c < 0 || a >= nx || b >= ny || c >= nz) continue;
      }
      const int64_t n = l + o.linear;
      if (seen.test(n)) continue;
      ++tested;
      if (!selected(n)) continue;
      seen.set(n);
      queue.push_back(n);
    }
  }
  return tested;
}

// A vector used as a FIFO without freeing: the component's indices stay in it.
struct KeepingQueue {
  std::vector<int64_t>& items;
  size_t head = 0;
  void push_back(int64_t v) { items.push_back(v); }
  bool empty() const { return head == items.size(); }
  int64_t front() const { return items[head]; }
  void pop_front() { ++head; }
};

struct Stats {
  ComponentReport r;
  const Geometry& g;
  explicit Stats(const Geometry& geometry, const Index3& first) : g(geometry) {
    r.first_ijk = first;
    r.min_ijk = first;
    r.max_ijk = first;
  }
  void add(int64_t l) {
    const Index3 p = g.ijk_of(l);
    ++r.voxels;
    for (int a = 0; a < 3; ++a) {
      r.min_ijk[a] = std::min(r.min_ijk[a], p[a]);
      r.max_ijk[a] = std::max(r.max_ijk[a], p[a]);
      if (p[a] == 0 || p[a] == g.dims[a] - 1) r.touches_border = true;
    }
  }
  ComponentReport done() {
    r.volume_ml = static_cast<double>(r.voxels) * g.spacing_mm.x * g.spacing_mm.y * g.spacing_mm.z / 1000.0;
    return r;
  }
};


template <class Pred>
std::vector<ComponentReport> label_components(const Geometry& g, const Pred& selected, int connectivity) {
  const std::vector<Offset> offsets = neighbour_offsets(g, connectivity);
  Bits seen(g.voxel_count());
  std::vector<ComponentReport> out;
  std::deque<int64_t> queue;
  const int64_t n = g.voxel_count();
  for (int64_t l = 0; l < n; ++l) {
    if (seen.test(l) || !selected(l)) continue;
    seen.set(l);
    Stats stats(g, g.ijk_of(l));
    flood(g, selected, offsets, seen, l, queue, [&](int64_t v) { stats.add(v); });
    ComponentReport r = stats.done();
    r.label = static_cast<int64_t>(out.size()) + 1;
    out.push_back(r);
  }
  return out;
}

template <class Pred>
FloodResult flood_component(const Geometry& g, const Pred& selected, int connectivity, const Index3& seed_ijk) {
  const std::vector<Offset> offsets = neighbour_offsets(g, connectivity);
  FloodResult result;
  result.report.first_ijk = seed_ijk;
  if (!g.contains(seed_ijk)) return result;
  const int64_t seed = g.linear_index(seed_ijk);
  result.voxels_tested = 1;
  if (!selected(seed)) return result;
  Bits seen(g.voxel_count());
  seen.set(seed);
  Stats stats(g, seed_ijk);
  KeepingQueue queue{result.linear_indices};
  result.voxels_tested += flood(g, selected, offsets, seen, seed, queue, [&](int64_t v) { stats.add(v); });
  result.report = stats.done();
  std::sort(result.linear_indices.begin(), result.linear_indices.end());
  return result;
}

}  // namespace skelnav::detail
