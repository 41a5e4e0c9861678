// Fuzz target: *.skel.json through read_skeleton_json (fuzz_target.hpp).
#include "fuzz_target.hpp"
#include "skelnav/io/skeleton_json.hpp"

namespace skelnav::fuzz {

int skeleton_json(const uint8_t* data, size_t size) {
  const auto file = write_file(fresh_scratch_dir(), "input.skel.json", {reinterpret_cast<const char*>(data), size});
  return guarded([&] { read_skeleton_json(file); });
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(skeleton_json)
