// The endoluminal ray caster (see render_frame.hpp for the contract).
//   1. Validation
//   2. Frame set-up: camera basis, physical <-> index transforms
//   4. Frames (in tiles, tile_renderer.cpp), interactive quality, pick
//   5. Skeleton overlay
// (3., the ray itself, is ray_caster.cpp.)

#include "skelnav/render/render_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <utility>

#include "skelnav/core/error.hpp"
#include "skelnav/core/parallel.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/render/render_internal.hpp"
#include "skelnav/render/tile_renderer.hpp"

namespace skelnav {

// ---- 1. Validation ------------------------------------------------------------------------

void validate_pose_shape(const CameraPose& pose) {
  if (!is_finite(pose.position_mm)) {
    throw InputError("camera position " + vec_text(pose.position_mm) + " is not a finite point; give x, y, z in mm");
  }
  if (!is_finite(pose.view) || norm(pose.view) < 1e-9) {
    throw InputError("camera view vector " + vec_text(pose.view) +
                     " is zero or not finite; give the direction the camera looks along");
  }
  if (!is_finite(pose.up) || norm(pose.up) < 1e-9) {
    throw InputError("camera up vector " + vec_text(pose.up) + " is zero or not finite; give a direction not parallel to view");
  }
  if (norm(cross(normalized(pose.view), normalized(pose.up))) < 1e-6) {
    throw InputError("camera up vector " + vec_text(pose.up) + " is parallel to the view vector " +
                     vec_text(pose.view) + "; give an up direction across the view");
  }
  if (!std::isfinite(pose.fov_deg) || pose.fov_deg <= 0 || pose.fov_deg > 120) {
    throw InputError("field of view " + number_text(pose.fov_deg) +
                     " degrees is outside (0, 120]; give fov_deg in the pose, or --fov, between 1 and 120");
  }
}

void validate_pose(const ScalarVolume& scan, const CameraPose& pose) {
  validate_pose_shape(pose);
  const Geometry& g = scan.geometry;
  if (g.voxel_count() <= 0) throw InputError("the scan is empty; nothing to render");
  const Vec3 ijk = g.mm_to_index(pose.position_mm);
  for (int a = 0; a < 3; ++a) {
    if (!(ijk[a] >= -0.5 && ijk[a] <= static_cast<double>(g.dims[a]) - 0.5)) {
      const Vec3 lo = g.index_to_mm({-0.5, -0.5, -0.5});
      const Vec3 hi = g.index_to_mm({g.dims[0] - 0.5, g.dims[1] - 0.5, g.dims[2] - 0.5});
      throw InputError("camera position " + vec_text(pose.position_mm) + " mm (voxel " + vec_text(ijk) +
                       ") lies outside the scan, whose corners are " + vec_text(lo) + " and " + vec_text(hi) +
                       " mm; place the camera inside the volume");
    }
  }
}

void validate_render_options(const RenderOptions& o) {
  if (o.width < 1 || o.height < 1 || o.width > 8192 || o.height > 8192) {
    throw InputError("frame size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                     " is outside 1..8192 pixels per side");
  }
  if (!std::isfinite(o.sample_step_mm) || o.sample_step_mm < 0) {
    throw InputError("sample step " + number_text(o.sample_step_mm) + " mm must be positive (or 0 for automatic)");
  }
  if (!std::isfinite(o.leap_margin_mm) || o.leap_margin_mm < 0) throw InputError("leap margin must be >= 0 mm");
  if (!std::isfinite(o.max_distance_mm) || o.max_distance_mm < 0) throw InputError("max distance must be >= 0 mm");
  if (o.interactive_downscale < 1 || o.interactive_downscale > 16) throw InputError("interactive downscale must be 1..16");
  if (o.transfer.table.size() != TransferFunction::kTableSize ||
      o.transfer.specular_table.size() != TransferFunction::kSpecularTableSize) {
    throw InputError("the transfer function has no lookup tables; build it with make_transfer_function");
  }
  if (!(o.hit_alpha > 0 && o.hit_alpha <= 1) || !(o.early_termination_alpha > 0 && o.early_termination_alpha <= 1)) {
    throw InputError("hit and early-termination opacities must lie in (0, 1]");
  }
}

// ---- 2. Frame set-up ------------------------------------------------------------------------

namespace detail {

CameraBasis make_camera_basis(const CameraPose& pose, int width, int height) {
  CameraBasis b;
  b.eye_mm = pose.position_mm;
  b.view = normalized(pose.view);
  b.right = normalized(cross(b.view, pose.up));  // screen x to the right, y down
  b.down = cross(b.view, b.right);               // = -up (orthonormalised)
  b.tan_half_v = std::tan(pose.fov_deg * M_PI / 360.0);
  b.tan_half_h = b.tan_half_v * width / height;
  b.width = width;
  b.height = height;
  b.x_scale = 2.0 * b.tan_half_h / width;
  b.y_scale = 2.0 * b.tan_half_v / height;
  return b;
}

IndexTransform make_index_transform(const Geometry& g) {
  IndexTransform t;
  // ijk = S^-1 R^T (x - o); gradient_mm = R S^-1 gradient_ijk.
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      t.mm_to_ijk[3 * r + c] = g.direction[3 * c + r] / g.spacing_mm[r];
      t.grad_ijk_to_mm[3 * r + c] = g.direction[3 * r + c] / g.spacing_mm[c];
    }
  t.origin_mm = g.origin_mm;
  return t;
}


}  // namespace detail

// ---- 4. Frames, interactive quality, pick ---------------------------------------------------------

namespace {

// The tiles (row-major indices) in the order the threads take them: nearest the frame's centre
// first. In an endoluminal view the far lumen, the costliest part (silhouettes of folds, most
// rays traced), lies near the centre; started first, it no longer leaves one thread finishing
// it while the other waits (chest CT benchmark frame: 5% less wall time at 256x256 and
// 512x512 on 2 threads). The frame itself does not depend on the order.
std::vector<int64_t> tiles_centre_first(int tiles_x, int tiles_y) {
  std::vector<int64_t> order(static_cast<size_t>(tiles_x) * static_cast<size_t>(tiles_y));
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int64_t>(i);
  auto squared_distance = [&](int64_t tile) {  // in tiles, from the frame's centre
    const double dx = static_cast<double>(tile % tiles_x) + 0.5 - 0.5 * tiles_x;
    const double dy = static_cast<double>(tile / tiles_x) + 0.5 - 0.5 * tiles_y;
    return dx * dx + dy * dy;
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](int64_t a, int64_t b) { return squared_distance(a) < squared_distance(b); });
  return order;
}

// Casts a width x height frame into fb, reusing its storage: the tiles write every pixel, so
// the buffers are only resized (a frame of the same size allocates and clears nothing).
void cast_frame(const RenderScene& scene, const CameraPose& pose, const RenderOptions& options, int width, int height,
                double step_factor, bool adaptive, const EmptySpaceMap* empty_space, const RunContext& ctx,
                FrameBuffers& fb) {
  const detail::RayCaster caster(scene, pose, options, width, height, step_factor, empty_space);
  fb.image.width = width;
  fb.image.height = height;
  fb.image.rgba.resize(4 * static_cast<size_t>(width) * static_cast<size_t>(height));
  fb.depth_mm.resize(static_cast<size_t>(width) * static_cast<size_t>(height));
  fb.stats = {};
  const int tiles_x = (width + detail::kTile - 1) / detail::kTile, tiles_y = (height + detail::kTile - 1) / detail::kTile;
  std::vector<RenderStats> tile_stats(static_cast<size_t>(tiles_x) * tiles_y);
  const std::vector<int64_t> order = tiles_centre_first(tiles_x, tiles_y);
  std::optional<detail::SharedCoarseRays> coarse;
  if (adaptive) {
    std::vector<int64_t> rank(order.size());
    for (size_t slot = 0; slot < order.size(); ++slot) rank[static_cast<size_t>(order[slot])] = static_cast<int64_t>(slot);
    coarse.emplace(width, height, std::move(rank));
  }
  parallel_for(ctx, 0, static_cast<int64_t>(order.size()), [&](int64_t slot) {
    const int64_t tile = order[static_cast<size_t>(slot)];
    // (One workspace per thread, kept across tiles and frames.)
    thread_local detail::TileWorkspace workspace;
    detail::TileRenderer tiles(caster, options, width, height, adaptive, workspace);
    // Counted locally: neighbouring tiles' counters share cache lines, and two threads
    // bumping them per ray would slow each other down.
    RenderStats counts;
    tiles.render(static_cast<int>(tile % tiles_x) * detail::kTile, static_cast<int>(tile / tiles_x) * detail::kTile, fb, counts,
                 coarse ? &*coarse : nullptr);
    tile_stats[static_cast<size_t>(tile)] = counts;
  });
  for (const RenderStats& st : tile_stats) {
    fb.stats.rays += st.rays;
    fb.stats.samples += st.samples;
    fb.stats.leaps += st.leaps;
    fb.stats.skipped += st.skipped;
    fb.stats.bundle_steps += st.bundle_steps;
    fb.stats.interpolated += st.interpolated;
    fb.stats.terminated += st.terminated;
  }
}

}  // namespace

