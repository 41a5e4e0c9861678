#pragma once
// One 64 x 64 tile of a frame: which pixels are traced and which are filled from traced
// neighbours (adaptive refinement). Internal to render_frame.cpp; not part of the public
// interface.

#include <array>
#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "skelnav/render/render_internal.hpp"

namespace skelnav::detail {

constexpr int kTile = 64;         // pixels per tile side: the unit of work of a thread
constexpr int kBundle = 8;        // pixels per bundle side: rays that share their first leaps and steps
constexpr int kGroup = 4;         // bundles per group side: bundles that share their first leaps
constexpr int kCoarsePixels = 8;  // the coarse grid's spacing: the refinement's first rays

/// A traced or interpolated pixel: composed colour and depth.
struct TilePixel {
  uint8_t rgb[3] = {0, 0, 0};
  float depth_mm = std::numeric_limits<float>::infinity();
  float first_contribution_mm = std::numeric_limits<float>::infinity();  // traced pixels
};

/// The coarse rays of a frame (every kCoarsePixels-th pixel in x and y, and the last column
/// and row) on the borders of its tiles: a tile's last coarse row and column are the next
/// tiles' first. Each is traced, counted and published by one tile, its owner: of the tiles
/// whose stores hold it, the first in the order the tiles are taken. Another tile copies it
/// once published, or else traces its own copy, not counted: the same pixel, since a ray's
/// samples lie at the same distances from any start before which all are transparent. So
/// neither the frame nor its counts depend on the threads; one thread traces every such ray
/// once. Thread safe.
class SharedCoarseRays {
 public:
  /// rank[t]: when tile t (row-major, kTile pixels) is taken.
  SharedCoarseRays(int width, int height, std::vector<int64_t> rank);
  bool owns(int tile, int x, int y) const;        // whether `tile` owns the coarse point at pixel (x, y)
  bool take(int x, int y, TilePixel& out) const;  // false when not published yet
  void publish(int x, int y, const TilePixel& traced);

 private:
  size_t index(int x, int y) const;
  int width_, height_, tiles_x_;  // frame pixels; tiles per row
  int columns_, rows_;            // coarse points per row and column
  std::vector<int64_t> rank_;
  std::vector<TilePixel> pixels_;
  std::unique_ptr<std::atomic<bool>[]> published_;
};

/// What a TileRenderer works in: a tile's pixels (55 KB) and work lists. Its contents do not
/// outlive a tile; kept (one per thread) so that a tile allocates and clears none of it.
struct TileWorkspace {
  // What the tile store knows of a pixel (local coordinates 0..kTile: one more row and
  // column than the tile, shared with the next tile, so every pixel lies between corners).
  enum class State : uint8_t { unknown, requested, traced, filled_cell, filled };
  struct Cell {
    int x0, y0, x1, y1;  // local corners (traced)
  };
  static constexpr size_t kPixels = (kTile + 1) * (kTile + 1);
  std::array<TilePixel, kPixels> store;  // (not cleared: a pixel is read only once traced or filled)
  std::array<State, kPixels> state{};
  std::vector<Cell> cells, split, failing;
  std::vector<std::pair<int, int>> pending;  // requested pixels, and their rays:
  std::vector<Vec3> dirs;
  std::vector<int64_t> starts;
  std::vector<RayResult> results;
  // Coarse pixels the tile publishes, and those it traces for itself (SharedCoarseRays).
  std::vector<std::pair<int, int>> to_publish, unowned;
};

/// Renders tiles of one frame: bundle starts, then either every pixel traced, or (adaptive)
/// a coarse grid traced and refined where it does not predict the pixels between (see
/// tile_renderer.cpp). Cheap to make, its storage being the workspace (one per tile in
/// render_frame.cpp); render() may be called for any number of tiles.
class TileRenderer {
 public:
  TileRenderer(const RayCaster& caster, const RenderOptions& options, int width, int height, bool adaptive,
               TileWorkspace& workspace);
  /// The tile whose first pixel is (x0, y0): writes its pixels into fb, counts into st.
  /// coarse: the frame's shared coarse rays (nullptr: the tile traces all of its own).
  void render(int x0, int y0, FrameBuffers& fb, RenderStats& st, SharedCoarseRays* coarse = nullptr);

