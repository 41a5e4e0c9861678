// Fuzz target: a MetaImage header and its data file (the input split at kDataSeparator; the
// data are written under the name its ElementDataFile field gives).
#include "scan_reading.hpp"

namespace skelnav::fuzz {

int mhd(const uint8_t* data, size_t size) {
  const auto [header, payload] = split_header_and_data(data, size);
  const auto dir = fresh_scratch_dir();
  const auto file = write_file(dir, "input.mhd", header);
  const std::string name = data_file_named_in(header, "ElementDataFile", '=');
  if (!name.empty() && name != "input.mhd" && name != "LOCAL") write_file(dir, name, payload);
  return read_like_a_user(file);
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(mhd)
