#include "skelnav/segment/label_regions.hpp"

#include <algorithm>
#include <cassert>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <type_traits>

#include "skelnav/core/error.hpp"
#include "skelnav/core/parallel.hpp"

namespace skelnav {
namespace {

// Calls fn(const T* voxels) with the view's voxels as their own type (the closed set).
template <class Fn>
decltype(auto) with_voxels(const LabelVolumeView& v, Fn&& fn) {
  switch (v.type) {
    case LabelType::kUint8: return fn(static_cast<const uint8_t*>(v.voxels));
    case LabelType::kInt8: return fn(static_cast<const int8_t*>(v.voxels));
    case LabelType::kUint16: return fn(static_cast<const uint16_t*>(v.voxels));
    case LabelType::kInt16: return fn(static_cast<const int16_t*>(v.voxels));
    case LabelType::kUint32: return fn(static_cast<const uint32_t*>(v.voxels));
    case LabelType::kInt32: return fn(static_cast<const int32_t*>(v.voxels));
    case LabelType::kUint64: return fn(static_cast<const uint64_t*>(v.voxels));
    case LabelType::kInt64: break;
  }
  return fn(static_cast<const int64_t*>(v.voxels));
}

template <class T>
int64_t as_label(T x) {
  return static_cast<int64_t>(x);  // (uint64 above 2^63 - 1: its int64 bits, as the header says)
}

std::array<int64_t, 3> strides_of(const LabelVolumeView& v) {
  if (v.strides != std::array<int64_t, 3>{0, 0, 0}) return v.strides;
  const Index3& d = v.geometry.dims;
  return {1, d[0], d[0] * d[1]};
}

// The box [lo, lo + dims) walked in memory order: fn(p, line, n, step) for each line of n voxels
// along the axis of smallest stride (p: the line's first voxel, line: its first value, step:
// the stride along it).
// The axes by increasing |stride|: [0] innermost in memory, [2] outermost.
std::array<int, 3> axes_by_stride(const std::array<int64_t, 3>& s) {
  std::array<int, 3> ax{0, 1, 2};
  std::sort(ax.begin(), ax.end(), [&](int a, int b) {
    const int64_t sa = s[a] < 0 ? -s[a] : s[a], sb = s[b] < 0 ? -s[b] : s[b];
    return sa < sb;
  });
  return ax;
}

template <class T, class Fn>
void for_each_line(const T* v, const std::array<int64_t, 3>& s, const Index3& lo, const Index3& dims, Fn&& fn) {
  const std::array<int, 3> ax = axes_by_stride(s);
  const int a0 = ax[0], a1 = ax[1], a2 = ax[2];
  Index3 p = lo;
  for (int64_t z = 0; z < dims[a2]; ++z)
    for (int64_t y = 0; y < dims[a1]; ++y) {
      p[a2] = lo[a2] + z;
      p[a1] = lo[a1] + y;
      p[a0] = lo[a0];
      fn(p, a0, v + p[0] * s[0] + p[1] * s[1] + p[2] * s[2], dims[a0], s[a0]);
    }
}

void grow(LabelExtent& e, const Index3& p, int axis, int64_t count) {
  Index3 q = p;
  q[axis] += count - 1;
  if (e.voxels == 0) {
    e.min_ijk = p;
    e.max_ijk = q;
  } else {
    for (int a = 0; a < 3; ++a) {
      e.min_ijk[a] = std::min(e.min_ijk[a], p[a]);
      e.max_ijk[a] = std::max(e.max_ijk[a], q[a]);
    }
  }
  e.voxels += count;
}

// One pass; a run of equal values along the innermost axis is one map update (labels come in
// runs), and a run of the previous run's label needs no lookup. With `runs`, each run is also
// kept (LabelVoxels::runs), so a label's region needs no second look at its box. The volume
// is cut into slabs across its outermost memory axis, scanned by ctx's threads and merged in
// slab order: the same result, runs in the same order, for any thread count.
template <class Key>
std::map<int64_t, LabelVoxels> scan_runs(const LabelVolumeView& view, const Key& key, bool runs,
                                         const RunContext& ctx = {}) {
  const Geometry& g = view.geometry;
  const std::array<int64_t, 3> strides = strides_of(view);
  const int outer = axes_by_stride(strides)[2];
  const int64_t slabs = std::min<int64_t>(g.dims[outer], 16);
  std::vector<std::map<int64_t, LabelVoxels>> found(static_cast<size_t>(std::max<int64_t>(slabs, 1)));
  parallel_for(ctx, 0, slabs, [&](int64_t slab) {
    std::map<int64_t, LabelVoxels>& out = found[static_cast<size_t>(slab)];
    Index3 lo{0, 0, 0}, dims = g.dims;
    lo[outer] = g.dims[outer] * slab / slabs;
    dims[outer] = g.dims[outer] * (slab + 1) / slabs - lo[outer];
    with_voxels(view, [&](const auto* v) {
      using T = std::remove_cv_t<std::remove_pointer_t<decltype(v)>>;
      LabelVoxels* last = nullptr;
      int64_t last_key = 0;
      for_each_line(v, strides, lo, dims, [&](Index3 p, int axis, const T* line, int64_t n, int64_t step) {
        const int64_t start = p[axis];
        for (int64_t x = 0; x < n;) {
          const T value = line[x * step];
          if (value == T{0} && step == 1) {
            // Background, mostly: skipped 8 bytes at a time where the line is contiguous.
            int64_t y = x + 1;
            constexpr int64_t kPerWord = static_cast<int64_t>(sizeof(uint64_t) / sizeof(T));
            for (uint64_t word = 0; y + kPerWord <= n; y += kPerWord) {
              std::memcpy(&word, line + y, sizeof word);
              if (word != 0) break;
            }
            while (y < n && line[y] == T{0}) ++y;
            x = y;
            continue;
          }
          int64_t run = 1;
          while (x + run < n && line[(x + run) * step] == value) ++run;
          if (value != T{0}) {
            const int64_t k = key(value);
            if (!last || k != last_key) {
              last = &out[k];
              last->extent.label = k;
              last->axis = axis;
              last_key = k;
            }
            p[axis] = start + x;
            grow(last->extent, p, axis, run);
            if (runs) last->runs.push_back({g.linear_index(p), static_cast<int32_t>(run)});
          }
          x += run;
        }
      });
    });
  });
  std::map<int64_t, LabelVoxels> out = std::move(found[0]);
  for (size_t slab = 1; slab < found.size(); ++slab)
    for (auto& [k, lv] : found[slab]) {
      auto [it, inserted] = out.try_emplace(k, std::move(lv));
      if (inserted) continue;
      LabelExtent& e = it->second.extent;
      for (int a = 0; a < 3; ++a) {
        e.min_ijk[a] = std::min(e.min_ijk[a], lv.extent.min_ijk[a]);
        e.max_ijk[a] = std::max(e.max_ijk[a], lv.extent.max_ijk[a]);
      }
      e.voxels += lv.extent.voxels;
      std::vector<LabelRun>& r = it->second.runs;
      r.insert(r.end(), lv.runs.begin(), lv.runs.end());
    }
  return out;
}

}  // namespace

std::vector<LabelExtent> label_extents(const LabelVolumeView& volume) {
  std::map<int64_t, LabelVoxels> found = scan_runs(volume, [](auto x) { return as_label(x); }, false);
  std::vector<LabelExtent> out;
  out.reserve(found.size());
  for (auto& [label, e] : found) out.push_back(e.extent);
  return out;
}

std::vector<LabelVoxels> label_voxels(const LabelVolumeView& volume, const RunContext& ctx) {
  std::map<int64_t, LabelVoxels> found = scan_runs(volume, [](auto x) { return as_label(x); }, true, ctx);
  std::vector<LabelVoxels> out;
  out.reserve(found.size());
  for (auto& [label, e] : found) out.push_back(std::move(e));
  return out;
}

LabelExtent nonzero_extent(const LabelVolumeView& volume) {
  std::map<int64_t, LabelVoxels> found = scan_runs(volume, [](auto) { return int64_t{0}; }, false);
  return found.empty() ? LabelExtent{} : found.begin()->second.extent;
}

namespace {

// Membership bits of the voxels of `extent`'s box that are in it (the label, or any nonzero
// value), over the box's own linear index (x fastest).
std::vector<uint64_t> box_bits(const LabelVolumeView& view, const LabelExtent& extent, const std::optional<int64_t>& label,
                               Index3& box_dims) {
  const Index3 lo = extent.min_ijk;
  for (int a = 0; a < 3; ++a) box_dims[a] = extent.max_ijk[a] - lo[a] + 1;
  std::vector<uint64_t> bits(static_cast<size_t>((box_dims[0] * box_dims[1] * box_dims[2] + 63) / 64), 0);
  with_voxels(view, [&](const auto* v) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(v)>>;
    const int64_t want = label.value_or(0);
    const bool any = !label;
    int64_t stride_in_box[3] = {1, box_dims[0], box_dims[0] * box_dims[1]};
    for_each_line(v, strides_of(view), lo, box_dims, [&](const Index3& p, int axis, const T* line, int64_t n, int64_t step) {
      int64_t b = (p[0] - lo[0]) + box_dims[0] * ((p[1] - lo[1]) + box_dims[1] * (p[2] - lo[2]));
      const int64_t db = stride_in_box[axis];
      for (int64_t x = 0; x < n; ++x, b += db) {
        const T value = line[x * step];
        if (any ? value != T{0} : as_label(value) == want) bits[static_cast<size_t>(b >> 6)] |= uint64_t{1} << (b & 63);
      }
    });
  });
  return bits;
}

// Membership bits of a label's voxels over its box (lo = extent.min_ijk), from the runs the
// one pass kept: O(label voxels), not O(box voxels).
std::vector<uint64_t> bits_of_runs(const Geometry& g, const LabelVoxels& lv, Index3& box_dims) {
  const Index3 lo = lv.extent.min_ijk;
  for (int a = 0; a < 3; ++a) box_dims[a] = lv.extent.max_ijk[a] - lo[a] + 1;
  std::vector<uint64_t> bits(static_cast<size_t>((box_dims[0] * box_dims[1] * box_dims[2] + 63) / 64), 0);
  const int64_t stride_in_box[3] = {1, box_dims[0], box_dims[0] * box_dims[1]};
  const int64_t db = stride_in_box[lv.axis];
  for (const LabelRun& run : lv.runs) {
    const Index3 p = g.ijk_of(run.first);
    int64_t b = (p[0] - lo[0]) + box_dims[0] * ((p[1] - lo[1]) + box_dims[1] * (p[2] - lo[2]));
    for (int32_t x = 0; x < run.length; ++x, b += db) bits[static_cast<size_t>(b >> 6)] |= uint64_t{1} << (b & 63);
  }
  return bits;
}

// --- components of a box's bits, by runs along x (union-find over runs) ------------------
// The components flood_component (components_impl.hpp) would find, numbered in scan order of
// their first voxels, at O(runs) union work instead of 27 tests and a few divisions a voxel.

struct XRun {
  int64_t x0, x1;  // inclusive, box i
  int64_t row;     // j + ny * k in the box
};

// The first set (want = true) or clear bit in [b, end), or end.
int64_t next_bit(const std::vector<uint64_t>& bits, int64_t b, int64_t end, bool want) {
  while (b < end) {
    const uint64_t word = want ? bits[static_cast<size_t>(b >> 6)] : ~bits[static_cast<size_t>(b >> 6)];
    const uint64_t rest = word >> (b & 63);
    if (rest) return std::min(end, b + __builtin_ctzll(rest));
    b = (b | 63) + 1;
  }
  return end;
}

int32_t find_root(std::vector<int32_t>& parent, int32_t r) {
  while (parent[static_cast<size_t>(r)] != r) {
    parent[static_cast<size_t>(r)] = parent[static_cast<size_t>(parent[static_cast<size_t>(r)])];  // (path halving)
    r = parent[static_cast<size_t>(r)];
  }
  return r;
}

struct BoxComponents {
  std::vector<XRun> runs;            // every run, in scan order
  std::vector<int32_t> component;    // per run: its component, 0-based in scan order of first voxels
  std::vector<ComponentReport> all;  // box coordinates; label = index + 1
};

BoxComponents box_components(const Geometry& box, const std::vector<uint64_t>& bits, int connectivity) {
  BoxComponents out;
  const int64_t nx = box.dims[0], ny = box.dims[1], nz = box.dims[2];
  std::vector<int64_t> row_first(static_cast<size_t>(ny * nz + 1), 0);
  for (int64_t row = 0; row < ny * nz; ++row) {
    row_first[static_cast<size_t>(row)] = static_cast<int64_t>(out.runs.size());
    const int64_t begin = row * nx, end = begin + nx;
    for (int64_t b = next_bit(bits, begin, end, true); b < end; b = next_bit(bits, b, end, true)) {
      const int64_t e = next_bit(bits, b, end, false);
      out.runs.push_back({b - begin, e - 1 - begin, row});
      b = e;
    }
  }
  row_first.back() = static_cast<int64_t>(out.runs.size());
  assert(out.runs.size() < static_cast<size_t>(std::numeric_limits<int32_t>::max()));
  std::vector<int32_t> parent(out.runs.size());
  for (size_t r = 0; r < parent.size(); ++r) parent[r] = static_cast<int32_t>(r);
  // Earlier rows that touch a row: 26: (j-1,k), (j-1..j+1,k-1), gaps of one x allowed; 6: (j-1,k), (j,k-1).
  const int64_t reach = connectivity == 26 ? 1 : 0;
  std::vector<std::array<int64_t, 2>> near;  // (dj, dk)
  if (connectivity == 26) near = {{-1, 0}, {-1, -1}, {0, -1}, {1, -1}};
  else near = {{-1, 0}, {0, -1}};
  for (int64_t k = 0; k < nz; ++k)
    for (int64_t j = 0; j < ny; ++j) {
      const int64_t row = j + ny * k;
      const int64_t a0 = row_first[static_cast<size_t>(row)], a1 = row_first[static_cast<size_t>(row + 1)];
      if (a0 == a1) continue;
      for (const auto& [dj, dk] : near) {
        if (j + dj < 0 || j + dj >= ny || k + dk < 0) continue;
        const int64_t other = (j + dj) + ny * (k + dk);
        int64_t p = row_first[static_cast<size_t>(other)];
        const int64_t p1 = row_first[static_cast<size_t>(other + 1)];
        for (int64_t a = a0; a < a1 && p < p1; ++a) {
          const XRun& ra = out.runs[static_cast<size_t>(a)];
          while (p < p1 && out.runs[static_cast<size_t>(p)].x1 + reach < ra.x0) ++p;
          for (int64_t q = p; q < p1 && out.runs[static_cast<size_t>(q)].x0 <= ra.x1 + reach; ++q) {
            const int32_t x = find_root(parent, static_cast<int32_t>(a)), y = find_root(parent, static_cast<int32_t>(q));
            if (x != y) parent[static_cast<size_t>(std::max(x, y))] = std::min(x, y);  // root: the first run
          }
        }
      }
    }
  out.component.assign(out.runs.size(), -1);
  for (size_t r = 0; r < out.runs.size(); ++r) {
    const XRun& run = out.runs[r];
    const int64_t j = run.row % ny, k = run.row / ny;
    const int32_t root = find_root(parent, static_cast<int32_t>(r));
    if (root == static_cast<int32_t>(r)) {  // a component's first run: its first voxel in scan order
      ComponentReport c;
      c.label = static_cast<int64_t>(out.all.size()) + 1;
      c.first_ijk = {run.x0, j, k};
      c.min_ijk = c.first_ijk;
      c.max_ijk = c.first_ijk;
      out.component[r] = static_cast<int32_t>(out.all.size());
      out.all.push_back(c);
    } else {
      out.component[r] = out.component[static_cast<size_t>(root)];
    }
    ComponentReport& c = out.all[static_cast<size_t>(out.component[r])];
    c.voxels += run.x1 - run.x0 + 1;
    c.min_ijk = {std::min(c.min_ijk[0], run.x0), std::min(c.min_ijk[1], j), std::min(c.min_ijk[2], k)};
    c.max_ijk = {std::max(c.max_ijk[0], run.x1), std::max(c.max_ijk[1], j), std::max(c.max_ijk[2], k)};
  }
  for (ComponentReport& c : out.all)  // (as components_impl.hpp's Stats::done)
    c.volume_ml = static_cast<double>(c.voxels) * box.spacing_mm.x * box.spacing_mm.y * box.spacing_mm.z / 1000.0;
  return out;
}

// The Segmentation of a label's box bits (box: the label's box as a grid of its own, lo: its
// first voxel on the scan), chosen as region_from_mask chooses.
Segmentation segmentation_of_bits(const Geometry& g, const Index3& lo, const Geometry& box,
                                  const std::vector<uint64_t>& bits, const MaskOptions& options, int64_t tested) {
  const ComponentChoice& choice = options.choice;
  BoxComponents bc = box_components(box, bits, choice.connectivity);
  std::vector<ComponentReport>& all = bc.all;

  // As region_from_mask chooses: largest first (ties: lower label); every component of at
  // least min_component_voxels with all_components, else the largest.
  std::vector<size_t> order(all.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    if (all[a].voxels != all[b].voxels) return all[a].voxels > all[b].voxels;
    return all[a].label < all[b].label;
  });
  std::vector<size_t> keep;
  if (!choice.all_components) {
    keep.push_back(order.front());
  } else {
    for (size_t i : order)
      if (all[i].voxels >= choice.min_component_voxels) keep.push_back(i);
    if (keep.empty())
      throw InputError("no component of " + options.name + " has at least " + std::to_string(choice.min_component_voxels) +
                       " voxels (the largest has " + std::to_string(all[order.front()].voxels) +
                       "); lower --min-component-voxels");
  }

