#pragma once
// The element lengths of a DICOM file checked against the file's size before GDCM reads it
// (issue 28). GDCM allocates the length an element claims before reading its value: a fuzzed
// 23 KB file asked for 2.9 GB, a PixelData length of 0x7FFFFFFF took a minute and 6 GB.
// The walk reads each element header as GDCM 3.0 does (gdcmReader.cxx and its element classes),
// not as DICOM says, so that every length GDCM will trust is one the walk checked:
// - the file meta group in explicit VR little endian; its transfer syntax told by GDCM's own
//   table (a syntax GDCM does not know ends the walk: GDCM reads no further);
// - the data set in that syntax's encoding. VR bytes GDCM does not know but are printable
//   are "UN" (a 4-byte length); bytes that are not printable make GDCM read on from that
//   element with 2-byte lengths ("VR16"), and where that fails, the whole data set again with
//   the VR guessed element by element: the walk follows each of these readings in turn;
// - a deflated data set inflated (at most 256 MB) and walked in memory;
// - sequences and items to their delimiters or lengths, encapsulated pixel data fragment by
//   fragment, at most 32 levels deep.
// InputError when a length runs past the end of the file, and where GDCM would assert (a
// sequence or an undefined length in group 0002, an undefined length of a VR other than SQ/UN
// outside the pixel data, an item outside a sequence, a header cut short) or would repair the
// file by guesswork the walk does not follow (items whose elements run past the item's length,
// byte-swapped items, an unreadable UN sequence), and where GDCM's image reader asserts (a
// known SOP class that is no image's, without a SOP Class UID in the data set; an RT dose's
// frame offsets without a Number of Frames, or fewer than 2 of them; an image attribute of
// another explicit VR than the dictionary's; a Samples per Pixel other than 1, 3 or 4).
// A file without "DICM" GDCM still reads as a bare data set, whatever it holds (a text file
// too). Such a file is refused unless it starts as an image's data set does (group 0008,
// either byte order), and then walked in the encoding GDCM takes from its first element.
// Cost: one read of each element header (seeks over the values); a deflated data set is held
// inflated while it is walked.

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
