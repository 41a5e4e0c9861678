// EmptySpaceMap against brute force: every transparent-cell bit equals "all 8 corners below the
// first opaque HU", every neighbourhood bit "the cell and its 26 neighbours transparent", every
// leap byte equals floor(DFB / quantum), on random scans whose region box
// reaches past the scan's border; and a region holding opaque values is still rendered exactly.

#include "skelnav/render/empty_space.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <span>

#include "render_fixtures.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/render/render_frame.hpp"

namespace skelnav {
namespace {

struct RandomScene {
  ScalarVolume scan;
  Region region;
  std::vector<float> dfb_mm;
};

// Air blobs (-1000 HU) in tissue with noise; the region = the air voxels, padded by 2 so the
// box crosses the scan border where air touches it.
RandomScene random_scene(unsigned seed, Index3 dims, Vec3 spacing) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(-60.0f, 60.0f);
  Geometry g;
  g.dims = dims;
  g.spacing_mm = spacing;
  RandomScene s;
  s.scan = ScalarVolume(g);
  MaskVolume mask(g, 0);
  const Vec3 centre{dims[0] * 0.45, dims[1] * 0.55, dims[2] * 0.5};
  for (int64_t k = 0; k < dims[2]; ++k)
    for (int64_t j = 0; j < dims[1]; ++j)
      for (int64_t i = 0; i < dims[0]; ++i) {
        const Vec3 d = Vec3{static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)} - centre;
        const bool air = norm(d) < dims[0] * 0.35 + 2.0 * std::sin(0.9 * i + 0.4 * j);
        s.scan.at(i, j, k) = (air ? -1000.0f : 30.0f) + noise(rng);
        mask.at(i, j, k) = air;
      }
  s.region = Region::from_mask(mask, 2);
  s.dfb_mm = distance_from_boundary_mm(s.region);
  return s;
}

TEST(EmptySpaceMap, CellsAndLeapsMatchBruteForce) {
  const TransferFunction tf = preset_transfer_function(TransferPreset::endoluminal);
  ASSERT_TRUE(std::isfinite(tf.first_opaque_hu));
  for (unsigned seed : {1u, 2u}) {
    const RandomScene s = random_scene(seed, {37, 29, 23}, {0.8, 0.7, 1.2});
    const EmptySpaceMap map = build_empty_space_map(s.scan, s.region, s.dfb_mm, tf);
    const Index3 b = s.region.box_dims(), lo = s.region.box_min_ijk();
    const Geometry& g = s.scan.geometry;
    ASSERT_TRUE(map.has_leaps());
    ASSERT_TRUE(map.has_transparent_cells());
    int64_t transparent = 0, opaque = 0;
    for (int64_t k = 0; k < b[2]; ++k)
      for (int64_t j = 0; j < b[1]; ++j)
        for (int64_t i = 0; i < b[0]; ++i) {
          bool below = i + 1 < b[0] && j + 1 < b[1] && k + 1 < b[2];
          for (int c = 0; c < 8 && below; ++c) {
            const Index3 v{lo[0] + i + (c & 1), lo[1] + j + ((c >> 1) & 1), lo[2] + k + ((c >> 2) & 1)};
            below = g.contains(v) && s.scan.at(v) < tf.first_opaque_hu;
          }
          ASSERT_EQ(map.address(i, j, k), 64 * map.brick_of(i, j, k) + EmptySpaceMap::in_brick(i, j, k));
          ASSERT_EQ(map.cell_transparent(i, j, k), below) << "cell " << i << "," << j << "," << k;
          (below ? transparent : opaque) += 1;
          const int64_t r = s.region.region_index_box_ijk(i, j, k);
          const int expected = r < 0 ? 0 : static_cast<int>(std::min(255.0, std::floor(s.dfb_mm[r] / map.quantum_mm)));
          ASSERT_EQ(map.leap_at(i, j, k), expected) << "voxel " << i << "," << j << "," << k;
        }
    EXPECT_GT(transparent, 100);
    EXPECT_GT(opaque, 100);
    // A neighbourhood: the cell and its 26 neighbours, all inside the box, transparent.
    int64_t neighbourhoods = 0;
    for (int64_t k = 0; k < b[2]; ++k)
      for (int64_t j = 0; j < b[1]; ++j)
        for (int64_t i = 0; i < b[0]; ++i) {
          bool all = true;
          for (int64_t n = 0; n < 27 && all; ++n) {
            const int64_t x = i + n % 3 - 1, y = j + (n / 3) % 3 - 1, z = k + n / 9 - 1;
            all = x >= 0 && y >= 0 && z >= 0 && x < b[0] && y < b[1] && z < b[2] && map.cell_transparent(x, y, z);
          }
          ASSERT_EQ(map.neighbourhood_transparent(i, j, k), all) << "cell " << i << "," << j << "," << k;
          neighbourhoods += all ? 1 : 0;
        }
    EXPECT_GT(neighbourhoods, 100);
    // The ray caster's lookup by scan index, up to one past the scan's last voxel: a box voxel's
    // own position, and the extra brick (no transparent cell, no leap) for any other.
    int64_t outside = 0;
    for (int64_t k = 0; k <= g.dims[2]; ++k)
      for (int64_t j = 0; j <= g.dims[1]; ++j)
        for (int64_t i = 0; i <= g.dims[0]; ++i) {
          const Index3 v{i - lo[0], j - lo[1], k - lo[2]};
          const bool in_box = v[0] >= 0 && v[1] >= 0 && v[2] >= 0 && v[0] < b[0] && v[1] < b[1] && v[2] < b[2];
          const int64_t expected = in_box ? map.address(v[0], v[1], v[2]) : map.outside_address;
          ASSERT_EQ(map.scan_address(i, j, k), expected) << "scan voxel " << i << "," << j << "," << k;
          outside += in_box ? 0 : 1;
        }
    EXPECT_GT(outside, 0) << "the box should not cover the scan here";
    ASSERT_EQ(map.leap_quanta.size(), static_cast<size_t>(map.outside_address + 64));
    EXPECT_EQ(map.leap_quanta[static_cast<size_t>(map.outside_address)], 0);
    EXPECT_EQ(map.transparent_cells.back(), 0u);
    EXPECT_EQ(map.transparent_neighbourhoods.back(), 0u);
  }
}

