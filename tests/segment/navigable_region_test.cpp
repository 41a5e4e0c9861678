// Every region mode on small generated volumes with known answers, every error, and
// the real data: the airway tree of the chest CT, the 3 components of the colon mask.

#include "skelnav/segment/navigable_region.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/image_io.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

Geometry grid(const Index3& dims) {
  Geometry g;
  g.dims = dims;
  g.spacing_mm = {0.5, 0.75, 2.0};
  g.origin_mm = {-10, 5, 100};
  return g;
}

void fill_box(ScalarVolume& v, const Index3& lo, const Index3& hi, float value) {
  for (int64_t k = lo[2]; k <= hi[2]; ++k)
    for (int64_t j = lo[1]; j <= hi[1]; ++j)
      for (int64_t i = lo[0]; i <= hi[0]; ++i) v.at(i, j, k) = value;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// Mask with two blobs of label 1 (sizes 27 and 64) and one blob of label 3 (8 voxels).
ScalarVolume two_blob_mask() {
  ScalarVolume m(grid({20, 16, 12}), 0.0f);
  fill_box(m, {2, 2, 2}, {4, 4, 4}, 1);        // 27, first in scan order -> label 1
  fill_box(m, {10, 8, 6}, {13, 11, 9}, 1);     // 64 -> label 2
  fill_box(m, {16, 12, 1}, {17, 13, 2}, 3);    // label value 3 (8 voxels), found first in scan order
  return m;
}

TEST(RegionFromMask, SeveralComponentsAreReportedAndTheLargestIsUsed) {
  const ScalarVolume m = two_blob_mask();
  const ScalarVolume copy = m;
  const Segmentation s = region_from_mask(m);
  EXPECT_EQ(m.voxels, copy.voxels);  // input untouched
  ASSERT_EQ(s.components.size(), 3u);
  // Labels follow the scan order of first voxels: the k=1 blob, then k=2, then k=6.
  EXPECT_EQ(s.components[0].voxels, 8);
  EXPECT_EQ(s.components[1].voxels, 27);
  EXPECT_EQ(s.components[2].voxels, 64);
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_EQ(s.regions[0].size(), 64);
  EXPECT_EQ(s.selected[0].label, 3);
  EXPECT_EQ(s.selected[0].min_ijk, (Index3{10, 8, 6}));
  EXPECT_EQ(s.selected[0].max_ijk, (Index3{13, 11, 9}));
  EXPECT_NEAR(s.selected[0].volume_ml, 64 * 0.5 * 0.75 * 2.0 / 1000, 1e-12);
  for (int64_t r = 0; r < s.regions[0].size(); ++r) EXPECT_EQ(m.at(s.regions[0].scan_ijk_of(r)), 1.0f);
}

TEST(RegionFromMask, AllComponentsGivesOneRegionEachLargestFirst) {
  MaskOptions o;
  o.choice.all_components = true;
  const Segmentation all = region_from_mask(two_blob_mask(), o);
  ASSERT_EQ(all.regions.size(), 3u);
  EXPECT_EQ(all.regions[0].size(), 64);
  EXPECT_EQ(all.regions[1].size(), 27);
  EXPECT_EQ(all.regions[2].size(), 8);
  o.choice.min_component_voxels = 20;
  const Segmentation big = region_from_mask(two_blob_mask(), o);
  ASSERT_EQ(big.regions.size(), 2u);
  EXPECT_EQ(big.components.size(), 3u);  // the small one is still reported
  o.choice.min_component_voxels = 100;
  EXPECT_NE(message_of([&] { region_from_mask(two_blob_mask(), o); }).find("the largest has 64"), std::string::npos);
}

TEST(RegionFromMask, LabelSelectsOnlyThatValue) {
  MaskOptions o;
  o.label = 3;
  const Segmentation s = region_from_mask(two_blob_mask(), o);
  ASSERT_EQ(s.components.size(), 1u);
  EXPECT_EQ(s.regions[0].size(), 8);
  o.label = 7;
  const std::string msg = message_of([&] { region_from_mask(two_blob_mask(), o); });
  EXPECT_NE(msg.find("label 7 is not present"), std::string::npos) << msg;
  EXPECT_NE(msg.find("0, 1, 3"), std::string::npos) << msg;
}

TEST(RegionFromMask, EmptyMaskIsAnInputError) {
  const ScalarVolume m(grid({5, 5, 5}), 0.0f);
  EXPECT_NE(message_of([&] { region_from_mask(m); }).find("no nonzero voxel"), std::string::npos);
}

TEST(RegionFromMask, ConnectivityDecidesWhetherDiagonalBlobsJoin) {
  ScalarVolume m(grid({8, 8, 8}), 0.0f);
  fill_box(m, {1, 1, 1}, {2, 2, 2}, 1);
  fill_box(m, {3, 3, 3}, {4, 4, 4}, 1);  // touches the first only at a corner
  MaskOptions o;
  o.choice.connectivity = 26;
  EXPECT_EQ(region_from_mask(m, o).components.size(), 1u);
  o.choice.connectivity = 6;
  EXPECT_EQ(region_from_mask(m, o).components.size(), 2u);
  o.choice.connectivity = 18;
  EXPECT_THROW(region_from_mask(m, o), InputError);
}

// Scan: soft tissue 40 HU with an air tube along x (the structure) and a separate air blob.
ScalarVolume tube_scan() {
  ScalarVolume s(grid({40, 20, 20}), 40.0f);
  fill_box(s, {5, 8, 8}, {34, 11, 11}, -1000);   // tube: 30x4x4 = 480 voxels
  fill_box(s, {20, 2, 2}, {23, 4, 4}, -990);     // blob: 4x3x3 = 36 voxels, not connected
  fill_box(s, {5, 9, 9}, {6, 10, 10}, -700);     // a partial-volume plug at the tube's end
  return s;
}

TEST(RegionFromSeed, ComponentHoldingTheSeed) {
  const ScalarVolume s = tube_scan();
  const Segmentation r = region_from_seed(s, {.lo = -1024, .hi = -900, .seed_ijk = {20, 9, 9}, .connectivity = 6});
  ASSERT_EQ(r.regions.size(), 1u);
  EXPECT_EQ(r.regions[0].size(), 480 - 8);
  EXPECT_EQ(r.selected[0].min_ijk, (Index3{5, 8, 8}));
  EXPECT_EQ(r.selected[0].max_ijk, (Index3{34, 11, 11}));
  EXPECT_FALSE(r.selected[0].touches_border);
  // A wider window takes the plug too.
  const Segmentation wide = region_from_seed(s, {.lo = -1024, .hi = -600, .seed_ijk = {20, 9, 9}});
  EXPECT_EQ(wide.regions[0].size(), 480);
  // Seeding the blob gives the blob.
  EXPECT_EQ(region_from_seed(s, {.lo = -1024, .hi = -900, .seed_ijk = {21, 3, 3}}).regions[0].size(), 36);
}

TEST(RegionFromSeed, CostFollowsTheComponent) {
  ScalarVolume s(grid({160, 160, 80}), 0.0f);  // 2M voxels
  fill_box(s, {10, 10, 10}, {14, 14, 14}, -1000);
  const Segmentation r = region_from_seed(s, {.lo = -1024, .hi = -900, .seed_ijk = {12, 12, 12}});
  EXPECT_EQ(r.regions[0].size(), 125);
  EXPECT_LE(r.voxels_tested, 27 * 125 + 1);
}

TEST(RegionFromSeed, SeedOutsideTheVolume) {
  const ScalarVolume s = tube_scan();
  const std::string msg = message_of([&] { region_from_seed(s, {.lo = -1024, .hi = -900, .seed_ijk = {40, 9, 9}}); });
  EXPECT_NE(msg.find("seed (40,9,9) lies outside the volume (dims 40x20x20"), std::string::npos) << msg;
  EXPECT_THROW(region_from_seed(s, {.lo = -1024, .hi = -900, .seed_ijk = {-1, 0, 0}}), InputError);
}

TEST(RegionFromSeed, SeedOutsideTheWindowSaysItsValue) {
  const ScalarVolume s = tube_scan();
  std::string msg = message_of([&] { region_from_seed(s, {.lo = -1024, .hi = -600, .seed_ijk = {0, 0, 0}}); });
  EXPECT_NE(msg.find("seed (0,0,0) has 40 HU, above the -600 HU upper threshold"), std::string::npos) << msg;
  msg = message_of([&] { region_from_seed(s, {.lo = -500, .hi = 50, .seed_ijk = {20, 9, 9}}); });
  EXPECT_NE(msg.find("has -1000 HU, below the -500 HU lower threshold"), std::string::npos) << msg;
}

TEST(RegionFromSeed, WindowSelectingNothing) {
  const ScalarVolume s = tube_scan();
  std::string msg = message_of([&] { region_from_seed(s, {.lo = 500, .hi = 900, .seed_ijk = {20, 9, 9}}); });
  EXPECT_NE(msg.find("selects no voxel"), std::string::npos) << msg;
  EXPECT_NE(msg.find("from -1000 to 40"), std::string::npos) << msg;
  msg = message_of([&] { region_from_seed(s, {.lo = 10, .hi = -10, .seed_ijk = {20, 9, 9}}); });
  EXPECT_NE(msg.find("is empty"), std::string::npos) << msg;
}

TEST(SeedFromMm, NearestVoxelOnAnObliqueGrid) {
  Geometry g = grid({10, 12, 8});
  const double a = 0.4;
  g.direction = {std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1};
  const Index3 ijk{7, 3, 5};
  const Vec3 p = g.index_to_mm({7.2, 2.8, 5.3});
  EXPECT_EQ(seed_ijk_from_mm(g, p), ijk);
  EXPECT_EQ(seed_ijk_from_mm(g, g.index_to_mm({-0.4, 0, 0})), (Index3{0, 0, 0}));
  const std::string msg = message_of([&] { seed_ijk_from_mm(g, g.index_to_mm({-0.6, 0, 0})); });
  EXPECT_NE(msg.find("outside the volume"), std::string::npos) << msg;
}

// Air around a body; inside: a large cavity and a small one; a cavity opening to the
// border (like the trachea leaving the scan) is dropped.
ScalarVolume body_scan() {
  ScalarVolume s(grid({30, 30, 20}), -1000.0f);
  fill_box(s, {3, 3, 3}, {26, 26, 16}, 30);         // body
  fill_box(s, {6, 6, 6}, {15, 15, 12}, -1000);      // big cavity: 10*10*7 = 700
  fill_box(s, {20, 20, 6}, {22, 22, 8}, -950);      // small cavity: 27
  fill_box(s, {18, 5, 0}, {20, 7, 10}, -1000);      // tube open to the scan border (k = 0)
  return s;
}

TEST(AutoLumen, LargestAirInsideTheBody) {
  const Segmentation s = auto_lumen(body_scan(), {});
  ASSERT_EQ(s.regions.size(), 1u);
  EXPECT_EQ(s.regions[0].size(), 700);
  EXPECT_EQ(s.selected[0].min_ijk, (Index3{6, 6, 6}));
  int64_t border = 0;
  for (const auto& c : s.components) border += c.touches_border;
  EXPECT_EQ(s.components.size(), 3u);  // outside air (with the open tube), big, small
  EXPECT_EQ(border, 1);
}

TEST(AutoLumen, AllComponentsAboveASize) {
  AutoLumenOptions o;
  o.choice.all_components = true;
  o.choice.min_component_voxels = 10;
  const Segmentation s = auto_lumen(body_scan(), o);
  ASSERT_EQ(s.regions.size(), 2u);
  EXPECT_EQ(s.regions[1].size(), 27);
  o.air_max = -980;  // the small cavity (-950 HU) is no longer air
  EXPECT_EQ(auto_lumen(body_scan(), o).regions.size(), 1u);
}

TEST(AutoLumen, NoAirInsideTheBodyIsAnInputError) {
  ScalarVolume s(grid({10, 10, 10}), -1000.0f);
  fill_box(s, {2, 2, 2}, {7, 7, 7}, 40);
  EXPECT_NE(message_of([&] { auto_lumen(s, {}); }).find("touches the scan border"), std::string::npos);
  const ScalarVolume tissue(grid({6, 6, 6}), 40.0f);
  EXPECT_NE(message_of([&] { auto_lumen(tissue, {}); }).find("no air voxel"), std::string::npos);
}

// ------------------------------------------------------------ real data

TEST(ChestCt, TracheaSeedGivesTheAirwayTreeNotTheLungs) {
  SKELNAV_REQUIRE_SHARED_DATA("lidc-idri-0314-chest-ct/dicom");
  const ScalarVolume ct = read_scan(testing::shared_data("lidc-idri-0314-chest-ct/dicom"));
  // docs/segmentation.md: seed in the trachea 14 mm below the top slice, window -1024:-950.
  const SeedOptions airway{.lo = -1024, .hi = -950, .seed_ijk = {240, 236, 260}, .connectivity = 26};
  const Segmentation s = region_from_seed(ct, airway);
  const ComponentReport& c = s.selected[0];
  // Airway-sized (tens of thousands of voxels, about 28 ml), not lung-sized (millions).
  EXPECT_GT(c.voxels, 20000);
  EXPECT_LT(c.voxels, 150000);
  // From the top of the scan (trachea leaves it) down through both main bronchi.
  EXPECT_EQ(c.max_ijk[2], 274);
  EXPECT_LT(c.min_ijk[2], 150);
  EXPECT_LT(c.min_ijk[0], 200);  // reaches into the right lung's bronchi (patient right = low i)...
  EXPECT_GT(c.max_ijk[0], 290);  // ...and the left's
  // The classic failure: a window reaching into the partial volume of the bronchial
  // walls leaks into the lung parenchyma (645,470 voxels at -900 HU, 26-connected).
  SeedOptions leaky = airway;
  leaky.hi = -900;
  EXPECT_GT(region_from_seed(ct, leaky).selected[0].voxels, 300000);
}

TEST(TotalSegmentator, ColonMaskHasThreeComponents) {
  SKELNAV_REQUIRE_SHARED_DATA("totalsegmentator-example/masks/colon.nii.gz");
  const ScalarVolume mask = read_scan(testing::shared_data("totalsegmentator-example/masks/colon.nii.gz"));
  const ScalarVolume ct = read_scan(testing::shared_data("totalsegmentator-example/ct.nii.gz"));
  EXPECT_TRUE(same_grid(mask.geometry, ct.geometry));
  EXPECT_EQ(mask.geometry.dims, (Index3{122, 101, 112}));
  const Segmentation s = region_from_mask(mask);
  ASSERT_EQ(s.components.size(), 3u);
  int64_t total = 0;
  for (const auto& c : s.components) total += c.voxels;
  EXPECT_EQ(total, 57888);
  EXPECT_EQ(s.regions[0].size(), s.selected[0].voxels);
  for (const auto& c : s.components) EXPECT_LE(c.voxels, s.selected[0].voxels);
}

}  // namespace
}  // namespace skelnav
