// Three-view maximum-intensity projection of the DFB with the skeleton drawn over it, in the
// radiological convention (radiological_axes.hpp) with the patient directions at the edges.

#include "skelnav/render/skeleton_preview.hpp"

#include "skelnav/render/radiological_axes.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace skelnav {
namespace {

constexpr StandardView kViews[3] = {StandardView::axial, StandardView::coronal, StandardView::sagittal};

}  // namespace

Rgba8 skeleton_level_colour(int level) {
  static constexpr std::array<Rgba8, 5> colours{
      {{40, 230, 60, 255}, {255, 215, 30, 255}, {255, 120, 30, 255}, {240, 60, 200, 255}, {80, 200, 255, 255}}};
  return colours[static_cast<size_t>(std::min(level, 4))];
}

Image render_skeleton_preview(const Region& region, std::span<const float> dfb_mm, const Skeleton& skeleton) {
  const Geometry& box = region.box_geometry();
  std::array<RadiologicalView, 3> views;
  for (size_t v = 0; v < 3; ++v) views[v] = radiological_view(box, kViews[v]);
  // One pixel per smallest spacing, finer when the region is small, so that the tallest view
  // has at least kMinExtentPx pixels and the three views side by side at least kMinWidthPx.
  constexpr double kMinExtentPx = 300, kMinWidthPx = 1200;
  constexpr int gap = 16, title = 28, text_scale = 2;
  double extent_mm = 0, row_mm = 0;
  for (int a = 0; a < 3; ++a) extent_mm = std::max(extent_mm, static_cast<double>(box.dims[a]) * box.spacing_mm[a]);
  for (const RadiologicalView& v : views) row_mm += static_cast<double>(box.dims[v.column_axis]) * box.spacing_mm[v.column_axis];
  const double px_mm =
      std::min({box.min_spacing_mm(), extent_mm / kMinExtentPx, row_mm / (kMinWidthPx - 4 * gap)});
  // Pixels per view along each box axis.
  std::array<int, 3> pixels{};
  for (int a = 0; a < 3; ++a)
    pixels[a] = std::max(1, static_cast<int>(std::lround(static_cast<double>(box.dims[a]) * box.spacing_mm[a] / px_mm)));
  // Projections in voxel units first (cost follows the region), then scaled to pixels.
  std::array<std::vector<float>, 3> mip;
  for (size_t v = 0; v < 3; ++v)
    mip[v].assign(static_cast<size_t>(box.dims[views[v].column_axis] * box.dims[views[v].row_axis]), 0.0f);
  float peak = 0;
  for (int64_t r = 0; r < region.size(); ++r) {
    const Index3 b = region.box_ijk_of(r);
    const float d = dfb_mm[static_cast<size_t>(r)];
    peak = std::max(peak, d);
    for (size_t v = 0; v < 3; ++v) {
      float& cell = mip[v][static_cast<size_t>(b[views[v].column_axis] + box.dims[views[v].column_axis] * b[views[v].row_axis])];
      cell = std::max(cell, d);
    }
  }
  int width = 4 * gap, height = 0;
  for (const RadiologicalView& v : views) {
    width += pixels[v.column_axis];
    height = std::max(height, pixels[v.row_axis]);
  }
  width = std::max(width, static_cast<int>(kMinWidthPx));  // (rounding of the views' widths: pad the right)
  height += title + 2 * gap + 8 * text_scale;
  Image image(width, height, {16, 16, 20, 255});
  const Rgba8 label_colour{120, 230, 255, 255};
  int left = gap;
  for (size_t v = 0; v < 3; ++v) {
    const RadiologicalView& view = views[v];
    const int cu = view.column_axis, cv = view.row_axis;
    const int w = pixels[cu], h = pixels[cv];
    const int top = title + gap;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        int64_t u = std::min<int64_t>(box.dims[cu] - 1, static_cast<int64_t>((x + 0.5) * px_mm / box.spacing_mm[cu]));
        int64_t vv = std::min<int64_t>(box.dims[cv] - 1, static_cast<int64_t>((y + 0.5) * px_mm / box.spacing_mm[cv]));
        if (view.flip_columns) u = box.dims[cu] - 1 - u;
        if (view.flip_rows) vv = box.dims[cv] - 1 - vv;
        const float d = mip[v][static_cast<size_t>(u + box.dims[cu] * vv)];
        const uint8_t g = d > 0 ? static_cast<uint8_t>(60 + 150 * std::sqrt(d / std::max(peak, 1e-6f))) : 0;
        image.set(left + x, top + y, {g, g, static_cast<uint8_t>(std::min(255, g + 10)), 255});
      }
    // Scan index -> pixel position in this view.
    auto to_pixel = [&](const Index3& scan_ijk, double& px, double& py) {
      double bu = static_cast<double>(scan_ijk[cu] - region.box_min_ijk()[cu]);
      double bv = static_cast<double>(scan_ijk[cv] - region.box_min_ijk()[cv]);
      if (view.flip_columns) bu = static_cast<double>(box.dims[cu] - 1) - bu;
      if (view.flip_rows) bv = static_cast<double>(box.dims[cv] - 1) - bv;
      px = left + (bu + 0.5) * box.spacing_mm[cu] / px_mm;
      py = top + (bv + 0.5) * box.spacing_mm[cv] / px_mm;
    };
    // Higher levels first, so the main centerline stays on top.
    for (int level = skeleton.max_level(); level >= 0; --level)
      for (const SkeletonPath& path : skeleton.paths) {
        if (path.level != level) continue;
        for (size_t i = 1; i < path.ijk.size(); ++i) {
          double x0, y0, x1, y1;
          to_pixel(path.ijk[i - 1], x0, y0);
          to_pixel(path.ijk[i], x1, y1);
          draw_line(image, x0, y0, x1, y1, level == 0 ? 2.0 : 1.5, skeleton_level_colour(level));
        }
      }
    // The links that close the loops the tree cut: white, dashed (every other step), under
    // nothing, so they read apart from every level's colour.
    for (const SkeletonLink& link : skeleton.links)
      for (size_t i = 1; i < link.ijk.size(); i += 2) {
        double x0, y0, x1, y1;
        to_pixel(link.ijk[i - 1], x0, y0);
        to_pixel(link.ijk[i], x1, y1);
        draw_line(image, x0, y0, x1, y1, 1.5, {255, 255, 255, 255});
      }
    double sx, sy, ex, ey;
    to_pixel(skeleton.source_ijk, sx, sy);
    to_pixel(skeleton.end_ijk, ex, ey);
    draw_disk(image, sx, sy, 4, {60, 120, 255, 255});
    draw_disk(image, ex, ey, 4, {255, 60, 60, 255});
    draw_text(image, left, 4, view.name, {220, 220, 220, 255}, text_scale);
    // Patient directions at the view's edges (radiological: R on the left of the axial view).
    const int glyph_h = 7 * text_scale;
    draw_text(image, left + 3, top + (h - glyph_h) / 2, view.left, label_colour, text_scale);
    draw_text(image, left + w - 3 - text_width_px(view.right, text_scale), top + (h - glyph_h) / 2, view.right,
              label_colour, text_scale);
    draw_text(image, left + (w - text_width_px(view.top, text_scale)) / 2, top + 3, view.top, label_colour, text_scale);
    draw_text(image, left + (w - text_width_px(view.bottom, text_scale)) / 2, top + h + 4, view.bottom, label_colour,
              text_scale);
    left += w + gap;
  }
  return image;
}

}  // namespace skelnav
