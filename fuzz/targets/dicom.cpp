// Fuzz target: one DICOM file, read alone and as the series of its folder.
#include "scan_reading.hpp"

namespace skelnav::fuzz {

int dicom(const uint8_t* data, size_t size) {
  const auto dir = fresh_scratch_dir();
  const auto file = write_file(dir, "slice.dcm", {reinterpret_cast<const char*>(data), size});
  read_like_a_user(file);
  return read_like_a_user(dir);
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(dicom)
