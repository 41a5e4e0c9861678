#pragma once
// Closing the enclosed cavities of a navigable region. A threshold leaves isolated
// voxels inside a lumen (noise above the window, a speck of fluid) as holes; each one
// caps the DFB of everything around it, and with it the centerline and the camera.
// A hole is a set of non-region voxels that no 6-connected path of non-region
// voxels joins to the outside of the region's box (the complement of a 26-connected
// region is taken 6-connected).

#include "skelnav/core/region.hpp"

namespace skelnav {

struct HoleFillResult {
  Region region;            // the input region plus its holes
  int64_t filled_voxels = 0;
};

/// The complement's components are found a box slice at a time on their runs along x
/// (segment/slab_components.hpp), so no box-sized array is made.
/// Cost: O(box voxels) time; memory: one box slice of bytes plus 24 bytes a run of the
/// complement (about one run a box row more than the region's). The box stays the same.
HoleFillResult fill_region_holes(const Region& region);

}  // namespace skelnav
