#pragma once
// The three orthogonal slices through the camera (axial, coronal, sagittal) with a
// cross-hair at the camera and its view direction, grey levels by window/level.
//
// Slices follow the scan's index grid (as the acquisition was stored): axial = constant k
// (columns i, rows j), coronal = constant j (columns i, rows k with the largest k at the
// top), sagittal = constant i (columns j, rows k, largest k at the top). With the usual
// LPS axial stacks this is the radiological display (patient right on the image left,
// anterior at the top of the axial slice, superior at the top of the others).
// Pixels are voxels (nearest neighbour); the physical size of the picture is returned so
// the GUI can draw it with the right aspect ratio on anisotropic scans.
// Cost: one pass over the slice's voxels. Thread safe (pure function).

#include <string>

#include "skelnav/render/image.hpp"
#include "skelnav/core/vec3.hpp"
#include "skelnav/core/volume.hpp"

namespace skelnav::viewer {

enum class SlicePlane { kAxial, kCoronal, kSagittal };
std::string to_string(SlicePlane plane);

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
