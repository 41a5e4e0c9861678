#pragma once
// A result at a glance: three orthogonal maximum-intensity projections of the
// region's DFB (axial, coronal, sagittal, side by side) with the skeleton's paths
// drawn in colour (main centerline green, branches by level), the source S (blue)
// and the end E (red). One pixel per smallest voxel spacing, so the views keep the
// scan's proportions.
// Cost: O(region voxels + box pixels). Views are in the scan's index axes (i to the
// right; k upward in the coronal and sagittal views).

#include <span>

#include "skelnav/core/region.hpp"
#include "skelnav/render/image.hpp"
#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

Image render_skeleton_preview(const Region& region, std::span<const float> dfb_mm, const Skeleton& skeleton);

/// Colour of the paths of a level (0: the main centerline).
Rgba8 skeleton_level_colour(int level);

}  // namespace skelnav
