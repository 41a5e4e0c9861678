#pragma once
// A result at a glance: three orthogonal maximum-intensity projections of the
// region's DFB (axial, coronal, sagittal, side by side) with the skeleton's paths
// drawn in colour (main centerline green, branches by level), the source S (blue)
// and the end E (red). One pixel per smallest voxel spacing (finer for small regions: the
// picture is at least 1200 px wide), so the views keep the scan's proportions.
// Views are in the radiological convention whatever the direction matrix
// (radiological_axes.hpp: patient right on the left of the axial and coronal views, anterior
// at the top of the axial one and on the left of the sagittal one, superior at the top), each
// titled, with R/L, A/P, S/I at its edges: a scan stored with direction (-1,-1,1) gives the
// same picture as its LPS twin.
// Cost: O(region voxels + picture pixels).

#include <span>

#include "skelnav/core/region.hpp"
#include "skelnav/render/image.hpp"
#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

Image render_skeleton_preview(const Region& region, std::span<const float> dfb_mm, const Skeleton& skeleton);

/// Colour of the paths of a level (0: the main centerline).
Rgba8 skeleton_level_colour(int level);

}  // namespace skelnav
