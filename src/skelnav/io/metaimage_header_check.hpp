#pragma once
// A MetaImage header (.mha, .mhd) checked before ITK's MetaIO reads it (issue 28). MetaIO
// copies each header line into fixed 255-byte buffers (a longer line aborted the process:
// "buffer overflow detected"), and spins forever on NDims = -1 or -3; both were found by
// fuzzing. Refused here, with our message:
//   - a header (the lines up to ElementDataFile) longer than 64 KB, or without ElementDataFile;
//   - a line longer than 250 characters, or one that is not "Key = Value";
//   - NDims that is not a whole number in 1..10 (MetaIO's limit), or DimSize that is not
//     NDims whole numbers >= 1.
// Cost: reads the header's text only.

#include <filesystem>

namespace skelnav {

void require_sane_metaimage_header(const std::filesystem::path& path);

}  // namespace skelnav
