// Image basics, 2-D drawing for overlays, the built-in 5x7 font, resampling, PNG.
//   1. Image, disks, lines
//   2. Font (glyphs drawn by hand: digits, capitals, a few punctuation marks)
//   3. Resampling and PNG

#include "skelnav/render/image.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "skelnav/core/error.hpp"
#include "skelnav/core/parallel.hpp"
#include "skelnav/io/png_io.hpp"

namespace skelnav {

// ---- 1. Image, disks, lines ----------------------------------------------------------

Image::Image(int w, int h, Rgba8 fill) : width(w), height(h) {
  if (w < 0 || h < 0) throw InputError("image size must not be negative");
  rgba.resize(static_cast<size_t>(w) * h * 4);
  for (size_t i = 0; i < rgba.size(); i += 4) {
    rgba[i] = fill.r; rgba[i + 1] = fill.g; rgba[i + 2] = fill.b; rgba[i + 3] = fill.a;
  }
}

void draw_disk(Image& image, double cx, double cy, double radius_px, Rgba8 colour) {
  if (!(radius_px > 0) || !std::isfinite(cx) || !std::isfinite(cy)) return;
  const int x0 = std::max(0, static_cast<int>(std::floor(cx - radius_px)));
  const int x1 = std::min(image.width - 1, static_cast<int>(std::ceil(cx + radius_px)));
  const int y0 = std::max(0, static_cast<int>(std::floor(cy - radius_px)));
  const int y1 = std::min(image.height - 1, static_cast<int>(std::ceil(cy + radius_px)));
  const double r2 = radius_px * radius_px;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      const double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
      if (dx * dx + dy * dy <= r2) image.set(x, y, colour);
    }
}

void draw_line(Image& image, double x0, double y0, double x1, double y1, double width_px, Rgba8 colour) {
  if (!std::isfinite(x0) || !std::isfinite(y0) || !std::isfinite(x1) || !std::isfinite(y1)) return;
  const double length = std::hypot(x1 - x0, y1 - y0);
  const int n = std::min(100000, static_cast<int>(std::ceil(length / 0.5)) + 1);
  const double r = std::max(0.5, width_px / 2);
  for (int s = 0; s <= n; ++s) {
    const double t = n > 0 ? static_cast<double>(s) / n : 0.0;
    draw_disk(image, x0 + t * (x1 - x0), y0 + t * (y1 - y0), r, colour);
  }
}

// ---- 2. Font --------------------------------------------------------------------------
// Each glyph is 7 rows of 5 bits (bit 4 = leftmost column). Lowercase letters are drawn
// as capitals; characters without a glyph as '?'.

