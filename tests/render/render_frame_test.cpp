// The ray caster against analytic truth on a straight tube: wall depth, leaping exactness,
// thread independence, overlay occlusion, pick, pose validation, interactive quality, adaptive
// refinement (folds, a slanted wall, a sphere's steep shading, polyps), shading of noisy
// translucent tissue, scans whose index axes are permuted and flipped.

#include "skelnav/render/render_frame.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <utility>
#include <vector>

#include "render_fixtures.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/render/overview.hpp"

namespace skelnav {
namespace {

CameraPose axis_pose(const test::TubeScene& s, double x_mm, double fov_deg = 90) {
  CameraPose p;
  p.position_mm = s.axis_point_mm + Vec3{x_mm, 0, 0};
  p.view = {1, 0, 0};
  p.up = {0, 0, 1};
  p.fov_deg = fov_deg;
  return p;
}

RenderOptions small_options(int w = 64, int h = 64) {
  RenderOptions o;
  o.width = w;
  o.height = h;
  return o;
}

TEST(RenderFrame, WallDepthMatchesTheAnalyticTube) {
  const auto s = test::make_tube_scene(96, 40, {1, 1, 1}, 12.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm};
  const CameraPose pose = axis_pose(s, 10.0);
  RenderOptions o = small_options();
  const FrameBuffers fb = render_frame_buffers(scene, pose, o);
  const auto wall = test::side_wall_pixels(s, pose, o.width, o.height);
  for (const auto& p : wall) {
    ASSERT_TRUE(std::isfinite(fb.depth_mm[p.index])) << "pixel " << p.index;
    EXPECT_NEAR(fb.depth_mm[p.index], p.expected_mm, p.tolerance_mm) << "pixel " << p.index;
  }
  EXPECT_GT(wall.size(), 200u);
  EXPECT_GT(fb.stats.leaps, 0);
}

TEST(RenderFrame, SpaceLeapingDoesNotChangeThePixels) {
  for (Vec3 spacing : {Vec3{1, 1, 1}, Vec3{0.7, 0.8, 1.3}}) {
    const auto s = test::make_tube_scene(100, 44, spacing, 13.0);
    const RenderScene with{s.scan, s.region, s.dfb_mm};
    const RenderScene cells_only{s.scan, s.region, {}};
    for (double fov : {60.0, 120.0}) {
      const CameraPose pose = axis_pose(s, 8.0, fov);
      RenderOptions o = small_options(80, 60);
      const FrameBuffers both = render_frame_buffers(with, pose, o);
      const FrameBuffers cells = render_frame_buffers(cells_only, pose, o);
      o.space_leaping = false;
      const FrameBuffers none = render_frame_buffers(with, pose, o);
      EXPECT_EQ(both.image.rgba, none.image.rgba) << "fov " << fov;
      EXPECT_EQ(both.depth_mm, none.depth_mm);
      EXPECT_EQ(cells.image.rgba, none.image.rgba) << "fov " << fov;
      EXPECT_EQ(cells.depth_mm, none.depth_mm);
      EXPECT_EQ(none.stats.leaps + none.stats.skipped, 0);
      EXPECT_GT(both.stats.leaps, 0);
      EXPECT_GT(cells.stats.skipped, 0);
      EXPECT_EQ(cells.stats.leaps, 0) << "no DFB, no leaps";
      EXPECT_EQ(none.stats.bundle_steps, 0);
      // Both ways of skipping leave only the samples near the wall (where single transparent
      // cells are sampled, not stepped over: only cells whose neighbours are transparent too
      // are), and leaps skip some that the cells alone leave.
      std::printf("[leaping] fov %.0f: samples %lld with leaps and cells, %lld cells only, %lld none\n", fov,
                  static_cast<long long>(both.stats.samples), static_cast<long long>(cells.stats.samples),
                  static_cast<long long>(none.stats.samples));
      EXPECT_LT(both.stats.samples * 3, none.stats.samples * 2) << "skipping should save many samples in the lumen";
      EXPECT_LE(both.stats.samples, cells.stats.samples) << "leaps should only skip positions the cells sample";
      EXPECT_LT(both.stats.leaps + both.stats.skipped, cells.stats.skipped) << "a leap replaces many steps";
    }
  }
}

// Bundles of neighbouring rays step over the transparent shell inside the wall together (where
// they lie within a cell of each other), with or without DFB leaps, and the frame is the one
// rendered without any skipping. Frames as large as the viewer's, so that bundles are narrow.
// (It fails when bundles step on while their rays lie up to 3 cells from the axis; at 2 the
// wrongly skipped positions happen to hold no opaque sample in this scene.)
TEST(RenderFrame, BundlesSteppingTogetherDoNotChangeThePixels) {
  for (Vec3 spacing : {Vec3{1, 1, 1}, Vec3{0.7, 0.8, 1.3}}) {
    constexpr int64_t n = 44, c = n / 2;  // the tube's cross-section (voxels) and its centre
    auto s = test::make_tube_scene(100, n, spacing, 13.0);
    // Wires one voxel thick across the lumen: rays that pass a cell or two from one must still
    // find it (a bundle that stepped on while some of its rays were farther than a cell from
    // its axis would skip them).
    for (int64_t t = 0; t < n; ++t)
      for (const auto [i, j, k] : {Index3{30, t, c + 4}, Index3{45, t, c - 5}, Index3{60, t, c + 2}, Index3{38, c + 6, t}}) {
        if (s.region.region_index_scan_ijk({i, j, k}) >= 0) s.scan.at(i, j, k) = 100.0f;
      }
    const RenderScene with{s.scan, s.region, s.dfb_mm};
    const RenderScene cells_only{s.scan, s.region, {}};
    const CameraPose pose = axis_pose(s, 8.0, 90.0);
    RenderOptions o = small_options(384, 384);
    const FrameBuffers both = render_frame_buffers(with, pose, o);
    const FrameBuffers cells = render_frame_buffers(cells_only, pose, o);
    o.space_leaping = false;
    const FrameBuffers none = render_frame_buffers(with, pose, o);
    EXPECT_GT(both.stats.bundle_steps, 0);
    EXPECT_GT(cells.stats.bundle_steps, 0);
    EXPECT_EQ(both.image.rgba, none.image.rgba);
    EXPECT_EQ(both.depth_mm, none.depth_mm);
    EXPECT_EQ(cells.image.rgba, none.image.rgba);
    EXPECT_EQ(cells.depth_mm, none.depth_mm);
  }
}

// The same tissue stored with its index axes permuted and one flipped (a direction matrix that
// is not the identity, as many scans have) and seen from the same pose gives the same frame:
// the caster must map the pose through the scan's geometry, not assume its axes.
TEST(RenderFrame, AFrameDoesNotDependOnHowTheScanAxesAreStored) {
  auto s = test::make_tube_scene(60, 36, {0.8, 0.9, 1.2}, 10.0);
  const Geometry& g = s.scan.geometry;
  // Nothing symmetric: the tissue's HU (and so its colour) changes along x and y, and a
  // tissue bump sits on one side of the tube ahead of the camera.
  const Vec3 bump_mm = s.axis_point_mm + Vec3{30.0, 6.0, 3.0};
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        float& hu = s.scan.at(i, j, k);
        const Vec3 p = g.index_to_mm({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
        if (norm(p - bump_mm) < 5.0) hu = 40.0f;
        if (hu > -500) hu = static_cast<float>(-300 + 6 * i + 4 * j);
      }
  // The same voxels stored with index (i', j', k') = (j, nx - 1 - i, k): axis i' runs along +y,
  // j' along -x.
  Geometry r;
  r.dims = {g.dims[1], g.dims[0], g.dims[2]};
  r.spacing_mm = {g.spacing_mm.y, g.spacing_mm.x, g.spacing_mm.z};
  r.origin_mm = g.origin_mm + Vec3{g.spacing_mm.x * static_cast<double>(g.dims[0] - 1), 0, 0};
  r.direction = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  ScalarVolume scan(r, 0.0f);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) scan.at(j, g.dims[0] - 1 - i, k) = s.scan.at(i, j, k);
  const Vec3 a = g.index_to_mm({3, 5, 7}), b = r.index_to_mm({5, static_cast<double>(g.dims[0] - 1 - 3), 7});
  ASSERT_NEAR(norm(a - b), 0.0, 1e-9) << "the permuted grid holds the same voxel centres";
  // Region = the air, in each grid.
  auto air_region = [](const ScalarVolume& v) {
    MaskVolume mask(v.geometry, 0);
    for (size_t i = 0; i < v.voxels.size(); ++i) mask.voxels[i] = v.voxels[i] < -500 ? 1 : 0;
    return Region::from_mask(mask);
  };
  const Region region_a = air_region(s.scan), region_b = air_region(scan);
  const std::vector<float> dfb_a = distance_from_boundary_mm(region_a), dfb_b = distance_from_boundary_mm(region_b);
  const RenderScene stored_as_is{s.scan, region_a, dfb_a}, permuted{scan, region_b, dfb_b};

  CameraPose pose;
  pose.position_mm = s.axis_point_mm + Vec3{9.0, 2.0, -1.5};
  pose.view = {1.0, 0.35, 0.2};
  pose.up = {0, 0, 1};
  pose.fov_deg = 100;
  for (bool adaptive : {false, true}) {
    RenderOptions o = small_options(72, 56);
    o.adaptive_refinement = adaptive;
    const FrameBuffers x = render_frame_buffers(stored_as_is, pose, o), y = render_frame_buffers(permuted, pose, o);
    // Only float rounding differs (the interpolation runs along other axes), so the colours
    // agree to a level or two; a refinement decision it flips may move a pixel further.
    double sum = 0;
    int far = 0, hit_mismatch = 0;
    for (size_t i = 0; i < x.image.rgba.size(); ++i) {
      const int d = std::abs(x.image.rgba[i] - y.image.rgba[i]);
      sum += d;
      far += d > 2 ? 1 : 0;
    }
    for (size_t i = 0; i < x.depth_mm.size(); ++i) {
      if (std::isfinite(x.depth_mm[i]) != std::isfinite(y.depth_mm[i])) {
        ++hit_mismatch;
      } else if (std::isfinite(x.depth_mm[i])) {
        EXPECT_NEAR(x.depth_mm[i], y.depth_mm[i], 0.01 * x.depth_mm[i]) << "pixel " << i;
      }
    }
    EXPECT_LT(sum / static_cast<double>(x.image.rgba.size()), 0.1) << "adaptive " << adaptive;
    EXPECT_LE(far, adaptive ? 20 : 4) << "adaptive " << adaptive;
    EXPECT_EQ(hit_mismatch, 0);
    EXPECT_GT(x.stats.leaps, 0);
    EXPECT_GT(y.stats.leaps, 0);
  }
}

TEST(RenderFrame, IdenticalForOneAndTwoThreads) {
  const auto s = test::make_tube_scene(80, 40, {0.9, 0.9, 1.1}, 11.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm, &s.skeleton};
  // (201 x 137: 4 x 3 tiles, the last ones 9 pixels wide and high, sharing coarse rays.)
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{70, 50}, {201, 137}})
    for (RenderQuality q : {RenderQuality::full, RenderQuality::interactive}) {
      RenderOptions o = small_options(w, h);
      o.quality = q;
      o.overlays.caption = "DFS 12.5 mm";
      RunContext one, two;
      one.threads = 1;
      two.threads = 2;
      const FrameBuffers a = render_frame_buffers(scene, axis_pose(s, 5.0), o, one);
      const FrameBuffers b = render_frame_buffers(scene, axis_pose(s, 5.0), o, two);
      EXPECT_EQ(a.image.rgba, b.image.rgba) << w << "x" << h;
      EXPECT_EQ(a.depth_mm, b.depth_mm) << w << "x" << h;
      // What the frame counts does not depend on the threads either.
      EXPECT_EQ(a.stats.rays, b.stats.rays) << w << "x" << h;
      EXPECT_EQ(a.stats.samples, b.stats.samples) << w << "x" << h;
      EXPECT_EQ(a.stats.leaps, b.stats.leaps) << w << "x" << h;
      EXPECT_EQ(a.stats.interpolated, b.stats.interpolated) << w << "x" << h;
    }
}