TEST(EmptySpaceMap, AnotherTransferFunctionRemarksTheCells) {
  const RandomScene s = random_scene(3, {24, 20, 18}, {1, 1, 1});
  EmptySpaceMap map = build_empty_space_map(s.scan, s.region, s.dfb_mm, preset_transfer_function(TransferPreset::endoluminal));
  const std::vector<uint8_t> leaps = map.leap_quanta;
  const TransferFunction bone = preset_transfer_function(TransferPreset::bone);
  update_transparent_cells(map, s.scan, bone);
  EXPECT_EQ(map.first_opaque_hu, bone.first_opaque_hu);
  EXPECT_EQ(map.leap_quanta, leaps);
  // Under the bone preset every voxel here (<= 90 HU) is transparent except on the last layers.
  EXPECT_TRUE(map.cell_transparent(3, 3, 3));
}

TEST(EmptySpaceMap, WrongDfbSizeIsAnInputError) {
  const RandomScene s = random_scene(4, {16, 16, 16}, {1, 1, 1});
  std::vector<float> short_dfb(s.dfb_mm.begin(), s.dfb_mm.end() - 1);
  EXPECT_THROW(build_empty_space_map(s.scan, s.region, short_dfb, preset_transfer_function(TransferPreset::endoluminal)),
               InputError);
}

// A tube with a block of opaque tissue (60 HU) inside its region, 45-49 mm along the axis
// (e.g. tagged fluid under a mask).
test::TubeScene tube_with_opaque_block() {
  auto s = test::make_tube_scene(90, 40, {0.9, 0.9, 1.1}, 12.0);
  for (int k = 17; k < 23; ++k)
    for (int j = 17; j < 23; ++j)
      for (int i = 50; i < 54; ++i) s.scan.at(i, j, k) = 60.0f;
  return s;
}

// The frame rendered with a prebuilt map, and the same frame rendered without any skipping.
struct MapAndPlainFrames {
  FrameBuffers with_map, plain;
};
MapAndPlainFrames render_with_map_and_plain(const test::TubeScene& s, std::span<const float> dfb_mm,
                                            const EmptySpaceMap& map, const CameraPose& pose, RenderOptions o) {
  MapAndPlainFrames f;
  f.with_map = render_frame_buffers(RenderScene{s.scan, s.region, dfb_mm, nullptr, &map}, pose, o);
  o.space_leaping = false;
  f.plain = render_frame_buffers(RenderScene{s.scan, s.region, dfb_mm}, pose, o);
  return f;
}