namespace {

struct Glyph {
  char c;
  uint8_t rows[7];
};

constexpr Glyph kGlyphs[] = {
    {' ', {0, 0, 0, 0, 0, 0, 0}},
    {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}},
    {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}},
    {'3', {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E}},
    {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}},
    {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
    {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}},
    {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
    {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}},
    {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
    {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
    {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}},
    {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
    {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}},
    {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
    {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}},
    {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
    {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}},
    {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
    {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}},
    {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
    {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}},
    {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
    {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
    {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}},
    {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
    {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}},
    {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
    {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}},
    {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
    {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}},
    {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
    {'Y', {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}},
    {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
    {'.', {0, 0, 0, 0, 0, 0x0C, 0x0C}},
    {',', {0, 0, 0, 0, 0x0C, 0x04, 0x08}},
    {':', {0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0}},
    {'-', {0, 0, 0, 0x1F, 0, 0, 0}},
    {'+', {0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0}},
    {'/', {0, 0x01, 0x02, 0x04, 0x08, 0x10, 0}},
    {'=', {0, 0, 0x1F, 0, 0x1F, 0, 0}},
    {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
    {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
    {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}},
    {'_', {0, 0, 0, 0, 0, 0, 0x1F}},
    {'#', {0x0A, 0x0A, 0x1F, 0x0A, 0x1F, 0x0A, 0x0A}},
    {'?', {0x0E, 0x11, 0x01, 0x02, 0x04, 0, 0x04}},
};

const Glyph& glyph_of(char c) {
  if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  for (const Glyph& g : kGlyphs)
    if (g.c == c) return g;
  for (const Glyph& g : kGlyphs)
    if (g.c == '?') return g;
  return kGlyphs[0];
}

}  // namespace

int text_width_px(std::string_view text, int scale) { return static_cast<int>(text.size()) * 6 * std::max(1, scale); }

void draw_text(Image& image, int x, int y, std::string_view text, Rgba8 colour, int scale) {
  if (text.empty()) return;  // no backing box either (text_width_px is 0)
  scale = std::max(1, scale);
  // Darkened backing box, one glyph cell's margin.
  const int bx0 = x - scale, by0 = y - scale;
  const int bx1 = x + text_width_px(text, scale), by1 = y + 8 * scale;
  for (int py = std::max(0, by0); py < std::min(image.height, by1); ++py)
    for (int px = std::max(0, bx0); px < std::min(image.width, bx1); ++px) {
      Rgba8 c = image.at(px, py);
      c.r = static_cast<uint8_t>(c.r * 0.35); c.g = static_cast<uint8_t>(c.g * 0.35); c.b = static_cast<uint8_t>(c.b * 0.35);
      image.set(px, py, c);
    }
  for (size_t n = 0; n < text.size(); ++n) {
    const Glyph& g = glyph_of(text[n]);
    const int gx = x + static_cast<int>(n) * 6 * scale;
    for (int row = 0; row < 7; ++row)
      for (int col = 0; col < 5; ++col) {
        if (!((g.rows[row] >> (4 - col)) & 1)) continue;
        for (int sy = 0; sy < scale; ++sy)
          for (int sx = 0; sx < scale; ++sx) {
            const int px = gx + col * scale + sx, py = y + row * scale + sy;
            if (image.contains(px, py)) image.set(px, py, colour);
          }
      }
  }
}

// ---- 3. Resampling and PNG ---------------------------------------------------------------

Image resize_bilinear(const Image& image, int width, int height, const RunContext& ctx) {
  Image out(width, height);
  if (image.width == 0 || image.height == 0) return out;
  // Where each output pixel centre falls in the source, one axis at a time (the interactive
  // frame is upscaled every frame: no clamping or division per pixel).
  struct Tap {
    int lo, hi;
    double t;
  };
  auto taps = [](int out_size, int in_size) {
    std::vector<Tap> v(static_cast<size_t>(out_size));
    const double scale = static_cast<double>(in_size) / out_size;
    for (int i = 0; i < out_size; ++i) {
      const double f = std::clamp((i + 0.5) * scale - 0.5, 0.0, in_size - 1.0);
      const int lo = static_cast<int>(f);
      v[static_cast<size_t>(i)] = {lo, std::min(lo + 1, in_size - 1), f - lo};
    }
    return v;
  };
  const std::vector<Tap> xs = taps(width, image.width), ys = taps(height, image.height);
  const size_t in_row = 4 * static_cast<size_t>(image.width);
  parallel_for(ctx, 0, height, [&](int64_t y) {
    const Tap& ty = ys[static_cast<size_t>(y)];
    const uint8_t* row0 = &image.rgba[in_row * static_cast<size_t>(ty.lo)];
    const uint8_t* row1 = &image.rgba[in_row * static_cast<size_t>(ty.hi)];
    uint8_t* q = &out.rgba[4 * static_cast<size_t>(width) * static_cast<size_t>(y)];
    for (const Tap& tx : xs) {
      const uint8_t *p00 = row0 + 4 * tx.lo, *p10 = row0 + 4 * tx.hi, *p01 = row1 + 4 * tx.lo, *p11 = row1 + 4 * tx.hi;
      for (int c = 0; c < 4; ++c) {
        const double v = (1 - ty.t) * ((1 - tx.t) * p00[c] + tx.t * p10[c]) + ty.t * ((1 - tx.t) * p01[c] + tx.t * p11[c]);
        q[c] = static_cast<uint8_t>(std::clamp(v + 0.5, 0.0, 255.0));
      }
      q += 4;
    }
  });
  return out;
}

void write_png(const Image& image, const std::filesystem::path& path) {
  write_png_rgba8(path, image.width, image.height, image.rgba);
}

Image read_png(const std::filesystem::path& path) {
  PngPixels p = read_png_rgba8(path);
  Image out;
  out.width = p.width;
  out.height = p.height;
  out.rgba = std::move(p.rgba);
  return out;
}

}  // namespace skelnav
