// The length of a skeleton path without its staircase, against analytic lines, arcs and a
// skeletonized oblique tube.

#include "skelnav/skeleton/path_length.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "skelnav/skeleton/skeletonize.hpp"
#include "skelnav/skeleton/smooth_polyline.hpp"
#include "skeleton/tube_fixtures.hpp"

namespace skelnav {
namespace {

using testing::brute_force_dfb_mm;
using testing::rasterise_tubes;
using testing::segment_polyline;

// The voxel centres of a 26-connected digital line: one voxel a step along the dominant axis,
// the others rounded (so consecutive points differ by at most 1 along each axis).
SkeletonPath digital_line(const Vec3& direction, int steps, const Vec3& spacing_mm) {
  const double dominant = std::max({std::abs(direction.x), std::abs(direction.y), std::abs(direction.z)});
  SkeletonPath path;
  for (int s = 0; s <= steps; ++s) {
    const Vec3 ijk = direction * (s / dominant);
    const Index3 v{std::llround(ijk.x), std::llround(ijk.y), std::llround(ijk.z)};
    path.ijk.push_back(v);
    path.xyz_mm.push_back({v[0] * spacing_mm.x, v[1] * spacing_mm.y, v[2] * spacing_mm.z});
  }
  return path;
}

double chord_mm(const SkeletonPath& p) { return distance(p.xyz_mm.front(), p.xyz_mm.back()); }

TEST(PathLength, AnObliqueDigitalLineMeasuresAsTheLineNotItsStaircase) {
  for (const Vec3& spacing : {Vec3{1, 1, 1}, Vec3{0.7, 0.7, 2.5}}) {
    const SkeletonPath line = digital_line({1, 0.4, 0.2}, 150, spacing);
    const double truth = chord_mm(line);
    // The staircase is several per cent longer than the line...
    EXPECT_GT(line.length_mm(), 1.05 * truth) << spacing.z;
    // ...its smoothed length is the line's.
    EXPECT_NEAR(smoothed_length_mm(line), truth, 0.01 * truth) << spacing.z;
  }
}

TEST(PathLength, ADigitalArcKeepsItsLength) {
  // A quarter circle of radius 40 voxels, traced as a 26-connected voxel path.
  const double radius = 40;
  SkeletonPath arc;
  for (int s = 0; s <= 4000; ++s) {
    const double a = 0.5 * M_PI * s / 4000;
    const Index3 v{std::llround(radius * std::cos(a)), std::llround(radius * std::sin(a)), 0};
    if (!arc.ijk.empty() && arc.ijk.back() == v) continue;
    arc.ijk.push_back(v);
    arc.xyz_mm.push_back({double(v[0]), double(v[1]), 0});
  }
  const double truth = 0.5 * M_PI * radius;
  EXPECT_GT(arc.length_mm(), 1.04 * truth);
  EXPECT_NEAR(smoothed_length_mm(arc), truth, 0.015 * truth);
}

TEST(PathLength, DegeneratePathsAndHeldEnds) {
  SkeletonPath empty;
  EXPECT_EQ(smoothed_length_mm(empty), 0.0);
  SkeletonPath one;
  one.xyz_mm = {{1, 2, 3}};
  EXPECT_EQ(smoothed_length_mm(one), 0.0);
  SkeletonPath two;
  two.xyz_mm = {{0, 0, 0}, {1, 1, 0}};
  EXPECT_DOUBLE_EQ(smoothed_length_mm(two), std::sqrt(2.0));
  // Smoothing holds both ends and leaves equally spaced collinear points where they are.
  const std::vector<Vec3> straight = segment_polyline({0, 0, 0}, {10, 5, 2}, 20);
  const std::vector<Vec3> smooth = smooth_gaussian(straight, 1.0, 2.0);
  ASSERT_EQ(smooth.size(), straight.size());
  for (size_t i = 0; i < straight.size(); ++i) EXPECT_LT(distance(smooth[i], straight[i]), 1e-9) << i;
  const SkeletonPath line = digital_line({1, 0.45, 0.3}, 60, {1, 1, 1});
  const std::vector<Vec3> held = smooth_gaussian(line.xyz_mm, 1.0, kLengthSmoothingPoints);
  EXPECT_EQ(held.front(), line.xyz_mm.front());
  EXPECT_EQ(held.back(), line.xyz_mm.back());
}

TEST(PathLength, TheSkeletonOfAnObliqueTubeMeasuresAsItsAxis) {
  // A tube of radius 5 mm with round ends (every point within 5 mm of the segment a-b) along
  // an oblique axis, 1 mm voxels: its centerline runs along the axis from the centre of one
  // end's half ball to the other's, |b - a|.
  Geometry g;
  g.dims = {110, 70, 60};
  const Vec3 a{10, 10, 10}, b{100, 50, 48};
  const double radius = 5;
  const std::vector<Vec3> axis = segment_polyline(a, b, 400);
  const Region region = Region::from_mask(rasterise_tubes(g, {{axis, [&](double) { return radius; }}}));
  const std::vector<float> dfb = brute_force_dfb_mm(region);
  const SkeletonPath centerline = skeletonize(region, dfb, {.levels = 0}).centerline();
  const double truth = distance(a, b);
  EXPECT_GT(centerline.length_mm(), 1.05 * truth);  // the staircase
  EXPECT_NEAR(smoothed_length_mm(centerline), truth, 0.02 * truth);
}

}  // namespace
}  // namespace skelnav
