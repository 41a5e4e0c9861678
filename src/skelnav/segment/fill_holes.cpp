#include "skelnav/segment/fill_holes.hpp"

#include <algorithm>
#include <iterator>
#include <vector>

#include "skelnav/segment/slab_components.hpp"

namespace skelnav {

HoleFillResult fill_region_holes(const Region& region) {
  const Geometry& box = region.box_geometry();
  const int64_t nx = box.dims[0], ny = box.dims[1], nz = box.dims[2];
  const int64_t slice = nx * ny;
  // The complement's 6-connected components on the box's grid, a slice at a time: those that
  // do not reach the box's faces are the holes (the padded box's faces are all outside).
  SlabComponents outside(box, 6);
  std::vector<uint8_t> selected(static_cast<size_t>(slice));
  const std::vector<int64_t>& inside = region.box_indices();  // ascending: slice by slice
  size_t cursor = 0;
  for (int64_t k = 0; k < nz; ++k) {
    std::fill(selected.begin(), selected.end(), uint8_t{1});
    for (; cursor < inside.size() && inside[cursor] < (k + 1) * slice; ++cursor)
      selected[static_cast<size_t>(inside[cursor] - k * slice)] = 0;
    outside.add_slab(k, 1, selected.data());
  }
  const std::vector<ComponentReport> parts = outside.components();
  std::vector<uint8_t> hole(parts.size() + 1, 0);
  HoleFillResult result;
  for (const ComponentReport& c : parts)
    if (!c.touches_border) {
      hole[static_cast<size_t>(c.label)] = 1;
      result.filled_voxels += c.voxels;
    }
  if (result.filled_voxels == 0) {
    result.region = region;
    return result;
  }
  std::vector<int64_t> holes;
  holes.reserve(static_cast<size_t>(result.filled_voxels));
  outside.for_each_run([&](int64_t start, int64_t length, int64_t label) {
    if (hole[static_cast<size_t>(label)])
      for (int64_t v = 0; v < length; ++v) holes.push_back(start + v);
  });
  std::vector<int64_t> indices;
  indices.reserve(region.box_indices().size() + holes.size());
  std::merge(region.box_indices().begin(), region.box_indices().end(), holes.begin(), holes.end(),
             std::back_inserter(indices));
  result.region = Region::from_box_indices(region.scan_geometry(), region.box_min_ijk(), box.dims, std::move(indices));
  return result;
}

}  // namespace skelnav
