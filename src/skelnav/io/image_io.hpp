#pragma once
// Reading scans and writing our fields through ITK (ITK stays inside io/: callers
// see only Volume and Geometry, in mm and LPS).
// Formats: a DICOM series from a directory (GDCM series sorting), NIfTI (.nii,
// .nii.gz), NRRD (.nrrd, .nhdr), MetaImage (.mha, .mhd).

#include <filesystem>
#include <string>
#include <vector>

#include "skelnav/core/volume.hpp"

namespace skelnav {

struct ReadOptions {
  /// DICOM only: the SeriesInstanceUID to read; empty: the series with the most slices.
  std::string series_uid;
};

/// Reads a 3-D scalar scan; intensities as stored after the rescale (HU for CT).
/// Throws InputError (what is wrong, what to do) for a missing path, an unreadable
/// or unsupported format, a 2-D or vector image, or a DICOM folder without a series.
ScalarVolume read_scan(const std::filesystem::path& path, const ReadOptions& options = {});

/// Writes a field with its geometry; the format follows the extension
/// (.nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd). Atomic: no partial file on failure.
void write_volume(const ScalarVolume& volume, const std::filesystem::path& path);
void write_volume(const MaskVolume& volume, const std::filesystem::path& path);

}  // namespace skelnav