  const auto shift = [&](ComponentReport c) {
    for (int a = 0; a < 3; ++a) {
      c.min_ijk[a] += lo[a];
      c.max_ijk[a] += lo[a];
      c.first_ijk[a] += lo[a];
    }
    c.touches_border = false;
    for (int a = 0; a < 3; ++a) c.touches_border = c.touches_border || c.min_ijk[a] == 0 || c.max_ijk[a] == g.dims[a] - 1;
    return c;
  };
  Segmentation s;
  s.voxels_tested = tested;
  const int64_t ny = box.dims[1];
  for (const size_t i : keep) {
    // The Region region_from_scan_indices would build (padding 1), straight from the runs:
    // box order and scan order agree (both x fastest), so the indices come out ascending.
    const ComponentReport c = shift(all[i]);
    const Index3 box_min{c.min_ijk[0] - 1, c.min_ijk[1] - 1, c.min_ijk[2] - 1};
    const Index3 box_dims{c.max_ijk[0] - c.min_ijk[0] + 3, c.max_ijk[1] - c.min_ijk[1] + 3, c.max_ijk[2] - c.min_ijk[2] + 3};
    std::vector<int64_t> indices;
    indices.reserve(static_cast<size_t>(c.voxels));
    for (size_t r = 0; r < bc.runs.size(); ++r) {
      if (bc.component[r] != static_cast<int32_t>(i)) continue;
      const XRun& run = bc.runs[r];
      const int64_t j = run.row % ny + lo[1] - box_min[1], k = run.row / ny + lo[2] - box_min[2];
      const int64_t row = box_dims[0] * (j + box_dims[1] * k);
      for (int64_t x = run.x0; x <= run.x1; ++x) indices.push_back(row + x + lo[0] - box_min[0]);
    }
    s.regions.push_back(Region::from_box_indices(g, box_min, box_dims, std::move(indices)));
    s.selected.push_back(c);
  }
  for (ComponentReport& c : all) c = shift(c);
  s.components = std::move(all);
  return s;
}

