#include "slices.hpp"

#include <algorithm>
#include <cmath>

#include "skelnav/core/error.hpp"
#include "skelnav/render/radiological_axes.hpp"

namespace skelnav::viewer {

std::string to_string(SlicePlane plane) {
  switch (plane) {
    case SlicePlane::kAxial: return "axial";
    case SlicePlane::kCoronal: return "coronal";
    case SlicePlane::kSagittal: return "sagittal";
  }
  return "?";
}

SlicePlane parse_slice_plane(const std::string& name) {
  if (name == "axial") return SlicePlane::kAxial;
  if (name == "coronal") return SlicePlane::kCoronal;
  if (name == "sagittal") return SlicePlane::kSagittal;
  throw InputError("unknown slice plane \"" + name + "\" (use axial, coronal or sagittal)");
}

uint8_t window_grey(double value, const WindowLevel& wl) {
  if (wl.window <= 0) return value >= wl.level ? 255 : 0;
  const double t = (value - (wl.level - wl.window / 2)) / wl.window;
  return static_cast<uint8_t>(std::clamp(t, 0.0, 1.0) * 255.0 + 0.5);
}

SliceAxes slice_axes(const Geometry& g, SlicePlane plane) {
  const RadiologicalView v = radiological_view(g, static_cast<StandardView>(static_cast<int>(plane)));
  return {v.depth_axis, v.column_axis, v.row_axis, v.flip_columns, v.flip_rows};
}

EdgeLabels slice_edge_labels(SlicePlane plane) {
  switch (plane) {
    case SlicePlane::kAxial: return {"R", "L", "A", "P"};
    case SlicePlane::kCoronal: return {"R", "L", "S", "I"};
    case SlicePlane::kSagittal: return {"A", "P", "S", "I"};
  }
  return {"?", "?", "?", "?"};
}

Index3 slice_pixel_voxel(const Geometry& g, SlicePlane plane, int64_t slice_index, double x_px, double y_px) {
  const SliceAxes a = slice_axes(g, plane);
  const int64_t w = g.dims[a.column_axis], h = g.dims[a.row_axis];
  const int64_t x = std::clamp<int64_t>(static_cast<int64_t>(std::floor(x_px)), 0, w - 1);
  const int64_t y = std::clamp<int64_t>(static_cast<int64_t>(std::floor(y_px)), 0, h - 1);
  Index3 ijk{0, 0, 0};
  ijk[a.fixed] = std::clamp<int64_t>(slice_index, 0, g.dims[a.fixed] - 1);
  ijk[a.column_axis] = a.flip_columns ? w - 1 - x : x;
  ijk[a.row_axis] = a.flip_rows ? h - 1 - y : y;
  return ijk;
}

SliceImage make_slice(const ScalarVolume& scan, SlicePlane plane, const Vec3& point_mm, const Vec3& view,
                      const WindowLevel& wl) {
  SliceImage out;
  const Geometry& g = scan.geometry;
  if (g.voxel_count() <= 0) return out;
  const SliceAxes a = slice_axes(g, plane);
  const int fixed = a.fixed, cu = a.column_axis, cv = a.row_axis;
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
    at[cv] = a.flip_rows ? h - 1 - y : y;
    for (int x = 0; x < w; ++x) {
      at[cu] = a.flip_columns ? w - 1 - x : x;
      const uint8_t v = window_grey(scan.at(at), wl);
      out.image.set(x, y, {v, v, v, 255});
    }
  }
  if (!on_scan) return out;

  const double fx = a.flip_columns ? (w - 1) - ijk[cu] : ijk[cu];
  const double fy = a.flip_rows ? (h - 1) - ijk[cv] : ijk[cv];
  const int px = static_cast<int>(std::lround(fx));
  const int py = static_cast<int>(std::lround(fy));
  out.cursor_x = px;
  out.cursor_y = py;
  const Rgba8 yellow{255, 220, 0, 255}, red{255, 40, 40, 255};
  const double width_px = std::max(1.0, std::max(w, h) / 150.0);
  auto line = [&](double x0, double y0, double x1, double y1, Rgba8 c, double lw) {  // pixel centres at +0.5
    draw_line(out.image, x0 + 0.5, y0 + 0.5, x1 + 0.5, y1 + 0.5, lw, c);
  };
  // Across the whole slice, with a gap around the point so that the voxel there stays visible.
  const int gap = std::max(3, std::max(w, h) / 40);
  line(0, py, px - gap, py, yellow, width_px);
  line(px + gap, py, w - 1, py, yellow, width_px);
  line(px, 0, px, py - gap, yellow, width_px);
  line(px, py + gap, px, h - 1, yellow, width_px);

  // View direction in index units, projected on the slice, scaled to pixels.
  const Vec3 tip_ijk = g.mm_to_index(point_mm + normalized(view));
  const Vec3 d = tip_ijk - ijk;  // index displacement of a 1 mm step along the view
  // Pixels are voxels: a 1 mm step moves d[cu] columns and d[cv] rows; scaling by the finer
  // spacing keeps the segment's on-screen length (len_px for a view in the plane) physical.
  const double scale = std::min(w, h) / 6.0 * std::min(g.spacing_mm[cu], g.spacing_mm[cv]);
  const double ex = px + (a.flip_columns ? -d[cu] : d[cu]) * scale;
  const double ey = py + (a.flip_rows ? -d[cv] : d[cv]) * scale;
  if (is_finite(d)) line(px, py, ex, ey, red, width_px);
  draw_disk(out.image, px + 0.5, py + 0.5, 1.5 * width_px, red);
  return out;
}

}  // namespace skelnav::viewer
