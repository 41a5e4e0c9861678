#pragma once
// What a scan file says about itself, read from its header only (no voxels):
// format, dimension, geometry (dims, spacing mm, origin mm, direction, LPS), pixel
// type, and for a DICOM folder the series found in it. This is what `skelnav info`
// prints; it lets a user choose a --series before paying for a full read.
//
// Cost: one header per file (for DICOM: every file's header is parsed by GDCM to sort
// the series, then the first and last slice of the chosen series). ITK stays inside
// io/: this header is plain data.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/io/image_io.hpp"

namespace skelnav {

/// One DICOM series of a folder, as GDCM sorts it.
struct DicomSeriesInfo {
  std::string uid;          // SeriesInstanceUID (0020,000e) of its first file
  std::string gdcm_id;      // GDCM's series identifier (the UID, possibly refined by size/orientation)
  int64_t slices = 0;       // number of files (slices)
  std::string description;  // SeriesDescription (0008,103e), may be empty
  std::string modality;     // Modality (0008,0060), may be empty
};

struct ImageInfo {
  std::filesystem::path path;
  std::string format;          // "DICOM series", "NIfTI", "NRRD", "MetaImage"
  int dimension = 0;           // number of axes stored in the file
  std::vector<int64_t> sizes;  // the size of every axis stored (dimension of them; 4-D: x, y, z, volumes)
  Geometry geometry;           // first three axes, mm and LPS
  std::string component_type;  // as stored (after the DICOM rescale): "int16", "float64", ...
  int components = 1;          // 1 for a scalar image
  /// What the values read are: "HU (CT: RescaleSlope/Intercept applied)", "Gy (RT dose:
  /// DoseGridScaling applied)", "as stored (MR: no unit)", "as stored x scl_slope + scl_inter"...
  std::string values;
  std::vector<DicomSeriesInfo> series;  // DICOM only: every series of the folder, most slices first
  std::string selected_uid;             // DICOM only: gdcm_id of the series read_scan would read
  std::vector<std::string> series_files;  // DICOM only: that series' files, slice k = file k (GDCM's order)
  std::vector<std::string> notes;       // what the reader assumes that the file does not say ("note: ...")
};

/// Reads the header of a scan (a file or a DICOM folder) without its voxels.
/// Unlike read_scan it does not reject 2-D or vector images: it describes them.
/// Throws InputError for a missing path, an unsupported/unreadable format, a DICOM
/// folder without a series, or an unknown --series UID.
ImageInfo read_image_info(const std::filesystem::path& path, const ReadOptions& options = {});

/// Whether the file stores integer voxels (after a DICOM rescale), so read_labels can read it.
bool stores_integers(const ImageInfo& info);
/// Whether it stores integers of 32 bits or more, which a float (exact only up to 2^24) may not hold.
bool may_exceed_float_integers(const ImageInfo& info);

}  // namespace skelnav
