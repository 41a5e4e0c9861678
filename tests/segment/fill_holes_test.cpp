// Hole filling of a navigable region: enclosed cavities close, open pockets stay.

#include "skelnav/segment/fill_holes.hpp"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace skelnav
