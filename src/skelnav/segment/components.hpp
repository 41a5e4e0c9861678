#pragma once
// Connected components of the voxels a predicate selects, on a scan's grid
// (6- or 26-connectivity), by breadth-first flood fill. The building block of every
// region mode (segment/navigable_region.hpp).
//
// Labels are deterministic: the whole-scan labelling visits voxels in scan order
// (x fastest) and numbers a component 1, 2, ... when its first voxel is met; a
// component's `first_ijk` is that voxel. Everything here is serial and independent
// of any thread count.
//
// Cost: label_components: O(scan voxels + 27 x selected voxels) time, one bit per
// scan voxel plus the BFS frontier. flood_component: O(27 x component voxels) time
// (it never walks the rest of the scan), one bit per scan voxel (zeroed, not walked)
// plus the component's indices (8 bytes per voxel).

#include <cstdint>
#include <functional>
#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/core/region.hpp"

namespace skelnav {

/// One connected component, in scan voxel indices.
struct ComponentReport {
  int64_t label = 0;          // 1-based, scan order of first voxels (0 when not from a labelling)
  int64_t voxels = 0;
  Index3 min_ijk{0, 0, 0};    // inclusive bounding box
  Index3 max_ijk{0, 0, 0};
  Index3 first_ijk{0, 0, 0};  // its first voxel in scan order (for labelling) or its seed
  bool touches_border = false;  // has a voxel on a face of the scan
  double volume_ml = 0;       // voxels x voxel volume (mm^3) / 1000
};

/// Selection predicate on scan linear indices (i + nx * (j + ny * k)). Must be pure.
using VoxelPredicate = std::function<bool(int64_t linear_index)>;

/// Every component of the selected voxels, ordered by label. connectivity: 6 or 26
/// (anything else: std::invalid_argument, a programmer error). No selected voxel: empty.
std::vector<ComponentReport> label_components(const Geometry& scan, const VoxelPredicate& selected,
                                              int connectivity);

struct FloodResult {
  ComponentReport report;               // label 0, first_ijk = the seed
  std::vector<int64_t> linear_indices;  // ascending scan linear indices of the component
  int64_t voxels_tested = 0;            // predicate evaluations: the work counter
};

/// The component holding `seed_ijk` (which must be inside the grid and selected; an
/// unselected seed gives an empty result).
FloodResult flood_component(const Geometry& scan, const VoxelPredicate& selected, int connectivity,
                            const Index3& seed_ijk);

/// The Region (core/region.hpp, padding 1) of ascending scan linear indices.
/// Cost: O(indices). Empty input: an empty Region on the scan's grid.
Region region_from_scan_indices(const Geometry& scan, const std::vector<int64_t>& ascending_linear_indices);

}  // namespace skelnav