void check_label_call(const LabelExtent& extent, const MaskOptions& options) {
  const ComponentChoice& choice = options.choice;
  if (choice.connectivity != 6 && choice.connectivity != 26)
    throw InputError("connectivity " + std::to_string(choice.connectivity) +
                     " is not supported; use 6 (faces) or 26 (faces, edges, corners)");
  if (extent.voxels == 0) {
    // region_from_mask's own message for an empty mask.
    MaskOptions none = options;
    none.label.reset();
    if (!options.label) region_from_mask(ScalarVolume(Geometry{.dims = {1, 1, 1}}, 0.0f), none);
    throw InputError("label " + std::to_string(*options.label) + " is not present in " + options.name +
                     "; pass one of the labels it holds");
  }
}

}  // namespace

Segmentation label_region(const LabelVolumeView& volume, const LabelExtent& extent, const MaskOptions& options) {
  check_label_call(extent, options);
  // The box as a grid of its own: its components are the label's (all its voxels are inside),
  // numbered in the same scan order.
  Geometry box = volume.geometry;
  const std::vector<uint64_t> bits = box_bits(volume, extent, options.label, box.dims);
  box.origin_mm = volume.geometry.index_to_mm(to_vec3(extent.min_ijk));
  return segmentation_of_bits(volume.geometry, extent.min_ijk, box, bits, options, box.voxel_count());
}

