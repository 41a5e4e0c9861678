#pragma once
// Reading one camera pose from a JSON file (`skelnav render --pose FILE [--frame N]`):
// either a single pose {"position_mm": [x,y,z], "view": [x,y,z], "up": [x,y,z], "fov_deg": f}
// or the poses file of `skelnav navigate` ({"frames": [pose, ...], "fov_deg": f}), of which
// frame N (default 0). "up" defaults to (0, -1, 0), "fov_deg" to the file's or 90.
// InputError naming the file, the frame and the field for anything else (issue 28).

#include <string>

#include "skelnav/core/camera_pose.hpp"

namespace skelnav {

/// frame < 0: the single pose, or frame 0 of a poses file.
CameraPose read_pose_file(const std::string& path, int frame = -1);

}  // namespace skelnav
