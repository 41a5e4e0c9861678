// The outside view of the region (see overview.hpp).

#include "skelnav/render/overview.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "skelnav/core/error.hpp"
#include "skelnav/core/parallel.hpp"
#include "skelnav/render/render_internal.hpp"

namespace skelnav {
namespace {

// Trilinear membership (0/1) of the region at a continuous box index.
double membership(const Region& region, const Vec3& q) {
  const double fx = std::floor(q.x), fy = std::floor(q.y), fz = std::floor(q.z);
  const auto i = static_cast<int64_t>(fx), j = static_cast<int64_t>(fy), k = static_cast<int64_t>(fz);
  const double tx = q.x - fx, ty = q.y - fy, tz = q.z - fz;
  double acc = 0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    if (region.region_index_box_ijk(i + dx, j + dy, k + dz) < 0) continue;
    acc += (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) * (dz ? tz : 1 - tz);
  }
  return acc;
}

}  // namespace

CameraPose overview_pose(const Region& region, const OverviewOptions& options) {
  if (region.empty()) throw InputError("the navigable region is empty; nothing to show in the overview");
  if (!is_finite(options.view) || norm(options.view) < 1e-9 || !is_finite(options.up) ||
      norm(cross(normalized(options.view), normalized(options.up))) < 1e-6) {
    throw InputError("overview view and up directions must be finite, non-zero and not parallel");
  }
  if (!(options.fov_deg > 0 && options.fov_deg <= 120)) throw InputError("overview field of view must lie in (0, 120] degrees");
  const Geometry& g = region.box_geometry();
  const Vec3 lo = g.index_to_mm({0, 0, 0});
  const Vec3 hi = g.index_to_mm({g.dims[0] - 1.0, g.dims[1] - 1.0, g.dims[2] - 1.0});
  const Vec3 centre = (lo + hi) * 0.5;
  const double radius = 0.5 * distance(lo, hi);
  const double half = options.fov_deg * M_PI / 360.0;
  const double aspect = static_cast<double>(options.width) / std::max(1, options.height);
  const double half_min = aspect >= 1 ? half : std::atan(std::tan(half) * aspect);
  CameraPose pose;
  pose.view = normalized(options.view);
  pose.up = normalized(options.up - pose.view * dot(options.up, pose.view));
  pose.position_mm = centre - pose.view * (radius / std::sin(half_min) * 1.02);
  pose.fov_deg = options.fov_deg;
  return pose;
}

