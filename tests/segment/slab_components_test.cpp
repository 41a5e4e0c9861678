// Components of a selection given slab by slab (SlabComponents, MaskRegionSlabs) against the
// whole-scan labelling (label_components, region_from_mask): the same reports and Regions for
// random masks, for slabs of 1 slice, 7 slices and the whole scan, in 6- and
// 26-connectivity; components that meet only across a slab face; the same errors.

#include "skelnav/segment/slab_components.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "skelnav/core/error.hpp"
#include "skelnav/segment/navigable_region.hpp"

namespace skelnav {
namespace {

Geometry grid(const Index3& dims) {
  Geometry g;
  g.dims = dims;
  g.spacing_mm = {0.5, 0.8, 2.0};
  g.origin_mm = {-3, 4, 10};
  return g;
}

void expect_same(const ComponentReport& a, const ComponentReport& b) {
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.voxels, b.voxels);
  EXPECT_EQ(a.min_ijk, b.min_ijk);
  EXPECT_EQ(a.max_ijk, b.max_ijk);
  EXPECT_EQ(a.first_ijk, b.first_ijk);
  EXPECT_EQ(a.touches_border, b.touches_border);
  EXPECT_EQ(a.volume_ml, b.volume_ml);
}

void expect_same(const Region& a, const Region& b) {
  EXPECT_EQ(a.box_min_ijk(), b.box_min_ijk());
  EXPECT_EQ(a.box_dims(), b.box_dims());
  EXPECT_EQ(a.box_indices(), b.box_indices());
  EXPECT_TRUE(same_grid(a.scan_geometry(), b.scan_geometry(), 0));
}

SlabComponents streamed(const Geometry& g, const std::vector<uint8_t>& on, int connectivity, int64_t slab) {
  SlabComponents c(g, connectivity);
  const int64_t slice = g.dims[0] * g.dims[1];
  for (int64_t k0 = 0; k0 < g.dims[2]; k0 += slab)
    c.add_slab(k0, std::min(slab, g.dims[2] - k0), on.data() + k0 * slice);
  return c;
}

class SlabComponentsTest : public ::testing::TestWithParam<std::tuple<int, double, int64_t>> {};

TEST_P(SlabComponentsTest, SameAsTheWholeScanLabelling) {
  const auto [connectivity, fill, slab] = GetParam();
  const Geometry g = grid({29, 11, 17});
  std::mt19937 rng(static_cast<unsigned>(connectivity * 1000 + fill * 100 + slab));
  std::bernoulli_distribution coin(fill);
  std::vector<uint8_t> on(static_cast<size_t>(g.voxel_count()));
  for (auto& v : on) v = coin(rng);
  const auto pred = [&](int64_t l) { return on[static_cast<size_t>(l)] != 0; };
  const std::vector<ComponentReport> want = label_components(g, pred, connectivity);
  const SlabComponents c = streamed(g, on, connectivity, slab);
  const std::vector<ComponentReport> got = c.components();
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < got.size(); ++i) expect_same(got[i], want[i]);
  // The Regions of the three largest.
  std::vector<size_t> order(want.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return want[a].voxels > want[b].voxels; });
  for (size_t n = 0; n < std::min<size_t>(3, order.size()); ++n) {
    const ComponentReport& w = want[order[n]];
    const FloodResult f = flood_component(g, pred, connectivity, w.first_ijk);
    expect_same(c.region_of(got[order[n]]), region_from_scan_indices(g, f.linear_indices));
  }
}

INSTANTIATE_TEST_SUITE_P(FillsSlabsConnectivity, SlabComponentsTest,
                         ::testing::Combine(::testing::Values(6, 26), ::testing::Values(0.2, 0.45, 0.7),
                                            ::testing::Values(int64_t{1}, int64_t{7}, int64_t{17})));

