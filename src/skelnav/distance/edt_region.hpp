#pragma once
// Exact Euclidean distance from boundary (DFB) of a navigable region. Paper §1-2.

#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"

namespace skelnav {

/// Exact Euclidean distance (mm) from each region voxel centre to the nearest
/// non-region voxel centre (voxels outside the scan count as non-region), with the
/// scan's anisotropic spacing. out[r] is the DFB of region voxel r; every value is
/// > 0 (at least the smallest spacing).
/// Separable exact transform (squared distances along x, then lower envelopes of
/// parabolas along y and z) restricted to the region's runs: along each line only
/// the foreground runs and their bounding background voxels are visited.
/// Cost: O(region voxels) time per axis; one float per region voxel plus scratch per
/// thread. Identical output for any ctx.threads. Empty region -> empty vector.
std::vector<float> distance_from_boundary_mm(const Region& region, const RunContext& ctx = {});

}  // namespace skelnav
