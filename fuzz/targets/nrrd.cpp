// Fuzz target: a input.nrrd file, header then voxels (scan_reading.hpp).
#include "scan_reading.hpp"

namespace skelnav::fuzz {

int nrrd(const uint8_t* data, size_t size) {
  return read_like_a_user(write_file(fresh_scratch_dir(), "input.nrrd", {reinterpret_cast<const char*>(data), size}));
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(nrrd)
