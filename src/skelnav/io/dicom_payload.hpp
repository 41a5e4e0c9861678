#pragma once
// Whether a DICOM file holds all the uncompressed pixel data its header promises. GDCM reads
// a cut file with a warning only ("Incomplete Pixel Data found"), and ITK returns the slice
// with the missing part left as it was, so a cut copy of a series would pass for a scan.

#include <filesystem>

namespace skelnav {

/// Throws InputError naming the file when its uncompressed pixel data (rows x columns x
/// samples x bits allocated / 8 x frames bytes) ends past the file's end. Compressed
/// (encapsulated or deflated) files, and files GDCM cannot parse, are left to ITK.
void check_dicom_payload(const std::filesystem::path& path);

}  // namespace skelnav