// Two blobs that meet only across the face between slices 6 and 7 (the first 7-slice slab's
// last face): by a face (one component in both connectivities), and by a corner only (one in
// 26-connectivity, two in 6).
TEST(SlabComponents, ComponentsMeetingOnlyAcrossASlabFace) {
  const Geometry g = grid({10, 10, 14});
  auto mask = [&](bool corner) {
    std::vector<uint8_t> on(static_cast<size_t>(g.voxel_count()), 0);
    for (int64_t k = 2; k <= 6; ++k) on[static_cast<size_t>(g.linear_index(3, 3, k))] = 1;
    const Index3 above = corner ? Index3{4, 4, 7} : Index3{3, 3, 7};
    for (int64_t k = above[2]; k <= 11; ++k) on[static_cast<size_t>(g.linear_index(above[0], above[1], k))] = 1;
    return on;
  };
  for (const int64_t slab : {int64_t{1}, int64_t{7}, int64_t{14}}) {
    EXPECT_EQ(streamed(g, mask(false), 6, slab).components().size(), 1u) << slab;
    EXPECT_EQ(streamed(g, mask(false), 26, slab).components().size(), 1u) << slab;
    EXPECT_EQ(streamed(g, mask(true), 6, slab).components().size(), 2u) << slab;
    EXPECT_EQ(streamed(g, mask(true), 26, slab).components().size(), 1u) << slab;
  }
}

// A U whose two legs join only in the last slab: labelled as one, its first voxel's label.
TEST(SlabComponents, LegsJoinedInALaterSlabAreOneComponent) {
  const Geometry g = grid({12, 5, 20});
  std::vector<uint8_t> on(static_cast<size_t>(g.voxel_count()), 0);
  for (int64_t k = 0; k < 19; ++k) {
    on[static_cast<size_t>(g.linear_index(2, 2, k))] = 1;
    on[static_cast<size_t>(g.linear_index(9, 2, k))] = 1;
  }
  for (int64_t i = 2; i <= 9; ++i) on[static_cast<size_t>(g.linear_index(i, 2, 19))] = 1;
  const std::vector<ComponentReport> c = streamed(g, on, 6, 4).components();
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].voxels, 2 * 19 + 8);
  EXPECT_EQ(c[0].first_ijk, (Index3{2, 2, 0}));
  EXPECT_TRUE(c[0].touches_border);
}

ScalarVolume random_labels(const Geometry& g, unsigned seed) {
  ScalarVolume v(g, 0.0f);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> pick(0, 9);
  for (float& x : v.voxels) {
    const int p = pick(rng);
    x = p < 5 ? 0.0f : p < 8 ? 1.0f : p < 9 ? 2.0f : std::numeric_limits<float>::quiet_NaN();
  }
  return v;
}

Segmentation streamed_mask(const ScalarVolume& v, const MaskOptions& options, int64_t slab) {
  MaskRegionSlabs m(v.geometry, options);
  const int64_t slice = v.geometry.dims[0] * v.geometry.dims[1];
  for (int64_t k0 = 0; k0 < v.geometry.dims[2]; k0 += slab)
    m.add_slab(k0, std::min(slab, v.geometry.dims[2] - k0), v.voxels.data() + k0 * slice);
  return m.finish();
}

void expect_same(const Segmentation& a, const Segmentation& b) {
  ASSERT_EQ(a.components.size(), b.components.size());
  for (size_t i = 0; i < a.components.size(); ++i) expect_same(a.components[i], b.components[i]);
  ASSERT_EQ(a.selected.size(), b.selected.size());
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (size_t i = 0; i < a.regions.size(); ++i) {
    expect_same(a.selected[i], b.selected[i]);
    expect_same(a.regions[i], b.regions[i]);
  }
}