 private:
  using State = TileWorkspace::State;
  using Cell = TileWorkspace::Cell;

  void render_every_pixel(RenderStats& st);
  /// The coarse grid's rays, those on the tile's borders shared through coarse_ (see the .cpp).
  void trace_coarse_grid(const std::vector<int>& cx, const std::vector<int>& cy, RenderStats& st);
  void render_adaptive(RenderStats& st);
  int64_t bundle_start(int bx, int by);  // the first sample of bundle (bx, by)'s rays
  /// The first sample of the rays through pixels [px0, px0 + side]^2 (clipped to the frame),
  /// leaping from k_from (safe for all of them).
  int64_t start_of_pixels(int px0, int py0, int side, int64_t k_from);
  /// Queues a ray; neighbours_first_mm: the nearest first contribution of the traced rays
  /// around it (+inf: none known, start at the bundle's start).
  void request(int lx, int ly, float neighbours_first_mm = std::numeric_limits<float>::infinity());
  void trace(RenderStats& st);  // traces the requested pixels into the store
  bool try_fill(const Cell& c, int size);  // fills a smooth cell of side `size`; false if it is not
  /// Whether split cell c of side `size`, its centre and edge midpoints traced, lies on one
  /// smooth gradient: every ray hits, and each midpoint is what the corners predict.
  bool on_one_gradient(const Cell& c, int size);
  void fill_bilinear(const Cell& c, int size);  // the untraced pixels of c from its corners
  void fill_between_corners(const Cell& c);  // a cell of side <= 2
  template <size_t N>
  void fill_or_request(int lx, int ly, const std::array<const TilePixel*, N>& around);

  TilePixel& at(int lx, int ly) { return store_[static_cast<size_t>(lx + (kTile + 1) * ly)]; }
  State& state(int lx, int ly) { return state_[static_cast<size_t>(lx + (kTile + 1) * ly)]; }
  bool traced(int lx, int ly) { return state(lx, ly) == State::traced; }
  std::array<const TilePixel*, 4> corners(const Cell& c) {
    return {&at(c.x0, c.y0), &at(c.x1, c.y0), &at(c.x0, c.y1), &at(c.x1, c.y1)};
  }

  const RayCaster& caster_;
  int width_, height_;
  bool adaptive_;
  double bg_[3];
  SharedCoarseRays* coarse_ = nullptr;
  int x0_ = 0, y0_ = 0, w_ = 0, h_ = 0;   // tile origin; pixels of this tile (<= kTile)
  int last_x_ = 0, last_y_ = 0;          // last local column / row known (<= kTile)
  static constexpr int64_t kUnknownStart = -1;  // a bundle start not computed yet
  std::array<std::array<int64_t, kTile / kBundle>, kTile / kBundle> bundle_start_{};
  std::array<std::array<int64_t, kTile / kBundle / kGroup>, kTile / kBundle / kGroup> group_start_{};
  RenderStats* stats_ = nullptr;  // the tile's counters (render())
  // The workspace's parts, under the names the tile code uses.
  std::array<TilePixel, TileWorkspace::kPixels>& store_;
  std::array<State, TileWorkspace::kPixels>& state_;
  std::vector<Cell>&cells_, &split_, &failing_;
  std::vector<std::pair<int, int>>& pending_;
  std::vector<std::pair<int, int>>&to_publish_, &unowned_;
  std::vector<Vec3>& dirs_;
  std::vector<int64_t>& starts_;
  std::vector<RayResult>& results_;
};

}  // namespace skelnav::detail
