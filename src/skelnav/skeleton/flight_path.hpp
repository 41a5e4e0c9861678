#pragma once
// The camera's flight path: a skeleton path smoothed to sub-voxel precision and
// resampled at equal arc length, never nearer the wall than the voxel path it
// comes from is within the smoothing window (paper §3.2: "smoother navigation along
// the precomputed voxel-based flight path").

#include <span>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/vec3.hpp"
#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

struct FlightPath {
  std::vector<Vec3> points_mm;     // equally spaced along the curve (mm, LPS)
  std::vector<double> arc_mm;      // arc length from points_mm[0]
  std::vector<double> radius_mm;   // DFB at each point (trilinear)
  std::vector<double> dfs_mm;      // distance from source, interpolated from the voxel path
  double step_mm = 0;              // spacing of the samples

  double length_mm() const { return arc_mm.empty() ? 0.0 : arc_mm.back(); }
  /// Point at arc length s (clamped to the ends), linear between samples.
  Vec3 point_at(double s_mm) const;
  /// Unit tangent at arc length s (toward increasing s).
  Vec3 tangent_at(double s_mm) const;
  /// Distance from source at arc length s.
  double dfs_at(double s_mm) const;
  /// Arc length of the sample nearest to a point (linear scan; O(samples)).
  double nearest_arc_mm(const Vec3& xyz_mm) const;
};

struct FlightPathOptions {
  double step_mm = 0;            // 0: half the smallest voxel spacing
  double smoothing_mm = 0;       // Gaussian sigma along the path; 0: 2 voxel lengths
};

/// Smooths `path` and resamples it. `dfb_mm` is the region's DFB (one value per
/// region voxel); each smoothed point is pulled back toward its voxel point until
/// its interpolated DFB is at least the lowest DFB of the voxel path within the
/// smoothing window (3 sigma either side). Held to the DFB of its own voxel point, the
/// curve would follow the voxel staircase, whose every step touches the DFB's ridge (an
/// oblique tube's flight path was as long as the staircase, 8-15% over its axis).
/// Cost: O(path points * smoothing window). A path of one point gives one sample.
FlightPath make_flight_path(const SkeletonPath& path, const Region& region, std::span<const float> dfb_mm,
                            const FlightPathOptions& options = {});

}  // namespace skelnav
