#pragma once
// GDCM asserts (aborts the process) on some damaged files rather than failing (issue 28: the
// length walk and the JPEG header check guard the cases found so far). Before ITK or GDCM parses
// a file a user names, or the first and last slice of a series, GDCM's image reader runs on it
// once in a child process (fork): if that child aborts, the file is refused in our words, and
// GDCM's message (a source path and an assertion) is not shown. Cost: one fork and one parse of
// the file, about a millisecond for a slice.

#include <filesystem>

namespace skelnav::detail {

/// Throws InputError naming the file when GDCM's image reader aborts (or crashes) on it. A file
/// GDCM merely fails to read passes: the caller's own read then says what is wrong.
void require_gdcm_survives(const std::filesystem::path& file);

}  // namespace skelnav::detail