FrameBuffers render_frame_buffers(const RenderScene& scene, const CameraPose& pose, const RenderOptions& options,
                                  const RunContext& ctx) {
  FrameBuffers fb;
  render_frame_buffers_into(fb, scene, pose, options, ctx);
  return fb;
}

void render_frame_buffers_into(FrameBuffers& fb, const RenderScene& scene, const CameraPose& pose,
                               const RenderOptions& options, const RunContext& ctx) {
  validate_render_options(options);
  validate_pose(scene.scan, pose);
  std::optional<EmptySpaceMap> own_space;
  const EmptySpaceMap* space = scene.empty_space;
  if (!space && options.space_leaping) {
    own_space = build_empty_space_map(scene.scan, scene.region, scene.dfb_mm, options.transfer, ctx);
    space = &*own_space;
  }
  if (options.quality == RenderQuality::interactive && options.interactive_downscale > 1) {
    const int ds = options.interactive_downscale;
    const int w = std::max(1, (options.width + ds - 1) / ds), h = std::max(1, (options.height + ds - 1) / ds);
    FrameBuffers low;
    cast_frame(scene, pose, options, w, h, 2.0, options.adaptive_refinement, space, ctx, low);
    fb.image = resize_bilinear(low.image, options.width, options.height, ctx);
    // Depth from the low pixel each pixel lies in (interpolated across a silhouette, it would
    // place a wall where there is none).
    fb.depth_mm.resize(static_cast<size_t>(options.width) * options.height);
    std::vector<int> low_x(static_cast<size_t>(options.width));
    for (int x = 0; x < options.width; ++x) low_x[static_cast<size_t>(x)] = std::min(w - 1, x * w / options.width);
    parallel_for(ctx, 0, options.height, [&](int64_t y) {
      const int ly = std::min(h - 1, static_cast<int>(y * h / options.height));
      const float* from = &low.depth_mm[static_cast<size_t>(w) * static_cast<size_t>(ly)];
      float* to = &fb.depth_mm[static_cast<size_t>(options.width) * static_cast<size_t>(y)];
      for (int x = 0; x < options.width; ++x) to[x] = from[low_x[static_cast<size_t>(x)]];
    });
    fb.stats = low.stats;
  } else {
    cast_frame(scene, pose, options, options.width, options.height, 1.0, options.adaptive_refinement, space, ctx, fb);
  }
  if (options.draw_overlays) {
    if (scene.skeleton) draw_skeleton_overlay(fb, *scene.skeleton, pose, options.overlays);
    // The caption where it fits: cut off, or over a large part of a small frame, it would hide
    // more than it tells (skipped when wider than the frame less its margins, or taller than
    // a sixth of it).
    const int scale = std::max(1, options.height / 256), margin = 4 * scale;
    const std::string& caption = options.overlays.caption;
    if (!caption.empty() && text_width_px(caption, scale) + 2 * margin <= options.width &&
        6 * (8 * scale + margin) <= options.height)
      draw_text(fb.image, margin, margin, caption, {255, 255, 255, 255}, scale);
  }
}

