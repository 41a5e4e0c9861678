// The overlay 2-D drawing of render/image.hpp against exact answers:
//   1. The 5x7 bitmap font: ink stays in its cell, glyphs are distinct, lowercase = uppercase,
//      unknown characters draw '?', the backing box and text_width_px agree with what is drawn,
//      scale 2 is scale 1 with every pixel doubled, clipping at every edge, a few glyphs pinned
//      as ASCII art (read from the glyph table in image.cpp: a change of the font's look fails here).
//   2. resize_bilinear on linear gradients (exact up to rounding), identity, constant images.

#include "skelnav/render/image.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace skelnav {
namespace {

// Every character the font has a glyph for (image.hpp), space included.
const std::string kSupported = " 0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZ.,:-+/=%()_#?";

constexpr Rgba8 kInk{255, 255, 255, 255};
constexpr Rgba8 kPaper{200, 120, 60, 255};  // darkened by the backing box to (70, 42, 21)

bool is_ink(const Image& img, int x, int y) { return img.at(x, y) == kInk; }

// The 5x7 (scaled: 5s x 7s) ink pattern of one character drawn alone at (s, s) on paper, as
// rows of '#' (ink) and '.' (anything else), cell-sized: 6s x 8s (glyph + spacing column/row).
std::vector<std::string> cell_of(char c, int scale = 1) {
  const int cw = 6 * scale, ch = 8 * scale;
  Image img(cw + 2 * scale, ch + 2 * scale, kPaper);
  draw_text(img, scale, scale, std::string(1, c), kInk, scale);
  std::vector<std::string> rows;
  for (int y = scale; y < scale + ch; ++y) {
    std::string row;
    for (int x = scale; x < scale + cw; ++x) row += is_ink(img, x, y) ? '#' : '.';
    rows.push_back(row);
  }
  return rows;
}

// Ink anywhere in the image outside [x0, x1) x [y0, y1)?
int ink_outside(const Image& img, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (is_ink(img, x, y) && (x < x0 || x >= x1 || y < y0 || y >= y1)) ++n;
  return n;
}

std::string joined(const std::vector<std::string>& rows) {
  std::string out;
  for (const std::string& r : rows) out += r + "\n";
  return out;
}

// ---- 1. Font -------------------------------------------------------------------------------

TEST(ImageText, EveryGlyphInksOnlyItsFiveBySevenCell) {
  for (int scale : {1, 2, 3}) {
    for (size_t n = 0; n < kSupported.size(); ++n) {
      const char c = kSupported[n];
      // Drawn as the middle character of three spaces' worth of room, at an odd offset.
      const int x = 7, y = 5;
      Image img(x + 20 * scale, y + 12 * scale, kPaper);
      draw_text(img, x, y, std::string(1, c), kInk, scale);
      EXPECT_EQ(ink_outside(img, x, y, x + 5 * scale, y + 7 * scale), 0)
          << "'" << c << "' scale " << scale << " draws outside its 5x7 glyph area";
      int ink = 0;
      for (int py = 0; py < img.height; ++py)
        for (int px = 0; px < img.width; ++px) ink += is_ink(img, px, py);
      if (c == ' ') {
        EXPECT_EQ(ink, 0) << "space has no ink";
      } else {
        EXPECT_GT(ink, 0) << "'" << c << "' draws nothing";
        EXPECT_EQ(ink % (scale * scale), 0) << "'" << c << "' ink is not made of scale x scale blocks";
      }
    }
  }
}

TEST(ImageText, DistinctCharactersHaveDistinctBitmaps) {
  std::map<std::string, char> seen;
  for (char c : kSupported) {
    const std::string bitmap = joined(cell_of(c));
    const auto [it, inserted] = seen.emplace(bitmap, c);
    EXPECT_TRUE(inserted) << "'" << c << "' looks exactly like '" << it->second << "':\n" << bitmap;
  }
  EXPECT_EQ(seen.size(), kSupported.size());
}

TEST(ImageText, LowercaseIsDrawnAsUppercaseAndUnknownAsQuestionMark) {
  for (char c = 'a'; c <= 'z'; ++c) {
    const char upper = static_cast<char>(c - 'a' + 'A');
    EXPECT_EQ(joined(cell_of(c)), joined(cell_of(upper))) << c;
    EXPECT_EQ(joined(cell_of(c, 2)), joined(cell_of(upper, 2))) << c;
  }
  // Whole strings too, not just single cells.
  Image a(80, 12, kPaper), b(80, 12, kPaper);
  draw_text(a, 2, 2, "dfs 12.5 mm", kInk);
  draw_text(b, 2, 2, "DFS 12.5 MM", kInk);
  EXPECT_EQ(a.rgba, b.rgba);
  const std::string question = joined(cell_of('?'));
  for (char c : std::string("@~!*<>[]{}|\\;\"'`^&$\t")) EXPECT_EQ(joined(cell_of(c)), question) << int(c);
  EXPECT_NE(joined(cell_of(' ')), question);
}

TEST(ImageText, WidthAndBackingBoxMatchTheDrawnExtent) {
  for (int scale : {1, 2, 3}) {
    for (const std::string text : {"DFS 123.4 MM", "M", "1", "(W#%)", ""}) {
      const int w = text_width_px(text, scale);
      EXPECT_EQ(w, static_cast<int>(text.size()) * 6 * scale);
      const int x = 3 * scale + 1, y = 2 * scale + 1;
      Image img(x + w + 10, y + 8 * scale + 10, kPaper);
      draw_text(img, x, y, text, kInk, scale);
      // Backing box: exactly [x - s, x + w) x [y - s, y + 8 s) is darkened (or inked), the rest untouched.
      const Rgba8 dark{static_cast<uint8_t>(kPaper.r * 0.35), static_cast<uint8_t>(kPaper.g * 0.35),
                       static_cast<uint8_t>(kPaper.b * 0.35), 255};
      int wrong = 0;
      for (int py = 0; py < img.height; ++py)
        for (int px = 0; px < img.width; ++px) {
          const bool in_box = !text.empty() && px >= x - scale && px < x + w && py >= y - scale && py < y + 8 * scale;
          const Rgba8 c = img.at(px, py);
          if (in_box ? !(c == dark || c == kInk) : !(c == kPaper)) ++wrong;
        }
      EXPECT_EQ(wrong, 0) << "'" << text << "' scale " << scale;
      if (text.empty()) continue;
      // Ink: the first glyph column is at x (these texts start with a glyph inked in column 0
      // or with '('), and for the texts ending in 'M'/'1'/')' the last inked column is
      // the last glyph's column 4 (M) or its own rightmost column: never in the spacing column.
      int ink_x0 = img.width, ink_x1 = -1, ink_y0 = img.height, ink_y1 = -1;
      for (int py = 0; py < img.height; ++py)
        for (int px = 0; px < img.width; ++px)
          if (is_ink(img, px, py)) {
            ink_x0 = std::min(ink_x0, px);
            ink_x1 = std::max(ink_x1, px);
            ink_y0 = std::min(ink_y0, py);
            ink_y1 = std::max(ink_y1, py);
          }
      EXPECT_GE(ink_x0, x);
      EXPECT_GE(ink_y0, y);
      EXPECT_LE(ink_x1, x + w - scale - 1) << "ink in the trailing spacing column";
      EXPECT_LE(ink_y1, y + 7 * scale - 1) << "ink in the spacing row";
      if (text.back() == 'M') {
        EXPECT_EQ(ink_x1, x + w - scale - 1) << "M fills its glyph's width";
      }
      if (text.front() == 'D' || text.front() == 'M') {
        EXPECT_EQ(ink_x0, x);
      }
      EXPECT_EQ(ink_y0, y);  // every text here has a glyph inked in its top row
    }
  }
}

TEST(ImageText, ScaleTwoIsScaleOneWithEveryPixelDoubled) {
  const std::string text = "DFS 1234.5 MM (0-9) %#_/=+,:?";
  const int x = 3, y = 2;
  Image one(text_width_px(text) + 2 * x, 8 + 2 * y, kPaper);
  draw_text(one, x, y, text, kInk, 1);
  Image two(2 * one.width, 2 * one.height, kPaper);
  draw_text(two, 2 * x, 2 * y, text, kInk, 2);
  int mismatches = 0;
  for (int py = 0; py < two.height; ++py)
    for (int px = 0; px < two.width; ++px) mismatches += !(two.at(px, py) == one.at(px / 2, py / 2));
  EXPECT_EQ(mismatches, 0);
  // Scale below 1 is scale 1.
  Image zero(one.width, one.height, kPaper);
  draw_text(zero, x, y, text, kInk, 0);
  EXPECT_EQ(zero.rgba, one.rgba);
  EXPECT_EQ(text_width_px(text, 0), text_width_px(text, 1));
}

TEST(ImageText, ClippedAtEveryEdgeDrawsTheVisiblePart) {
  const std::string text = "DFS 88.8 MM";
  for (int scale : {1, 2}) {
    const int w = text_width_px(text, scale), h = 8 * scale;
    const int pad = w + h;  // the big canvas holds the text wherever it is placed relative to the small one
    for (const auto& [dx, dy] : std::vector<std::pair<int, int>>{
             {-5, -3}, {-w + 2, 4}, {20, -h + 1}, {30, 5}, {25, 12}, {-w - 10, 0}, {0, -h - 10}, {100, 100}}) {
      Image small(40, 16, kPaper);
      draw_text(small, dx, dy, text, kInk, scale);  // never writes outside the image
      Image big(small.width + 2 * pad, small.height + 2 * pad, kPaper);
      draw_text(big, dx + pad, dy + pad, text, kInk, scale);
      int mismatches = 0;
      for (int y = 0; y < small.height; ++y)
        for (int x = 0; x < small.width; ++x) mismatches += !(small.at(x, y) == big.at(x + pad, y + pad));
      EXPECT_EQ(mismatches, 0) << "offset " << dx << "," << dy << " scale " << scale;
    }
  }
  Image empty;  // 0 x 0: nothing to draw, no crash
  draw_text(empty, 0, 0, text, kInk);
  EXPECT_TRUE(empty.rgba.empty());
}

TEST(ImageText, GlyphsMatchTheirPinnedPatterns) {
  // 5x7 patterns read from image.cpp's glyph table (bit 4 = leftmost column), plus the
  // empty spacing column and row of the 6x8 cell.
  const std::map<char, std::vector<std::string>> expected = {
      {'0', {".###..", "#...#.", "#..##.", "#.#.#.", "##..#.", "#...#.", ".###..", "......"}},
      {'1', {"..#...", ".##...", "..#...", "..#...", "..#...", "..#...", ".###..", "......"}},
      {'8', {".###..", "#...#.", "#...#.", ".###..", "#...#.", "#...#.", ".###..", "......"}},
      {'D', {"###...", "#..#..", "#...#.", "#...#.", "#...#.", "#..#..", "###...", "......"}},
      {'F', {"#####.", "#.....", "#.....", "####..", "#.....", "#.....", "#.....", "......"}},
      {'S', {".####.", "#.....", "#.....", ".###..", "....#.", "....#.", "####..", "......"}},
      {'M', {"#...#.", "##.##.", "#.#.#.", "#.#.#.", "#...#.", "#...#.", "#...#.", "......"}},
      {'.', {"......", "......", "......", "......", "......", ".##...", ".##...", "......"}},
      {'?', {".###..", "#...#.", "....#.", "...#..", "..#...", "......", "..#...", "......"}},
  };
  for (const auto& [c, rows] : expected) EXPECT_EQ(joined(cell_of(c)), joined(rows)) << "glyph '" << c << "'";
}

// ---- 2. Resampling -------------------------------------------------------------------------

// Source pixel coordinate of output pixel centre x (resize_bilinear's mapping: centres aligned,
// clamped to the first/last source pixel).
double source_coordinate(int x, int from, int to) {
  return std::clamp((x + 0.5) * from / to - 0.5, 0.0, from - 1.0);
}

TEST(ResizeBilinear, LinearGradientsAreReproducedUpToRounding) {
  // R rises by 15 per column, G by 25 per row, B constant, A constant: bilinear interpolation
  // of a linear function is exact, so every output is the rounded analytic value.
  const int sw = 16, sh = 8;
  Image src(sw, sh);
  for (int y = 0; y < sh; ++y)
    for (int x = 0; x < sw; ++x)
      src.set(x, y, {static_cast<uint8_t>(10 + 15 * x), static_cast<uint8_t>(20 + 25 * y), 77, 200});
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{40, 20}, {5, 3}, {16, 8}, {33, 7}, {1, 1}}) {
    const Image out = resize_bilinear(src, w, h);
    ASSERT_EQ(out.width, w);
    ASSERT_EQ(out.height, h);
    ASSERT_EQ(out.rgba.size(), static_cast<size_t>(4 * w * h));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double r = 10 + 15 * source_coordinate(x, sw, w);
        const double g = 20 + 25 * source_coordinate(y, sh, h);
        const Rgba8 c = out.at(x, y);
        EXPECT_LE(std::abs(c.r - r), 0.5 + 1e-9) << w << "x" << h << " at " << x << "," << y;
        EXPECT_LE(std::abs(c.g - g), 0.5 + 1e-9) << w << "x" << h << " at " << x << "," << y;
        EXPECT_EQ(c.b, 77);
        EXPECT_EQ(c.a, 200);
      }
  }
  // Same size: the identity. Exact 2x upscale: the known quarter-pixel values.
  EXPECT_EQ(resize_bilinear(src, sw, sh).rgba, src.rgba);
  Image ramp(4, 1);
  for (int x = 0; x < 4; ++x) ramp.set(x, 0, {static_cast<uint8_t>(40 * x), 0, 0, 255});
  const Image up = resize_bilinear(ramp, 8, 1);
  const int expected_r[8] = {0, 10, 30, 50, 70, 90, 110, 120};
  for (int x = 0; x < 8; ++x) EXPECT_EQ(up.at(x, 0).r, expected_r[x]) << x;
}

TEST(ResizeBilinear, ConstantStaysConstantAndEmptyGivesBlack) {
  const Image flat(7, 5, {12, 34, 56, 78});
  const Image out = resize_bilinear(flat, 23, 11);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) EXPECT_EQ(out.at(x, y), (Rgba8{12, 34, 56, 78}));
  const Image from_empty = resize_bilinear(Image{}, 3, 2);
  EXPECT_EQ(from_empty.width, 3);
  EXPECT_EQ(from_empty.height, 2);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 3; ++x) EXPECT_EQ(from_empty.at(x, y), (Rgba8{0, 0, 0, 255}));
}

}  // namespace
}  // namespace skelnav
