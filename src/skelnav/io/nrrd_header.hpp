#pragma once
// What ITK 5.2's NRRD reader gets wrong, or assumes without a word, read from the header text
// before ITK reads the file:
//  * "space: left-anterior-superior" comes out mirrored in x and y (ITK issue 5207, fixed
//    after 5.2: it flips x where y should be flipped);
//  * "space units" other than mm are ignored (a file in metres would be read 1000x too small);
//  * "space directions" with a zero vector or two parallel ones are replaced by an identity
//    matrix (the volume would lie somewhere else, with other spacings);
//  * a header with neither "space directions" nor "spacings" is read at 1 mm;
//  * its voxel data: skelnav reads it itself (nrrd_payload_source + read_payload), since ITK
//    5.2 lacks bzip2, reads a payload longer than promised shifted, and allocates what a
//    damaged header claims.
// Cost: the header text (at most 1 MB of it).

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "skelnav/io/voxel_stream.hpp"

namespace skelnav {

/// Throws InputError (what is wrong, what to do) for a header ITK 5.2 would misread: LAS
/// space, space units other than mm, zero or parallel space directions. Returns notes on what
/// ITK assumes (e.g. 1 mm when the header gives no spacing), each a line "note: ...".
/// A file that is not a NRRD (no "NRRD" magic) is left to ITK: no error, no note.
std::vector<std::string> check_nrrd_header(const std::filesystem::path& path);

/// Where the voxel data of a NRRD (.nrrd, or .nhdr with its data file) lies and how it is
/// encoded (raw, gzip, bzip2, ascii/text, hex; endian, byte skip, line skip), for
/// read_payload. Throws InputError naming the field, its value, what is wrong and what to do
/// for a missing or bad type, sizes, encoding, endian, byte skip (-1 only with raw) or line
/// skip, a data file split over several files, or an attached header with no data after it.
PayloadSource nrrd_payload_source(const std::filesystem::path& path);

/// ITK 5.2 refuses a NRRD with more axes than its space has dimensions ("#independent axes
/// (4) doesn't match dimension of space"), i.e. every 4-D scan (x, y, z, time). For such a
/// file (its first three axes spatial, the others with space direction "none"): the header
/// cut to its first three axes (as a detached header text with no data), for ITK to take the
/// geometry from, and the sizes of every axis. Empty text for any other file.
struct NrrdShadow {
  std::string text;
  std::vector<int64_t> sizes;
};
NrrdShadow nrrd_3d_shadow(const std::filesystem::path& path);

}  // namespace skelnav
