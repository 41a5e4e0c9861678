// label_extents, label_region, nonzero_region against region_from_mask / Region::from_mask of
// the whole volume: random label volumes (blobs of several components, touching labels), every
// voxel type, x-fastest and C-ordered (k fastest) views, 6- and 26-connectivity, all components.

#include "skelnav/segment/label_regions.hpp"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "skelnav/core/error.hpp"

namespace skelnav {
namespace {

// Labels 1..labels as random blobs (clusters of small boxes), so each label has several
// components and neighbours it touches.
LabelVolume random_labels(const Index3& dims, int labels, unsigned seed) {
  Geometry g;
  g.dims = dims;
  g.spacing_mm = {0.8, 1.0, 1.7};
  g.origin_mm = {-10, 5, 2};
  LabelVolume v(g, 0);
  std::mt19937 rng(seed);
  for (int l = 1; l <= labels; ++l)
    for (int b = 0; b < 4; ++b) {
      Index3 lo, size;
      for (int a = 0; a < 3; ++a) {
        size[a] = 1 + static_cast<int64_t>(rng() % 4);
        lo[a] = static_cast<int64_t>(rng() % static_cast<unsigned>(dims[a] - size[a] + 1));
      }
      for (int64_t k = lo[2]; k < lo[2] + size[2]; ++k)
        for (int64_t j = lo[1]; j < lo[1] + size[1]; ++j)
          for (int64_t i = lo[0]; i < lo[0] + size[0]; ++i) v.at(i, j, k) = l;
    }
  return v;
}

void expect_same_regions(const Segmentation& a, const Segmentation& b) {
  ASSERT_EQ(a.regions.size(), b.regions.size());
  for (size_t r = 0; r < a.regions.size(); ++r) {
    EXPECT_EQ(a.regions[r].box_min_ijk(), b.regions[r].box_min_ijk());
    EXPECT_EQ(a.regions[r].box_dims(), b.regions[r].box_dims());
    EXPECT_EQ(a.regions[r].box_indices(), b.regions[r].box_indices());
    EXPECT_EQ(a.selected[r].label, b.selected[r].label);
    EXPECT_EQ(a.selected[r].first_ijk, b.selected[r].first_ijk);
  }
  ASSERT_EQ(a.components.size(), b.components.size());
  for (size_t c = 0; c < a.components.size(); ++c) {
    EXPECT_EQ(a.components[c].voxels, b.components[c].voxels);
    EXPECT_EQ(a.components[c].min_ijk, b.components[c].min_ijk);
    EXPECT_EQ(a.components[c].max_ijk, b.components[c].max_ijk);
    EXPECT_EQ(a.components[c].touches_border, b.components[c].touches_border);
  }
}

// The volume as voxels of type T in C order (k fastest), with the view's strides saying so.
template <class T>
std::vector<T> c_ordered(const LabelVolume& v) {
  const Index3& d = v.geometry.dims;
  std::vector<T> out(static_cast<size_t>(v.geometry.voxel_count()));
  for (int64_t i = 0; i < d[0]; ++i)
    for (int64_t j = 0; j < d[1]; ++j)
      for (int64_t k = 0; k < d[2]; ++k) out[static_cast<size_t>(k + d[2] * (j + d[1] * i))] = static_cast<T>(v.at(i, j, k));
  return out;
}

TEST(LabelRegions, EveryLabelAsRegionFromMaskOfTheWholeVolume) {
  const LabelVolume v = random_labels({19, 14, 11}, 12, 7);
  const LabelVolumeView x_fastest{v.voxels.data(), LabelType::kInt64, v.geometry, {0, 0, 0}};
  const std::vector<uint16_t> c = c_ordered<uint16_t>(v);
  const Index3& d = v.geometry.dims;
  const LabelVolumeView c_view{c.data(), LabelType::kUint16, v.geometry, {d[1] * d[2], d[2], 1}};
  const std::vector<LabelExtent> extents = label_extents(x_fastest);
  ASSERT_EQ(extents.size(), 12u);
  const std::vector<LabelVoxels> x_runs = label_voxels(x_fastest), c_runs = label_voxels(c_view);
  ASSERT_EQ(x_runs.size(), extents.size());
  ASSERT_EQ(c_runs.size(), extents.size());
  {
    RunContext two;
    two.threads = 2;
    const std::vector<LabelVoxels> threaded = label_voxels(c_view, two);  // slabs merged in order
    ASSERT_EQ(threaded.size(), c_runs.size());
    for (size_t l = 0; l < threaded.size(); ++l) {
      EXPECT_EQ(threaded[l].extent.voxels, c_runs[l].extent.voxels);
      EXPECT_EQ(threaded[l].extent.min_ijk, c_runs[l].extent.min_ijk);
      EXPECT_EQ(threaded[l].extent.max_ijk, c_runs[l].extent.max_ijk);
      ASSERT_EQ(threaded[l].runs.size(), c_runs[l].runs.size());
      for (size_t r = 0; r < threaded[l].runs.size(); ++r) {
        EXPECT_EQ(threaded[l].runs[r].first, c_runs[l].runs[r].first);
        EXPECT_EQ(threaded[l].runs[r].length, c_runs[l].runs[r].length);
      }
    }
  }
  for (size_t l = 0; l < extents.size(); ++l) {
    const LabelExtent& e = extents[l];
    for (const LabelVoxels* lv : {&x_runs[l], &c_runs[l]}) {
      EXPECT_EQ(lv->extent.label, e.label);
      EXPECT_EQ(lv->extent.voxels, e.voxels);
      EXPECT_EQ(lv->extent.min_ijk, e.min_ijk);
      EXPECT_EQ(lv->extent.max_ijk, e.max_ijk);
    }
    int64_t count = 0;
    for (const int64_t x : v.voxels) count += x == e.label;
    EXPECT_EQ(e.voxels, count);
    for (const int connectivity : {6, 26})
      for (const bool all : {false, true}) {
        MaskOptions o;
        o.label = e.label;
        o.choice = {connectivity, all, 2};
        Segmentation whole;
        try {
          whole = region_from_mask(v, o);
        } catch (const InputError&) {
          EXPECT_THROW(label_region(x_fastest, e, o), InputError);  // (no component of 2 voxels)
          EXPECT_THROW(label_region(c_view, c_runs[l], o), InputError);
          continue;
        }
        SCOPED_TRACE("label " + std::to_string(e.label) + ", connectivity " + std::to_string(connectivity));
        expect_same_regions(label_region(x_fastest, e, o), whole);
        expect_same_regions(label_region(c_view, e, o), whole);
        expect_same_regions(label_region(x_fastest, x_runs[l], o), whole);
        expect_same_regions(label_region(c_view, c_runs[l], o), whole);
      }
  }
  EXPECT_EQ(label_extents(c_view).size(), extents.size());
}

TEST(LabelRegions, NonzeroVoxelsAndTypes) {
  const LabelVolume v = random_labels({13, 9, 10}, 5, 3);
  MaskVolume mask(v.geometry, 0);
  for (size_t i = 0; i < v.voxels.size(); ++i) mask.voxels[i] = v.voxels[i] != 0;
  const Region expected = Region::from_mask(mask);
  const std::vector<int8_t> s8 = c_ordered<int8_t>(v);
  const std::vector<uint32_t> u32 = c_ordered<uint32_t>(v);
  const Index3& d = v.geometry.dims;
  const std::array<int64_t, 3> c_strides{d[1] * d[2], d[2], 1};
  for (const LabelVolumeView& view : {LabelVolumeView{s8.data(), LabelType::kInt8, v.geometry, c_strides},
                                      LabelVolumeView{u32.data(), LabelType::kUint32, v.geometry, c_strides},
                                      LabelVolumeView{v.voxels.data(), LabelType::kInt64, v.geometry, {0, 0, 0}}}) {
    const Region r = nonzero_region(view);
    EXPECT_EQ(r.box_min_ijk(), expected.box_min_ijk());
    EXPECT_EQ(r.box_dims(), expected.box_dims());
    EXPECT_EQ(r.box_indices(), expected.box_indices());
    MaskOptions o;
    expect_same_regions(label_region(view, nonzero_extent(view), o), region_from_mask(v, o));
  }
}

TEST(LabelRegions, EmptyVolume) {
  Geometry g;
  g.dims = {4, 5, 6};
  const std::vector<uint8_t> zeros(120, 0);
  const LabelVolumeView view{zeros.data(), LabelType::kUint8, g, {0, 0, 0}};
  EXPECT_TRUE(label_extents(view).empty());
  EXPECT_EQ(nonzero_extent(view).voxels, 0);
  EXPECT_TRUE(nonzero_region(view).empty());
  MaskOptions o;
  o.name = "the mask";
  try {
    label_region(view, nonzero_extent(view), o);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the mask has no nonzero voxel"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace skelnav
