// Coverage on a straight closed tube: near 100% with a fly-through both ways, less one way,
// and less again with a narrower field of view; missed patches where the camera never looks.

#include "skelnav/render/coverage.hpp"

#include <gtest/gtest.h>

#include <cstdio>

#include "render_fixtures.hpp"
#include "skelnav/core/error.hpp"

namespace skelnav {
namespace {

std::vector<CameraPose> fly(const test::TubeScene& s, double x0, double x1, double step, double fov, bool forward) {
  std::vector<CameraPose> poses;
  for (double x = x0; x <= x1 + 1e-9; x += step) {
    CameraPose p;
    p.position_mm = s.axis_point_mm + Vec3{forward ? x : x1 - (x - x0), 0, 0};
    p.view = {forward ? 1.0 : -1.0, 0, 0};
    p.up = {0, 0, 1};
    p.fov_deg = fov;
    poses.push_back(p);
  }
  return poses;
}

TEST(Coverage, WallFacesOfATubeHaveTheRightArea) {
  const auto s = test::make_tube_scene(40, 20, {1, 1, 2}, 6.0);
  const WallSurface w = extract_wall_surface(s.region);
  ASSERT_GT(w.size(), 0);
  // Every face separates a region voxel from a non-region voxel; the normal points inward.
  for (int64_t i = 0; i < w.size(); ++i) {
    const Vec3 inside = s.region.mm_of(w.voxel[static_cast<size_t>(i)]);
    EXPECT_GT(dot(w.normal[static_cast<size_t>(i)], inside - w.centre_mm[static_cast<size_t>(i)]), 0);
  }
  double sum = 0;
  for (float a : w.area_mm2) sum += a;
  EXPECT_NEAR(sum, w.total_area_mm2, 1e-6 * sum);
}

TEST(Coverage, WallAreaIsCorrectedForTheStaircaseWithTheDfb) {
  // A tube of radius 12 mm along x on 1 mm voxels (x = 2..97: 96 mm) with flat caps: its
  // voxel faces add up to about 4/pi of its lateral area; corrected by the DFB's normals
  // they come within a few per cent.
  const auto s = test::make_tube_scene(100, 28, {1, 1, 1}, 12.0, 2);
  const double pi = 3.14159265358979323846;
  const double analytic = 2 * pi * 12.0 * 96.0 + 2 * pi * 12.0 * 12.0;
  const WallSurface faces = extract_wall_surface(s.region);
  const WallSurface corrected = extract_wall_surface(s.region, s.dfb_mm);
  ASSERT_EQ(faces.size(), corrected.size());
  EXPECT_GT(faces.total_area_mm2, 1.2 * analytic);
  EXPECT_NEAR(corrected.total_area_mm2, analytic, 0.07 * analytic);
  std::printf("[coverage] tube r = 12 mm: faces %.0f mm^2, corrected %.0f mm^2, analytic %.0f mm^2\n",
              faces.total_area_mm2, corrected.total_area_mm2, analytic);
  // Flat caps keep their faces' area: the faces of the cap at x = 2 whose voxel is off the rim.
  for (int64_t f = 0; f < corrected.size(); ++f) {
    const auto i = static_cast<size_t>(f);
    const Index3 v = s.region.box_ijk_of(corrected.voxel[i]);
    const Vec3 c = s.region.box_geometry().index_to_mm(to_vec3(v)) - s.axis_point_mm;
    if (corrected.side[i] == 0 && c.y * c.y + c.z * c.z < 6.0 * 6.0) {
      EXPECT_NEAR(corrected.area_mm2[i], 1.0, 1e-3);
    }
  }
  EXPECT_THROW(extract_wall_surface(s.region, std::vector<float>(3, 1.0f)), InputError);
}

TEST(Coverage, StraightTubeNearFullBothWaysAndLessWithANarrowView) {
  const auto s = test::make_tube_scene(124, 28, {1, 1, 1}, 10.0, 2);
  const WallSurface w = extract_wall_surface(s.region);
  // The lumen spans x = 2..121 (index); the camera flies from x = 4 to 119 mm along the axis.
  const auto ante = fly(s, 4, 119, 3, 90, true);
  const auto retro = fly(s, 4, 119, 3, 90, false);
  CoverageOptions o;
  o.depth_width = o.depth_height = 64;
  RunContext one, two;
  one.threads = 1;
  two.threads = 2;
  const auto seen_a = seen_faces(w, s.region, s.dfb_mm, ante, o, one);
  EXPECT_EQ(seen_a, seen_faces(w, s.region, s.dfb_mm, ante, o, two));
  const auto seen_r = seen_faces(w, s.region, s.dfb_mm, retro, o, two);
  std::vector<uint8_t> both(seen_a.size());
  for (size_t i = 0; i < both.size(); ++i) both[i] = seen_a[i] | seen_r[i];
  const auto sa = summarize_coverage(w, s.region, seen_a, 5.0);
  const auto sr = summarize_coverage(w, s.region, seen_r, 5.0);
  const auto sb = summarize_coverage(w, s.region, both, 5.0);
  EXPECT_GT(sb.percent_seen, 98.0);
  EXPECT_GT(sa.percent_seen, 80.0);
  EXPECT_LT(sa.percent_seen, sb.percent_seen);
  EXPECT_NEAR(sa.percent_seen, sr.percent_seen, 3.0);  // symmetric tube
  // One way, the wall beside the first frame and the start cap are missed: one patch there.
  ASSERT_FALSE(sa.missed.empty());
  EXPECT_LT(sa.missed[0].centroid_mm.x - s.axis_point_mm.x, 20.0);
  // The patch's point on the wall is one of its unseen faces; the centroid of a patch that
  // wraps around the tube lies off the wall.
  bool on_an_unseen_face = false;
  for (int64_t f = 0; f < w.size(); ++f)
    on_an_unseen_face |= !seen_a[static_cast<size_t>(f)] && w.centre_mm[static_cast<size_t>(f)] == sa.missed[0].on_wall_mm;
  EXPECT_TRUE(on_an_unseen_face);
  // A narrower field of view sees less of the wall.
  const auto narrow = fly(s, 4, 119, 3, 30, true);
  const auto sn = summarize_coverage(w, s.region, seen_faces(w, s.region, s.dfb_mm, narrow, o), 5.0);
  EXPECT_LT(sn.percent_seen, sa.percent_seen - 5.0);
  // Patch DFS from the nearest path point.
  std::vector<Vec3> pts;
  std::vector<double> dfs;
  for (const CameraPose& p : ante) {
    pts.push_back(p.position_mm);
    dfs.push_back(p.position_mm.x - ante[0].position_mm.x);
  }
  const auto sd = summarize_coverage(w, s.region, seen_a, 5.0, pts, dfs);
  ASSERT_FALSE(sd.missed.empty());
  EXPECT_GE(sd.missed[0].dfs_mm, 0.0);
  EXPECT_LT(sd.missed[0].dfs_mm, 20.0);
}

TEST(Coverage, ACameraOutsideTheRegionSeesNothing) {
  const auto s = test::make_tube_scene(40, 24, {1, 1, 1}, 8.0);
  const WallSurface w = extract_wall_surface(s.region);
  CameraPose p;
  p.position_mm = s.axis_point_mm + Vec3{20, 11, 0};  // in the tissue
  const auto seen = seen_faces(w, s.region, s.dfb_mm, std::span<const CameraPose>(&p, 1), {});
  EXPECT_EQ(summarize_coverage(w, s.region, seen, 1.0).seen_area_mm2, 0.0);
}

}  // namespace
}  // namespace skelnav
