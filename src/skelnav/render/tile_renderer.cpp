// One tile of a frame (see tile_renderer.hpp). With adaptive refinement (Levoy's image-space
// refinement) a ray is traced only where the traced rays around a pixel do not predict it:
//   1. a coarse grid, every 8th pixel in x and y, is traced;
//   2. a cell whose corners agree has its centre traced; when the centre is what the corners
//      predict, the cell is smooth and all its pixels are filled bilinearly; every other cell
//      is split in four (its centre traced, then its edge midpoints from a little before the
//      nearest first contribution of corners and centre; below side 8, the centre too from a
//      little before its corners'), from side 8 to 4 to 2, except a cell
//      on one smooth gradient (all its rays hit; its colour changes too fast for the corners
//      to agree) whose centre and edge midpoints are all what its corners predict: its four
//      quarters are filled bilinearly from those nine rays;
//   3. in the cells of side 2 left, a pixel between traced ones is filled with their mean
//      where they agree and traced where they do not (from a little before their nearest
//      first contribution).
// "Agree": colours within kColourTolerance levels per channel and depths within
// kDepthTolerance of the nearer (or all rays miss). Smooth wall passes; silhouettes, fold
// edges, highlights and the depth jumps that hide overlays are traced.
// Every decision uses rays of this tile's store only (its pixels and one more row and column,
// shared with the next tile): the frame does not depend on scheduling. The coarse rays on the
// shared rows and columns are traced once for the tiles that share them (SharedCoarseRays)
// and give the same pixels as each tile's own.

#include "skelnav/render/tile_renderer.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>

