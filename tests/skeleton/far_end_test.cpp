// The automatic source's first sweep on blocks of voxels (far_end.hpp) against the same sweep
// at full resolution (the MCS tree from the deepest voxel over every voxel, its farthest voxel,
// axis_end_of_path along the tree's path from there): the same source on phantoms of every
// kind, thick slices among them, and on the real masks of ../shared/data.

#include "skelnav/skeleton/far_end.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/segment/navigable_region.hpp"
#include "skelnav/skeleton/path_ends.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

// The source of a first sweep over every voxel (what automatic_source did before the blocks).
int64_t full_resolution_source(const Region& region, std::span<const float> dfb_mm) {
  const int64_t deepest = std::max_element(dfb_mm.begin(), dfb_mm.end()) - dfb_mm.begin();
  const McsTree tree = build_mcs_tree(region, dfb_mm, deepest);
  const int64_t far = farthest_voxel(tree);
  const int64_t on_axis = axis_end_of_path(region, dfb_mm, trace_to_source(tree, far));
  return on_axis >= 0 ? on_axis : far;
}

void expect_same_source(const Region& region, const std::string& what) {
  SCOPED_TRACE(what);
  const std::vector<float> dfb = distance_from_boundary_mm(region);
  const int64_t blocks = automatic_source(region, dfb, SourceSide::kFarthest, EdgeCost::kInverseDfbSquared);
  const int64_t full = full_resolution_source(region, dfb);
  EXPECT_EQ(region.scan_ijk_of(blocks), region.scan_ijk_of(full));
  // The path starts at the far end and runs inward through region voxels.
  const std::vector<int64_t> path = far_end_path(region, dfb, 0, EdgeCost::kInverseDfbSquared);
  ASSERT_FALSE(path.empty());
  for (const int64_t v : path) ASSERT_TRUE(v >= 0 && v < region.size());
}

TEST(FarEnd, TheSameSourceAsAFullResolutionSweepOnPhantoms) {
  expect_same_source(Region::from_mask(make_colon_phantom({.seed = 1, .scale = 0.5}).lumen), "colon phantom");
  expect_same_source(Region::from_mask(make_tree_phantom({.seed = 2, .scale = 0.6}).lumen), "tree phantom");
  BentTubePhantomOptions thick;
  thick.radius_mm = 4;
  thick.radius_ratio = 3;
  thick.bend_ratio = 2.5;
  thick.spacing_mm = {0.7, 0.7, 2.0};  // blocks of 2 x 2 x 1 voxels
  expect_same_source(Region::from_mask(make_bent_tube_phantom(thick).lumen), "bent tube, 2 mm slices");
  BentTubePhantomOptions folds;
  folds.radius_mm = 10;
  folds.fold_depth = 0.35;
  folds.flat_ends = true;
  folds.spacing_mm = {0.8, 0.8, 0.8};
  expect_same_source(Region::from_mask(make_bent_tube_phantom(folds).lumen), "folds and flat ends, isotropic");
}

TEST(FarEnd, TheSameSourceAsAFullResolutionSweepOnRealMasks) {
  for (const std::string name : {"med-rad-trees/airway_resp3.nii.gz", "med-rad-trees/liver_portal_vein_1.nii.gz",
                                 "totalsegmentator-example/masks/colon.nii.gz"}) {
    SKELNAV_REQUIRE_SHARED_DATA(name);
    // (The mask's largest component, as the CLI takes it.)
    const Segmentation s = region_from_mask(read_scan(testing::shared_data(name)));
    expect_same_source(s.regions.front(), name);
  }
}

}  // namespace
}  // namespace skelnav