TEST(MaskRegionSlabs, SameSegmentationAsRegionFromMask) {
  const ScalarVolume v = random_labels(grid({23, 14, 15}), 7);
  LabelVolume labels(v.geometry, 0);
  for (size_t i = 0; i < v.voxels.size(); ++i) labels.voxels[i] = std::isnan(v.voxels[i]) ? 3 : int64_t(v.voxels[i]);
  for (const int connectivity : {6, 26})
    for (const bool all : {false, true})
      for (const std::optional<int64_t> label : {std::optional<int64_t>{}, std::optional<int64_t>{2}}) {
        const MaskOptions o{label, {connectivity, all, 3}, "mask m.nrrd"};
        for (const int64_t slab : {int64_t{1}, int64_t{7}, int64_t{15}}) {
          SCOPED_TRACE(::testing::Message() << connectivity << " " << all << " " << label.has_value() << " " << slab);
          expect_same(streamed_mask(v, o, slab), region_from_mask(v, o));
          MaskRegionSlabs m(labels.geometry, o);
          const int64_t slice = v.geometry.dims[0] * v.geometry.dims[1];
          for (int64_t k0 = 0; k0 < v.geometry.dims[2]; k0 += slab)
            m.add_slab(k0, std::min(slab, v.geometry.dims[2] - k0), labels.voxels.data() + k0 * slice);
          expect_same(m.finish(), region_from_mask(labels, o));
        }
      }
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A file's 8- and 16-bit integers, tested as stored: region_from_mask's answer on their floats.
template <class T>
Segmentation streamed_stored(const ScalarVolume& v, const MaskOptions& options, int64_t slab) {
  std::vector<T> stored(v.voxels.size());
  for (size_t i = 0; i < stored.size(); ++i) stored[i] = static_cast<T>(std::isnan(v.voxels[i]) ? 0 : v.voxels[i]);
  MaskRegionSlabs m(v.geometry, options);
  const int64_t slice = v.geometry.dims[0] * v.geometry.dims[1];
  for (int64_t k0 = 0; k0 < v.geometry.dims[2]; k0 += slab)
    m.add_slab(k0, std::min(slab, v.geometry.dims[2] - k0), stored.data() + k0 * slice);
  return m.finish();
}

TEST(MaskRegionSlabs, StoredSmallIntegersGiveTheSameSegmentation) {
  ScalarVolume v = random_labels(grid({23, 14, 15}), 9);
  for (float& x : v.voxels)
    if (std::isnan(x)) x = 0;
  for (const std::optional<int64_t> label : {std::optional<int64_t>{}, std::optional<int64_t>{2}}) {
    const MaskOptions o{label, {26, true, 3}, "mask m.nrrd"};
    const Segmentation want = region_from_mask(v, o);
    expect_same(streamed_stored<uint8_t>(v, o, 4), want);
    expect_same(streamed_stored<int8_t>(v, o, 7), want);
    expect_same(streamed_stored<uint16_t>(v, o, 1), want);
    expect_same(streamed_stored<int16_t>(v, o, 15), want);
  }
  // A label no 8-bit value is (300 would wrap to 44 as a uint8): absent, with the values listed.
  const MaskOptions absent{int64_t{300}, {}, "mask m.nrrd"};
  EXPECT_EQ(message_of([&] { streamed_stored<uint8_t>(v, absent, 4); }),
            message_of([&] { region_from_mask(v, absent); }));
}

TEST(MaskRegionSlabs, SameErrorsAsRegionFromMask) {
  const ScalarVolume v = random_labels(grid({9, 8, 10}), 3);
  const ScalarVolume empty(v.geometry, 0.0f);
  const MaskOptions absent{int64_t{5}, {}, "mask m.nrrd"};
  const std::string want = message_of([&] { region_from_mask(v, absent); });
  EXPECT_NE(want.find("label 5 is not present in mask m.nrrd (values present: 0, 1, 2)"), std::string::npos) << want;
  EXPECT_EQ(message_of([&] { streamed_mask(v, absent, 3); }), want);
  const MaskOptions plain{{}, {}, "mask m.nrrd"};
  EXPECT_EQ(message_of([&] { streamed_mask(empty, plain, 4); }), message_of([&] { region_from_mask(empty, plain); }));
  const MaskOptions big{{}, {26, true, 100000}, "mask m.nrrd"};
  EXPECT_EQ(message_of([&] { streamed_mask(v, big, 4); }), message_of([&] { region_from_mask(v, big); }));
}

}  // namespace
}  // namespace skelnav

