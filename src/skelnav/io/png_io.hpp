#pragma once
// PNG files of 8-bit RGBA pixels through libpng (frames, overviews, reference images).
// Layout: row-major, row 0 at the top, 4 bytes per pixel (r, g, b, a), no padding:
// pixel (x, y) starts at rgba[4 * (x + width * y)].

#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

namespace skelnav {

/// Writes an RGBA8 image as PNG (colour type RGBA, 8 bits). Atomic (write_file_atomically):
/// no partial file on failure. Throws InputError when width/height are not positive, the
/// buffer size is not 4*width*height, or the file cannot be written (what to do in the message).
/// Output bytes depend only on the pixels (no time stamps), so identical frames give identical files.
void write_png_rgba8(const std::filesystem::path& path, int width, int height, std::span<const uint8_t> rgba,
                     int compression_level = 6);

struct PngPixels {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // 4 * width * height, layout as above
};

/// Reads any PNG (grey, palette, RGB, 16-bit...) converted to RGBA8. Throws InputError for a
/// missing or invalid file.
PngPixels read_png_rgba8(const std::filesystem::path& path);

}  // namespace skelnav
