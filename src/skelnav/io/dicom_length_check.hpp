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
// when nesting passes 32 levels. A file without "DICM" is left to GDCM. Cost: one read of
// each element header (seeks over the values).

#include <filesystem>

namespace skelnav {

void require_dicom_lengths_within_file(const std::filesystem::path& path);

}  // namespace skelnav
