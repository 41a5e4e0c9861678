#pragma once
// An RGBA8 image (the renderer's output) and the 2-D drawing the overlays need: pixels,
// disks, anti-aliasing-free lines, text in a tiny built-in 5x7 bitmap font, and upscaling.
// Layout: row-major, row 0 at the top, pixel (x, y) at rgba[4 * (x + width * y)] —
// the layout write_png_rgba8 (io/png_io.hpp) takes.

#include <cstdint>
#include <filesystem>
#include <string_view>
#include <vector>

#include "skelnav/core/run_context.hpp"

namespace skelnav {

struct Rgba8 {
  uint8_t r = 0, g = 0, b = 0, a = 255;
  friend constexpr bool operator==(const Rgba8&, const Rgba8&) = default;
};

struct Image {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // 4 * width * height

  Image() = default;
  Image(int w, int h, Rgba8 fill = {0, 0, 0, 255});

  bool contains(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  Rgba8 at(int x, int y) const {
    const uint8_t* p = rgba.data() + 4 * (static_cast<size_t>(x) + static_cast<size_t>(width) * y);
    return {p[0], p[1], p[2], p[3]};
  }
  void set(int x, int y, Rgba8 c) {
    uint8_t* p = rgba.data() + 4 * (static_cast<size_t>(x) + static_cast<size_t>(width) * y);
    p[0] = c.r; p[1] = c.g; p[2] = c.b; p[3] = c.a;
  }
};

/// Filled disk of radius_px around (cx, cy) (pixel centres at integer + 0.5); clipped.
void draw_disk(Image& image, double cx, double cy, double radius_px, Rgba8 colour);
/// Line of the given width between two points (pixel coordinates); clipped.
void draw_line(Image& image, double x0, double y0, double x1, double y1, double width_px, Rgba8 colour);
/// Text in a 5x7 bitmap font (digits, capitals — lowercase drawn as capitals — and . , : - + / = % ( ) _ #;
/// others as '?'), each glyph 6*scale px wide and
/// 8*scale tall, top-left at (x, y), on a darkened backing box so it reads on any frame.
void draw_text(Image& image, int x, int y, std::string_view text, Rgba8 colour, int scale = 1);
/// Width in pixels of draw_text's output.
int text_width_px(std::string_view text, int scale = 1);

/// Bilinear resampling to width x height (pixel centres aligned). Deterministic, the same for
/// any ctx.threads.
Image resize_bilinear(const Image& image, int width, int height, const RunContext& ctx = {});

/// Writes the image as PNG (atomic). Throws InputError on failure.
void write_png(const Image& image, const std::filesystem::path& path);
/// Reads a PNG as RGBA8. Throws InputError on failure.
Image read_png(const std::filesystem::path& path);

}  // namespace skelnav