TEST(RenderFrame, ReusedBuffersGiveTheFrameOfFreshOnes) {
  // A viewer renders into the same buffers frame after frame, at full and interactive
  // quality and after a resize: nothing of an earlier frame may show through.
  const auto s = test::make_tube_scene(80, 40, {0.9, 0.9, 1.1}, 11.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm, &s.skeleton};
  FrameBuffers reused;
  RenderOptions big = small_options(90, 70);
  big.background = {0, 0, 255, 255};
  render_frame_buffers_into(reused, scene, axis_pose(s, 20.0), big);
  for (RenderQuality q : {RenderQuality::full, RenderQuality::interactive}) {
    RenderOptions o = small_options(70, 50);
    o.quality = q;
    render_frame_buffers_into(reused, scene, axis_pose(s, 5.0), o);
    const FrameBuffers fresh = render_frame_buffers(scene, axis_pose(s, 5.0), o);
    EXPECT_EQ(reused.image.width, 70);
    EXPECT_EQ(reused.image.height, 50);
    EXPECT_EQ(reused.image.rgba, fresh.image.rgba);
    EXPECT_EQ(reused.depth_mm, fresh.depth_mm);
    EXPECT_EQ(reused.stats.rays, fresh.stats.rays);
  }
  // A bad pose leaves the last frame as it was.
  const std::vector<uint8_t> before = reused.image.rgba;
  CameraPose bad = axis_pose(s, 5.0);
  bad.view = {0, 0, 0};
  EXPECT_THROW(render_frame_buffers_into(reused, scene, bad, small_options(70, 50)), InputError);
  EXPECT_EQ(reused.image.rgba, before);
}

