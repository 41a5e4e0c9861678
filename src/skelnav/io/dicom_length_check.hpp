#pragma once
// The element lengths of a DICOM file checked against the file's size before GDCM reads it
// (issue 28). GDCM allocates the length an element claims before reading its value: a fuzzed
// 23 KB file asked for 2.9 GB, a PixelData length of 0x7FFFFFFF took a minute and 6 GB.
// Walks the element headers (not their values) of a Part 10 file ("DICM" after the
// preamble): the file meta group in explicit VR little endian, then the data set in its
// transfer syntax's encoding (implicit or explicit VR, little or big endian; a deflated data
// set is left to GDCM). Sequences and items of undefined length are followed to their
// delimiters, encapsulated pixel data fragment by fragment, at most 32 levels deep.
// InputError when an element, item or fragment claims more bytes than the file has left, or
// when nesting passes 32 levels.
// A file without "DICM" GDCM still reads as a bare data set, whatever it holds (a text file
// too), guessing the VR encoding element by element. Such a file is refused unless it starts
// as an image's data set does (group 0008, either byte order), and then walked the same way.
// Cost: one read of each element header (seeks over the values).

#include <filesystem>

namespace skelnav {

/// Throws InputError (which file, which element, what to do) when an element claims more
/// bytes than the file has: for a file a user names.
void require_dicom_lengths_within_file(const std::filesystem::path& path);

/// For the files of a folder: a Part 10 file is checked as above (InputError: a damaged slice
/// is the user's to fix); a file without "DICM" whose lengths run past its end (a text or XML
/// file beside the slices, or a damaged bare data set) gives false, so the folder's scan can
/// leave it out rather than let GDCM allocate what it claims.
bool dicom_folder_file_is_safe(const std::filesystem::path& path);

}  // namespace skelnav