namespace skelnav {
namespace {

// A CT-like scan: a body (40 HU) in air, an air tube and pocket inside, air noise outside.
ScalarVolume ct_like(const Geometry& g, unsigned seed) {
  ScalarVolume v(g, -1000.0f);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(-60, 60);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const bool body = i > 1 && j > 1 && k > 1 && i < g.dims[0] - 2 && j < g.dims[1] - 2 && k < g.dims[2] - 2;
        const bool tube = (j == 5 || j == 6) && k > 3 && k < g.dims[2] - 4 && i > 3 && i < g.dims[0] - 4;
        const bool pocket = i >= 4 && i <= 6 && j >= 9 && j <= 11 && k >= 3 && k <= 5;
        v.at(i, j, k) = (body && !tube && !pocket ? 40.0f : -1000.0f) + noise(rng);
      }
  return v;
}

std::optional<Segmentation> streamed_scan(ScanRegionSlabs& m, const ScalarVolume& v, int64_t slab) {
  const int64_t slice = v.geometry.dims[0] * v.geometry.dims[1];
  for (int64_t k0 = 0; k0 < v.geometry.dims[2]; k0 += slab)
    m.add_slab(k0, std::min(slab, v.geometry.dims[2] - k0), v.voxels.data() + k0 * slice);
  return m.finish();
}

TEST(ScanRegionSlabs, SameAsAutoLumenAndRegionFromSeed) {
  const ScalarVolume v = ct_like(grid({21, 14, 16}), 5);
  for (const int connectivity : {6, 26})
    for (const int64_t slab : {int64_t{1}, int64_t{7}, int64_t{16}}) {
      SCOPED_TRACE(::testing::Message() << connectivity << " " << slab);
      for (const bool all : {false, true}) {
        AutoLumenOptions a;
        a.choice = {connectivity, all, 2};
        ScanRegionSlabs m(v.geometry, a);
        const std::optional<Segmentation> got = streamed_scan(m, v, slab);
        ASSERT_TRUE(got);
        expect_same(*got, auto_lumen(v, a));
      }
      SeedOptions s{-1100, -900, {8, 5, 7}, connectivity};
      ScanRegionSlabs m(v.geometry, s);
      const std::optional<Segmentation> got = streamed_scan(m, v, slab);
      ASSERT_TRUE(got);
      expect_same(*got, region_from_seed(v, s));
    }
}

TEST(ScanRegionSlabs, SameErrorsAsTheWholeScan) {
  const ScalarVolume v = ct_like(grid({21, 14, 16}), 6);
  const auto both = [&](const SeedOptions& s) {
    const std::string want = message_of([&] { region_from_seed(v, s); });
    EXPECT_NE(want, "(no error)");
    EXPECT_EQ(message_of([&] {
                ScanRegionSlabs m(v.geometry, s);
                streamed_scan(m, v, 3);
              }),
              want);
  };
  both({-1100, -900, {10, 10, 8}, 26});   // the seed in the body
  both({500, 900, {8, 5, 7}, 26});        // a window selecting nothing
  both({-900, -1100, {8, 5, 7}, 26});     // an empty window
  both({-1100, -900, {8, 50, 7}, 26});    // a seed outside the volume
  AutoLumenOptions a;
  a.air_max = -2000;  // no air
  const std::string want = message_of([&] { auto_lumen(v, a); });
  EXPECT_EQ(message_of([&] {
              ScanRegionSlabs m(v.geometry, a);
              streamed_scan(m, v, 3);
            }),
            want);
}

TEST(ScanRegionSlabs, NonFiniteVoxelsAskForTheWholeScan) {
  ScalarVolume v = ct_like(grid({12, 14, 10}), 7);
  v.at(3, 3, 3) = std::numeric_limits<float>::quiet_NaN();
  ScanRegionSlabs m(v.geometry, AutoLumenOptions{});
  EXPECT_FALSE(streamed_scan(m, v, 4));
}

}  // namespace
}  // namespace skelnav