TEST(RenderFrame, EveryPresetRendersSomethingAndBiopsyIsTranslucent) {
  const auto s = test::make_tube_scene(80, 40, {1, 1, 1}, 11.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm};
  for (TransferPreset p : {TransferPreset::endoluminal, TransferPreset::biopsy, TransferPreset::soft}) {
    RenderOptions o = small_options(32, 32);
    o.transfer = preset_transfer_function(p);
    const FrameBuffers fb = render_frame_buffers(scene, axis_pose(s, 5.0), o);
    int64_t lit = 0;
    for (size_t i = 0; i < fb.image.rgba.size(); i += 4) lit += fb.image.rgba[i] > 20;
    EXPECT_GT(lit, 32 * 32 / 2) << transfer_preset_name(p);
  }
  // The endoluminal wall stops rays within a few mm; the biopsy wall lets them go on.
  RenderOptions opaque = small_options(16, 16), biopsy = small_options(16, 16);
  biopsy.transfer = preset_transfer_function(TransferPreset::biopsy);
  const auto a = render_frame_buffers(scene, axis_pose(s, 5.0), opaque);
  const auto b = render_frame_buffers(scene, axis_pose(s, 5.0), biopsy);
  EXPECT_GT(b.stats.samples, 3 * a.stats.samples);
  EXPECT_EQ(parse_transfer_preset("bone"), TransferPreset::bone);
  EXPECT_THROW(parse_transfer_preset("glass"), InputError);
}

