#pragma once
// Surface coverage of a fly-through: which part of the region's wall the reader saw
// (Pickhardt et al.: about 77% of the colon wall in one direction, about 94% in both).
//
// Wall surface: the faces between a region voxel and a 6-neighbour outside the region (faces
// of the voxel grid, area = product of the two in-plane spacings, mm^2, corrected for the
// staircase when the DFB is given: see extract_wall_surface). A face is seen from a
// frame when (1) its centre lies in the camera's view frustum (vertical fov_deg, aspect
// width/height of CoverageOptions), within max_distance_mm, (2) it faces the camera (its
// normal, pointing into the lumen, has a positive dot product with the direction to the
// camera) and (3) the line of sight from the camera to it stays in the region: decided with
// a depth map of the frame (depth_width x depth_height rays marched through the region by
// DFB sphere tracing to the first non-region voxel) — the face is visible when its distance
// is at most the largest hit depth of the 3x3 depth pixels around its projection plus
// depth_tolerance_mm (a shadow-map test; exact up to the depth map's resolution at silhouettes).
//
// Missed patches: connected components of unseen faces (two faces connect when their voxels
// are equal or 26-neighbours), with area, centroid and the DFS of the nearest point of the
// given path; those of at least min_patch_mm2 are listed, largest first.
//
// Cost: faces + frames * (depth pixels * sphere-tracing steps + faces). Memory: ~40 bytes per
// face + 4 bytes per region voxel. Identical output for any ctx.threads.

#include <cstdint>
#include <span>
#include <vector>

#include "skelnav/core/camera_pose.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"

namespace skelnav {

struct WallSurface {
  std::vector<int64_t> voxel;     // region index of the face's region voxel
  std::vector<uint8_t> side;      // 0..5: -x, +x, -y, +y, -z, +z (box index axes) toward the outside
  std::vector<Vec3> centre_mm;    // face centre (mm, LPS)
  std::vector<Vec3> normal;       // unit normal pointing into the region (toward the lumen)
  std::vector<float> area_mm2;
  double total_area_mm2 = 0;
  int64_t size() const { return static_cast<int64_t>(voxel.size()); }
};

/// All wall faces of the region, in ascending (region index, side) order. O(region voxels).
/// Without dfb_mm a face's area is the voxel face's, so the wall's area comes out as the
/// staircase's: 4/pi too large on a cylinder, up to sqrt 3 on a plane oblique to every axis.
/// With the region's DFB, each face's area is corrected by the wall's normal there (from the DFB
/// gradient 1.5 voxels inside): exact on planes at any angle. InputError for a DFB of another size.
WallSurface extract_wall_surface(const Region& region, std::span<const float> dfb_mm = {});

struct CoverageOptions {
  int width = 1;                    // aspect of the view frustum (width / height)
  int height = 1;
  int depth_width = 256;            // depth map resolution
  int depth_height = 256;
  double max_distance_mm = 0;       // 0: unlimited
  double depth_tolerance_mm = 0;    // 0: one voxel diagonal
  double min_patch_mm2 = 10;        // report missed patches of at least this area
};

/// Marks the faces seen from any of `frames` (each with its own fov_deg). seen[f] is 0 or 1.
/// Poses are not validated beyond finiteness; a pose outside the region sees nothing.
std::vector<uint8_t> seen_faces(const WallSurface& surface, const Region& region, std::span<const float> dfb_mm,
                                std::span<const CameraPose> frames, const CoverageOptions& options,
                                const RunContext& ctx = {});

struct MissedPatch {
  double area_mm2 = 0;
  int64_t faces = 0;
  Vec3 centroid_mm;     // area-weighted mean of face centres (may lie off a curved patch)
  Vec3 on_wall_mm;      // a point of the patch: the centre of its face nearest the centroid
  double dfs_mm = -1;   // DFS of the path point nearest on_wall_mm (-1 when no path is given)
};

struct CoverageSummary {
  int64_t faces = 0;
  double total_area_mm2 = 0;
  double seen_area_mm2 = 0;
  double percent_seen = 0;          // 100 * seen / total (0 for an empty surface)
  std::vector<MissedPatch> missed;  // area >= min_patch_mm2, largest first (ties: smallest centroid)
};

/// Labels of the unseen faces' patches: label[f] = the patch of face f (0, 1, ... in order of
/// each patch's first face), -1 for a seen face. `patches` gets the number of patches.
std::vector<int32_t> label_unseen_patches(const WallSurface& surface, const Region& region,
                                          std::span<const uint8_t> seen, int32_t* patches = nullptr);

/// Percentage seen and missed patches. path_points_mm / path_dfs_mm (same length, may be empty)
/// give each patch's DFS from the nearest path point.
CoverageSummary summarize_coverage(const WallSurface& surface, const Region& region, std::span<const uint8_t> seen,
                                   double min_patch_mm2, std::span<const Vec3> path_points_mm = {},
                                   std::span<const double> path_dfs_mm = {});

}  // namespace skelnav
