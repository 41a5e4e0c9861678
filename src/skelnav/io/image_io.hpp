#pragma once
// Reading scans and writing our fields through ITK (ITK stays inside io/: callers
// see only Volume and Geometry, in mm and LPS).
// Formats: a DICOM series from a directory (GDCM series sorting), NIfTI (.nii,
// .nii.gz), NRRD (.nrrd, .nhdr), MetaImage (.mha, .mhd).
//
// Geometry is the file's own: dims, spacing (mm), origin (mm, LPS: ITK converts
// NIfTI's RAS), direction cosines (row-major, column c = index axis c). For a DICOM
// series, slices are sorted by position along the slice normal (GDCM); the spacing
// along k comes from the slice positions.
// Cost: the whole image is read once and converted to float (4 bytes per voxel).
// Thread safety: independent calls on different files may run concurrently.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "skelnav/core/run_context.hpp"
#include "skelnav/core/volume.hpp"

namespace skelnav {

struct ReadOptions {
  /// DICOM only: the series to read, given as its SeriesInstanceUID (or GDCM's series
  /// identifier as `skelnav info` lists it); empty: the series with the most slices
  /// (ties: the first in GDCM's order). A single DICOM file reads the series holding it.
  std::string series_uid;
  /// 4-D (or higher) files: the volume to read, 0-based along the axes past the third (for a
  /// 4-D file, its 4th index). -1: the first, with a note saying so when there are several.
  int64_t volume = -1;
};

/// Reads a 3-D scalar scan (or one volume of a 4-D file, see ReadOptions::volume); values
/// exactly as stored, in either byte order, after the file's own scaling: DICOM
/// RescaleSlope/Intercept (HU for CT) and DoseGridScaling (Gy for RT dose), NIfTI
/// scl_slope/scl_inter. NRRD and NIfTI voxels are read by skelnav (voxel_stream.hpp): a
/// payload longer or shorter than the header promises is refused with both sizes.
/// Throws InputError (what is wrong, what to do; never a library's text) for a missing path,
/// an unreadable or unsupported format, a 2-D image (or one with a single slice along an
/// axis), a vector/multi-component image, a DICOM folder without a series, or a --volume
/// the file does not have.
/// Progress: ctx.report("reading DICOM series", fraction) once per slice file for a
/// series (and once at the end for a file); a cancel through ctx throws Cancelled.
ScalarVolume read_scan(const std::filesystem::path& path, const ReadOptions& options = {},
                       const RunContext& ctx = {});

/// A scan and what its reader had to assume about it, one "note: ..." line each (e.g. "note:
/// no spacing in the header; 1 mm assumed"); empty when the file said everything.
struct ScanAndNotes {
  ScalarVolume scan;
  std::vector<std::string> notes;
};

/// read_scan, keeping the notes for the user to see (the CLI prints them with the region).
ScanAndNotes read_scan_and_notes(const std::filesystem::path& path, const ReadOptions& options = {},
                                 const RunContext& ctx = {});

/// What read_scan_and_notes would give of `path` but its voxels: the geometry and the notes,
/// from the header(s) only (a command that takes the region from a mask needs the scan's grid,
/// not its values). Throws InputError as read_scan does for what a header shows; truncated
/// voxel data, which is not read, is not noticed. Cost: read_image_info's.
struct GeometryAndNotes {
  Geometry geometry;
  std::vector<std::string> notes;
};
GeometryAndNotes read_scan_geometry(const std::filesystem::path& path, const ReadOptions& options = {});

/// Reads an integer mask or label image with its values exact as int64 (read_scan's floats
/// merge labels above 2^24: 16777216 and 16777217 read alike). Cost: 8 bytes per voxel.
/// Throws InputError as read_scan does, and for a file that stores floats (see stores_integers).
LabelVolume read_labels(const std::filesystem::path& path, const ReadOptions& options = {},
                        const RunContext& ctx = {});

struct WriteOptions {
  /// Compress the voxel data (gzip for NRRD/MetaImage; .nii.gz is always compressed,
  /// .nii never). Deterministic either way.
  bool compress = true;
};

/// Writes a field with its geometry; the format follows the extension
/// (.nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd). Float volumes are stored as float32,
/// masks as uint8, int16 volumes as int16. Atomic: no partial file on failure (for the detached-header formats
/// .nhdr/.mhd, the data file is moved into place before the header appears).
/// Throws InputError for an unknown extension or when the file cannot be written.
void write_volume(const ScalarVolume& volume, const std::filesystem::path& path, const WriteOptions& options = {});
void write_volume(const MaskVolume& volume, const std::filesystem::path& path, const WriteOptions& options = {});
/// As above, stored as int16 (a CT in HU as a scanner writes it).
void write_volume(const Volume<int16_t>& volume, const std::filesystem::path& path, const WriteOptions& options = {});

/// The extensions write_volume accepts, for messages: ".nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd".
std::string writable_volume_extensions();

/// Throws InputError unless write_volume can write this file name (by extension), so a
/// command can reject a bad output name before any work.
void check_writable_volume_path(const std::filesystem::path& path);

}  // namespace skelnav