TEST(RenderFrame, CenterlineOverlayIsDrawnAndHiddenBehindTheWall) {
  auto s = test::make_tube_scene(96, 40, {1, 1, 1}, 12.0);
  // A second path outside the tube (behind the wall), parallel to the axis.
  SkeletonPath hidden = s.skeleton.paths[0];
  hidden.id = 1;
  hidden.level = 1;
  hidden.parent = 0;
  hidden.parent_index = 0;
  for (Vec3& p : hidden.xyz_mm) p.z += 16.0;
  s.skeleton.paths.push_back(hidden);
  const RenderScene scene{s.scan, s.region, s.dfb_mm, &s.skeleton};
  RenderOptions o = small_options(64, 64);
  const CameraPose pose = axis_pose(s, 10.0);
  const FrameBuffers plain = render_frame_buffers(RenderScene{s.scan, s.region, s.dfb_mm}, pose, o);
  const FrameBuffers drawn = render_frame_buffers(scene, pose, o);
  // The axis ahead projects onto the image centre: green there.
  const Rgba8 c = drawn.image.at(32, 32);
  EXPECT_EQ(c, o.overlays.centerline_colour);
  int64_t branch_pixels = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) branch_pixels += drawn.image.at(x, y) == o.overlays.branch_colour;
  EXPECT_EQ(branch_pixels, 0) << "a line behind the wall must be hidden";
  EXPECT_NE(plain.image.rgba, drawn.image.rgba);
}

// A camera 1.5 mm beside the centerline it flies along: the centerline's part just in front of
// the eye would project to a stroke from the frame's edge to the middle. It is clipped, so the
// line stays near where it leaves the eye, while the rest of the axis is still drawn.
TEST(RenderFrame, CenterlineBesideTheEyeDoesNotStreakToTheFrameEdge) {
  const auto s = test::make_tube_scene(96, 40, {1, 1, 1}, 12.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm, &s.skeleton};
  RenderOptions o = small_options(64, 64);
  CameraPose pose = axis_pose(s, 10.0);
  pose.position_mm.z += 1.5;  // above the axis: the axis lies below the eye
  const FrameBuffers drawn = render_frame_buffers(scene, pose, o);
  int near_centre = 0, far_out = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      if (!(drawn.image.at(x, y) == o.overlays.centerline_colour)) continue;
      (std::abs(y + 0.5 - 32) <= 12 ? near_centre : far_out) += 1;
    }
  EXPECT_GT(near_centre, 0) << "the axis ahead is drawn";
  EXPECT_EQ(far_out, 0) << "a stroke toward the frame's edge";
}

TEST(RenderFrame, PickReturnsAPointOnTheWall) {
  const auto s = test::make_tube_scene(96, 40, {1, 1, 1}, 12.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm};
  const CameraPose pose = axis_pose(s, 10.0);
  RenderOptions o = small_options(64, 64);
  for (auto [x, y] : {std::pair{5.0, 32.0}, std::pair{60.0, 10.0}, std::pair{32.0, 2.0}}) {
    const auto hit = pick_point_mm(scene, pose, o, x, y);
    ASSERT_TRUE(hit.has_value());
    const Vec3 d = *hit - s.axis_point_mm;
    EXPECT_NEAR(std::hypot(d.y, d.z), s.radius_mm, 1.2);
  }
}

TEST(RenderFrame, BadPosesAreInputErrors) {
  const auto s = test::make_tube_scene(40, 30, {1, 1, 1}, 8.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm};
  const RenderOptions o = small_options(8, 8);
  CameraPose p = axis_pose(s, 5.0);
  p.position_mm.x = std::nan("");
  EXPECT_THROW(render_frame(scene, p, o), InputError);
  p = axis_pose(s, 5.0);
  p.position_mm.y += 1000;
  try {
    render_frame(scene, p, o);
    ADD_FAILURE() << "outside pose accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outside the scan"), std::string::npos) << e.what();
  }
  p = axis_pose(s, 5.0);
  p.view = {0, 0, 0};
  EXPECT_THROW(render_frame(scene, p, o), InputError);
  p = axis_pose(s, 5.0);
  p.up = p.view;
  EXPECT_THROW(render_frame(scene, p, o), InputError);
  p = axis_pose(s, 5.0);
  p.fov_deg = 150;
  EXPECT_THROW(render_frame(scene, p, o), InputError);
  RenderOptions bad = o;
  bad.width = 0;
  EXPECT_THROW(render_frame(scene, axis_pose(s, 5.0), bad), InputError);
}

