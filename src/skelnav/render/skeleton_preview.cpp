// Three-view maximum-intensity projection of the DFB with the skeleton drawn over it.

#include "skelnav/render/skeleton_preview.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace skelnav {
namespace {

// One projection: `u_axis` to the right, `v_axis` up (when flip_v) or down, max along `depth_axis`.
struct View {
  int u_axis, v_axis, depth_axis;
  bool flip_v;
  const char* label;
};

constexpr std::array<View, 3> kViews{{{0, 1, 2, false, "AXIAL"}, {0, 2, 1, true, "CORONAL"}, {1, 2, 0, true, "SAGITTAL"}}};

}  // namespace

Rgba8 skeleton_level_colour(int level) {
  static constexpr std::array<Rgba8, 5> colours{
      {{40, 230, 60, 255}, {255, 215, 30, 255}, {255, 120, 30, 255}, {240, 60, 200, 255}, {80, 200, 255, 255}}};
  return colours[static_cast<size_t>(std::min(level, 4))];
}

Image render_skeleton_preview(const Region& region, std::span<const float> dfb_mm, const Skeleton& skeleton) {
  const Geometry& box = region.box_geometry();
  // One pixel per smallest spacing, finer when the region is small, so the tallest view
  // has at least kMinExtentPx pixels.
  constexpr double kMinExtentPx = 300;
  double extent_mm = 0;
  for (int a = 0; a < 3; ++a) extent_mm = std::max(extent_mm, static_cast<double>(box.dims[a]) * box.spacing_mm[a]);
  const double px_mm = std::min(box.min_spacing_mm(), extent_mm / kMinExtentPx);
  // Pixels per view along each box axis.
  std::array<int, 3> pixels{};
  for (int a = 0; a < 3; ++a)
    pixels[a] = std::max(1, static_cast<int>(std::lround(static_cast<double>(box.dims[a]) * box.spacing_mm[a] / px_mm)));
  // Projections in voxel units first (cost follows the region), then scaled to pixels.
  std::array<std::vector<float>, 3> mip;
  for (size_t v = 0; v < 3; ++v)
    mip[v].assign(static_cast<size_t>(box.dims[kViews[v].u_axis] * box.dims[kViews[v].v_axis]), 0.0f);
  float peak = 0;
  for (int64_t r = 0; r < region.size(); ++r) {
    const Index3 b = region.box_ijk_of(r);
    const float d = dfb_mm[static_cast<size_t>(r)];
    peak = std::max(peak, d);
    for (size_t v = 0; v < 3; ++v) {
      float& cell = mip[v][static_cast<size_t>(b[kViews[v].u_axis] + box.dims[kViews[v].u_axis] * b[kViews[v].v_axis])];
      cell = std::max(cell, d);
    }
  }
  const int gap = 8, title = 14;
  const int width = pixels[0] + pixels[0] + pixels[1] + 4 * gap;
  const int height = std::max(pixels[1], pixels[2]) + title + 2 * gap;
  Image image(width, height, {16, 16, 20, 255});
  int left = gap;
  for (size_t v = 0; v < 3; ++v) {
    const View& view = kViews[v];
    const int w = pixels[view.u_axis], h = pixels[view.v_axis];
    const int top = title + gap;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const int64_t u = std::min<int64_t>(box.dims[view.u_axis] - 1, static_cast<int64_t>((x + 0.5) * px_mm / box.spacing_mm[view.u_axis]));
        int64_t vv = std::min<int64_t>(box.dims[view.v_axis] - 1, static_cast<int64_t>((y + 0.5) * px_mm / box.spacing_mm[view.v_axis]));
        if (view.flip_v) vv = box.dims[view.v_axis] - 1 - vv;
        const float d = mip[v][static_cast<size_t>(u + box.dims[view.u_axis] * vv)];
        const uint8_t g = d > 0 ? static_cast<uint8_t>(60 + 150 * std::sqrt(d / std::max(peak, 1e-6f))) : 0;
        image.set(left + x, top + y, {g, g, static_cast<uint8_t>(std::min(255, g + 10)), 255});
      }
    // Box index -> pixel position in this view.
    auto to_pixel = [&](const Index3& scan_ijk, double& px, double& py) {
      const double bu = static_cast<double>(scan_ijk[view.u_axis] - region.box_min_ijk()[view.u_axis]);
      double bv = static_cast<double>(scan_ijk[view.v_axis] - region.box_min_ijk()[view.v_axis]);
      if (view.flip_v) bv = static_cast<double>(box.dims[view.v_axis] - 1) - bv;
      px = left + (bu + 0.5) * box.spacing_mm[view.u_axis] / px_mm;
      py = top + (bv + 0.5) * box.spacing_mm[view.v_axis] / px_mm;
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
    draw_text(image, left, 3, view.label, {220, 220, 220, 255});
    left += w + gap;
  }
  return image;
}

}  // namespace skelnav
