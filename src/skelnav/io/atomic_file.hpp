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

/// The extension including compound ones: ".nii.gz", ".skel.json", ".mrk.json", else the last.
std::string full_extension(const std::filesystem::path& path);

}  // namespace skelnav
