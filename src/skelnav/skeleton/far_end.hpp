#pragma once
// The first sweep of the automatic source (skeletonize.hpp, SourceSide::kFarthest), on a
// coarser grid: where the region ends farthest from a voxel, and the way in from there.
//
// Why: the sweep only has to find which end of the region lies farthest along the lumen, and
// the way from that end's wall up onto its axis (for axis_end_of_path, path_ends.hpp, which
// places the source on the axis from the region itself). A full-resolution minimum-cost tree
// for that cost as much as the tree from the source that follows it; on blocks of 2x2x2 voxels
// it costs a fraction of it.
//
// The coarse grid: a block is in it when any of its voxels is in the region (so the region's
// connections are kept), its DFB is the largest of its voxels' (the block's deepest). A block
// is 2 voxels along an axis whose spacing is within 1.5 x the finest, 1 along a coarser one
// (2x2x2 on 0.7x0.7x1.0 mm voxels, 2x2x1 on 0.7x0.7x1.6 mm: thick slices are not merged
// further); blocks are padded by one, as a region's box is. The tree is the MCS tree of that
// grid with the same cost, from the block holding `from`; the far end is its block of largest
// DFS, and the coarse path runs through the deepest voxel of each block of the tree's path back
// to `from`'s block.
// The end redone at full resolution: the MCS tree of the region's voxels within a ball around
// the coarse end, as far back along the path as axis_end_of_path looks (3 radii and 4 DFB
// errors), from the path's point there; of the voxels within two blocks of the coarse end, the
// one of largest DFS is the end (on its wall, as a full sweep's farthest voxel is), and the
// tree's path from it replaces the coarse path within the ball.
// Returns region voxels from the end inward (the refined part 26-connected, then a voxel a
// block).
// Cost: O(N) to build the grid, MCS trees over about N / 8 blocks (N / 4 on thick slices, plus
// the blocks a surface crosses) and over the ball's voxels; memory: the grid's arrays.

#include <cstdint>
#include <span>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace skelnav {

std::vector<int64_t> far_end_path(const Region& region, std::span<const float> dfb_mm, int64_t from, EdgeCost cost,
                                  const RunContext& ctx = {});

}  // namespace skelnav