TEST(RenderFrame, InteractiveQualityIsCheaperAndClose) {
  const auto s = test::make_tube_scene(96, 40, {1, 1, 1}, 12.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm};
  RenderOptions full = small_options(64, 64), fast = full;
  full.adaptive_refinement = false;
  fast.quality = RenderQuality::interactive;
  const auto a = render_frame_buffers(scene, axis_pose(s, 10.0), full);
  const auto b = render_frame_buffers(scene, axis_pose(s, 10.0), fast);
  EXPECT_EQ(b.image.width, 64);
  EXPECT_LT(b.stats.rays * 3, a.stats.rays);
  double diff = 0;
  for (size_t i = 0; i < a.image.rgba.size(); ++i) diff += std::abs(a.image.rgba[i] - b.image.rgba[i]);
  EXPECT_LT(diff / a.image.rgba.size(), 12.0);
}

TEST(RenderFrame, AdaptiveRefinementTracesFewerRaysAndStaysClose) {
  // A tube with rings of tissue (folds) so that the frame has edges to keep.
  auto s = test::make_tube_scene(120, 44, {0.8, 0.8, 1.0}, 14.0);
  const Geometry& g = s.scan.geometry;
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 30; i < g.dims[0] - 4; i += 18) {
        const double dy = (j - 21.5) * 0.8, dz = (k - 21.5) * 1.0;
        if (dy * dy + dz * dz > 9.0 * 9.0) s.scan.at(i, j, k) = s.scan.at(i + 1, j, k) = 40.0f;
      }
  const RenderScene scene{s.scan, s.region, s.dfb_mm, &s.skeleton};
  for (double fov : {70.0, 110.0}) {
    RenderOptions o = small_options(160, 120);
    const CameraPose pose = axis_pose(s, 6.0, fov);
    const FrameBuffers adaptive = render_frame_buffers(scene, pose, o);
    o.adaptive_refinement = false;
    const FrameBuffers every = render_frame_buffers(scene, pose, o);
    EXPECT_GT(adaptive.stats.interpolated, 0);
    EXPECT_LT(adaptive.stats.rays * 10, every.stats.rays * 8) << "fov " << fov;
    double sum = 0;
    int64_t far_off = 0;
    for (size_t i = 0; i < every.image.rgba.size(); i += 4) {
      int worst = 0;
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(adaptive.image.rgba[i + c] - every.image.rgba[i + c]));
      sum += worst;
      far_off += worst > 24;
    }
    const double pixels = static_cast<double>(every.image.rgba.size() / 4);
    EXPECT_LT(sum / pixels, 1.0) << "mean worst-channel difference, fov " << fov;
    EXPECT_LT(far_off, pixels * 0.005) << "fov " << fov;
    // The depth that hides overlays agrees where the wall is continuous.
    int64_t depth_off = 0;
    for (size_t i = 0; i < every.depth_mm.size(); ++i)
      depth_off += std::abs(adaptive.depth_mm[i] - every.depth_mm[i]) > 0.05f * every.depth_mm[i];
    EXPECT_LT(depth_off, pixels * 0.005) << "fov " << fov;
  }
}

TEST(RenderFrame, AdaptiveRefinementCoversEveryPixelOfAnySize) {
  // Sizes that leave partial tiles and cells (and tiles one pixel wide or high): every pixel
  // must come from this frame's rays (a pixel left out would keep another tile's value or the
  // background), close to tracing it, and with the depth of the wall.
  const auto s = test::make_tube_scene(96, 40, {1, 1, 1}, 12.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm};
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{97, 61}, {33, 33}, {1, 40}, {40, 1}, {9, 8}, {2, 2}}) {
    RenderOptions o = small_options(w, h);
    o.background = {0, 0, 255, 255};  // nothing in the tube is blue
    const CameraPose pose = axis_pose(s, 10.0, 100.0);
    const FrameBuffers adaptive = render_frame_buffers(scene, pose, o);
    o.adaptive_refinement = false;
    const FrameBuffers every = render_frame_buffers(scene, pose, o);
    int worst = 0;
    for (size_t p = 0; p < every.depth_mm.size(); ++p) {
      for (int c = 0; c < 3; ++c)
        worst = std::max(worst, std::abs(adaptive.image.rgba[4 * p + c] - every.image.rgba[4 * p + c]));
      ASSERT_TRUE(std::isfinite(every.depth_mm[p]));  // the camera looks at the tube's wall everywhere
      ASSERT_NEAR(adaptive.depth_mm[p], every.depth_mm[p], 0.05f * every.depth_mm[p]) << w << "x" << h << " pixel " << p;
    }
    EXPECT_LE(worst, 24) << w << "x" << h;
    // Every pixel traced or filled (the row and column two tiles share are traced by both).
    EXPECT_GE(adaptive.stats.rays + adaptive.stats.interpolated, every.stats.rays) << w << "x" << h;
  }
}