Segmentation label_region(const LabelVolumeView& volume, const LabelVoxels& voxels, const MaskOptions& options) {
  check_label_call(voxels.extent, options);
  Geometry box = volume.geometry;
  const std::vector<uint64_t> bits = bits_of_runs(volume.geometry, voxels, box.dims);
  box.origin_mm = volume.geometry.index_to_mm(to_vec3(voxels.extent.min_ijk));
  return segmentation_of_bits(volume.geometry, voxels.extent.min_ijk, box, bits, options, voxels.extent.voxels);
}

Region nonzero_region(const LabelVolumeView& volume) {
  const Geometry& g = volume.geometry;
  const LabelExtent e = nonzero_extent(volume);
  if (e.voxels == 0) return Region::from_box_indices(g, {0, 0, 0}, {1, 1, 1}, {});
  Index3 dims{};
  const std::vector<uint64_t> bits = box_bits(volume, e, std::nullopt, dims);
  // The Region's box: the extent's box padded by one voxel on every side.
  const Index3 box_min{e.min_ijk[0] - 1, e.min_ijk[1] - 1, e.min_ijk[2] - 1};
  const Index3 box_dims{dims[0] + 2, dims[1] + 2, dims[2] + 2};
  std::vector<int64_t> indices;
  indices.reserve(static_cast<size_t>(e.voxels));
  for (size_t w = 0; w < bits.size(); ++w)
    for (uint64_t word = bits[w]; word; word &= word - 1) {
      const int64_t b = static_cast<int64_t>(w * 64) + __builtin_ctzll(word);
      const int64_t i = b % dims[0], j = (b / dims[0]) % dims[1], k = b / (dims[0] * dims[1]);
      indices.push_back((i + 1) + box_dims[0] * ((j + 1) + box_dims[1] * (k + 1)));
    }
  return Region::from_box_indices(g, box_min, box_dims, std::move(indices));
}

}  // namespace skelnav
