#pragma once
// Sampling a per-region-voxel field (one value per region index, e.g. the DFB in mm)
// at arbitrary physical points. Voxels outside the region read as `outside_value`
// (0 for the DFB, which is what makes the field continuous across the wall).

#include <cstdint>
#include <span>

#include "skelnav/core/region.hpp"

namespace skelnav {

/// Value of voxel (i, j, k) in box coordinates; outside_value off the region.
inline float region_field_at_box_ijk(const Region& region, std::span<const float> field, int64_t i, int64_t j,
                                     int64_t k, float outside_value = 0.0f) {
  const int64_t r = region.region_index_box_ijk(i, j, k);
  return r < 0 ? outside_value : field[static_cast<size_t>(r)];
}

/// Trilinear interpolation at a continuous box index (voxel centres at integers).
/// Cost: 8 lookups. Thread safe.
float sample_region_field_box(const Region& region, std::span<const float> field, const Vec3& box_ijk,
                              float outside_value = 0.0f);

/// Trilinear interpolation at a physical point (mm, LPS).
inline float sample_region_field_mm(const Region& region, std::span<const float> field, const Vec3& xyz_mm,
                                    float outside_value = 0.0f) {
  return sample_region_field_box(region, field, region.box_geometry().mm_to_index(xyz_mm), outside_value);
}

/// Gradient (per mm, in physical LPS axes) of the trilinear field by central
/// differences with step h_mm along each physical axis.
Vec3 region_field_gradient_mm(const Region& region, std::span<const float> field, const Vec3& xyz_mm,
                              double h_mm, float outside_value = 0.0f);

}  // namespace skelnav