// A scan, its region (air) and the region's DFB.
struct SceneVolumes {
  ScalarVolume scan;
  Region region;
  std::vector<float> dfb_mm;
  RenderScene scene() const { return {scan, region, dfb_mm}; }
};

// Air and tissue (40 HU) on either side of the surface where depth_mm(voxel position) = 0
// (positive in the tissue). The HU rises linearly across it over 2 mm, which trilinear
// interpolation reproduces exactly on a plane, so the -650 HU surface is the analytic one.
template <class DepthIntoTissue>
SceneVolumes air_and_tissue(const Geometry& g, DepthIntoTissue depth_mm) {
  ScalarVolume scan(g, 0.0f);
  MaskVolume air(g, 0);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const double d = depth_mm(g.index_to_mm({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)}));
        const double hu = -1000.0 + 1040.0 * std::clamp(0.5 + d / 2.0, 0.0, 1.0);
        scan.at(i, j, k) = static_cast<float>(hu);
        air.at(i, j, k) = hu < -900 ? 1 : 0;
      }
  Region region = Region::from_mask(air);
  std::vector<float> dfb = distance_from_boundary_mm(region);
  return {std::move(scan), std::move(region), std::move(dfb)};
}

TEST(RenderFrame, AdaptiveRefinementFillsAWallSeenAtASlantWithItsDepth) {
  // Air before a plane wall that the camera sees at a slant (the wall's normal 45 degrees off
  // the view: the depth triples across the frame). Depth along a plane changes strongly but
  // smoothly over the frame; its inverse is linear in the screen, so the refinement must fill
  // most of the frame, with the depth of a ray per pixel.
  Geometry g;
  g.dims = {128, 96, 64};
  g.spacing_mm = {1, 1, 1};
  const Vec3 normal = normalized(Vec3{1, 1, 0});
  const Vec3 on_plane{50, 48, 32};
  const SceneVolumes volumes = air_and_tissue(g, [&](const Vec3& p_mm) { return dot(p_mm - on_plane, normal); });
  const RenderScene scene = volumes.scene();
  CameraPose pose;
  pose.position_mm = {10, 70, 32};
  pose.view = {1, 0, 0};
  pose.up = {0, 0, 1};
  pose.fov_deg = 50;
  RenderOptions o = small_options(128, 128);
  const FrameBuffers adaptive = render_frame_buffers(scene, pose, o);
  o.adaptive_refinement = false;
  const FrameBuffers every = render_frame_buffers(scene, pose, o);
  ASSERT_EQ(every.stats.rays, 128 * 128);
  // A ray's depth is that of the sample where its opacity passes hit_alpha, so it lies on the
  // sample grid: a filled pixel may differ from a traced one by up to a step (0.5 mm here).
  float worst_depth_mm = 0;
  int worst_colour = 0;
  for (size_t p = 0; p < every.depth_mm.size(); ++p) {
    ASSERT_TRUE(std::isfinite(every.depth_mm[p]));  // the wall fills the view
    worst_depth_mm = std::max(worst_depth_mm, std::abs(adaptive.depth_mm[p] - every.depth_mm[p]));
    for (int c = 0; c < 3; ++c)
      worst_colour = std::max(worst_colour, std::abs(adaptive.image.rgba[4 * p + c] - every.image.rgba[4 * p + c]));
  }
  EXPECT_LT(worst_depth_mm, 0.6f);
  EXPECT_LE(worst_colour, 8);
  // (10.6% traced; 20.6% when depths had to agree within 4% and were predicted linearly.)
  EXPECT_LT(adaptive.stats.rays * 100, every.stats.rays * 15) << "traced " << adaptive.stats.rays;
}

