#include "skelnav/segment/label_regions.hpp"

#include <algorithm>
#include <map>
#include <optional>
#include <type_traits>

#include "skelnav/core/error.hpp"
#include "skelnav/segment/components_impl.hpp"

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
template <class T, class Fn>
void for_each_line(const T* v, const std::array<int64_t, 3>& s, const Index3& lo, const Index3& dims, Fn&& fn) {
  std::array<int, 3> ax{0, 1, 2};
  std::sort(ax.begin(), ax.end(), [&](int a, int b) {
    const int64_t sa = s[a] < 0 ? -s[a] : s[a], sb = s[b] < 0 ? -s[b] : s[b];
    return sa < sb;
  });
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
// runs), and a run of the previous run's label needs no lookup.
template <class Key>
std::map<int64_t, LabelExtent> scan_runs(const LabelVolumeView& view, const Key& key) {
  std::map<int64_t, LabelExtent> out;
  with_voxels(view, [&](const auto* v) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(v)>>;
    LabelExtent* last = nullptr;
    int64_t last_key = 0;
    for_each_line(v, strides_of(view), {0, 0, 0}, view.geometry.dims,
                  [&](Index3 p, int axis, const T* line, int64_t n, int64_t step) {
                    const int64_t start = p[axis];
                    for (int64_t x = 0; x < n;) {
                      const T value = line[x * step];
                      int64_t run = 1;
                      while (x + run < n && line[(x + run) * step] == value) ++run;
                      if (value != T{0}) {
                        const int64_t k = key(value);
                        if (!last || k != last_key) {
                          last = &out[k];
                          last->label = k;
                          last_key = k;
                        }
                        p[axis] = start + x;
                        grow(*last, p, axis, run);
                      }
                      x += run;
                    }
                  });
  });
  return out;
}

}  // namespace

std::vector<LabelExtent> label_extents(const LabelVolumeView& volume) {
  std::map<int64_t, LabelExtent> found = scan_runs(volume, [](auto x) { return as_label(x); });
  std::vector<LabelExtent> out;
  out.reserve(found.size());
  for (auto& [label, e] : found) out.push_back(e);
  return out;
}

LabelExtent nonzero_extent(const LabelVolumeView& volume) {
  std::map<int64_t, LabelExtent> found = scan_runs(volume, [](auto) { return int64_t{0}; });
  return found.empty() ? LabelExtent{} : found.begin()->second;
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

}  // namespace

Segmentation label_region(const LabelVolumeView& volume, const LabelExtent& extent, const MaskOptions& options) {
  const Geometry& g = volume.geometry;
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
  // The box as a grid of its own: its components are the label's (all its voxels are inside),
  // numbered in the same scan order.
  Geometry box = g;
  const std::vector<uint64_t> bits = box_bits(volume, extent, options.label, box.dims);
  const Index3 lo = extent.min_ijk;
  box.origin_mm = g.index_to_mm(to_vec3(lo));
  const auto in = [&bits](int64_t b) { return (bits[static_cast<size_t>(b >> 6)] >> (b & 63)) & 1u; };

  // The components in scan order of their first voxels (region_from_mask's labels): a flood
  // from each set bit not yet reached, so only the label's voxels are walked, not its box.
  const std::vector<detail::Offset> offsets = detail::neighbour_offsets(box, choice.connectivity);
  detail::Bits seen(box.voxel_count());
  std::vector<std::vector<int64_t>> members;  // each component's box indices, ascending
  std::vector<ComponentReport> all;
  int64_t tested = 0;
  for (size_t w = 0; w < bits.size(); ++w)
    for (uint64_t word = bits[w]; word; word &= word - 1) {
      const int64_t first = static_cast<int64_t>(w * 64) + __builtin_ctzll(word);
      if (seen.test(first)) continue;
      seen.set(first);
      std::vector<int64_t> indices;
      detail::KeepingQueue queue{indices};
      detail::Stats stats(box, box.ijk_of(first));
      tested += 1 + detail::flood(box, in, offsets, seen, first, queue, [&](int64_t v) { stats.add(v); });
      std::sort(indices.begin(), indices.end());
      ComponentReport r = stats.done();
      r.label = static_cast<int64_t>(all.size()) + 1;
      all.push_back(r);
      members.push_back(std::move(indices));
    }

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
  for (const size_t i : keep) {
    std::vector<int64_t>& indices = members[i];
    // Box linear -> scan linear indices (both ascending: the same k, j, i order).
    for (int64_t& l : indices) {
      const Index3 q = box.ijk_of(l);
      l = g.linear_index(q[0] + lo[0], q[1] + lo[1], q[2] + lo[2]);
    }
    s.regions.push_back(region_from_scan_indices(g, indices));
    s.selected.push_back(shift(all[i]));
  }
  for (ComponentReport& c : all) c = shift(c);
  s.components = std::move(all);
  return s;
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
