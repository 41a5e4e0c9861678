#include "skelnav/io/png_io.hpp"

#include <png.h>

#include <csetjmp>
#include <cstdio>
#include <memory>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/atomic_file.hpp"

namespace skelnav {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

[[noreturn]] void png_error_handler(png_structp png, png_const_charp message) {
  auto* text = static_cast<std::string*>(png_get_error_ptr(png));
  if (text) *text = message ? message : "unknown libpng error";
  std::longjmp(png_jmpbuf(png), 1);
}
void png_warning_handler(png_structp, png_const_charp) {}

// The libpng part of writing, kept free of C++ objects with destructors between setjmp and longjmp.
bool write_png_file(std::FILE* file, int width, int height, const uint8_t* rgba, int level, std::string* error) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, error, png_error_handler, png_warning_handler);
  if (!png) {
    *error = "libpng could not start";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, file);
  png_set_compression_level(png, level);
  // One filter for every row: libpng's default tries all five on each row and keeps the best,
  // which cost more than the compression at level 1; "up" alone keeps our frames as small (a
  // rendered wall changes little from one row to the next). docs/rendering.md has the frame rates.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8, PNG_COLOR_TYPE_RGBA,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    png_write_row(png, const_cast<png_bytep>(rgba + static_cast<size_t>(4) * width * y));
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

bool read_png_file(std::FILE* file, PngPixels* out, std::string* error) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, error, png_error_handler, png_warning_handler);
  if (!png) {
    *error = "libpng could not start";
    return false;
  }
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_init_io(png, file);
  png_read_info(png, info);
  const png_uint_32 w = png_get_image_width(png, info), h = png_get_image_height(png, info);
  const int colour = png_get_color_type(png, info);
  const int depth = png_get_bit_depth(png, info);
  if (depth == 16) png_set_strip_16(png);
  if (colour == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (colour == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (colour == PNG_COLOR_TYPE_GRAY || colour == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
  if (!(colour & PNG_COLOR_MASK_ALPHA) && !png_get_valid(png, info, PNG_INFO_tRNS))
    png_set_filler(png, 0xff, PNG_FILLER_AFTER);
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  if (png_get_rowbytes(png, info) != static_cast<size_t>(w) * 4) {
    *error = "unsupported pixel layout";
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  out->width = static_cast<int>(w);
  out->height = static_cast<int>(h);
  out->rgba.assign(static_cast<size_t>(w) * h * 4, 0);
  // Row by row (no C++ objects with destructors may live across a longjmp).
  for (int pass = 0; pass < passes; ++pass)
    for (png_uint_32 y = 0; y < h; ++y) png_read_row(png, out->rgba.data() + static_cast<size_t>(w) * 4 * y, nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

void write_png_rgba8(const std::filesystem::path& path, int width, int height, std::span<const uint8_t> rgba,
                     int compression_level) {
  if (width <= 0 || height <= 0) {
    throw InputError("cannot write PNG " + path.string() + ": image size " + std::to_string(width) + "x" +
                     std::to_string(height) + " is empty; give a positive width and height");
  }
  if (rgba.size() != static_cast<size_t>(width) * height * 4) {
    throw InputError("cannot write PNG " + path.string() + ": " + std::to_string(rgba.size()) +
                     " bytes given for a " + std::to_string(width) + "x" + std::to_string(height) +
                     " RGBA image (needs 4 bytes per pixel)");
  }
  if (compression_level < 0 || compression_level > 9) compression_level = 6;
  write_file_atomically(path, [&](const std::filesystem::path& tmp) {
    FilePtr file(std::fopen(tmp.c_str(), "wb"));
    if (!file) throw InputError("cannot open " + tmp.string() + " for writing; check the folder's permissions");
    std::string error;
    if (!write_png_file(file.get(), width, height, rgba.data(), compression_level, &error)) {
      throw InputError("cannot write PNG " + path.string() + ": " + error);
    }
    if (std::fflush(file.get()) != 0 || std::ferror(file.get())) {
      throw InputError("cannot write PNG " + path.string() + ": the disk may be full");
    }
  });
}

PngPixels read_png_rgba8(const std::filesystem::path& path) {
  FilePtr file(std::fopen(path.c_str(), "rb"));
  if (!file) throw InputError("cannot open PNG " + path.string() + ": the file does not exist or is unreadable");
  unsigned char signature[8] = {};
  if (std::fread(signature, 1, 8, file.get()) != 8 || png_sig_cmp(signature, 0, 8) != 0) {
    throw InputError(path.string() + " is not a PNG file");
  }
  std::rewind(file.get());
  PngPixels out;
  std::string error;
  if (!read_png_file(file.get(), &out, &error)) {
    throw InputError("cannot read PNG " + path.string() + ": " + error);
  }
  return out;
}

}  // namespace skelnav