TEST(RenderFrame, AdaptiveRefinementFillsASteepSmoothShadingFromFewRays) {
  // A tissue sphere (20 mm radius) seen from 40 mm: it fills the view, and the headlight's
  // shading falls from full at its centre towards the ambient light at its rim (just outside
  // the view), by more than the corners' colour tolerance per cell but linearly at the cells'
  // scale. The cells on it are
  // filled once their centres and edge midpoints confirm the corners' prediction (otherwise
  // they would be split down to single pixels), and the frame stays that of a ray per pixel.
  Geometry g;
  g.dims = {96, 96, 96};
  g.spacing_mm = {1, 1, 1};
  const Vec3 centre_mm{56, 48, 48};
  const SceneVolumes volumes = air_and_tissue(g, [&](const Vec3& p_mm) { return 20.0 - norm(p_mm - centre_mm); });
  const RenderScene scene = volumes.scene();
  CameraPose pose;
  pose.position_mm = centre_mm - Vec3{40, 0, 0};
  pose.view = {1, 0, 0};
  pose.up = {0, 0, 1};
  pose.fov_deg = 40;  // the frame's corners 27 degrees off the view, the rim 30
  RenderOptions o = small_options(128, 128);
  const FrameBuffers adaptive = render_frame_buffers(scene, pose, o);
  o.adaptive_refinement = false;
  const FrameBuffers every = render_frame_buffers(scene, pose, o);
  double sum = 0;
  int worst = 0;
  for (size_t p = 0; p < every.depth_mm.size(); ++p) {
    ASSERT_TRUE(std::isfinite(every.depth_mm[p]));  // the sphere fills the view
    int pixel_worst = 0;
    for (int c = 0; c < 3; ++c)
      pixel_worst = std::max(pixel_worst, std::abs(adaptive.image.rgba[4 * p + c] - every.image.rgba[4 * p + c]));
    sum += pixel_worst;
    worst = std::max(worst, pixel_worst);
  }
  EXPECT_LT(sum / static_cast<double>(every.depth_mm.size()), 1.0) << "mean worst-channel difference";
  EXPECT_LE(worst, 8);
  // (11.6% traced, 0.58 levels mean, at most 3; 23.5% traced when every such cell was split.)
  EXPECT_LT(adaptive.stats.rays * 100, every.stats.rays * 16) << "traced " << adaptive.stats.rays;
}

// Tissue spheres (40 HU, out of the region) in the tube scene, whose region and DFB follow.
SceneVolumes with_tissue_spheres(const test::TubeScene& s,
                                     const std::vector<std::pair<Vec3, double>>& spheres_mm) {
  const Geometry& g = s.scan.geometry;
  MaskVolume air = s.region.to_scan_mask();
  ScalarVolume scan = s.scan;
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const Vec3 voxel_mm = g.index_to_mm({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
        for (const auto& [centre_mm, radius_mm] : spheres_mm)
          if (norm(voxel_mm - centre_mm) <= radius_mm) {
            scan.at(i, j, k) = 40.0f;
            air.at(i, j, k) = 0;
          }
      }
  Region region = Region::from_mask(air);
  std::vector<float> dfb = distance_from_boundary_mm(region);
  return {std::move(scan), std::move(region), std::move(dfb)};
}

// Of the pixels where, with a ray per pixel, `with` is nearer than `without` by over 1 mm
// (a polyp's), how many adaptive refinement keeps nearer (unshaded, 128 x 128).
struct PolypPixels {
  int64_t polyp = 0, kept = 0;
};
PolypPixels polyp_pixels_kept(const RenderScene& without, const RenderScene& with, const CameraPose& pose) {
  RenderOptions o = small_options(128, 128);
  o.shading = false;
  o.adaptive_refinement = false;
  const FrameBuffers wall = render_frame_buffers(without, pose, o);
  const FrameBuffers every = render_frame_buffers(with, pose, o);
  o.adaptive_refinement = true;
  const FrameBuffers adaptive = render_frame_buffers(with, pose, o);
  PolypPixels n;
  for (size_t p = 0; p < wall.depth_mm.size(); ++p) {
    if (!(every.depth_mm[p] < wall.depth_mm[p] - 1)) continue;
    ++n.polyp;
    n.kept += adaptive.depth_mm[p] < wall.depth_mm[p] - 1;
  }
  return n;
}

TEST(RenderFrame, AdaptiveRefinementKeepsAPolypSmallerThanItsCells) {
  // A small tissue sphere (1.5 mm radius, like a polyp on the tip of a fold) 30 mm ahead of the
  // camera, about 6 pixels across, seen against the tube's end cap 43 mm away and centred
  // between the refinement's coarse rays (pixel 68, 60; the grid is every 8th pixel): the four
  // corners of its cell all see the cap and agree (unshaded, so that the headlight's highlight
  // does not split the cell anyway). The cell's centre ray is the probe that finds it; the
  // sphere must cover its pixels as with a ray per pixel.
  const auto s = test::make_tube_scene(60, 30, {1, 1, 1}, 12.0);
  const CameraPose pose = axis_pose(s, 15.0, 90.0);
  const Vec3 polyp_mm = pose.position_mm + Vec3{30, -1.875, 1.875};  // screen right is -y, up +z
  const SceneVolumes with_polyp = with_tissue_spheres(s, {{polyp_mm, 1.5}});
  const PolypPixels n = polyp_pixels_kept({s.scan, s.region, s.dfb_mm}, with_polyp.scene(), pose);
  ASSERT_GT(n.polyp, 15);  // the polyp is in view
  EXPECT_GE(n.kept * 10, n.polyp * 9) << n.kept << " of " << n.polyp;
}

TEST(RenderFrame, AdaptiveRefinementKeepsAPolypInACellWhoseCornersDisagree) {
  // The polyp above, and a larger sphere behind it (38 mm ahead, 3.9 mm radius, up and to the
  // left) that covers the top-left corner ray of the polyp's cell (pixel 64, 56) but none of
  // the polyp's pixels. The corners disagree (38 against 43 mm), so no agreement test sends a
  // probe: the split cell's centre, traced first and from the bundle's start, must find it.
  // (With the split rays started near the corners alone, 38 mm less a margin, beyond the
  // polyp, 11 of its 28 pixels were kept.)
  const auto s = test::make_tube_scene(60, 30, {1, 1, 1}, 12.0);
  const CameraPose pose = axis_pose(s, 15.0, 90.0);
  const Vec3 polyp_mm = pose.position_mm + Vec3{30, -1.875, 1.875};
  const Vec3 behind_mm = pose.position_mm + Vec3{38, 2.375, 7.125};  // pixel 60, 52 at 38 mm
  const SceneVolumes behind = with_tissue_spheres(s, {{behind_mm, 3.9}});
  const SceneVolumes both = with_tissue_spheres(s, {{behind_mm, 3.9}, {polyp_mm, 1.5}});
  RenderOptions o = small_options(128, 128);
  o.shading = false;
  o.adaptive_refinement = false;
  const FrameBuffers corner = render_frame_buffers(behind.scene(), pose, o);
  const FrameBuffers cap = render_frame_buffers({s.scan, s.region, s.dfb_mm}, pose, o);
  const size_t top_left = 64 + 128 * 56;
  ASSERT_LT(corner.depth_mm[top_left], cap.depth_mm[top_left] * 0.9) << "the sphere behind covers the corner ray";
  const PolypPixels n = polyp_pixels_kept(behind.scene(), both.scene(), pose);
  ASSERT_GT(n.polyp, 15);
  EXPECT_GE(n.kept * 10, n.polyp * 9) << n.kept << " of " << n.polyp;
}

// Mean absolute difference between horizontally neighbouring pixels (worst channel): how
// speckled a frame is.
double roughness(const Image& im) {
  double sum = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x + 1 < im.width; ++x) {
      const size_t p = 4 * (static_cast<size_t>(x) + static_cast<size_t>(im.width) * y);
      int worst = 0;
      for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(im.rgba[p + c] - im.rgba[p + 4 + c]));
      sum += worst;
    }
  return sum / (static_cast<double>(im.width - 1) * im.height);
}

