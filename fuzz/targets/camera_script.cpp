// Fuzz target: a camera script's text through parse_camera_script and its params.
#include "fuzz_target.hpp"
#include "skelnav/camera/camera_script.hpp"

namespace skelnav::fuzz {

int camera_script(const uint8_t* data, size_t size) {
  return guarded([&] {
    const CameraScript script = parse_camera_script({reinterpret_cast<const char*>(data), size});
    CameraParams params;
    apply_script_params(script, params);
  });
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(camera_script)
