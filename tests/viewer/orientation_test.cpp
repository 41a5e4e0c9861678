// Pictures a person can read (issue 26, item 5): the skeleton preview in the radiological
// convention with R/L, A/P, S/I labels, at least 1200 px wide; a scan stored with direction
// (-1,-1,1) gives the same preview as its LPS twin; the overview's labels follow its eye.

#include <gtest/gtest.h>

#include "overview.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/render/radiological_axes.hpp"
#include "skelnav/render/skeleton_preview.hpp"

namespace skelnav {
namespace {

// An L-shaped tube in a small box: along +i at the bottom, then up +k; its skeleton is the
// voxel path along the axis (not computed: the same path in both storages).
struct LTube {
  Region region;
  std::vector<float> dfb;
  Skeleton skeleton;
};

LTube make_l_tube(bool mirrored) {
  Geometry g;
  g.dims = {40, 24, 36};
  g.spacing_mm = {1.0, 1.0, 1.5};
  g.origin_mm = {10, -20, 30};
  Geometry stored = g;
  if (mirrored) {  // the same physical voxels, stored with direction (-1,-1,1)
    stored.origin_mm = g.index_to_mm({39, 23, 0});
    stored.direction = {-1, 0, 0, 0, -1, 0, 0, 0, 1};
  }
  auto index_in = [&](int64_t i, int64_t j, int64_t k) -> Index3 {
    return mirrored ? Index3{39 - i, 23 - j, k} : Index3{i, j, k};
  };
  MaskVolume m(stored, 0);
  for (int64_t k = 0; k < 36; ++k)
    for (int64_t j = 0; j < 24; ++j)
      for (int64_t i = 0; i < 40; ++i) {
        const bool low = k >= 3 && k <= 9 && j >= 6 && j <= 17 && i >= 4 && i <= 34;   // along +i
        const bool rise = i >= 26 && i <= 34 && j >= 6 && j <= 17 && k >= 3 && k <= 32;  // up +k
        const bool pocket = i >= 4 && i <= 8 && j >= 2 && j <= 6 && k >= 5 && k <= 8;   // an asymmetric pocket
        if (low || rise || pocket) {
          const Index3 q = index_in(i, j, k);
          m.at(q[0], q[1], q[2]) = 1;
        }
      }
  LTube t;
  t.region = Region::from_mask(m);
  t.dfb = distance_from_boundary_mm(t.region);
  SkeletonPath p;
  for (int64_t i = 6; i <= 30; ++i) p.ijk.push_back(index_in(i, 12, 6));
  for (int64_t k = 7; k <= 30; ++k) p.ijk.push_back(index_in(30, 12, k));
  for (const Index3& q : p.ijk) p.xyz_mm.push_back(stored.index_to_mm(to_vec3(q)));
  t.skeleton.volume = stored;
  t.skeleton.paths.push_back(p);
  t.skeleton.source_ijk = p.ijk.back();
  t.skeleton.end_ijk = p.ijk.front();
  return t;
}

int64_t count(const Image& img, Rgba8 c) {
  int64_t n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgba8 p = img.at(x, y);
      n += p.r == c.r && p.g == c.g && p.b == c.b;
    }
  return n;
}

TEST(Preview, AMirroredDirectionMatrixGivesTheSamePictureAsItsTwin) {
  const LTube a = make_l_tube(false), b = make_l_tube(true);
  ASSERT_EQ(a.region.size(), b.region.size());
  const Image pa = render_skeleton_preview(a.region, a.dfb, a.skeleton);
  const Image pb = render_skeleton_preview(b.region, b.dfb, b.skeleton);
  ASSERT_EQ(pa.width, pb.width);
  ASSERT_EQ(pa.height, pb.height);
  EXPECT_GE(pa.width, 1200);
  EXPECT_EQ(pa.rgba, pb.rgba) << "the preview of the (-1,-1,1) scan is mirrored against its twin";
  // Labels (R/L A/P S/I) are drawn in their colour.
  EXPECT_GT(count(pa, {120, 230, 255, 255}), 100);
}

TEST(Preview, TheAxialViewHasThePatientsRightOnTheLeft) {
  // The L's rise is at high i (+x: the patient's left): in the axial view it lies on the right.
  const LTube a = make_l_tube(false);
  const RadiologicalView v = radiological_view(a.region.box_geometry(), StandardView::axial);
  EXPECT_EQ(v.column_axis, 0);
  EXPECT_FALSE(v.flip_columns);
  EXPECT_STREQ(v.left, "R");
  const RadiologicalView s = radiological_view(a.region.box_geometry(), StandardView::sagittal);
  EXPECT_EQ(s.column_axis, 1);
  EXPECT_EQ(s.row_axis, 2);
  EXPECT_TRUE(s.flip_rows);  // superior (high k) at the top
  Geometry m = a.region.box_geometry();
  m.direction = {-1, 0, 0, 0, -1, 0, 0, 0, 1};
  EXPECT_TRUE(radiological_view(m, StandardView::axial).flip_columns);
  EXPECT_TRUE(radiological_view(m, StandardView::axial).flip_rows);
  // A coronal acquisition (index k along -y): the axial view's rows come from k.
  Geometry c = a.region.box_geometry();
  c.direction = {1, 0, 0, 0, 0, -1, 0, 1, 0};
  const RadiologicalView cv = radiological_view(c, StandardView::axial);
  EXPECT_EQ(cv.depth_axis, 1);
  EXPECT_EQ(cv.row_axis, 2);
  EXPECT_TRUE(cv.flip_rows);
}

TEST(OverviewLabels, FollowTheEye) {
  CameraPose front;  // the overview's default: from the front, superior up
  front.view = {0, 1, 0};
  front.up = {0, 0, 1};
  const viewer::OverviewLabels l = viewer::overview_labels(front);
  EXPECT_STREQ(l.left, "R");  // radiological
  EXPECT_STREQ(l.right, "L");
  EXPECT_STREQ(l.top, "S");
  EXPECT_STREQ(l.bottom, "I");
  CameraPose above;  // from above, anterior up
  above.view = {0, 0, -1};
  above.up = {0, -1, 0};
  const viewer::OverviewLabels t = viewer::overview_labels(above);
  EXPECT_STREQ(t.top, "A");
  EXPECT_STREQ(t.right, "R");
}

}  // namespace
}  // namespace skelnav
