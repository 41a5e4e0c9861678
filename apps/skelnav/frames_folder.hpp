#pragma once
// A folder of PNG frames (frame_00000.png, frame_00001.png, ...) that only ever holds the
// frames of one whole run: a failed or cancelled run leaves nothing, and a run with --force
// leaves none of the frames of an earlier, longer one behind.

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

#include "skelnav/render/image.hpp"

namespace skelnav::cli {

/// "frame_00042.png" for i = 42.
std::string frame_file_name(size_t i);

/// Whether `name` is a frame file name (frame_ and at least five digits, .png).
bool is_frame_file_name(const std::string& name);

/// Renders frames 0..count-1 into a hidden folder beside `folder`, then moves them into it
/// (creating it; in an existing folder, its frame files are removed first, other files are
/// left alone). On any exception the hidden folder is removed and `folder` is untouched.
void write_frames_folder(const std::filesystem::path& folder, size_t count, const std::function<Image(size_t)>& frame);

}  // namespace skelnav::cli
