#include "skelnav/segment/fill_holes.hpp"

#include <vector>

namespace skelnav {

HoleFillResult fill_region_holes(const Region& region) {
  const Geometry& box = region.box_geometry();
  const int64_t nx = box.dims[0], ny = box.dims[1], nz = box.dims[2];
  const int64_t total = box.voxel_count();
  // 1: region, 2: outside reached from the box border; 0 left at the end: a hole.
  std::vector<uint8_t> state(static_cast<size_t>(total), 0);
  for (int64_t b : region.box_indices()) state[static_cast<size_t>(b)] = 1;
  std::vector<int64_t> stack;
  auto visit = [&](int64_t b) {
    if (state[static_cast<size_t>(b)] == 0) {
      state[static_cast<size_t>(b)] = 2;
      stack.push_back(b);
    }
  };
  // The box is padded, so every border voxel is outside the region: start there.
  for (int64_t k = 0; k < nz; ++k)
    for (int64_t j = 0; j < ny; ++j)
      for (int64_t i = 0; i < nx; ++i)
        if (i == 0 || j == 0 || k == 0 || i == nx - 1 || j == ny - 1 || k == nz - 1) visit(box.linear_index(i, j, k));
  while (!stack.empty()) {
    const int64_t b = stack.back();
    stack.pop_back();
    const int64_t i = b % nx, j = (b / nx) % ny, k = b / (nx * ny);
    if (i > 0) visit(b - 1);
    if (i + 1 < nx) visit(b + 1);
    if (j > 0) visit(b - nx);
    if (j + 1 < ny) visit(b + nx);
    if (k > 0) visit(b - nx * ny);
    if (k + 1 < nz) visit(b + nx * ny);
  }
  HoleFillResult result;
  std::vector<int64_t> indices;
  indices.reserve(region.box_indices().size());
  for (int64_t b = 0; b < total; ++b) {
    if (state[static_cast<size_t>(b)] == 2) continue;
    if (state[static_cast<size_t>(b)] == 0) ++result.filled_voxels;
    indices.push_back(b);
  }
  result.region = Region::from_box_indices(region.scan_geometry(), region.box_min_ijk(), box.dims, std::move(indices));
  return result;
}

}  // namespace skelnav
