// Fuzz target: camera parameters' JSON through apply_camera_params_json.
#include "fuzz_target.hpp"
#include "skelnav/camera/camera_script.hpp"

namespace skelnav::fuzz {

int camera_params(const uint8_t* data, size_t size) {
  return guarded([&] {
    CameraParams params;
    apply_camera_params_json({reinterpret_cast<const char*>(data), size}, params);
  });
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(camera_params)