Image render_frame(const RenderScene& scene, const CameraPose& pose, const RenderOptions& options,
                   const RunContext& ctx) {
  return render_frame_buffers(scene, pose, options, ctx).image;
}

Vec3 pixel_ray_direction(const CameraPose& pose, int width, int height, double x_px, double y_px) {
  return detail::make_camera_basis(pose, width, height).ray(x_px, y_px);
}

std::optional<ProjectedPoint> project_point(const CameraPose& pose, int width, int height, const Vec3& xyz_mm) {
  const detail::CameraBasis b = detail::make_camera_basis(pose, width, height);
  return b.project(xyz_mm);
}

std::optional<ProjectedPoint> detail::CameraBasis::project(const Vec3& xyz_mm) const {
  const Vec3 v = xyz_mm - eye_mm;
  const double z = dot(v, view);
  if (!(z > 1e-9)) return std::nullopt;
  ProjectedPoint p;
  p.x_px = (dot(v, right) / z / tan_half_h + 1.0) * 0.5 * width;
  p.y_px = (dot(v, down) / z / tan_half_v + 1.0) * 0.5 * height;
  p.distance_mm = norm(v);
  return p;
}

std::optional<Vec3> pick_point_mm(const RenderScene& scene, const CameraPose& pose, const RenderOptions& options,
                                  double x_px, double y_px) {
  validate_render_options(options);
  validate_pose(scene.scan, pose);
  const detail::RayCaster caster(scene, pose, options, options.width, options.height, 1.0, scene.empty_space);
  RenderStats st;
  const Vec3 dir = caster.basis().ray(x_px, y_px);
  const detail::RayResult res = caster.cast(dir, st);
  if (!std::isfinite(res.depth_mm)) return std::nullopt;
  return pose.position_mm + dir * static_cast<double>(res.depth_mm);
}

