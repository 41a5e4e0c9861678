#include "overview.hpp"

#include <algorithm>
#include <cmath>

namespace skelnav::viewer {

OverviewPanel make_overview_panel(const RenderScene& scene, int width, int height, const RunContext& ctx) {
  OverviewOptions options;
  options.width = width;
  options.height = height;
  options.camera.reset();
  OverviewPanel panel;
  panel.eye = overview_pose(scene.region, options);
  panel.base = render_overview(scene, options, ctx);
  return panel;
}

OverviewLabels overview_labels(const CameraPose& eye) {
  // The screen's right and up in patient space; each edge gets the patient axis nearest it.
  const Vec3 view = normalized(eye.view);
  const Vec3 up = normalized(eye.up - view * dot(eye.up, view));
  const Vec3 right = cross(view, up);
  static const char* kPositive[3] = {"L", "P", "S"};
  static const char* kNegative[3] = {"R", "A", "I"};
  auto nearest = [&](const Vec3& d, int skip) {
    int best = skip == 0 ? 1 : 0;
    for (int a = 0; a < 3; ++a)
      if (a != skip && std::abs(d[a]) > std::abs(d[best])) best = a;
    return best;
  };
  OverviewLabels l;
  const int h = nearest(right, -1);
  l.right = right[h] >= 0 ? kPositive[h] : kNegative[h];
  l.left = right[h] >= 0 ? kNegative[h] : kPositive[h];
  const int v = nearest(up, h);
  l.top = up[v] >= 0 ? kPositive[v] : kNegative[v];
  l.bottom = up[v] >= 0 ? kNegative[v] : kPositive[v];
  return l;
}

Image draw_overview(const OverviewPanel& panel, const std::vector<Vec3>& marks_mm, const CameraPose& camera) {
  Image image = panel.base;
  if (image.width <= 0) return image;
  const int w = image.width, h = image.height;
  // Patient directions at the edges (the default eye, from the front, is radiological: R left).
  const OverviewLabels l = overview_labels(panel.eye);
  const int scale = w >= 240 ? 2 : 1, glyph = 7 * scale;
  const Rgba8 label{120, 230, 255, 255};
  draw_text(image, 3, (h - glyph) / 2, l.left, label, scale);
  draw_text(image, w - 3 - text_width_px(l.right, scale), (h - glyph) / 2, l.right, label, scale);
  draw_text(image, (w - text_width_px(l.top, scale)) / 2, 3, l.top, label, scale);
  draw_text(image, (w - text_width_px(l.bottom, scale)) / 2, h - glyph - 3, l.bottom, label, scale);
  const double r = std::max(2.0, std::min(w, h) / 90.0);
  for (const Vec3& m : marks_mm)
    if (auto p = project_point(panel.eye, w, h, m)) draw_disk(image, p->x_px, p->y_px, r, {255, 150, 0, 255});
  const auto c = project_point(panel.eye, w, h, camera.position_mm);
  if (!c) return image;
  // The view line: 1/12 of the picture long for a view across the screen.
  const double eye_distance = distance(panel.eye.position_mm, camera.position_mm);
  const double half_height_mm = eye_distance * std::tan(panel.eye.fov_deg * M_PI / 360.0);
  const double length_mm = half_height_mm * 2.0 / 12.0;
  if (auto t = project_point(panel.eye, w, h, camera.position_mm + normalized(camera.view) * length_mm))
    draw_line(image, c->x_px, c->y_px, t->x_px, t->y_px, 2.0, {255, 60, 60, 255});
  draw_disk(image, c->x_px, c->y_px, r + 1, {255, 40, 40, 255});
  return image;
}

std::optional<SkeletonPoint> pick_skeleton_point(const OverviewPanel& panel, const Skeleton& skeleton, double x_px,
                                                 double y_px, double max_distance_px) {
  std::optional<SkeletonPoint> best;
  double best_d2 = max_distance_px * max_distance_px, best_depth = 0;
  const double same_px2 = 1.0;  // within a pixel: prefer the point nearest the eye
  for (size_t p = 0; p < skeleton.paths.size(); ++p) {
    const auto& pts = skeleton.paths[p].xyz_mm;
    for (size_t i = 0; i < pts.size(); ++i) {
      const auto q = project_point(panel.eye, panel.base.width, panel.base.height, pts[i]);
      if (!q) continue;
      const double d2 = (q->x_px - x_px) * (q->x_px - x_px) + (q->y_px - y_px) * (q->y_px - y_px);
      const bool nearer_pixel = d2 < best_d2 - same_px2 || !best;
      const bool same_pixel_nearer_eye = best && std::abs(d2 - best_d2) <= same_px2 && q->distance_mm < best_depth;
      if (d2 <= max_distance_px * max_distance_px && (nearer_pixel || same_pixel_nearer_eye)) {
        best_d2 = d2;
        best_depth = q->distance_mm;
        best = SkeletonPoint{static_cast<int>(p), static_cast<int64_t>(i)};
      }
    }
  }
  return best;
}

}  // namespace skelnav::viewer