RenderOptions small_frame() {
  RenderOptions o;
  o.width = 64;
  o.height = 48;
  return o;
}

TEST(EmptySpaceMap, PrebuiltMapGivesTheSameFrameAndOpaqueContentStaysVisible) {
  // DFB leaping would fly through the block, so the DFB is left out; transparent-cell skipping
  // must still see it.
  const auto s = tube_with_opaque_block();
  CameraPose pose;
  pose.position_mm = s.axis_point_mm + Vec3{20, 0, 0};
  pose.view = {1, 0.2, 0.1};
  pose.up = {0, 0, 1};
  for (TransferPreset preset : {TransferPreset::biopsy, TransferPreset::bone, TransferPreset::soft, TransferPreset::endoluminal}) {
    RenderOptions o = small_frame();
    o.transfer = preset_transfer_function(preset);
    const EmptySpaceMap map = build_empty_space_map(s.scan, s.region, {}, o.transfer);
    const auto [skipped, plain] = render_with_map_and_plain(s, {}, map, pose, o);
    EXPECT_EQ(skipped.image.rgba, plain.image.rgba) << transfer_preset_name(preset);
    EXPECT_EQ(skipped.depth_mm, plain.depth_mm) << transfer_preset_name(preset);
  }
  pose.view = {1, 0, 0};
  const RenderOptions o = small_frame();
  const EmptySpaceMap map = build_empty_space_map(s.scan, s.region, {}, o.transfer);
  const auto [skipped, plain] = render_with_map_and_plain(s, {}, map, pose, o);
  EXPECT_EQ(skipped.image.rgba, plain.image.rgba);
  EXPECT_EQ(skipped.depth_mm, plain.depth_mm);
  EXPECT_GT(skipped.stats.skipped, 0);
  // The block is ~25 mm ahead on the axis: the centre pixel hits it, not the far end cap.
  const float centre_depth = plain.depth_mm[static_cast<size_t>(24 * 64 + 32)];
  EXPECT_LT(centre_depth, 30.0f);
  EXPECT_GT(centre_depth, 15.0f);
}

TEST(EmptySpaceMap, LeapsStayExactWhenTheFunctionShowsVoxelsOfTheRegion) {
  // The same opaque block inside the region, now with the DFB given: the leaps must come from
  // the region's transparent part, or they would fly through the block.
  const auto s = tube_with_opaque_block();
  CameraPose pose;
  pose.position_mm = s.axis_point_mm + Vec3{8, 0, 0};
  pose.view = {1, 0, 0};
  pose.up = {0, 0, 1};
  for (TransferPreset preset : {TransferPreset::endoluminal, TransferPreset::biopsy, TransferPreset::bone}) {
    RenderOptions o = small_frame();
    o.adaptive_refinement = false;
    o.transfer = preset_transfer_function(preset);
    const EmptySpaceMap map = build_empty_space_map(s.scan, s.region, s.dfb_mm, o.transfer);
    ASSERT_TRUE(map.leaps_exact_for(o.transfer)) << transfer_preset_name(preset);
    const auto [leaping, plain] = render_with_map_and_plain(s, s.dfb_mm, map, pose, o);
    EXPECT_EQ(leaping.image.rgba, plain.image.rgba) << transfer_preset_name(preset);
    EXPECT_EQ(leaping.depth_mm, plain.depth_mm) << transfer_preset_name(preset);
    EXPECT_GT(leaping.stats.leaps, 0) << "the clear part of the lumen is still leapt";
  }
  // A map built for bone (the block, 60 HU, transparent under it) is not exact for endoluminal.
  const EmptySpaceMap bone_map =
      build_empty_space_map(s.scan, s.region, s.dfb_mm, preset_transfer_function(TransferPreset::bone));
  EXPECT_TRUE(bone_map.leaps_exact_for(preset_transfer_function(TransferPreset::bone)));
  EXPECT_FALSE(bone_map.leaps_exact_for(preset_transfer_function(TransferPreset::endoluminal)));
  // Rendered with it anyway, the caster leaps no more and the frame stays exact.
  const auto [with_bone_map, plain] = render_with_map_and_plain(s, s.dfb_mm, bone_map, pose, small_frame());
  EXPECT_EQ(with_bone_map.image.rgba, plain.image.rgba);
  EXPECT_EQ(with_bone_map.stats.leaps, 0);
}

}  // namespace
}  // namespace skelnav
