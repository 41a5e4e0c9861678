#pragma once
// A folder of PNG frames (frame_00000.png, frame_00001.png, ...) that only ever holds the
// frames of one whole run (issue 28): frames are staged (io/output_stage.hpp) and published
// only when every one is written, so a failed or cancelled run leaves nothing; without
// --force no frame file is ever replaced, not even one another run wrote meanwhile; with it,
// a run leaves none of the frames of an earlier, longer run behind.
// The frames are encoded in parallel with the rendering (issue 30): the caller renders, in
// order, on its own thread; encoder threads compress and write.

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

/// zlib level of the frames: 1, the fastest, so that encoding keeps up with the rendering;
/// the files are somewhat larger than at the default 6. Frames are a movie's input, not an archive.
inline constexpr int kFrameCompressionLevel = 1;

/// Calls frame(0..count-1) in order on the calling thread and writes each as PNG into
/// `folder` (created when absent; other files in it are left alone), on `encoder_threads`
/// threads (at least 1) beside the caller. All or none: on any exception nothing is published,
/// a folder this call created is removed again, and the exception is rethrown. An InputError
/// when a frame file exists at publication and `replace_frames` is false.
void write_frames_folder(const std::filesystem::path& folder, size_t count, const std::function<Image(size_t)>& frame,
                         bool replace_frames, int encoder_threads);

}  // namespace skelnav::cli
