#pragma once
// What ITK 5.2's NRRD reader gets wrong, or assumes without a word, read from the header text
// before ITK reads the file:
//  * "space: left-anterior-superior" comes out mirrored in x and y (ITK issue 5207, fixed
//    after 5.2: it flips x where y should be flipped);
//  * "space units" other than mm are ignored (a file in metres would be read 1000x too small);
//  * "space directions" with a zero vector or two parallel ones are replaced by an identity
//    matrix (the volume would lie somewhere else, with other spacings);
//  * a header with neither "space directions" nor "spacings" is read at 1 mm;
//  * raw or gzip voxel data shorter than the header promises ends in ITK's raw exception, or
//    in the allocation of a volume a damaged header makes up.
// Cost: the header text (at most 1 MB of it), and for the payload check the file size or,
// for gzip, the stream (see gzip_stream_bytes).

#include <filesystem>
#include <string>
#include <vector>

namespace skelnav {

/// Throws InputError (what is wrong, what to do) for a header ITK 5.2 would misread: LAS
/// space, space units other than mm, zero or parallel space directions. Returns notes on what
/// ITK assumes (e.g. 1 mm when the header gives no spacing), each a line "note: ...".
/// A file that is not a NRRD (no "NRRD" magic) is left to ITK: no error, no note.
std::vector<std::string> check_nrrd_header(const std::filesystem::path& path);

/// Throws InputError when the voxel data is shorter than sizes x type size: for raw encoding
/// the data file's size past the header (or byte skip), for gzip the decompressed stream.
/// Other encodings, line skips, and detached data given as a LIST or file pattern are left
/// to ITK.
void check_nrrd_payload(const std::filesystem::path& path);

}  // namespace skelnav
