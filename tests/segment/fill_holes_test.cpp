// Hole filling of a navigable region: enclosed cavities close, open pockets stay; the same
// holes as a flood of the outside over the whole box, for holes that span many slices.

#include "skelnav/segment/fill_holes.hpp"

#include <gtest/gtest.h>

#include <random>

namespace skelnav {
namespace {

TEST(FillHoles, EnclosedCavitiesCloseAndOpenPocketsStay) {
  Geometry g;
  g.dims = {12, 12, 12};
  MaskVolume mask(g, 0);
  for (int64_t k = 2; k < 10; ++k)
    for (int64_t j = 2; j < 10; ++j)
      for (int64_t i = 2; i < 10; ++i) mask.at(i, j, k) = 1;
  mask.at(5, 5, 5) = 0;  // a single-voxel hole
  mask.at(6, 6, 6) = 0;  // diagonal to it: a separate hole under 6-connectivity of the background
  mask.at(7, 4, 4) = 0;
  mask.at(7, 4, 5) = 0;  // a two-voxel hole
  for (int64_t k = 2; k < 10; ++k) mask.at(3, 3, k) = 0;  // a tunnel open at both faces: not a hole
  const Region region = Region::from_mask(mask);
  const HoleFillResult filled = fill_region_holes(region);
  EXPECT_EQ(filled.filled_voxels, 4);
  EXPECT_EQ(filled.region.size(), region.size() + 4);
  EXPECT_EQ(filled.region.box_dims(), region.box_dims());
  EXPECT_GE(filled.region.region_index_scan_ijk({5, 5, 5}), 0);
  EXPECT_GE(filled.region.region_index_scan_ijk({6, 6, 6}), 0);
  EXPECT_GE(filled.region.region_index_scan_ijk({7, 4, 5}), 0);
  EXPECT_LT(filled.region.region_index_scan_ijk({3, 3, 5}), 0) << "the open tunnel stays";
  EXPECT_LT(filled.region.region_index_scan_ijk({0, 0, 0}), 0);
}

TEST(FillHoles, RegionWithoutHolesIsUnchanged) {
  Geometry g;
  g.dims = {6, 6, 6};
  MaskVolume mask(g, 0);
  mask.at(1, 1, 1) = mask.at(2, 2, 2) = mask.at(3, 2, 2) = 1;
  const Region region = Region::from_mask(mask);
  const HoleFillResult filled = fill_region_holes(region);
  EXPECT_EQ(filled.filled_voxels, 0);
  EXPECT_EQ(filled.region.box_indices(), region.box_indices());
}

// Brute force: flood the box's outside (6-connected) from its faces; the rest is the region.
std::vector<int64_t> flooded_fill(const Region& region) {
  const Geometry& box = region.box_geometry();
  const int64_t nx = box.dims[0], ny = box.dims[1], nz = box.dims[2];
  std::vector<uint8_t> state(static_cast<size_t>(box.voxel_count()), 0);
  for (int64_t b : region.box_indices()) state[static_cast<size_t>(b)] = 1;
  std::vector<int64_t> stack;
  for (int64_t b = 0; b < box.voxel_count(); ++b) {
    const Index3 p = box.ijk_of(b);
    if ((p[0] == 0 || p[1] == 0 || p[2] == 0 || p[0] == nx - 1 || p[1] == ny - 1 || p[2] == nz - 1) && !state[b]) {
      state[static_cast<size_t>(b)] = 2;
      stack.push_back(b);
    }
  }
  while (!stack.empty()) {
    const Index3 p = box.ijk_of(stack.back());
    stack.pop_back();
    for (const Index3 d : {Index3{1, 0, 0}, Index3{-1, 0, 0}, Index3{0, 1, 0}, Index3{0, -1, 0}, Index3{0, 0, 1},
                           Index3{0, 0, -1}}) {
      const Index3 q{p[0] + d[0], p[1] + d[1], p[2] + d[2]};
      if (!box.contains(q) || state[static_cast<size_t>(box.linear_index(q))]) continue;
      state[static_cast<size_t>(box.linear_index(q))] = 2;
      stack.push_back(box.linear_index(q));
    }
  }
  std::vector<int64_t> out;
  for (int64_t b = 0; b < box.voxel_count(); ++b)
    if (state[static_cast<size_t>(b)] != 2) out.push_back(b);
  return out;
}

TEST(FillHoles, SameHolesAsAFloodOfTheWholeBox) {
  // A dense random blob: many holes, some long and winding through many slices.
  Geometry g;
  g.dims = {17, 13, 23};
  for (const double fill : {0.6, 0.75, 0.9}) {
    MaskVolume mask(g, 0);
    std::mt19937 rng(static_cast<unsigned>(fill * 100));
    std::bernoulli_distribution coin(fill);
    for (int64_t k = 1; k < g.dims[2] - 1; ++k)
      for (int64_t j = 1; j < g.dims[1] - 1; ++j)
        for (int64_t i = 1; i < g.dims[0] - 1; ++i) mask.at(i, j, k) = coin(rng);
    // A hole that spans every slice but the first and last of the blob.
    for (int64_t k = 3; k < g.dims[2] - 3; ++k) mask.at(8, 6, k) = 0;
    const Region region = Region::from_mask(mask);
    const HoleFillResult filled = fill_region_holes(region);
    const std::vector<int64_t> want = flooded_fill(region);
    EXPECT_EQ(filled.region.box_indices(), want) << fill;
    EXPECT_EQ(filled.filled_voxels, static_cast<int64_t>(want.size()) - region.size()) << fill;
    EXPECT_GT(filled.filled_voxels, 0) << fill;
  }
}

}  // namespace
}  // namespace skelnav
