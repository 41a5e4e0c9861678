#include "skelnav/skeleton/far_end.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>

#include "skelnav/skeleton/path_ends.hpp"

namespace skelnav {
namespace {

// Calls visit(r, i, j, k) for every region voxel r with its box ijk (a division a box row, not
// a voxel: voxels come in box order).
template <class Visit>
void for_each_voxel_ijk(const Region& region, Visit&& visit) {
  const int64_t nx = region.box_dims()[0], ny = region.box_dims()[1];
  int64_t row = -1, row_end = 0, j = 0, k = 0;
  const std::vector<int64_t>& boxes = region.box_indices();
  for (size_t r = 0; r < boxes.size(); ++r) {
    const int64_t b = boxes[r];
    if (b >= row_end) {
      row = b / nx;
      row_end = (row + 1) * nx;
      j = row % ny;
      k = row / ny;
    }
    visit(static_cast<int64_t>(r), b - row * nx, j, k);
  }
}

struct BlockGrid {
  Region blocks;               // the blocks holding region voxels
  std::vector<float> dfb_mm;   // a block's largest DFB
  Index3 size{1, 1, 1};        // voxels a block along each axis (1 or 2)
  Index3 shift{0, 0, 0};       // log2 of size (a shift, not a division, a voxel)
  Index3 dims{0, 0, 0};        // of the blocks' box
  int64_t block_of(int64_t i, int64_t j, int64_t k) const {  // box index of the block of voxel (i, j, k)
    return ((i >> shift[0]) + 1) + dims[0] * (((j >> shift[1]) + 1) + dims[1] * ((k >> shift[2]) + 1));
  }
};

// Two voxels a block along an axis whose spacing is within 1.5 x the finest, one along a
// coarser axis (thick slices are not merged further: a block is never more elongated than
// 1.5 x the finest spacing allows, nor than the voxels already are).
Index3 block_size(const Vec3& spacing_mm) {
  const double finest = std::min({spacing_mm.x, spacing_mm.y, spacing_mm.z});
  const double limit = 1.5 * finest * (1 + 1e-9);
  return {spacing_mm.x <= limit ? 2 : 1, spacing_mm.y <= limit ? 2 : 1, spacing_mm.z <= limit ? 2 : 1};
}

BlockGrid make_block_grid(const Region& region, std::span<const float> dfb_mm) {
  BlockGrid grid;
  const Index3& d = region.box_dims();
  const Index3& n = grid.size = block_size(region.box_geometry().spacing_mm);
  for (int a = 0; a < 3; ++a) grid.shift[a] = n[a] == 2 ? 1 : 0;
  grid.dims = {(d[0] + n[0] - 1) / n[0] + 2, (d[1] + n[1] - 1) / n[1] + 2, (d[2] + n[2] - 1) / n[2] + 2};
  Geometry g = region.box_geometry();
  g.dims = grid.dims;
  g.spacing_mm = {g.spacing_mm.x * static_cast<double>(n[0]), g.spacing_mm.y * static_cast<double>(n[1]),
                  g.spacing_mm.z * static_cast<double>(n[2])};
  // Block 1 spans voxels 0 to n - 1: its centre lies at (n - 1) / 2, block 0's a block before.
  const auto centre_of_block_0 = [](int64_t size) { return static_cast<double>(size - 1) / 2 - static_cast<double>(size); };
  g.origin_mm = region.box_geometry().index_to_mm(Vec3{centre_of_block_0(n[0]), centre_of_block_0(n[1]), centre_of_block_0(n[2])});
  std::vector<uint64_t> bits(static_cast<size_t>((g.voxel_count() + 63) / 64), 0);
  for_each_voxel_ijk(region, [&](int64_t, int64_t i, int64_t j, int64_t k) {
    const int64_t b = grid.block_of(i, j, k);
    bits[static_cast<size_t>(b >> 6)] |= uint64_t{1} << (b & 63);
  });
  std::vector<int64_t> indices;
  for (size_t w = 0; w < bits.size(); ++w)
    for (uint64_t word = bits[w]; word; word &= word - 1)
      indices.push_back(static_cast<int64_t>(w * 64) + std::countr_zero(word));
  grid.blocks = Region::from_box_indices(g, {0, 0, 0}, grid.dims, std::move(indices));
  grid.dfb_mm.assign(static_cast<size_t>(grid.blocks.size()), 0.0f);
  for_each_voxel_ijk(region, [&](int64_t r, int64_t i, int64_t j, int64_t k) {
    float& block_dfb = grid.dfb_mm[static_cast<size_t>(grid.blocks.region_index(grid.block_of(i, j, k)))];
    block_dfb = std::max(block_dfb, dfb_mm[static_cast<size_t>(r)]);
  });
  return grid;
}

// The region voxels of block `block` (a region index of grid.blocks).
std::vector<int64_t> voxels_of_block(const Region& region, const BlockGrid& grid, int64_t block) {
  const Index3 c = grid.blocks.box_ijk_of(block);
  std::vector<int64_t> voxels;
  const Index3& n = grid.size;
  for (int64_t dk = 0; dk < n[2]; ++dk)
    for (int64_t dj = 0; dj < n[1]; ++dj)
      for (int64_t di = 0; di < n[0]; ++di) {
        const int64_t v =
            region.region_index_box_ijk(n[0] * (c[0] - 1) + di, n[1] * (c[1] - 1) + dj, n[2] * (c[2] - 1) + dk);
        if (v >= 0) voxels.push_back(v);  // (ascending: box order)
      }
  return voxels;
}

int64_t deepest_of(const std::vector<int64_t>& voxels, std::span<const float> dfb_mm) {
  int64_t best = voxels.front();
  for (const int64_t v : voxels)
    if (dfb_mm[static_cast<size_t>(v)] > dfb_mm[static_cast<size_t>(best)]) best = v;
  return best;
}

// The coarse path's end redone at full resolution: the MCS tree of the region's voxels within
// a ball around the end, from the path's point P where the ball ends (three radii of the lumen
// and four DFB errors back from the end), reaches the end's wall as its farthest voxel, as the
// tree over the whole region does; the path from there to P replaces the coarse one's points
// within the ball.
std::vector<int64_t> refine_end(const Region& region, std::span<const float> dfb_mm, std::vector<int64_t> path,
                                double near_end_mm, EdgeCost cost) {
  const Vec3 end_mm = region.mm_of(path.front());
  const double slack_mm = dfb_slack_mm(region);
  size_t p = 0;
  double deepest_mm = 0, reach_mm = 0;
  for (; p + 1 < path.size(); ++p) {
    deepest_mm = std::max(deepest_mm, static_cast<double>(dfb_mm[static_cast<size_t>(path[p])]));
    reach_mm = 3 * deepest_mm + 4 * slack_mm;  // (what axis_end_of_path looks at: 3 radii and 4 DFB errors)
    if (distance(region.mm_of(path[p]), end_mm) > reach_mm) break;
  }
  if (p == 0) return path;
  reach_mm = std::max(reach_mm, distance(region.mm_of(path[p]), end_mm)) + slack_mm;
  // The region's voxels within the ball, in a box of their own (one voxel of padding).
  const Geometry& box = region.box_geometry();
  const Vec3 centre = box.mm_to_index(end_mm);
  const Vec3& s = box.spacing_mm;
  const Index3 half{static_cast<int64_t>(reach_mm / s.x) + 1, static_cast<int64_t>(reach_mm / s.y) + 1,
                    static_cast<int64_t>(reach_mm / s.z) + 1};
  Index3 lo{}, dims{};
  for (int a = 0; a < 3; ++a) {
    const auto c = static_cast<int64_t>(std::llround(centre[a]));
    lo[a] = std::max<int64_t>(0, c - half[a]) - 1;
    dims[a] = std::min<int64_t>(region.box_dims()[a] - 1, c + half[a]) - lo[a] + 2;
  }
  std::vector<int64_t> local_boxes, global;
  std::vector<float> local_dfb;
  // (Distances in mm from index steps times the spacing: the direction matrix keeps lengths.
  // A row's voxels within the ball are one run of i, found without a test a voxel.)
  const Index3 e = region.box_ijk_of(path.front());
  for (int64_t k = lo[2] + 1; k < lo[2] + dims[2] - 1; ++k)
    for (int64_t j = lo[1] + 1; j < lo[1] + dims[1] - 1; ++j) {
      const double dy = static_cast<double>(j - e[1]) * s.y, dz = static_cast<double>(k - e[2]) * s.z;
      const double across = reach_mm * reach_mm - dy * dy - dz * dz;
      if (across < 0) continue;
      const auto half_i = static_cast<int64_t>(std::sqrt(across) / s.x);
      for (int64_t i = std::max(lo[0] + 1, e[0] - half_i); i <= std::min(lo[0] + dims[0] - 2, e[0] + half_i); ++i) {
        const int64_t v = region.region_index_box_ijk(i, j, k);
        if (v < 0) continue;
        local_boxes.push_back((i - lo[0]) + dims[0] * ((j - lo[1]) + dims[1] * (k - lo[2])));
        global.push_back(v);
        local_dfb.push_back(dfb_mm[static_cast<size_t>(v)]);
      }
    }
  const Index3 scan_lo{region.box_min_ijk()[0] + lo[0], region.box_min_ijk()[1] + lo[1], region.box_min_ijk()[2] + lo[2]};
  const Region ball = Region::from_box_indices(region.scan_geometry(), scan_lo, dims, std::move(local_boxes));
  const int64_t local_p = std::lower_bound(global.begin(), global.end(), path[p]) - global.begin();
  if (local_p >= ball.size() || global[static_cast<size_t>(local_p)] != path[p]) return path;
  const McsTree tree = build_mcs_tree(ball, local_dfb, local_p, cost);
  // The far end is where the coarse search found it: of the voxels within two blocks of the
  // coarse end, the one of largest DFS (the ball's own border, where the lumen runs on out of
  // it, is no end).
  int64_t far = -1;
  for (const int32_t v : tree.order) {
    if (distance(ball.mm_of(v), end_mm) > near_end_mm) continue;
    if (far < 0 || tree.dfs_mm[static_cast<size_t>(v)] > tree.dfs_mm[static_cast<size_t>(far)]) far = v;
  }
  if (far < 0) return path;
  std::vector<int64_t> refined;
  for (const int64_t v : trace_to_source(tree, far)) refined.push_back(global[static_cast<size_t>(v)]);
  refined.insert(refined.end(), path.begin() + static_cast<std::ptrdiff_t>(p) + 1, path.end());
  return refined;
}

}  // namespace

std::vector<int64_t> far_end_path(const Region& region, std::span<const float> dfb_mm, int64_t from, EdgeCost cost,
                                  const RunContext& ctx) {
  const BlockGrid grid = make_block_grid(region, dfb_mm);
  const Index3 f = region.box_ijk_of(from);
  const int64_t from_block = grid.blocks.region_index(grid.block_of(f[0], f[1], f[2]));
  const McsTree tree = build_mcs_tree(grid.blocks, grid.dfb_mm, from_block, cost, ctx);
  const std::vector<int64_t> blocks = trace_to_source(tree, farthest_voxel(tree));
  std::vector<int64_t> path;
  path.reserve(blocks.size());
  for (const int64_t b : blocks) path.push_back(deepest_of(voxels_of_block(region, grid, b), dfb_mm));
  // The end: of its block's voxels, the one farthest from the next point in (the wall of the
  // end, as a full-resolution tree's farthest voxel is).
  if (path.size() >= 2) {
    const Vec3 inward = region.mm_of(path[1]);
    double farthest = -1;
    for (const int64_t v : voxels_of_block(region, grid, blocks.front())) {
      const double d = distance(region.mm_of(v), inward);
      if (d > farthest) farthest = d, path[0] = v;
    }
  }
  const Vec3& block_mm = grid.blocks.box_geometry().spacing_mm;
  return refine_end(region, dfb_mm, std::move(path), 2 * std::sqrt(dot(block_mm, block_mm)), cost);
}

}  // namespace skelnav