TEST(RenderFrame, NoisyTranslucentTissueIsNotSpeckledByItsShading) {
  // The tube in tissue of -600 HU with noise (sigma 80 HU) whose peaks reach the biopsy
  // preset's translucent wall band: the noise's gradients are not surfaces, so shading must
  // not turn them into flakes; the frame is about as smooth as without shading. (Carrying a
  // noisy normal on along the ray, the shading this replaced, made it 1.7x rougher.)
  auto s = test::make_tube_scene(96, 40, {1, 1, 1}, 8.0);
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.0f, 80.0f);
  for (float& v : s.scan.voxels)
    if (v > -500) v = -600.0f + noise(rng);
  const RenderScene scene{s.scan, s.region, s.dfb_mm};
  RenderOptions o = small_options(96, 96);
  o.transfer = preset_transfer_function(TransferPreset::biopsy);
  const CameraPose pose = axis_pose(s, 10.0, 90.0);
  const Image shaded = render_frame(scene, pose, o);
  o.shading = false;
  const Image flat = render_frame(scene, pose, o);
  EXPECT_LT(roughness(shaded), 1.25 * roughness(flat) + 1.0) << "flat " << roughness(flat);
}

TEST(Overview, ShowsTheRegionTheSkeletonAndTheCamera) {
  const auto s = test::make_tube_scene(60, 30, {1, 1, 1}, 9.0);
  const RenderScene scene{s.scan, s.region, s.dfb_mm, &s.skeleton};
  OverviewOptions o;
  o.width = 96;
  o.height = 64;
  o.camera = axis_pose(s, 20.0);
  RunContext one, two;
  one.threads = 1;
  two.threads = 2;
  const Image a = render_overview(scene, o, one);
  const Image b = render_overview(scene, o, two);
  EXPECT_EQ(a.rgba, b.rgba);
  int64_t surface = 0, camera = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      surface += a.at(x, y) != o.background;
      camera += a.at(x, y) == o.camera_colour;
    }
  EXPECT_GT(surface, a.width * a.height / 10);
  EXPECT_GT(camera, 10);
}

}  // namespace
}  // namespace skelnav
