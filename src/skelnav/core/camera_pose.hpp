#pragma once
// Where a camera is and where it looks, in physical space (mm, LPS). Shared by the
// camera model (which produces poses), the renderer and the viewer (which use them).

#include "skelnav/core/vec3.hpp"

namespace skelnav {

struct CameraPose {
  Vec3 position_mm;
  Vec3 view{1, 0, 0};  // unit viewing direction
  Vec3 up{0, 0, 1};    // unit, orthogonal to view
  double fov_deg = 90;  // full vertical field of view
};

}  // namespace skelnav
