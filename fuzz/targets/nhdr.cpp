// Fuzz target: a detached NRRD header and its data file (the input split at kDataSeparator;
// the data are written under the name the header's "data file" field gives).
#include "scan_reading.hpp"

namespace skelnav::fuzz {

int nhdr(const uint8_t* data, size_t size) {
  const auto [header, payload] = split_header_and_data(data, size);
  const auto dir = fresh_scratch_dir();
  const auto file = write_file(dir, "input.nhdr", header);
  for (const char* key : {"data file", "datafile"}) {
    const std::string name = data_file_named_in(header, key, ':');
    if (!name.empty() && name != "input.nhdr") write_file(dir, name, payload);
  }
  return read_like_a_user(file);
}

}  // namespace skelnav::fuzz
SKELNAV_FUZZ_ENTRY(nhdr)
