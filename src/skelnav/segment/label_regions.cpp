#include "skelnav/segment/label_regions.hpp"

#include <algorithm>
#include <limits>
#include <map>

#include "skelnav/core/error.hpp"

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

void grow(LabelExtent& e, int64_t i, int64_t j, int64_t k, int64_t count) {
  if (e.voxels == 0) {
    e.min_ijk = {i, j, k};
    e.max_ijk = {i + count - 1, j, k};
  } else {
    e.min_ijk = {std::min(e.min_ijk[0], i), std::min(e.min_ijk[1], j), std::min(e.min_ijk[2], k)};
    e.max_ijk = {std::max(e.max_ijk[0], i + count - 1), std::max(e.max_ijk[1], j), std::max(e.max_ijk[2], k)};
  }
  e.voxels += count;
}

// One pass over the rows; a run of equal values along x is one map update (labels come in runs).
template <class T, class Key>
void scan_runs(const T* v, const Index3& d, const Key& key, std::map<int64_t, LabelExtent>& out) {
  for (int64_t k = 0; k < d[2]; ++k)
    for (int64_t j = 0; j < d[1]; ++j) {
      const T* row = v + d[0] * (j + d[1] * k);
      for (int64_t i = 0; i < d[0];) {
        const T x = row[i];
        int64_t n = 1;
        while (i + n < d[0] && row[i + n] == x) ++n;
        if (x != T{0}) {
          LabelExtent& e = out[key(x)];
          e.label = key(x);
          grow(e, i, j, k, n);
        }
        i += n;
      }
    }
}

}  // namespace

std::vector<LabelExtent> label_extents(const LabelVolumeView& volume) {
  std::map<int64_t, LabelExtent> found;
  with_voxels(volume, [&](const auto* v) {
    scan_runs(v, volume.geometry.dims, [](auto x) { return as_label(x); }, found);
  });
  std::vector<LabelExtent> out;
  out.reserve(found.size());
  for (auto& [label, e] : found) out.push_back(e);
  return out;
}

LabelExtent nonzero_extent(const LabelVolumeView& volume) {
  std::map<int64_t, LabelExtent> found;
  with_voxels(volume, [&](const auto* v) { scan_runs(v, volume.geometry.dims, [](auto) { return int64_t{0}; }, found); });
  return found.empty() ? LabelExtent{} : found.begin()->second;
}

Segmentation label_region(const LabelVolumeView& volume, const LabelExtent& extent, const MaskOptions& options) {
  const Geometry& g = volume.geometry;
  MaskOptions crop_options = options;
  crop_options.label.reset();  // the crop holds 1 where the label (or any nonzero value) is
  if (extent.voxels == 0) {
    // region_from_mask's own message for an empty mask / an absent label.
    ScalarVolume none(Geometry{.dims = {1, 1, 1}}, 0.0f);
    if (!options.label) region_from_mask(none, crop_options);
    throw InputError("label " + std::to_string(*options.label) + " is not present in " + options.name +
                     "; pass one of the labels it holds");
  }
  // The crop: the extent's box on the volume's grid.
  Geometry crop_grid = g;
  const Index3 lo = extent.min_ijk;
  for (int a = 0; a < 3; ++a) crop_grid.dims[a] = extent.max_ijk[a] - lo[a] + 1;
  crop_grid.origin_mm = g.index_to_mm(to_vec3(lo));
  ScalarVolume crop(crop_grid, 0.0f);
  with_voxels(volume, [&](const auto* v) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(v)>>;
    const bool any = !options.label;
    const int64_t label = options.label.value_or(0);
    const Index3& cd = crop_grid.dims;
    for (int64_t k = 0; k < cd[2]; ++k)
      for (int64_t j = 0; j < cd[1]; ++j) {
        const T* row = v + g.linear_index(lo[0], lo[1] + j, lo[2] + k);
        float* out = crop.voxels.data() + crop_grid.linear_index(0, j, k);
        for (int64_t i = 0; i < cd[0]; ++i)
          out[i] = (any ? row[i] != T{0} : as_label(row[i]) == label) ? 1.0f : 0.0f;
      }
  });
  Segmentation s = region_from_mask(crop, crop_options);
  // Back on the volume's grid: the same voxels, the box shifted by the crop's corner.
  for (Region& r : s.regions) {
    const Index3 m = r.box_min_ijk();
    r = Region::from_box_indices(g, {m[0] + lo[0], m[1] + lo[1], m[2] + lo[2]}, r.box_dims(), r.box_indices());
  }
  const auto shift = [&](ComponentReport& c) {
    for (int a = 0; a < 3; ++a) {
      c.min_ijk[a] += lo[a];
      c.max_ijk[a] += lo[a];
      c.first_ijk[a] += lo[a];
    }
    c.touches_border = false;
    for (int a = 0; a < 3; ++a) c.touches_border = c.touches_border || c.min_ijk[a] == 0 || c.max_ijk[a] == g.dims[a] - 1;
  };
  for (ComponentReport& c : s.components) shift(c);
  for (ComponentReport& c : s.selected) shift(c);
  return s;
}

Region nonzero_region(const LabelVolumeView& volume) {
  const Geometry& g = volume.geometry;
  const LabelExtent e = nonzero_extent(volume);
  if (e.voxels == 0) return Region::from_box_indices(g, {0, 0, 0}, {1, 1, 1}, {});
  const Index3 box_min{e.min_ijk[0] - 1, e.min_ijk[1] - 1, e.min_ijk[2] - 1};
  const Index3 box_dims{e.max_ijk[0] - e.min_ijk[0] + 3, e.max_ijk[1] - e.min_ijk[1] + 3, e.max_ijk[2] - e.min_ijk[2] + 3};
  std::vector<int64_t> indices;
  indices.reserve(static_cast<size_t>(e.voxels));
  with_voxels(volume, [&](const auto* v) {
    using T = std::remove_cv_t<std::remove_pointer_t<decltype(v)>>;
    for (int64_t k = e.min_ijk[2]; k <= e.max_ijk[2]; ++k)
      for (int64_t j = e.min_ijk[1]; j <= e.max_ijk[1]; ++j) {
        const T* row = v + g.linear_index(0, j, k);
        const int64_t b = box_dims[0] * ((j - box_min[1]) + box_dims[1] * (k - box_min[2])) - box_min[0];
        for (int64_t i = e.min_ijk[0]; i <= e.max_ijk[0]; ++i)
          if (row[i] != T{0}) indices.push_back(b + i);
      }
  });
  return Region::from_box_indices(g, box_min, box_dims, std::move(indices));
}

}  // namespace skelnav