// ---- 5. Skeleton overlay ----------------------------------------------------------------------------

namespace detail {

void draw_polyline_depth_tested(FrameBuffers& fb, const CameraBasis& basis, const std::vector<Vec3>& points,
                                double width_px, Rgba8 colour, double hidden_blend, double near_mm) {
  const double radius = std::max(0.5, width_px / 2);
  const int W = fb.image.width, H = fb.image.height;
  auto splat = [&](const ProjectedPoint& pp) {
    const int x0 = std::max(0, static_cast<int>(std::floor(pp.x_px - radius)));
    const int x1 = std::min(W - 1, static_cast<int>(std::ceil(pp.x_px + radius)));
    const int y0 = std::max(0, static_cast<int>(std::floor(pp.y_px - radius)));
    const int y1 = std::min(H - 1, static_cast<int>(std::ceil(pp.y_px + radius)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double dx = x + 0.5 - pp.x_px, dy = y + 0.5 - pp.y_px;
        if (dx * dx + dy * dy > radius * radius) continue;
        const size_t pix = static_cast<size_t>(x) + static_cast<size_t>(W) * y;
        if (pp.distance_mm <= fb.depth_mm[pix]) {
          fb.image.set(x, y, colour);
        } else if (hidden_blend > 0) {
          Rgba8 c = fb.image.at(x, y);
          c.r = static_cast<uint8_t>(c.r + hidden_blend * (colour.r - c.r));
          c.g = static_cast<uint8_t>(c.g + hidden_blend * (colour.g - c.g));
          c.b = static_cast<uint8_t>(c.b + hidden_blend * (colour.b - c.b));
          fb.image.set(x, y, c);
        }
      }
  };
  for (size_t i = 0; i + 1 < points.size() || (points.size() == 1 && i == 0); ++i) {
    Vec3 a = points[i], b = points.size() == 1 ? points[i] : points[i + 1];
    // Clip the segment to the half space in front of the camera's near plane.
    const double za = dot(a - basis.eye_mm, basis.view), zb = dot(b - basis.eye_mm, basis.view);
    if (za < near_mm && zb < near_mm) continue;
    if (za < near_mm) a = a + (b - a) * ((near_mm - za) / (zb - za));
    if (zb < near_mm) b = b + (a - b) * ((near_mm - zb) / (za - zb));
    const auto pa = basis.project(a), pb = basis.project(b);
    if (!pa || !pb) continue;
    const double length_px = std::hypot(pb->x_px - pa->x_px, pb->y_px - pa->y_px);
    if (!std::isfinite(length_px)) continue;
    const int n = std::clamp(static_cast<int>(std::ceil(length_px / std::max(0.5, radius * 0.5))), 1, 4096);
    for (int s = 0; s <= n; ++s) {
      const auto pp = basis.project(a + (b - a) * (static_cast<double>(s) / n));
      if (pp) splat(*pp);
    }
  }
}

}  // namespace detail

namespace {

// The voxel path zigzags by up to a voxel where the lumen is wide (the paper's cost does
// not weigh step length); for display only, draw it through a moving average of +-3
// points, the window shrunk symmetrically at the ends so they stay put.
std::vector<Vec3> smoothed_for_display(const std::vector<Vec3>& points) {
  constexpr int64_t kHalfWindow = 3;
  const int64_t n = static_cast<int64_t>(points.size());
  std::vector<Vec3> out(points.size());
  for (int64_t i = 0; i < n; ++i) {
    const int64_t w = std::min({kHalfWindow, i, n - 1 - i});
    Vec3 sum;
    for (int64_t d = -w; d <= w; ++d) sum += points[static_cast<size_t>(i + d)];
    out[static_cast<size_t>(i)] = sum / static_cast<double>(2 * w + 1);
  }
  return out;
}

// Where a path runs through the lumen the camera is in, a little beside the eye (the camera
// flies along a smoothed path, not the voxel centerline), its part just in front of the eye
// projects to a long stroke from the frame's edge to the lumen. Such a path is clipped at 4x
// its distance from the eye (a stroke starting within about a quarter of the half-frame from
// where the path leaves the eye, at 90 degrees). Paths farther away, beyond the lumen's radius
// there, keep the 0.5 mm near plane.
double overlay_near_mm(const std::vector<Vec3>& points, const std::vector<double>& radius_mm, const Vec3& eye_mm) {
  constexpr double kNearPlaneMm = 0.5, kNearPerOffset = 4.0;
  double offset_mm = std::numeric_limits<double>::infinity(), radius_there_mm = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const double d = distance(points[i], eye_mm);
    if (d < offset_mm) {
      offset_mm = d;
      radius_there_mm = i < radius_mm.size() ? radius_mm[i] : 0.0;
    }
  }
  if (!(offset_mm < radius_there_mm)) return kNearPlaneMm;
  return std::max(kNearPlaneMm, kNearPerOffset * offset_mm);
}

}  // namespace

void draw_skeleton_overlay(FrameBuffers& buffers, const Skeleton& skeleton, const CameraPose& pose,
                           const OverlayOptions& overlays) {
  if (buffers.depth_mm.size() != static_cast<size_t>(buffers.image.width) * buffers.image.height) return;
  const detail::CameraBasis basis = detail::make_camera_basis(pose, buffers.image.width, buffers.image.height);
  // Branches first, so the centerline stays on top where they meet.
  for (int pass = 0; pass < 2; ++pass)
    for (const SkeletonPath& path : skeleton.paths) {
      const bool main = path.level == 0;
      if (pass == 0 && (main || !overlays.branches)) continue;
      if (pass == 1 && (!main || !overlays.centerline)) continue;
      const std::vector<Vec3> points = smoothed_for_display(path.xyz_mm);
      detail::draw_polyline_depth_tested(buffers, basis, points, overlays.line_width_px,
                                         main ? overlays.centerline_colour : overlays.branch_colour, 0.0,
                                         overlay_near_mm(points, path.radius_mm, pose.position_mm));
    }
}

}  // namespace skelnav
