// Fuzz target: a pose or a poses file through read_pose_file, frame 0 and frame 2.
#include "fuzz_target.hpp"
#include "skelnav/camera/pose_file.hpp"

namespace skelnav::fuzz {

int pose(const uint8_t* data, size_t size) {
  const auto file = write_file(fresh_scratch_dir(), "input.json", {reinterpret_cast<const char*>(data), size});
  guarded([&] { read_pose_file(file.string(), -1); });
  return guarded([&] { read_pose_file(file.string(), 2); });
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(pose)
