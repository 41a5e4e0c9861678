#include "skelnav/segment/slab_components.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace skelnav {

SlabComponents::SlabComponents(const Geometry& scan, int connectivity) : scan_(scan), connectivity_(connectivity) {
  if (connectivity != 6 && connectivity != 26) throw std::invalid_argument("connectivity must be 6 or 26");
  if (scan.dims[0] > INT32_MAX) throw std::invalid_argument("rows longer than 2^31 voxels");
  prev_rows_.assign(static_cast<size_t>(scan.dims[1] + 1), 0);
  rows_ = prev_rows_;
}

int64_t SlabComponents::find(int64_t r) const {
  while (parent_[static_cast<size_t>(r)] != r) {
    const int64_t up = parent_[static_cast<size_t>(parent_[static_cast<size_t>(r)])];
    parent_[static_cast<size_t>(r)] = up;  // path halving
    r = up;
  }
  return r;
}

void SlabComponents::unite(int64_t a, int64_t b) {
  a = find(a);
  b = find(b);
  if (a == b) return;
  // The lower run stays the root: a component's root is then its first run in scan order.
  if (a < b) parent_[static_cast<size_t>(b)] = a;
  else parent_[static_cast<size_t>(a)] = b;
}

// Unites each run of one row with the runs of a neighbouring row it touches: overlapping x
// ranges (a face row, 6-connectivity) or ranges within one voxel (`reach` 1: 26-connectivity).
// Both rows are sorted by x, so one sweep does it.
void SlabComponents::join_rows(int64_t a_begin, int64_t a_end, int64_t b_begin, int64_t b_end, int64_t reach) {
  int64_t p = b_begin;
  for (int64_t a = a_begin; a < a_end; ++a) {
    const Run& ra = runs_[static_cast<size_t>(a)];
    const int64_t a0 = ra.i0, a1 = a0 + ra.length - 1;
    while (p < b_end && runs_[static_cast<size_t>(p)].i0 + runs_[static_cast<size_t>(p)].length - 1 + reach < a0) ++p;
    for (int64_t q = p; q < b_end && runs_[static_cast<size_t>(q)].i0 <= a1 + reach; ++q) unite(a, q);
  }
}

namespace {

// The first index >= i below n whose byte is nonzero (or zero), eight bytes at a time across
// a stretch of the other kind (a mask row is mostly zeros, its runs tens of voxels).
int64_t next_where(const uint8_t* row, int64_t i, int64_t n, bool nonzero) {
  constexpr uint64_t kOnes = 0x0101010101010101u, kHighs = 0x8080808080808080u;
  while (i + 8 <= n) {
    uint64_t w;
    std::memcpy(&w, row + i, 8);
    const bool has_zero_byte = ((w - kOnes) & ~w & kHighs) != 0;
    if (nonzero ? w != 0 : has_zero_byte) break;
    i += 8;
  }
  while (i < n && (row[i] != 0) != nonzero) ++i;
  return i;
}

}  // namespace

void SlabComponents::add_slab(int64_t k0, int64_t slices, const uint8_t* selected) {
  if (k0 != next_k_ || slices < 0 || k0 + slices > scan_.dims[2])
    throw std::invalid_argument("slabs must come in order, from slice 0 to the last");
  const int64_t nx = scan_.dims[0], ny = scan_.dims[1];
  const int64_t reach = connectivity_ == 26 ? 1 : 0;
  for (int64_t s = 0; s < slices; ++s) {
    const int64_t k = k0 + s;
    const uint8_t* slice = selected + s * nx * ny;
    for (int64_t j = 0; j < ny; ++j) {
      const uint8_t* row = slice + j * nx;
      const int64_t base = nx * (j + ny * k);
      rows_[static_cast<size_t>(j)] = static_cast<int64_t>(runs_.size());
      for (int64_t i = next_where(row, 0, nx, true); i < nx; i = next_where(row, i, nx, true)) {
        const int64_t end = next_where(row, i, nx, false);
        parent_.push_back(static_cast<int64_t>(runs_.size()));
        runs_.push_back({base + i, static_cast<int32_t>(i), static_cast<int32_t>(end - i)});
        i = end;
      }
      const int64_t b = rows_[static_cast<size_t>(j)], e = static_cast<int64_t>(runs_.size());
      rows_[static_cast<size_t>(j + 1)] = e;
      if (b == e) continue;
      if (j > 0) join_rows(b, e, rows_[static_cast<size_t>(j - 1)], b, reach);
      if (k == 0) continue;
      // The previous slice: in the same slab or the one before (its rows are kept).
      join_rows(b, e, prev_rows_[static_cast<size_t>(j)], prev_rows_[static_cast<size_t>(j + 1)], reach);
      if (reach == 0) continue;
      if (j > 0) join_rows(b, e, prev_rows_[static_cast<size_t>(j - 1)], prev_rows_[static_cast<size_t>(j)], reach);
      if (j + 1 < ny)
        join_rows(b, e, prev_rows_[static_cast<size_t>(j + 1)], prev_rows_[static_cast<size_t>(j + 2)], reach);
    }
    std::swap(prev_rows_, rows_);
  }
  next_k_ = k0 + slices;
}