Image render_overview(const RenderScene& scene, const OverviewOptions& options, const RunContext& ctx) {
  if (options.width < 1 || options.height < 1 || options.width > 8192 || options.height > 8192) {
    throw InputError("overview size " + std::to_string(options.width) + "x" + std::to_string(options.height) +
                     " is outside 1..8192 pixels per side");
  }
  const Region& region = scene.region;
  const CameraPose pose = overview_pose(region, options);
  const detail::CameraBasis basis = detail::make_camera_basis(pose, options.width, options.height);
  const detail::IndexTransform xf = detail::make_index_transform(region.box_geometry());
  const Geometry& g = region.box_geometry();
  const double step = 0.7 * std::min({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z});
  const Vec3 eye = xf.point(pose.position_mm);
  const Vec3 lo{0, 0, 0}, hi{g.dims[0] - 1.0, g.dims[1] - 1.0, g.dims[2] - 1.0};
  const double op = std::clamp(options.surface_opacity, 0.0, 1.0);
  FrameBuffers fb;
  fb.image = Image(options.width, options.height, options.background);
  fb.depth_mm.assign(static_cast<size_t>(options.width) * options.height, std::numeric_limits<float>::infinity());
  const Vec3 base{options.surface_colour.r / 255.0, options.surface_colour.g / 255.0, options.surface_colour.b / 255.0};
  const Vec3 bg{options.background.r / 255.0, options.background.g / 255.0, options.background.b / 255.0};
  parallel_for(ctx, 0, options.height, [&](int64_t y) {
    for (int x = 0; x < options.width; ++x) {
      const Vec3 dir = basis.ray(x + 0.5, y + 0.5);
      const Vec3 d = xf.vector(dir);
      double t0 = 0, t1 = std::numeric_limits<double>::infinity();
      Vec3 colour{0, 0, 0};
      double alpha = 0;
      float depth = std::numeric_limits<float>::infinity();
      if (detail::clip_ray_to_box(eye, d, lo, hi, t0, t1)) {
        bool inside = membership(region, eye + d * t0) >= 0.5;
        int layers = 0;
        for (double t = t0; t <= t1 && layers < 6 && alpha < 0.98; t += step) {
          const bool now = membership(region, eye + d * t) >= 0.5;
          if (now && !inside) {
            // Refine the crossing by bisection, shade with the membership gradient.
            double a = t - step, b = t;
            for (int it = 0; it < 8; ++it) {
              const double m = 0.5 * (a + b);
              (membership(region, eye + d * m) >= 0.5 ? b : a) = m;
            }
            const Vec3 p = eye + d * b;
            const Vec3 grad_ijk{membership(region, p + Vec3{0.5, 0, 0}) - membership(region, p - Vec3{0.5, 0, 0}),
                                membership(region, p + Vec3{0, 0.5, 0}) - membership(region, p - Vec3{0, 0.5, 0}),
                                membership(region, p + Vec3{0, 0, 0.5}) - membership(region, p - Vec3{0, 0, 0.5})};
            const Vec3 n = normalized(xf.gradient_to_mm(grad_ijk));
            const double ndotl = norm(n) > 0 ? std::abs(dot(n, dir)) : 1.0;
            const double lit = 0.25 + 0.75 * ndotl;
            const double spec = 0.2 * std::pow(ndotl, 24.0);
            const double w = (1 - alpha) * op;
            colour += (base * lit + Vec3{spec, spec, spec}) * w;
            alpha += w;
            if (!std::isfinite(depth)) depth = static_cast<float>(b);
            ++layers;
          }
          inside = now;
        }
      }
      const size_t pix = static_cast<size_t>(x) + static_cast<size_t>(options.width) * static_cast<size_t>(y);
      uint8_t* q = &fb.image.rgba[4 * pix];
      for (int c = 0; c < 3; ++c)
        q[c] = static_cast<uint8_t>(std::clamp((colour[c] + (1 - alpha) * bg[c]) * 255.0 + 0.5, 0.0, 255.0));
      q[3] = 255;
      fb.depth_mm[pix] = depth;
    }
  });
  // Skeleton: in front of the first surface in full colour, behind it blended by the surface's transparency.
  if (options.draw_skeleton && scene.skeleton) {
    for (int pass = 0; pass < 2; ++pass)
      for (const SkeletonPath& path : scene.skeleton->paths) {
        const bool main = path.level == 0;
        if (pass == 0 && (main || !options.overlays.branches)) continue;
        if (pass == 1 && (!main || !options.overlays.centerline)) continue;
        detail::draw_polyline_depth_tested(fb, basis, path.xyz_mm, options.overlays.line_width_px,
                                           main ? options.overlays.centerline_colour : options.overlays.branch_colour,
                                           1.0 - op);
      }
  }
  if (options.camera) {
    const CameraPose& cam = *options.camera;
    const auto p = basis.project(cam.position_mm);
    if (p) {
      const double scale = std::max(1.0, options.height / 256.0);
      const double arrow_mm = 0.08 * distance(pose.position_mm, cam.position_mm);
      const auto tip = basis.project(cam.position_mm + normalized(cam.view) * arrow_mm);
      if (tip) draw_line(fb.image, p->x_px, p->y_px, tip->x_px, tip->y_px, 2 * scale, options.camera_colour);
      draw_disk(fb.image, p->x_px, p->y_px, 4 * scale, options.camera_colour);
    }
  }
  return fb.image;
}

}  // namespace skelnav
