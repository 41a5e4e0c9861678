// The flight path: smoothed, equally spaced, and never nearer the wall than the
// voxel centerline it comes from.

#include "skelnav/skeleton/flight_path.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "skelnav/core/region_field.hpp"
#include "skelnav/skeleton/path_length.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "skeleton/tube_fixtures.hpp"

namespace skelnav {
namespace {

using testing::arc_polyline;
using testing::brute_force_dfb_mm;
using testing::distance_to_polyline;
using testing::rasterise_tubes;

double max_turn_rad(const std::vector<Vec3>& points, size_t stride) {
  double worst = 0;
  for (size_t i = stride; i + stride < points.size(); i += stride) {
    const Vec3 a = normalized(points[i] - points[i - stride]), b = normalized(points[i + stride] - points[i]);
    worst = std::max(worst, std::acos(std::clamp(dot(a, b), -1.0, 1.0)));
  }
  return worst;
}

// The lowest DFB along the voxel polyline (its segments sampled, not only its voxel centres:
// the trilinear field dips between two centres, and the flight path's anchors lie on the
// segments).
double lowest_dfb_along(const Region& region, const std::vector<float>& dfb, const std::vector<Vec3>& polyline) {
  double lowest = 1e9;
  for (size_t i = 0; i < polyline.size(); ++i)
    for (int t = 0; t < (i + 1 < polyline.size() ? 16 : 1); ++t) {
      const Vec3 p = i + 1 < polyline.size() ? polyline[i] + (polyline[i + 1] - polyline[i]) * (t / 16.0) : polyline[i];
      lowest = std::min<double>(lowest, sample_region_field_mm(region, dfb, p));
    }
  return lowest;
}

struct CurvedTube {
  Region region;
  std::vector<float> dfb;
  std::vector<Vec3> axis;
  SkeletonPath centerline;
};

CurvedTube curved_tube() {
  Geometry g;
  g.dims = {60, 60, 16};
  g.spacing_mm = {0.9, 0.9, 1.2};
  CurvedTube t;
  t.axis = arc_polyline(g.index_to_mm({30, 30, 8}), 20, 0.2, 4.2, 160);
  t.region = Region::from_mask(rasterise_tubes(g, {{t.axis, [](double f) { return 3.5 + 1.5 * std::sin(6 * f); }}}));
  t.dfb = brute_force_dfb_mm(t.region);
  t.centerline = skeletonize(t.region, t.dfb, {.levels = 0}).centerline();
  return t;
}

// On an oblique tube the voxel path is a staircase; the flight path is the smooth curve along
// it (as long as the centerline's smoothed length, not the staircase's), and still no nearer
// the wall than the voxel path is anywhere.
TEST(FlightPath, AnObliqueTubesFlightPathDoesNotFollowTheStaircase) {
  Geometry g;
  g.dims = {90, 60, 50};
  const Vec3 a{10, 10, 10}, b{80, 45, 38};
  const std::vector<Vec3> axis = testing::segment_polyline(a, b, 300);
  const Region region = Region::from_mask(rasterise_tubes(g, {{axis, [](double) { return 5.0; }}}));
  const std::vector<float> dfb = brute_force_dfb_mm(region);
  const SkeletonPath centerline = skeletonize(region, dfb, {.levels = 0}).centerline();
  const FlightPath path = make_flight_path(centerline, region, dfb);
  EXPECT_GT(centerline.length_mm(), 1.06 * path.length_mm());
  EXPECT_NEAR(path.length_mm(), smoothed_length_mm(centerline), 0.02 * path.length_mm());
  const double voxel_path_min = lowest_dfb_along(region, dfb, centerline.xyz_mm);
  for (const double r : path.radius_mm) EXPECT_GE(r, voxel_path_min - 1e-6);
}

TEST(FlightPath, IsEquallySpacedSmoothAndNoNearerTheWall) {
  const CurvedTube t = curved_tube();
  const FlightPath path = make_flight_path(t.centerline, t.region, t.dfb);
  ASSERT_GT(path.points_mm.size(), 20u);
  const double step = 0.45;  // half the smallest spacing
  EXPECT_DOUBLE_EQ(path.step_mm, step);
  for (size_t i = 1; i < path.points_mm.size(); ++i) {
    const double seg = distance(path.points_mm[i - 1], path.points_mm[i]);
    EXPECT_LE(seg, step * 1.05) << i;
    EXPECT_NEAR(path.arc_mm[i] - path.arc_mm[i - 1], seg, 1e-9);
  }
  // Never nearer the wall than the voxel path: compare with the DFB at the nearest
  // point of the voxel polyline (the anchor it was pulled toward lies next to it).
  const double voxel_path_min = lowest_dfb_along(t.region, t.dfb, t.centerline.xyz_mm);
  double flight_min = 1e9;
  for (size_t i = 0; i < path.points_mm.size(); ++i) {
    const float dfb = sample_region_field_mm(t.region, t.dfb, path.points_mm[i]);
    EXPECT_GT(dfb, 0.0f);
    EXPECT_NEAR(path.radius_mm[i], dfb, 1e-6);
    flight_min = std::min<double>(flight_min, dfb);
  }
  EXPECT_GE(flight_min, voxel_path_min - 1e-6);
  // Smoother than the voxel path: smaller turns over the same arc length.
  EXPECT_LT(max_turn_rad(path.points_mm, 4), max_turn_rad(t.centerline.xyz_mm, 2));
  // And at least as close to the analytic axis on average.
  double voxel_offset = 0, flight_offset = 0;
  for (const Vec3& p : t.centerline.xyz_mm) voxel_offset += distance_to_polyline(p, t.axis);
  for (const Vec3& p : path.points_mm) flight_offset += distance_to_polyline(p, t.axis);
  EXPECT_LE(flight_offset / path.points_mm.size(), voxel_offset / t.centerline.xyz_mm.size() + 0.05);
  // DFS runs from the end (largest) to the source (0) like the centerline.
  EXPECT_NEAR(path.dfs_mm.front(), t.centerline.dfs_mm.front(), 1e-6);
  EXPECT_NEAR(path.dfs_mm.back(), 0.0, 1e-6);
}

TEST(FlightPath, AccessorsInterpolateAndClamp) {
  const CurvedTube t = curved_tube();
  const FlightPath path = make_flight_path(t.centerline, t.region, t.dfb);
  EXPECT_EQ(path.point_at(-5), path.points_mm.front());
  EXPECT_EQ(path.point_at(path.length_mm() + 5), path.points_mm.back());
  const double s = path.arc_mm[10] * 0.5 + path.arc_mm[11] * 0.5;
  EXPECT_NEAR(distance(path.point_at(s), (path.points_mm[10] + path.points_mm[11]) * 0.5), 0, 1e-9);
  EXPECT_NEAR(norm(path.tangent_at(s)), 1.0, 1e-9);
  EXPECT_NEAR(path.nearest_arc_mm(path.points_mm[37]), path.arc_mm[37], 1e-12);
}

TEST(FlightPath, SinglePointPathGivesOneSample) {
  const CurvedTube t = curved_tube();
  SkeletonPath one = t.centerline;
  one.ijk.resize(1);
  one.xyz_mm.resize(1);
  one.radius_mm.resize(1);
  one.dfs_mm.resize(1);
  const FlightPath path = make_flight_path(one, t.region, t.dfb);
  ASSERT_EQ(path.points_mm.size(), 1u);
  EXPECT_EQ(path.length_mm(), 0.0);
}

}  // namespace
}  // namespace skelnav
