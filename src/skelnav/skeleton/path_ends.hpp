#pragma once
// Where a path through a lumen should end: on the lumen's axis, not on its wall.
//
// The MCS tree's farthest voxel from the source (the end E, an automatic source, a branch
// tip) lies on the wall of its end: on the rim of a rounded end (8-13 mm off the axis in a
// colon), in a corner of a flat cut. axis_end_of_path moves such an end to where the axis
// ends, in two steps:
//   1. Back along the path to where its DFB stops rising (the top of the ramp up from the
//      wall): the centre of a rounded end's half ball, or the apex of the cone of balls that
//      touch both a flat cut and the wall.
//   2. Ahead of that point, out of the end along the lumen's direction (taken from the path
//      farther in, clear of the end's own turn): the region voxels there form the end's cap;
//      its last half radius is a small cap (about 0.65 r^3) at a dome, a slab of the whole lumen
//      (about 1.57 r^3) at a flat cut. At a cut the end is the centre of the cut's face (the
//      voxels whose next voxel out along the axis is outside); at a rounded end, the centre of
//      the layer one radius short of the dome's tip.
// An end voxel on the scan's first or last slice (along any index axis) is a cut where the
// lumen leaves the scan: the end is the centre of the region's voxels on that slice around it.
// Units: mm. Cost: O(path points within a few radii of the end + the slab's voxels).
// Deterministic (ties: the smaller region index). A path of one voxel is its own end.

#include <cstdint>
#include <span>
#include <vector>

#include "skelnav/core/region.hpp"

namespace skelnav {

/// How far the DFB at a voxel centre may lie from the true distance to the wall: half the
/// largest voxel spacing (mm).
double dfb_slack_mm(const Region& region);

/// `path` lists region voxels from the end to be placed (path[0]) inward; returns the region
/// voxel where the axis ends (see above). It may lie off the path (step 2), never outside
/// the region. Tolerances are half the largest voxel spacing (the DFB's own error at voxel
/// centres), so the result does not depend on the scan's resolution beyond it.
/// whole_lumen: the path is the lumen's own (the centerline's ends): a flat stretch along the
/// wall below half the lumen's radius near the end is not taken for the top of the ramp. Not
/// for a branch, whose path runs on into its parent's wider lumen.
int64_t axis_end_of_path(const Region& region, std::span<const float> dfb_mm, std::span<const int64_t> path,
                         bool whole_lumen = true);

/// Step 1 alone: the index in `path` where its DFB stops rising (cheap: O(path points within
/// a few radii of the end), no look at the region around it). For a side sub-tree of the MCS
/// tree it is the centre of the branch's end ball when the sub-tree is a tube of its own, and
/// lies back in the parent's lumen when it is a pocket (whose DFB rises on into the parent).
size_t ramp_top_of_path(const Region& region, std::span<const float> dfb_mm, std::span<const int64_t> path);

}  // namespace skelnav
