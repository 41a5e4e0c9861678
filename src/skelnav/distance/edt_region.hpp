#pragma once
// Exact Euclidean distance from boundary (DFB) of a navigable region. Paper §1-2
// ("DFB values ... are the exact real Euclidian distances", Saito et al. [22]).
//
// Sections: DfbWork (work counter), distance_from_boundary_mm.
//
// Algorithm: the separable exact transform in squared distances (Saito-Toriwaki's
// decomposition; each 1-D pass is Felzenszwalb-Huttenlocher's lower envelope of
// parabolas), restricted to the region. Along any grid line, a site beyond a
// non-region voxel can never be nearer than that non-region voxel (its value is
// 0 in every pass), so each maximal run of region voxels on a line is solved on
// its own, with its two bounding non-region voxels as zero-valued sites. Runs are
// found from the region's membership bits (Region::contains_box_index), so
// nothing of size box or scan is ever allocated or walked.

#include <cstdint>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"

namespace skelnav {

/// What one DFB computation touched; a test uses it to show that the cost follows
/// the region, not its box or the scan.
struct DfbWork {
  /// Membership lookups made by the three 1-D passes. Per axis: one run-start test
  /// per region voxel, then each run of L voxels is walked (L lookups) up to its
  /// stopping non-region voxel (1 more): 2 * region_voxels + runs per axis, so
  /// 6 * region_voxels < voxels_visited <= 9 * region_voxels, whatever the box or scan.
  int64_t voxels_visited = 0;
  /// Runs of region voxels along x, y and z (summed over the three axes).
  int64_t runs = 0;
};

/// Exact Euclidean distance (mm) from each region voxel centre to the nearest
/// non-region voxel centre (voxels outside the scan count as non-region: the
/// Region's box is padded by >= 1 non-region voxel, so that falls out), with the
/// scan's anisotropic spacing (spacing_mm; the direction matrix does not change
/// distances). out[r] is the DFB of region voxel r (region index order); every
/// value is >= the smallest spacing.
///
/// Exactness: squared distances are accumulated in double; out[r] is
/// float(sqrt(d2)), i.e. exact up to float rounding of the true distance.
/// Cost: three passes, each O(region voxels) time (at most 3 * region voxels
/// membership-bit lookups per pass, see DfbWork); memory one double + one float per
/// region voxel, plus O(longest run) scratch per task. Nothing of the box's or the
/// scan's size is allocated or walked. Threaded with parallel_for over blocks of
/// region indices (a run belongs to the block holding its first voxel); every run
/// writes only its own voxels, so the output is bit-identical for any ctx.threads.
/// Measured: docs/benchmarks.md (`make bench`).
/// Progress: ctx.report("dfb", f) before and after each pass (Cancelled is thrown
/// from the calling thread, between passes).
/// Degenerate cases: empty region -> empty vector (not an error).
std::vector<float> distance_from_boundary_mm(const Region& region, const RunContext& ctx = {});

/// The same, also reporting the work done into `work` (overwritten).
std::vector<float> distance_from_boundary_mm(const Region& region, const RunContext& ctx, DfbWork& work);

}  // namespace skelnav
