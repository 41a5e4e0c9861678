// The coarse rays the tiles of a frame share (tile_renderer.hpp): which tile owns a ray, the
// publish/copy protocol, and the frame and its counts the same whether the other tiles wait
// for a ray's owner or trace their own copies first.

#include <gtest/gtest.h>

#include <vector>

#include "render_fixtures.hpp"
#include "skelnav/render/empty_space.hpp"
#include "skelnav/render/render_internal.hpp"
#include "skelnav/render/tile_renderer.hpp"

namespace skelnav {
namespace {

using detail::SharedCoarseRays;

TEST(SharedCoarseRays, TheFirstTileToBeTakenOwnsARayOnASharedBorder) {
  // 70 x 50: tile 0 (pixels 0..63, its store to column 64) and tile 1 (64..69).
  for (const std::vector<int64_t>& rank : {std::vector<int64_t>{0, 1}, std::vector<int64_t>{1, 0}}) {
    const SharedCoarseRays rays(70, 50, rank);
    const int first = rank[0] == 0 ? 0 : 1;
    EXPECT_TRUE(rays.owns(first, 64, 8));  // in both stores
    EXPECT_FALSE(rays.owns(1 - first, 64, 8));
    EXPECT_TRUE(rays.owns(first, 64, 49));  // the last row
    EXPECT_TRUE(rays.owns(0, 56, 8));       // in tile 0's store only
    EXPECT_TRUE(rays.owns(1, 69, 8));       // the last column: tile 1's only
    EXPECT_TRUE(rays.owns(1, 69, 49));
    EXPECT_FALSE(rays.owns(0, 69, 49));
  }
}

TEST(SharedCoarseRays, ARayIsCopiedOnlyOnceItIsPublished) {
  SharedCoarseRays rays(70, 50, {0, 1});
  detail::TilePixel out, traced;
  EXPECT_FALSE(rays.take(64, 48, out));
  traced.rgb[0] = 10;
  traced.rgb[2] = 30;
  traced.depth_mm = 5.5f;
  traced.first_contribution_mm = 4.25f;
  rays.publish(64, 48, traced);
  ASSERT_TRUE(rays.take(64, 48, out));
  EXPECT_EQ(out.rgb[0], 10);
  EXPECT_EQ(out.rgb[2], 30);
  EXPECT_EQ(out.depth_mm, 5.5f);
  EXPECT_EQ(out.first_contribution_mm, 4.25f);
  // Its neighbours, the last column and row among them, are each their own.
  for (const auto& [x, y] : std::vector<std::pair<int, int>>{{69, 48}, {64, 49}, {69, 49}, {56, 48}, {64, 40}, {0, 0}})
    EXPECT_FALSE(rays.take(x, y, out)) << x << ", " << y;
}

// Renders the tiles of the frame in `order`, sharing their coarse rays through `shared`
// (nullptr: each tile traces all of its own).
FrameBuffers render_tiles(const detail::RayCaster& caster, const RenderOptions& o, const std::vector<int64_t>& order,
                          SharedCoarseRays* shared) {
  FrameBuffers fb;
  fb.image.width = o.width;
  fb.image.height = o.height;
  fb.image.rgba.resize(4 * static_cast<size_t>(o.width) * static_cast<size_t>(o.height));
  fb.depth_mm.resize(static_cast<size_t>(o.width) * static_cast<size_t>(o.height));
  detail::TileWorkspace workspace;
  const int tiles_x = (o.width + detail::kTile - 1) / detail::kTile;
  for (const int64_t tile : order) {
    detail::TileRenderer tiles(caster, o, o.width, o.height, true, workspace);
    tiles.render(static_cast<int>(tile % tiles_x) * detail::kTile, static_cast<int>(tile / tiles_x) * detail::kTile, fb,
                 fb.stats, shared);
  }
  return fb;
}

TEST(SharedCoarseRays, NeitherTheFrameNorItsCountsDependOnWhetherATileRanBeforeTheOwnersOfItsRays) {
  const auto s = test::make_tube_scene(100, 44, {0.7, 0.8, 1.3}, 13.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm};
  RenderOptions o;
  o.width = 200;  // 4 x 3 tiles, the last column and row of them partial
  o.height = 136;
  CameraPose pose;
  pose.position_mm = s.axis_point_mm + Vec3{6.0, 2.0, -1.5};
  pose.view = {1, 0.15, 0.1};
  pose.up = {0, 0, 1};
  pose.fov_deg = 100;
  const EmptySpaceMap space = build_empty_space_map(s.scan, s.region, s.dfb_mm, o.transfer, RunContext{});
  const detail::RayCaster caster(scene, pose, o, o.width, o.height, 1.0, &space);
  std::vector<int64_t> forward(12), backward(12);
  for (int64_t i = 0; i < 12; ++i) {
    forward[static_cast<size_t>(i)] = i;
    backward[static_cast<size_t>(i)] = 11 - i;
  }
  const FrameBuffers own = render_tiles(caster, o, forward, nullptr);
  // The tiles ranked in row order; taken in that order (every ray's owner first, as on one
  // thread) and in the opposite one (every tile before the owners of its rays).
  SharedCoarseRays in_order(o.width, o.height, forward), out_of_order(o.width, o.height, forward);
  const FrameBuffers owners_first = render_tiles(caster, o, forward, &in_order);
  const FrameBuffers owners_last = render_tiles(caster, o, backward, &out_of_order);
  for (const FrameBuffers* fb : {&owners_first, &owners_last}) {
    EXPECT_EQ(fb->image.rgba, own.image.rgba);
    EXPECT_EQ(fb->depth_mm, own.depth_mm);
    EXPECT_EQ(fb->stats.rays, owners_first.stats.rays);
    EXPECT_EQ(fb->stats.samples, owners_first.stats.samples);
    EXPECT_EQ(fb->stats.leaps, owners_first.stats.leaps);
    EXPECT_EQ(fb->stats.skipped, owners_first.stats.skipped);
    EXPECT_EQ(fb->stats.bundle_steps, owners_first.stats.bundle_steps);
    EXPECT_EQ(fb->stats.terminated, owners_first.stats.terminated);
    EXPECT_EQ(fb->stats.interpolated, own.stats.interpolated);
  }
  // The coarse rays on the inner tile borders traced once instead of once per tile: columns
  // 64, 128 and 192 hold 18 coarse points each (rows 0, 8, .., 128 and 135), rows 64 and 128
  // 26 (columns 0, 8, .., 192 and 199); the 6 points where they cross are in 4 tiles' stores.
  const int64_t on_borders = 3 * 18 + 2 * 26 - 6, crossings = 6;
  EXPECT_EQ(own.stats.rays - owners_first.stats.rays, (on_borders - crossings) * 1 + crossings * 3);
  EXPECT_LT(owners_first.stats.samples, own.stats.samples);
  EXPECT_GT(own.stats.leaps, 0);
}

}  // namespace
}  // namespace skelnav
