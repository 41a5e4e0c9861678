#include "skelnav/core/region.hpp"

#include <gtest/gtest.h>

#include <random>

#include "skelnav/core/region_field.hpp"

namespace skelnav {
namespace {

MaskVolume random_mask(const Index3& dims, double fill, unsigned seed) {
  Geometry g;
  g.dims = dims;
  g.spacing_mm = {0.7, 0.8, 1.5};
  g.origin_mm = {-10, 20, 5};
  MaskVolume m(g, 0);
  std::mt19937 rng(seed);
  std::bernoulli_distribution on(fill);
  for (auto& v : m.voxels) v = on(rng) ? 1 : 0;
  return m;
}

TEST(Region, IndexRoundTripsAgainstTheMask) {
  const MaskVolume mask = random_mask({9, 7, 5}, 0.4, 3);
  const Region region = Region::from_mask(mask);
  int64_t count = 0;
  for (auto v : mask.voxels) count += v;
  ASSERT_EQ(region.size(), count);
  for (int64_t r = 0; r < region.size(); ++r) {
    const Index3 ijk = region.scan_ijk_of(r);
    EXPECT_TRUE(mask.at(ijk));
    EXPECT_EQ(region.region_index_scan_ijk(ijk), r);
    const Vec3 expected = mask.geometry.index_to_mm(to_vec3(ijk));
    EXPECT_NEAR(distance(region.mm_of(r), expected), 0.0, 1e-9);
  }
  for (int64_t k = -2; k < 7; ++k)
    for (int64_t j = -2; j < 9; ++j)
      for (int64_t i = -2; i < 11; ++i) {
        const Index3 ijk{i, j, k};
        const bool in = mask.geometry.contains(ijk) && mask.at(ijk);
        EXPECT_EQ(region.region_index_scan_ijk(ijk) >= 0, in);
      }
}

TEST(Region, BoxIsPaddedSoEveryVoxelHasAllNeighbours) {
  const MaskVolume mask = random_mask({6, 6, 6}, 0.9, 5);
  const Region region = Region::from_mask(mask, 1);
  for (int64_t r = 0; r < region.size(); ++r) {
    const Index3 b = region.box_ijk_of(r);
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(b[a], 1);
      EXPECT_LE(b[a], region.box_dims()[a] - 2);
    }
  }
  EXPECT_EQ(region.box_min_ijk()[0], -1);  // voxels on the scan border: the box reaches outside
}

TEST(Region, EmptyMaskGivesEmptyRegion) {
  Geometry g;
  g.dims = {4, 4, 4};
  const Region region = Region::from_mask(MaskVolume(g, 0));
  EXPECT_TRUE(region.empty());
  EXPECT_EQ(region.region_index_scan_ijk({1, 1, 1}), -1);
}

TEST(RegionField, TrilinearSampleMatchesVoxelValuesAndInterpolates) {
  Geometry g;
  g.dims = {5, 5, 5};
  g.spacing_mm = {1, 2, 3};
  MaskVolume mask(g, 0);
  for (int64_t k = 1; k < 4; ++k)
    for (int64_t j = 1; j < 4; ++j)
      for (int64_t i = 1; i < 4; ++i) mask.at(i, j, k) = 1;
  const Region region = Region::from_mask(mask);
  std::vector<float> field(static_cast<size_t>(region.size()));
  for (int64_t r = 0; r < region.size(); ++r) field[static_cast<size_t>(r)] = static_cast<float>(region.scan_ijk_of(r)[0]);
  // At a voxel centre: the voxel's value.
  EXPECT_FLOAT_EQ(sample_region_field_mm(region, field, g.index_to_mm({2, 2, 2})), 2.0f);
  // Half way between x = 2 and x = 3 (both inside): 2.5.
  EXPECT_FLOAT_EQ(sample_region_field_mm(region, field, g.index_to_mm({2.5, 2, 2})), 2.5f);
  // Half way to the outside voxel x = 4 (value 0): 1.5.
  EXPECT_FLOAT_EQ(sample_region_field_mm(region, field, g.index_to_mm({3.5, 2, 2})), 1.5f);
  // Far outside the box: the outside value.
  EXPECT_FLOAT_EQ(sample_region_field_mm(region, field, {100, 100, 100}), 0.0f);
  // The gradient along x inside is 1 per voxel = 1 per mm here.
  const Vec3 grad = region_field_gradient_mm(region, field, g.index_to_mm({2.25, 2, 2}), 0.25);
  EXPECT_NEAR(grad.x, 1.0, 1e-6);
  EXPECT_NEAR(grad.y, 0.0, 1e-6);
}

}  // namespace
}  // namespace skelnav
