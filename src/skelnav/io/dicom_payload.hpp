#pragma once
// Whether a DICOM file holds all the uncompressed pixel data its header promises. GDCM reads
// a cut file with a warning only ("Incomplete Pixel Data found"), and ITK returns the slice
// with the missing part left as it was, so a cut copy of a series would pass for a scan.

#include <filesystem>

namespace skelnav {

/// What the reader must know of a file's pixel data beyond what ITK tells.
struct DicomPixelFacts {
  /// Explicit VR big endian with 32-bit values: GDCM 3.0 hands their bytes over with each
  /// 16-bit half swapped (an RT dose of 795,000..1,254,000 read as 23,068,690..4,292,345,856),
  /// so the reader swaps the halves back.
  bool big_endian_32 = false;
  bool compressed = false;  // encapsulated (JPEG, JPEG 2000, RLE...) or deflated
};

/// Throws InputError naming the file when its uncompressed pixel data (rows x columns x
/// samples x bits allocated / 8 x frames bytes) ends past the file's end, or when it has no
/// DICOM header GDCM can parse (say, a file cut within its preamble). Compressed
/// (encapsulated or deflated) files are checked by their decoder.
DicomPixelFacts check_dicom_payload(const std::filesystem::path& path);

}  // namespace skelnav