namespace skelnav::detail {
namespace {

constexpr int kCoarse = kCoarsePixels;  // coarse grid spacing (pixels): cells of 8, 4, then 2
static_assert(std::has_single_bit(static_cast<unsigned>(kCoarse)), "cells are halved down to 2");
constexpr int kColourTolerance = 8;
// A silhouette (a fold in front of the wall beyond) is a depth jump of tens of per cent; a
// wall seen at a slant changes depth smoothly, by more than 4% across a cell of 8 pixels.
constexpr float kDepthTolerance = 0.10f;
// A smooth cell's centre lies within this many levels (per channel) of its corners' mean
// colour, and within this fraction of their mean inverse depth (inverse depth is bilinear
// over the screen on a plane): the corners predict its pixels.
constexpr float kCentreColourTolerance = 4.0f;
constexpr float kCentreDepthTolerance = 0.02f;
// A cell whose corners differ by up to this many levels per channel may be on one smooth
// gradient (the shading across a wall seen at a slant changes by more than kColourTolerance
// per cell, the more so the smaller the frame). Its five midpoint rays must confirm it. (At 48
// the chest CT's benchmark frame at 512x512 had 5 pixels more than 16 levels from a ray per
// pixel, at 32 none.)
constexpr int kGradientColourTolerance = 32;

uint8_t to_byte(double v) { return static_cast<uint8_t>(std::clamp(v * 255.0 + 0.5, 0.0, 255.0)); }

bool colours_within(const TilePixel& p, const TilePixel& q, int levels) {
  for (int c = 0; c < 3; ++c)
    if (std::abs(static_cast<int>(p.rgb[c]) - static_cast<int>(q.rgb[c])) > levels) return false;
  return true;
}

bool similar(const TilePixel& p, const TilePixel& q) {
  if (!colours_within(p, q, kColourTolerance)) return false;
  const bool pf = std::isfinite(p.depth_mm), qf = std::isfinite(q.depth_mm);
  if (pf != qf) return false;
  return !pf || std::abs(p.depth_mm - q.depth_mm) <= kDepthTolerance * std::min(p.depth_mm, q.depth_mm);
}

// Whether traced pixel p is what the four pixels around it predict: its colour within
// kCentreColourTolerance levels of their mean per channel and, when it hits, its inverse depth
// within kCentreDepthTolerance of their mean inverse depth (bilinear over the screen on a plane).
bool as_predicted(const TilePixel& p, const std::array<const TilePixel*, 4>& around) {
  for (int ch = 0; ch < 3; ++ch) {
    int sum = 0;
    for (const TilePixel* q : around) sum += q->rgb[ch];
    if (std::abs(static_cast<float>(p.rgb[ch]) - 0.25f * static_cast<float>(sum)) > kCentreColourTolerance) return false;
  }
  if (!std::isfinite(p.depth_mm)) return true;
  float inverse_sum = 0;
  for (const TilePixel* q : around) inverse_sum += 1 / q->depth_mm;
  const float mean = 0.25f * inverse_sum;
  return std::abs(1 / p.depth_mm - mean) <= kCentreDepthTolerance * mean;
}

// Where a cell side [lo, hi] splits into sides of at most `half`: its ends and, when longer,
// the point `half` in.
struct SplitPoints {
  int at[3];
  int count;
  const int* begin() const { return at; }
  const int* end() const { return at + count; }
  size_t size() const { return static_cast<size_t>(count); }
  int operator[](size_t i) const { return at[i]; }
};
SplitPoints split_points(int lo, int hi, int half) {
  if (hi - lo > half) return {{lo, lo + half, hi}, 3};
  return {{lo, hi, hi}, 2};
}

// Coarse points along a side of `pixels`: every kCoarse-th pixel and the last.
int coarse_points(int pixels) { return (pixels - 1) / kCoarse + ((pixels - 1) % kCoarse != 0 ? 2 : 1); }

}  // namespace

SharedCoarseRays::SharedCoarseRays(int width, int height, std::vector<int64_t> rank)
    : width_(width), height_(height), tiles_x_((width + kTile - 1) / kTile), columns_(coarse_points(width)),
      rows_(coarse_points(height)), rank_(std::move(rank)) {
  const size_t n = static_cast<size_t>(columns_) * static_cast<size_t>(rows_);
  pixels_.resize(n);
  published_ = std::make_unique<std::atomic<bool>[]>(n);  // (all false)
}

bool SharedCoarseRays::owns(int tile, int x, int y) const {
  // The tiles whose stores hold (x, y): its own, and on a tile border the tiles before it,
  // whose stores reach one column and row further. (A tile one pixel wide or high traces
  // every pixel, no coarse grid: TileRenderer::render.)
  int owner = -1;
  for (const int tx : {x / kTile, x % kTile == 0 ? x / kTile - 1 : -1})
    for (const int ty : {y / kTile, y % kTile == 0 ? y / kTile - 1 : -1}) {
      if (tx < 0 || ty < 0 || width_ - 1 - tx * kTile <= 0 || height_ - 1 - ty * kTile <= 0) continue;
      const int t = tx + tiles_x_ * ty;
      if (owner < 0 || rank_[static_cast<size_t>(t)] < rank_[static_cast<size_t>(owner)]) owner = t;
    }
  return owner == tile;
}

size_t SharedCoarseRays::index(int x, int y) const {
  // A coarse point lies on a multiple of kCoarse or on the last column (row).
  const int i = x % kCoarse == 0 ? x / kCoarse : columns_ - 1;
  const int j = y % kCoarse == 0 ? y / kCoarse : rows_ - 1;
  return static_cast<size_t>(i) + static_cast<size_t>(columns_) * static_cast<size_t>(j);
}

bool SharedCoarseRays::take(int x, int y, TilePixel& out) const {
  const size_t i = index(x, y);
  if (!published_[i].load(std::memory_order_acquire)) return false;
  out = pixels_[i];
  return true;
}

void SharedCoarseRays::publish(int x, int y, const TilePixel& traced) {
  const size_t i = index(x, y);
  pixels_[i] = traced;
  published_[i].store(true, std::memory_order_release);
}

TileRenderer::TileRenderer(const RayCaster& caster, const RenderOptions& options, int width, int height, bool adaptive,
                           TileWorkspace& workspace)
    : caster_(caster), width_(width), height_(height), adaptive_(adaptive),
      bg_{options.background.r / 255.0, options.background.g / 255.0, options.background.b / 255.0},
      store_(workspace.store), state_(workspace.state), cells_(workspace.cells), split_(workspace.split),
      failing_(workspace.failing), pending_(workspace.pending), to_publish_(workspace.to_publish),
      unowned_(workspace.unowned), dirs_(workspace.dirs), starts_(workspace.starts),
      results_(workspace.results) {}

void TileRenderer::render(int x0, int y0, FrameBuffers& fb, RenderStats& st, SharedCoarseRays* coarse) {
  coarse_ = coarse;
  x0_ = x0;
  y0_ = y0;
  w_ = std::min(kTile, width_ - x0);
  h_ = std::min(kTile, height_ - y0);
  last_x_ = std::min(kTile, width_ - 1 - x0);
  last_y_ = std::min(kTile, height_ - 1 - y0);
  state_.fill(State::unknown);
  pending_.clear();
  dirs_.clear();
  starts_.clear();
  for (auto& row : bundle_start_) row.fill(kUnknownStart);
  for (auto& row : group_start_) row.fill(kUnknownStart);
  stats_ = &st;
  // A tile one pixel wide or high has no cells to refine.
  if (!adaptive_ || last_x_ == 0 || last_y_ == 0) {
    render_every_pixel(st);
  } else {
    render_adaptive(st);
  }
  // Copied out row by row, through locals: the bytes written may alias anything for the
  // compiler, which would otherwise reload every member after each of them.
  const int w = w_, h = h_;
  int64_t interpolated = 0;
  for (int ly = 0; ly < h; ++ly) {
    const size_t row = static_cast<size_t>(x0_) + static_cast<size_t>(width_) * static_cast<size_t>(y0_ + ly);
    uint8_t* q = &fb.image.rgba[4 * row];
    float* depth = &fb.depth_mm[row];
    const TilePixel* p = &at(0, ly);
    const State* s = &state(0, ly);
    for (int lx = 0; lx < w; ++lx, q += 4) {
      q[0] = p[lx].rgb[0];
      q[1] = p[lx].rgb[1];
      q[2] = p[lx].rgb[2];
      q[3] = 255;
      depth[lx] = p[lx].depth_mm;
      interpolated += (s[lx] == State::filled || s[lx] == State::filled_cell) ? 1 : 0;
    }
  }
  st.interpolated += interpolated;
}

void TileRenderer::render_every_pixel(RenderStats& st) {
  for (int ly = 0; ly < h_; ++ly)
    for (int lx = 0; lx < w_; ++lx) request(lx, ly);
  trace(st);
}

void TileRenderer::render_adaptive(RenderStats& st) {
  // The coarse grid, and the tile's last column and row.
  std::vector<int> cx, cy;
  for (int x = 0; x <= last_x_; x += kCoarse) cx.push_back(x);
  if (cx.back() != last_x_) cx.push_back(last_x_);
  for (int y = 0; y <= last_y_; y += kCoarse) cy.push_back(y);
  if (cy.back() != last_y_) cy.push_back(last_y_);
  trace_coarse_grid(cx, cy, st);
  cells_.clear();
  for (size_t j = 0; j + 1 < cy.size(); ++j)
    for (size_t i = 0; i + 1 < cx.size(); ++i) cells_.push_back({cx[i], cy[j], cx[i + 1], cy[j + 1]});

  auto corners_agree = [&](const Cell& c) {
    const auto k = corners(c);
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        if (!similar(*k[a], *k[b])) return false;
    return true;
  };
  // Cells of side `size` whose corners agree have their centre traced; those the centre
  // confirms are filled, the others split in four, down to cells of side 2.
  for (int size = kCoarse; size > 2; size /= 2) {
    for (const Cell& c : cells_)
      if (c.x1 - c.x0 == size && c.y1 - c.y0 == size && corners_agree(c)) request(c.x0 + size / 2, c.y0 + size / 2);
    trace(st);
    // The cells left are split in four. Their centres first. In a cell of the coarse grid
    // whose corners disagreed, the centre is the probe for what lies nearer than them, traced
    // from the bundle's start. A smaller cell's corners include such a probe, and its centre
    // (2.8 pixels from them in a cell of 4) lies nearer traced rays than the coarse cell's edge
    // midpoints (4 pixels): it starts near its corners' first contribution as those do.
    split_.clear();
    failing_.clear();
    for (const Cell& c : cells_) {
      if (try_fill(c, size)) continue;
      failing_.push_back(c);
      const SplitPoints xs = split_points(c.x0, c.x1, size / 2), ys = split_points(c.y0, c.y1, size / 2);
      if (xs.size() == 3 && ys.size() == 3 && !traced(xs[1], ys[1])) {
        float first = std::numeric_limits<float>::infinity();
        if (size < kCoarse)
          for (const TilePixel* p : corners(c)) first = std::min(first, p->first_contribution_mm);
        request(xs[1], ys[1], first);
      }
    }
    trace(st);
    // Then the edge midpoints, from a little before the nearest first contribution of the
    // corners and centre (as in fill_or_request: nothing lies nearer between them unless it
    // is smaller than the probes' spacing). A cell at the tile's edge without a centre
    // traces them from the bundle's start.
    for (const Cell& c : failing_) {
      const SplitPoints xs = split_points(c.x0, c.x1, size / 2), ys = split_points(c.y0, c.y1, size / 2);
      float first = std::numeric_limits<float>::infinity();
      if (xs.size() == 3 && ys.size() == 3) {
        first = at(xs[1], ys[1]).first_contribution_mm;
        for (const TilePixel* p : corners(c)) first = std::min(first, p->first_contribution_mm);
      }
      for (const int y : ys)
        for (const int x : xs)
          if (state(x, y) != State::traced && state(x, y) != State::requested) request(x, y, first);
    }
    trace(st);
    // A cell on one smooth gradient has its quarters filled; the others are split.
    for (const Cell& c : failing_) {
      const SplitPoints xs = split_points(c.x0, c.x1, size / 2), ys = split_points(c.y0, c.y1, size / 2);
      const bool gradient = on_one_gradient(c, size);
      for (size_t j = 0; j + 1 < ys.size(); ++j)
        for (size_t i = 0; i + 1 < xs.size(); ++i) {
          const Cell quarter{xs[i], ys[j], xs[i + 1], ys[j + 1]};
          if (gradient) {
            fill_bilinear(quarter, size / 2);
          } else {
            split_.push_back(quarter);
          }
        }
    }
    cells_.swap(split_);
  }
  // Cells of side 2 or less: the pixels between their corners.
  for (const Cell& c : cells_) fill_between_corners(c);
  trace(st);
}

// The coarse grid's pixels. Those on the tile's borders that another tile owns are copied
// once it has published them, else traced here uncounted (that tile counts them); those this
// tile owns are traced, counted and published.
void TileRenderer::trace_coarse_grid(const std::vector<int>& cx, const std::vector<int>& cy, RenderStats& st) {
  to_publish_.clear();
  unowned_.clear();
  const int tile = x0_ / kTile + (width_ + kTile - 1) / kTile * (y0_ / kTile);
  for (const int y : cy)
    for (const int x : cx) {
      if (!coarse_) {
        request(x, y);
      } else if (coarse_->owns(tile, x0_ + x, y0_ + y)) {
        request(x, y);
        to_publish_.push_back({x, y});
      } else if (coarse_->take(x0_ + x, y0_ + y, at(x, y))) {
        state(x, y) = State::traced;
      } else {
        unowned_.push_back({x, y});
      }
    }
  trace(st);
  for (const auto& [x, y] : to_publish_) coarse_->publish(x0_ + x, y0_ + y, at(x, y));
  if (unowned_.empty()) return;
  // Traced again here, counted by their owner. (Their bundles are this tile's last, whose
  // starts its own coarse rays above needed: nothing else is computed for them.)
  for (const auto& [x, y] : unowned_) request(x, y);
  RenderStats uncounted;
  trace(uncounted);
}

bool TileRenderer::try_fill(const Cell& c, int size) {
  const int mx = c.x0 + size / 2, my = c.y0 + size / 2;
  if (c.x1 - c.x0 != size || c.y1 - c.y0 != size || !traced(mx, my)) return false;
  const auto k = corners(c);
  const TilePixel& centre = at(mx, my);
  for (const TilePixel* p : k)
    if (!similar(centre, *p)) return false;  // (so all five hit or all miss)
  if (!as_predicted(centre, k)) return false;
  fill_bilinear(c, size);
  return true;
}

bool TileRenderer::on_one_gradient(const Cell& c, int size) {
  if (c.x1 - c.x0 != size || c.y1 - c.y0 != size) return false;
  const auto k = corners(c);
  for (const TilePixel* p : k)
    if (!std::isfinite(p->depth_mm)) return false;
  for (int a = 0; a < 4; ++a)
    for (int b = a + 1; b < 4; ++b)
      if (!colours_within(*k[a], *k[b], kGradientColourTolerance)) return false;
  // Each midpoint as the corners around it predict (inverse depth is linear on a plane, so a
  // wall seen at a slant passes, a silhouette between two surfaces does not).
  const int h = size / 2;
  struct Midpoint {
    int x, y;
    std::array<const TilePixel*, 4> around;  // a side's two corners twice, or all four
  };
  const Midpoint midpoints[5] = {{c.x0 + h, c.y0 + h, k},
                                 {c.x0 + h, c.y0, {k[0], k[1], k[0], k[1]}},
                                 {c.x0 + h, c.y1, {k[2], k[3], k[2], k[3]}},
                                 {c.x0, c.y0 + h, {k[0], k[2], k[0], k[2]}},
                                 {c.x1, c.y0 + h, {k[1], k[3], k[1], k[3]}}};
  for (const Midpoint& m : midpoints) {
    if (!traced(m.x, m.y) || !std::isfinite(at(m.x, m.y).depth_mm)) return false;
    if (!as_predicted(at(m.x, m.y), m.around)) return false;
  }
  return true;
}

void TileRenderer::fill_bilinear(const Cell& c, int size) {
  const auto k = corners(c);
  const bool finite = std::isfinite(k[0]->depth_mm);  // the callers' corners all hit or all miss
  // Bilinear from the corners in integer weights (u, v in 1/size steps; size * size is a power
  // of two, so the rounding division is a shift), depth through its inverse; traced pixels stay.
  const int sum = size * size, shift = std::countr_zero(static_cast<unsigned>(sum));
  const float inverse_size = 1.0f / static_cast<float>(size), inverse_sum = 1.0f / static_cast<float>(sum);
  const float inverse[4] = {1 / k[0]->depth_mm, 1 / k[1]->depth_mm, 1 / k[2]->depth_mm, 1 / k[3]->depth_mm};
  // (Copied: the pixels written below are bytes, which may alias the corners for the compiler.)
  int rgb[4][3];
  for (int a = 0; a < 4; ++a)
    for (int ch = 0; ch < 3; ++ch) rgb[a][ch] = k[a]->rgb[ch];
  const int x0 = c.x0, y0 = c.y0;
  for (int v = 0; v <= size; ++v) {
    // Along a row the colour numerators grow by the same amount per pixel:
    // w00 c0 + w10 c1 + w01 c2 + w11 c3 = size ((size - v) c0 + v c2) + u ((size - v)(c1 - c0) + v (c3 - c2)),
    // and so does the inverse depth (the same weights over size * size).
    int numerator[3], per_pixel[3];
    for (int ch = 0; ch < 3; ++ch) {
      numerator[ch] = size * ((size - v) * rgb[0][ch] + v * rgb[2][ch]) + sum / 2;
      per_pixel[ch] = (size - v) * (rgb[1][ch] - rgb[0][ch]) + v * (rgb[3][ch] - rgb[2][ch]);
    }
    const float left = static_cast<float>(size - v) * inverse[0] + static_cast<float>(v) * inverse[2];
    const float right = static_cast<float>(size - v) * inverse[1] + static_cast<float>(v) * inverse[3];
    const float inverse_left = left * inverse_size, inverse_per_pixel = (right - left) * inverse_sum;
    TilePixel* row = &at(x0, y0 + v);
    State* row_state = &state(x0, y0 + v);
    for (int u = 0; u <= size; ++u) {
      if (row_state[u] != State::traced) {
        TilePixel& p = row[u];
        for (int ch = 0; ch < 3; ++ch) p.rgb[ch] = static_cast<uint8_t>(numerator[ch] >> shift);
        p.depth_mm = finite ? 1 / (inverse_left + static_cast<float>(u) * inverse_per_pixel)
                            : std::numeric_limits<float>::infinity();
        row_state[u] = State::filled_cell;
      }
      for (int ch = 0; ch < 3; ++ch) numerator[ch] += per_pixel[ch];
    }
  }
}

void TileRenderer::fill_between_corners(const Cell& c) {
  const int a0 = c.x0, a1 = c.x1, b0 = c.y0, b1 = c.y1;
  const bool wide = a1 - a0 == 2, tall = b1 - b0 == 2;
  const TilePixel *p00 = &at(a0, b0), *p10 = &at(a1, b0), *p01 = &at(a0, b1), *p11 = &at(a1, b1);
  if (wide) {
    fill_or_request<2>(a0 + 1, b0, {p00, p10});
    fill_or_request<2>(a0 + 1, b1, {p01, p11});
  }
  if (tall) {
    fill_or_request<2>(a0, b0 + 1, {p00, p01});
    fill_or_request<2>(a1, b0 + 1, {p10, p11});
  }
  if (wide && tall) fill_or_request<4>(a0 + 1, b0 + 1, {p00, p10, p01, p11});
}

// A pixel between traced ones: their mean where they agree pairwise, else traced. Decided once
// (a pixel on an edge is seen from both sides); overrides a neighbouring smooth cell's fill.
// (N is a template parameter so that the loops over the neighbours unroll.)
template <size_t N>
void TileRenderer::fill_or_request(int lx, int ly, const std::array<const TilePixel*, N>& around) {
  static_assert(N == 2 || N == 4, "the rounded mean is a shift");
  if (lx >= w_ || ly >= h_) return;  // the next tile's pixel
  const State s = state(lx, ly);
  if (s == State::traced || s == State::requested || s == State::filled) return;
  bool agree = true;
  for (size_t a = 0; a < N; ++a)
    for (size_t b = a + 1; b < N; ++b) agree = agree && similar(*around[a], *around[b]);
  if (!agree) {
    // Traced from a little before the nearest of its neighbours' first contributions: one
    // pixel from traced rays, nothing can lie nearer unless it is under a pixel wide. (The
    // centres of cells of 8 and 4 are not started so: they are the probes that find small
    // features, e.g. a polyp between the corners.)
    float first = std::numeric_limits<float>::infinity();
    for (const TilePixel* p : around) first = std::min(first, p->first_contribution_mm);
    request(lx, ly, first);
    return;
  }
  int sum[3] = {0, 0, 0};
  float depth = 0;
  for (const TilePixel* p : around) {
    for (int ch = 0; ch < 3; ++ch) sum[ch] += p->rgb[ch];
    depth += p->depth_mm;
  }
  constexpr int shift = N == 4 ? 2 : 1;
  TilePixel& out = at(lx, ly);
  for (int ch = 0; ch < 3; ++ch) out.rgb[ch] = static_cast<uint8_t>((sum[ch] + static_cast<int>(N) / 2) >> shift);
  out.depth_mm = depth / static_cast<float>(N);  // +inf when they all miss
  state(lx, ly) = State::filled;
}

// Bundles of kBundle x kBundle pixels (one more row and column, for the next tile's corners)
// share their first DFB leaps, and groups of kGroup x kGroup bundles share theirs before that
// (the group's start is safe for each of its bundles' rays, which lie within its cone). A
// start is computed when the first ray that needs it is requested: with refinement, many
// bundles of a smooth wall have none.
int64_t TileRenderer::bundle_start(int bx, int by) {
  int64_t& k = bundle_start_[by][bx];
  if (k != kUnknownStart) return k;
  const int gx = bx / kGroup, gy = by / kGroup;
  int64_t& group = group_start_[gy][gx];
  constexpr int kGroupPixels = kGroup * kBundle;
  if (group == kUnknownStart)
    group = start_of_pixels(x0_ + gx * kGroupPixels, y0_ + gy * kGroupPixels, kGroupPixels, 0);
  k = start_of_pixels(x0_ + bx * kBundle, y0_ + by * kBundle, kBundle, group);
  return k;
}

int64_t TileRenderer::start_of_pixels(int px0, int py0, int side, int64_t k_from) {
  const int px1 = std::min(width_ - 1, px0 + side), py1 = std::min(height_ - 1, py0 + side);
  const Vec3 axis = caster_.basis().ray(0.5 * (px0 + px1 + 1), 0.5 * (py0 + py1 + 1));
  // The ray farthest from the axis is a corner's: the directions within an angle of the
  // axis meet the image plane in an ellipse (convex), so the pixel centres' rectangle
  // lies inside it when its corners do.
  double spread = 0;
  for (const int y : {py0, py1})
    for (const int x : {px0, px1}) spread = std::max(spread, norm(caster_.basis().ray(x + 0.5, y + 0.5) - axis));
  return caster_.bundle_start(axis, spread * (1 + 1e-6), k_from, *stats_);
}

void TileRenderer::request(int lx, int ly, float neighbours_first_mm) {
  const int bx = std::min(lx / kBundle, kTile / kBundle - 1), by = std::min(ly / kBundle, kTile / kBundle - 1);
  state(lx, ly) = State::requested;
  pending_.push_back({lx, ly});
  dirs_.push_back(caster_.basis().ray(x0_ + lx + 0.5, y0_ + ly + 0.5));
  int64_t start = bundle_start(bx, by);
  if (std::isfinite(neighbours_first_mm)) start = std::max(start, caster_.start_near(neighbours_first_mm));
  starts_.push_back(start);
}

void TileRenderer::trace(RenderStats& st) {
  results_.resize(dirs_.size());
  caster_.cast_many(dirs_, starts_, results_, st);
  for (size_t i = 0; i < results_.size(); ++i) {
    const RayResult& res = results_[i];
    const double rest = 1 - res.a;
    const auto [lx, ly] = pending_[i];
    TilePixel& p = at(lx, ly);
    p.rgb[0] = to_byte(res.r + rest * bg_[0]);
    p.rgb[1] = to_byte(res.g + rest * bg_[1]);
    p.rgb[2] = to_byte(res.b + rest * bg_[2]);
    p.depth_mm = res.depth_mm;
    p.first_contribution_mm = res.first_contribution_mm;
    state(lx, ly) = State::traced;
  }
  pending_.clear();
  dirs_.clear();
  starts_.clear();
}

}  // namespace skelnav::detail
