#pragma once
// The paper's §2: minimum-cost spanning tree over the region's 26-neighbour graph
// (Dijkstra, DFB cost), then the main centerline and its branches (Steps 1-3).

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

/// The minimum-cost spanning tree from a source voxel. Indices are region indices.
struct McsTree {
  int64_t source = -1;
  std::vector<int32_t> parent;      // -1 for the source and for voxels not reached
  std::vector<float> dfs_mm;        // distance from source along the tree (mm); -1 if not reached
  std::vector<int32_t> order;       // region indices in the order they left the heap
};

}  // namespace skelnav
