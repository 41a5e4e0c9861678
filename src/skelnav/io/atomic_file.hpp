#pragma once
// Writing a file so that no half-written output is ever left behind: the writer
// fills a temporary file beside the target (same extension, so format detection
// by name still works), which is renamed over the target only on success.

#include <filesystem>
#include <functional>

namespace skelnav {

/// Calls write(temporary_path); on success renames it to `path`, on any exception
/// removes the temporary file and rethrows.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(const std::filesystem::path& temporary_path)>& write);

/// A header that names a data file beside it (.nhdr, .mhd): write(staged_header) writes the header
/// and its data files under their final names in a private folder beside `header`; on success
/// the data files move into place first and the header last (through write_file_atomically), so
/// a reader never sees a header without complete data; on any exception nothing is left.
void write_detached_atomically(const std::filesystem::path& header,
                               const std::function<void(const std::filesystem::path& staged_header)>& write);

/// The extension including compound ones: ".nii.gz", ".skel.json", ".mrk.json", else the last.
std::string full_extension(const std::filesystem::path& path);
/// full_extension in lower case, to tell a format by name (".NII.GZ" is ".nii.gz").
std::string lowered_full_extension(const std::filesystem::path& path);

}  // namespace skelnav
