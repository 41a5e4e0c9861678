#pragma once
// Small analytic scenes for the render tests: a straight air tube (radius R) in soft tissue.

#include <cmath>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/volume.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/render/render_frame.hpp"
#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav::test {

struct TubeScene {
  ScalarVolume scan;
  Region region;
  std::vector<float> dfb_mm;
  Skeleton skeleton;   // the tube's axis as a one-path skeleton
  double radius_mm = 0;
  Vec3 axis_point_mm;  // a point on the axis (x varies along the tube)
};

/// Tube along x through the middle of an nx x n x n grid of the given spacing (mm); air (-1000
/// HU) within radius_mm of the axis, 40 HU outside; region = the air voxels. End caps: the
/// first and last `cap` slices along x are tissue, so the tube is closed.
inline TubeScene make_tube_scene(int nx, int n, Vec3 spacing, double radius_mm, int cap = 2) {
  TubeScene s;
  Geometry g;
  g.dims = {nx, n, n};
  g.spacing_mm = spacing;
  g.origin_mm = {-10.0, -5.0, 3.0};
  s.scan = ScalarVolume(g, 40.0f);
  MaskVolume mask(g, 0);
  const double cy = (n - 1) * 0.5 * spacing.y, cz = (n - 1) * 0.5 * spacing.z;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = cap; i < nx - cap; ++i) {
        const double dy = j * spacing.y - cy, dz = k * spacing.z - cz;
        if (dy * dy + dz * dz <= radius_mm * radius_mm) {
          s.scan.at(i, j, k) = -1000.0f;
          mask.at(i, j, k) = 1;
        }
      }
  s.region = Region::from_mask(mask);
  s.dfb_mm = distance_from_boundary_mm(s.region);
  s.radius_mm = radius_mm;
  s.axis_point_mm = g.index_to_mm({0, (n - 1) * 0.5, (n - 1) * 0.5});
  s.skeleton.volume = g;
  SkeletonPath path;
  for (int i = nx - cap - 1; i >= cap; --i) {
    const Index3 ijk{i, (n - 1) / 2, (n - 1) / 2};
    path.ijk.push_back(ijk);
    path.xyz_mm.push_back(g.index_to_mm({static_cast<double>(i), (n - 1) * 0.5, (n - 1) * 0.5}));
    path.radius_mm.push_back(radius_mm);
    path.dfs_mm.push_back((i - cap) * spacing.x);
  }
  s.skeleton.paths.push_back(path);
  return s;
}

/// A pixel whose ray, from a camera on the tube's axis looking along +x, meets the tube's side
/// wall: at the analytic distance R / sin(angle to the axis). The opacity threshold sits about
/// half a voxel inside the air/tissue edge, so allow a voxel measured across the wall (the
/// distance along the ray stretches by 1 / sin).
struct SideWallPixel {
  size_t index;  // x + width * y
  double expected_mm, tolerance_mm;
};

/// Every third pixel in x and y of a width x height frame from `pose` whose ray meets the side
/// wall within max_along_mm along the axis (before the far cap).
inline std::vector<SideWallPixel> side_wall_pixels(const TubeScene& s, const CameraPose& pose, int width, int height,
                                                   double max_along_mm = 60) {
  std::vector<SideWallPixel> out;
  for (int y = 0; y < height; y += 3)
    for (int x = 0; x < width; x += 3) {
      const Vec3 dir = pixel_ray_direction(pose, width, height, x + 0.5, y + 0.5);
      const double sin_angle = std::sqrt(dir.y * dir.y + dir.z * dir.z);
      const double expected = s.radius_mm / sin_angle;
      if (expected * dir.x > max_along_mm) continue;
      out.push_back({static_cast<size_t>(x) + static_cast<size_t>(width) * static_cast<size_t>(y), expected,
                     1.5 / sin_angle});
    }
  return out;
}

}  // namespace skelnav::test