std::vector<int64_t> SlabComponents::labels(int64_t& count) const {
  std::vector<int64_t> label(runs_.size());
  count = 0;
  for (size_t r = 0; r < runs_.size(); ++r) {
    const int64_t root = find(static_cast<int64_t>(r));
    // (A root precedes its runs, so its label is known.)
    label[r] = root == static_cast<int64_t>(r) ? ++count : label[static_cast<size_t>(root)];
  }
  return label;
}

std::vector<ComponentReport> SlabComponents::components() const {
  if (next_k_ != scan_.dims[2]) throw std::logic_error("SlabComponents::components before the last slice");
  int64_t count = 0;
  const std::vector<int64_t> label = labels(count);
  std::vector<ComponentReport> out(static_cast<size_t>(count));
  const int64_t nx = scan_.dims[0], ny = scan_.dims[1], nz = scan_.dims[2];
  for (size_t r = 0; r < runs_.size(); ++r) {
    const Run& run = runs_[r];
    ComponentReport& c = out[static_cast<size_t>(label[r] - 1)];
    const int64_t row = run.start / nx;
    const Index3 lo{run.i0, row % ny, row / ny};
    const Index3 hi{run.i0 + run.length - 1, lo[1], lo[2]};
    if (c.voxels == 0) {  // its first run: the first voxel in scan order
      c.label = label[r];
      c.first_ijk = c.min_ijk = lo;
      c.max_ijk = hi;
    }
    c.voxels += run.length;
    for (int a = 0; a < 3; ++a) {
      c.min_ijk[a] = std::min(c.min_ijk[a], lo[a]);
      c.max_ijk[a] = std::max(c.max_ijk[a], hi[a]);
    }
    c.touches_border = c.touches_border || lo[0] == 0 || hi[0] == nx - 1 || lo[1] == 0 || lo[1] == ny - 1 ||
                       lo[2] == 0 || lo[2] == nz - 1;
  }
  const Vec3& s = scan_.spacing_mm;
  for (ComponentReport& c : out) c.volume_ml = static_cast<double>(c.voxels) * s.x * s.y * s.z / 1000.0;
  return out;
}

Region SlabComponents::region_of(const ComponentReport& component) const {
  int64_t count = 0;
  const std::vector<int64_t> label = labels(count);
  const Index3& lo = component.min_ijk;
  const Index3 box_min{lo[0] - 1, lo[1] - 1, lo[2] - 1};
  const Index3 box_dims{component.max_ijk[0] - lo[0] + 3, component.max_ijk[1] - lo[1] + 3,
                        component.max_ijk[2] - lo[2] + 3};
  std::vector<int64_t> box;
  box.reserve(static_cast<size_t>(component.voxels));
  const int64_t nx = scan_.dims[0], ny = scan_.dims[1];
  // Runs are in scan order, and scan order and box order agree (both x fastest).
  for (size_t r = 0; r < runs_.size(); ++r) {
    if (label[r] != component.label) continue;
    const Run& run = runs_[r];
    const int64_t row = run.start / nx;
    const int64_t j = row % ny - box_min[1], k = row / ny - box_min[2];
    const int64_t first = (run.i0 - box_min[0]) + box_dims[0] * (j + box_dims[1] * k);
    for (int64_t v = 0; v < run.length; ++v) box.push_back(first + v);
  }
  return Region::from_box_indices(scan_, box_min, box_dims, std::move(box));
}

int64_t SlabComponents::label_at(const Index3& ijk) const {
  if (!scan_.contains(ijk)) return 0;
  const int64_t l = scan_.linear_index(ijk);
  // The last run starting at or before l; runs never cross a row, so it holds l or nothing does.
  const auto it = std::upper_bound(runs_.begin(), runs_.end(), l, [](int64_t v, const Run& r) { return v < r.start; });
  if (it == runs_.begin()) return 0;
  const Run& run = *(it - 1);
  if (l >= run.start + run.length) return 0;
  int64_t count = 0;
  const std::vector<int64_t> label = labels(count);
  return label[static_cast<size_t>(it - 1 - runs_.begin())];
}

void SlabComponents::for_each_run(const std::function<void(int64_t, int64_t, int64_t)>& f) const {
  int64_t count = 0;
  const std::vector<int64_t> label = labels(count);
  for (size_t r = 0; r < runs_.size(); ++r) f(runs_[r].start, runs_[r].length, label[r]);
}

int64_t SlabComponents::memory_bytes() const {
  return static_cast<int64_t>(runs_.capacity() * sizeof(Run) + parent_.capacity() * sizeof(int64_t) +
                              (prev_rows_.capacity() + rows_.capacity()) * sizeof(int64_t));
}

}  // namespace skelnav
