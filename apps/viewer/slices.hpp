#pragma once
// The three orthogonal slices through the camera (axial, coronal, sagittal) with a
// cross-hair at the camera and its view direction, grey levels by window/level.
//
// Slices are drawn in the radiological convention whatever the direction matrix
// (render/radiological_axes.hpp): the index axis nearest each patient axis (LPS: +x left, +y posterior, +z superior) is found from the
// direction matrix (slice_axes), and flipped where it points the other way, so that the
// patient's right is on the image's left (axial, coronal), anterior at the top of the axial
// slice and on the left of the sagittal one, superior at the top of the coronal and sagittal
// ones. With the usual LPS axial stacks (identity direction) that is the index grid itself:
// axial = constant k (columns i, rows j), coronal = constant j (columns i, rows k with the
// largest k at the top), sagittal = constant i (columns j, rows k, largest k at the top); a
// scan stored with direction (-1,-1,1) gives the same picture, not its mirror image.
// Pixels are voxels (nearest neighbour); the physical size of the picture is returned so
// the GUI can draw it with the right aspect ratio on anisotropic scans. The cross-hair spans
// the whole slice (a gap around the point), about 1/150 of the slice wide, so that it stays
// visible when the picture is drawn smaller than its voxels.
// Cost: one pass over the slice's voxels. Thread safe (pure function).

#include <string>

#include "skelnav/render/image.hpp"
#include "skelnav/core/vec3.hpp"
#include "skelnav/core/volume.hpp"

namespace skelnav::viewer {

enum class SlicePlane { kAxial, kCoronal, kSagittal };
std::string to_string(SlicePlane plane);
/// "axial" / "coronal" / "sagittal" -> the plane; InputError otherwise.
SlicePlane parse_slice_plane(const std::string& name);

/// How a plane's picture lies on the index grid: the slice is constant along index axis
/// `fixed`; picture column x is index `column_axis` (x, or dims-1-x when flip_columns), row y is
/// index `row_axis` (y, or dims-1-y when flip_rows).
struct SliceAxes {
  int fixed = 2, column_axis = 0, row_axis = 1;
  bool flip_columns = false, flip_rows = false;
};
SliceAxes slice_axes(const Geometry& scan, SlicePlane plane);

/// The patient directions at the picture's left, right, top and bottom edges in the
/// radiological display ("R", "L", "A", "P", "S", "I").
struct EdgeLabels {
  const char* left;
  const char* right;
  const char* top;
  const char* bottom;
};
EdgeLabels slice_edge_labels(SlicePlane plane);

/// The voxel under picture pixel (x_px, y_px) (continuous; clamped onto the picture) of the
/// slice `slice_index` of `plane`.
Index3 slice_pixel_voxel(const Geometry& scan, SlicePlane plane, int64_t slice_index, double x_px, double y_px);

/// Grey = clamp((value - (level - window/2)) / window) * 255, in the scan's units (HU).
struct WindowLevel {
  double window = 1500;  // lung/airway window by default
  double level = -500;
};

struct SliceImage {
  Image image;                         // RGBA8, row 0 at the top
  double width_mm = 0, height_mm = 0;  // physical extent of the picture
  int slice_index = -1;                // the k, j or i of the slice; -1 when the point is off the scan
  int cursor_x = -1, cursor_y = -1;    // pixel of the cross-hair (the camera)
};

/// The slice of `scan` through `point_mm` in `plane`, a yellow cross-hair at the point and
/// a red segment along the projection of `view` (unit, mm) onto the slice, 1/6 of the
/// slice's size for a view lying in the plane. A point outside the scan gives the middle
/// slice with no cross-hair (slice_index -1). An empty scan gives an empty image.
SliceImage make_slice(const ScalarVolume& scan, SlicePlane plane, const Vec3& point_mm, const Vec3& view,
                      const WindowLevel& window_level);

/// Grey value (0..255) of `value` under a window/level (window <= 0 acts as a threshold at level).
uint8_t window_grey(double value, const WindowLevel& window_level);

}  // namespace skelnav::viewer
