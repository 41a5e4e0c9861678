#pragma once
// Endoluminal direct volume rendering by CPU ray casting (paper §4: every navigation frame
// is a volume rendering of the CT from the camera).
//
// Per pixel: a perspective ray from the camera (CameraPose: position_mm, view, up, vertical
// fov_deg in (0, 120]; horizontal fov from the aspect ratio), sampled front to back every
// sample_step_mm with trilinear interpolation of the scan (HU), classified by the transfer
// function, opacity-corrected for the step, shaded (Phong, headlight; gradient by central
// differences of the trilinear scan, one voxel apart; reused for samples less than a voxel
// further along the same ray or contributing under 2%) and composited until alpha > 0.98
// (early ray termination) or the ray leaves the scan.
//
// Space leaping (paper §1's distance field put to work): where the ray is inside the
// navigable region, the DFB of the nearest region voxel minus leap_margin_mm is a distance the
// ray can jump without coming within a voxel cell of any non-region voxel, so it jumps (to
// the last sample position of the fixed step grid before that distance, so the samples taken
// are exactly those the ray would take without leaping); within the margin of the wall it
// steps on. The default margin (1.5 voxel diagonals) makes this exact as long as the
// region's voxels are transparent under the transfer function (air lumen with the
// endoluminal/biopsy presets); when some are not (e.g. tagged fluid inside a mask), the
// EmptySpaceMap leaps by the DFB of the region's transparent part instead, exact again.
// Empty-space skipping: a sample position whose trilinear cell has all 8 corners below the
// transfer function's first non-transparent HU is stepped over without sampling (exact for
// any transfer function). Both come from an EmptySpaceMap (empty_space.hpp), built once per
// scene; options.space_leaping = false turns both off.
//
// Depth: for every pixel, the distance along the ray (mm) where the accumulated opacity first
// reaches hit_alpha (infinity if never): used to hide overlays behind the wall and to pick.
//
// Full quality refines adaptively (RenderOptions::adaptive_refinement, tile_renderer.cpp):
// every 8th pixel is traced; an 8 x 8 cell whose corners and centre agree is filled
// bilinearly, the others are split (4 x 4, then 2 x 2), and a pixel between the rays of a
// 2 x 2 cell is filled from them where they agree, else traced.
//
// Threads: 64 x 64 pixel tiles in parallel (parallel_for); 8 x 8 bundles of rays share their
// first leaps and their steps over the wall's transparent shell, and two rays are marched in
// turn. Every pixel depends only on rays of its own tile (and fixed neighbours), never on
// scheduling, so the output is identical for any ctx.threads (a coarse ray on the border of
// two tiles is traced once for both, and gives the same pixel whichever traces it). Cost:
// O(pixels * samples per ray); with leaping a ray in the lumen costs O(log(distance) + wall
// samples). Memory: the image + depth (+ the EmptySpaceMap when the scene brings none).

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "skelnav/core/camera_pose.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/core/volume.hpp"
#include "skelnav/render/empty_space.hpp"
#include "skelnav/render/image.hpp"
#include "skelnav/render/transfer_function.hpp"
#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

/// What is rendered. References, not copies: the caller keeps them alive while rendering.
struct RenderScene {
  const ScalarVolume& scan;             // HU, the whole scan (geometry in mm, LPS)
  const Region& region;                 // navigable region on the scan's grid
  std::span<const float> dfb_mm = {};   // DFB per region voxel (distance/edt_region.hpp); empty: no leaping
  const Skeleton* skeleton = nullptr;   // for overlays; nullptr: none
  /// What the rays may skip, built once for this scan, region, DFB and transfer function
  /// (empty_space.hpp) and reused for every frame; nullptr: render_frame builds one per frame
  /// (one pass over the region's box), pick_point_mm skips nothing.
  const EmptySpaceMap* empty_space = nullptr;
};

/// Both qualities refine adaptively unless RenderOptions::adaptive_refinement is false.
enum class RenderQuality {
  interactive,  // 1/interactive_downscale of the resolution, twice the step, upscaled bilinearly
  full,         // the full resolution and step
};

struct OverlayOptions {
  bool centerline = true;   // paths[0] of the skeleton (the paper's green line, Fig. 6)
  bool branches = true;     // paths of level >= 1
  double line_width_px = 2.0;
  Rgba8 centerline_colour{40, 230, 70, 255};
  Rgba8 branch_colour{60, 170, 255, 255};
  /// Text drawn in the top-left corner (e.g. "DFS 123.4 mm"); empty: none.
  std::string caption;
};

