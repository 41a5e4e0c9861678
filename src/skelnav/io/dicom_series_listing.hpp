#pragma once
// The series of a set of DICOM files (io/ internal), grouped and sorted by the rules of ITK's
// GDCMSeriesFileNames with series details (GDCM's series helper), from each file's header
// alone: each file is read up to its pixel data, where the series helper read every file whole
// and kept all of them in memory (172 MB for the 139 MB chest CT).
//
// The rules: a file is an image slice when its header parses and has Rows and Columns. Its
// series is its SeriesInstanceUID refined by SeriesNumber, SequenceName, SliceThickness, Rows
// and Columns (GDCM's identifier: the UID, a dot, the five values joined, every character but
// letters, digits and dots removed). A series' files are sorted by their position along the
// slice normal of the first file's orientation (ImagePositionPatient and -OrientationPatient,
// or an enhanced image's functional groups, as GDCM finds them); when two share a position (or
// all do), by InstanceNumber if every file's differs; else by file name.

#include <string>
#include <vector>

#include "skelnav/core/vec3.hpp"

namespace skelnav::detail {

struct ListedDicomSeries {
  std::string gdcm_id;             // GDCM's identifier (above)
  std::string uid;                 // SeriesInstanceUID of its first file, trimmed
  std::string description;         // SeriesDescription (0008,103e) of its first file, may be empty
  std::string modality;            // Modality (0008,0060) of its first file, may be empty
  std::vector<std::string> files;  // sorted as above: slice k = file k
  /// Each file's ImagePositionPatient (mm), parallel to `files`; empty when a file has none
  /// that is three finite numbers (then only the voxel read checks the positions).
  std::vector<Vec3> positions_mm;
};

/// A DICOM text value without its padding: leading spaces, trailing spaces and NULs.
std::string trimmed_text(std::string s);

/// The series among `files`, by identifier (GDCM's order). Files that are not image slices are
/// left out. Only the headers are read, over up to `threads` threads; the result is the same for
/// any thread count.
std::vector<ListedDicomSeries> list_dicom_series(const std::vector<std::string>& files, int threads);

}  // namespace skelnav::detail
