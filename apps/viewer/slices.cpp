#include "slices.hpp"

#include <algorithm>
#include <cmath>

namespace skelnav::viewer {

std::string to_string(SlicePlane plane) {
  switch (plane) {
    case SlicePlane::kAxial: return "axial";
    case SlicePlane::kCoronal: return "coronal";
    case SlicePlane::kSagittal: return "sagittal";
  }
  return "?";
}

uint8_t window_grey(double value, const WindowLevel& wl) {
  if (wl.window <= 0) return value >= wl.level ? 255 : 0;
  const double t = (value - (wl.level - wl.window / 2)) / wl.window;
  return static_cast<uint8_t>(std::clamp(t, 0.0, 1.0) * 255.0 + 0.5);
}

SliceImage make_slice(const ScalarVolume& scan, SlicePlane plane, const Vec3& point_mm, const Vec3& view,
                      const WindowLevel& wl) {
  SliceImage out;
  const Geometry& g = scan.geometry;
  if (g.voxel_count() <= 0) return out;
  // Image axes as index axes: columns along axis `cu`, rows along axis `cv` (flipped for k).
  int fixed = 2, cu = 0, cv = 1;
  bool flip_v = false;
  if (plane == SlicePlane::kCoronal) { fixed = 1; cu = 0; cv = 2; flip_v = true; }
  if (plane == SlicePlane::kSagittal) { fixed = 0; cu = 1; cv = 2; flip_v = true; }
  const int w = static_cast<int>(g.dims[cu]);
  const int h = static_cast<int>(g.dims[cv]);
  out.width_mm = w * g.spacing_mm[cu];
  out.height_mm = h * g.spacing_mm[cv];

  const Vec3 ijk = g.mm_to_index(point_mm);
  const bool on_scan = is_finite(ijk) && g.contains_continuous(ijk);
  const int64_t s = on_scan ? std::llround(ijk[fixed]) : g.dims[fixed] / 2;
  out.slice_index = on_scan ? static_cast<int>(s) : -1;

  out.image = Image(w, h);
  Index3 at{0, 0, 0};
  at[fixed] = s;
  for (int y = 0; y < h; ++y) {
    at[cv] = flip_v ? h - 1 - y : y;
    for (int x = 0; x < w; ++x) {
      at[cu] = x;
      const uint8_t v = window_grey(scan.at(at), wl);
      out.image.set(x, y, {v, v, v, 255});
    }
  }
  if (!on_scan) return out;

  const int px = static_cast<int>(std::lround(ijk[cu]));
  const int py = static_cast<int>(std::lround(flip_v ? (h - 1) - ijk[cv] : ijk[cv]));
  out.cursor_x = px;
  out.cursor_y = py;
  const Rgba8 yellow{255, 220, 0, 255}, red{255, 40, 40, 255};
  auto line = [&](double x0, double y0, double x1, double y1, Rgba8 c) {  // pixel centres at +0.5
    draw_line(out.image, x0 + 0.5, y0 + 0.5, x1 + 0.5, y1 + 0.5, 1.0, c);
  };
  const int gap = std::max(2, std::min(w, h) / 40), arm = std::max(6, std::min(w, h) / 12);
  line(px - arm, py, px - gap, py, yellow);
  line(px + gap, py, px + arm, py, yellow);
  line(px, py - arm, px, py - gap, yellow);
  line(px, py + gap, px, py + arm, yellow);

  // View direction in index units, projected on the slice, scaled to pixels.
  const Vec3 tip_ijk = g.mm_to_index(point_mm + normalized(view));
  const Vec3 d = tip_ijk - ijk;  // index displacement of a 1 mm step along the view
  // Pixels are voxels: a 1 mm step moves d[cu] columns and d[cv] rows; scaling by the finer
  // spacing keeps the segment's on-screen length (len_px for a view in the plane) physical.
  const double scale = std::min(w, h) / 6.0 * std::min(g.spacing_mm[cu], g.spacing_mm[cv]);
  const double ex = px + d[cu] * scale;
  const double ey = flip_v ? py - d[cv] * scale : py + d[cv] * scale;
  line(px, py, ex, ey, red);
  draw_disk(out.image, px + 0.5, py + 0.5, 1.5, red);
  return out;
}

}  // namespace skelnav::viewer