struct RenderOptions {
  int width = 512;
  int height = 512;
  /// Ray sample spacing (mm); 0: half the smallest voxel spacing.
  double sample_step_mm = 0;
  RenderQuality quality = RenderQuality::full;
  /// Full quality: Levoy's adaptive refinement (tile_renderer.cpp): trace every 8th pixel in x
  /// and y, fill a cell bilinearly where its corners and centre agree (colours within a few
  /// levels, depths within 10%, the centre as the corners predict), else split it, down to
  /// 2 pixels. On the colon phantom and the chest-CT airway 17-26% of the rays are traced
  /// (bench/render); silhouettes, fold edges and highlights are traced. The frame is still
  /// identical for any thread count. false: trace every pixel. Interactive quality refines
  /// its smaller frame the same way.
  bool adaptive_refinement = true;
  int interactive_downscale = 2;
  TransferFunction transfer = preset_transfer_function(TransferPreset::endoluminal);
  bool shading = true;
  /// Space leaping inside the region (needs scene.dfb_mm) and transparent-cell skipping.
  bool space_leaping = true;
  /// Safety distance to the wall kept by a leap (mm); 0: 1.5 voxel diagonals (|spacing| * 1.5), the
  /// bound that makes leaping exact: a sample whose trilinear cell touches a non-region voxel
  /// is never skipped.
  double leap_margin_mm = 0;
  double early_termination_alpha = 0.98;
  /// Opacity at which a ray counts as hitting the wall (depth buffer, overlays, pick).
  double hit_alpha = 0.5;
  /// Rays stop after this distance (mm); 0: when they leave the scan.
  double max_distance_mm = 0;
  Rgba8 background{0, 0, 0, 255};
  /// Skeleton lines and caption (drawn only when scene.skeleton / caption are set).
  bool draw_overlays = true;
  OverlayOptions overlays;
};

/// Work counters of one frame (tests use them to show leaping saves samples).
struct RenderStats {
  int64_t rays = 0;
  int64_t samples = 0;       // trilinear scan samples classified
  int64_t leaps = 0;         // DFB jumps taken
  int64_t skipped = 0;       // sample positions stepped over in transparent cells
  int64_t bundle_steps = 0;  // sample positions a bundle of rays stepped over at once, each ray's cell transparent
  int64_t interpolated = 0;  // pixels filled from traced neighbours (adaptive_refinement)
  int64_t terminated = 0;    // rays stopped by early termination
};

struct FrameBuffers {
  Image image;                  // width x height RGBA8
  std::vector<float> depth_mm;  // per pixel (row-major, top row first): hit distance, +inf for none
  RenderStats stats;
};

/// Throws InputError when the pose cannot be rendered: a non-finite number, a zero or
/// non-finite view or up vector, up parallel to view, fov_deg outside (0, 120], or a
/// position outside the scan's extent (all with the offending values and what to do).
/// `up` need not be exactly orthogonal to view nor unit: it is orthonormalised.
void validate_pose(const ScalarVolume& scan, const CameraPose& pose);
/// validate_pose's checks that need no scan (all but the position's place), for a command to
/// run before it reads the scan.
void validate_pose_shape(const CameraPose& pose);

/// Throws InputError for width/height outside [1, 8192], a negative or non-finite step, etc.
void validate_render_options(const RenderOptions& options);

/// The frame, its depth buffer and counters. Validates pose and options first.
FrameBuffers render_frame_buffers(const RenderScene& scene, const CameraPose& pose, const RenderOptions& options,
                                  const RunContext& ctx = {});
/// render_frame_buffers() into `fb`, reusing its storage: for a viewer or a movie, whose frames
/// keep their size, a full-quality frame then allocates (and page-faults in) no buffers. A bad
/// pose or bad options leave fb as it was (they are checked first).
void render_frame_buffers_into(FrameBuffers& fb, const RenderScene& scene, const CameraPose& pose,
                               const RenderOptions& options, const RunContext& ctx = {});

/// The frame only (render_frame_buffers(...).image).
Image render_frame(const RenderScene& scene, const CameraPose& pose, const RenderOptions& options,
                   const RunContext& ctx = {});

/// Unit direction (mm, LPS) of the ray through pixel (x_px, y_px) of a width x height frame
/// (continuous pixel coordinates: the centre of pixel (i, j) is (i + 0.5, j + 0.5); y down).
Vec3 pixel_ray_direction(const CameraPose& pose, int width, int height, double x_px, double y_px);

/// Projects a point into the frame: pixel coordinates and distance from the camera (mm);
/// nullopt when the point is behind the camera (or on its plane).
struct ProjectedPoint {
  double x_px = 0, y_px = 0, distance_mm = 0;
};
std::optional<ProjectedPoint> project_point(const CameraPose& pose, int width, int height, const Vec3& xyz_mm);

/// The first opaque point (accumulated opacity >= options.hit_alpha) along the ray through
/// pixel (x_px, y_px) of a frame of options.width x options.height, in mm (LPS); nullopt when
/// the ray leaves the scan (or max distance) first. Same sampling as render_frame (full
/// quality), so it agrees with the depth buffer. Cost: one ray. Thread safe.
std::optional<Vec3> pick_point_mm(const RenderScene& scene, const CameraPose& pose, const RenderOptions& options,
                                  double x_px, double y_px);

/// Draws the skeleton's paths (options.overlays) into `buffers.image`, hidden where the wall is
/// in front: a line pixel is drawn only where the line's distance from the camera is less
/// than depth_mm at that pixel. render_frame calls it when options.draw_overlays is set.
void draw_skeleton_overlay(FrameBuffers& buffers, const Skeleton& skeleton, const CameraPose& pose,
                           const OverlayOptions& overlays);

}  // namespace skelnav
