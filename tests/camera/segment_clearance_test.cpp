// clear_fraction / segment_is_clear against the analytic tube: a radial segment is cut
// where the DFB crosses the threshold, an axial one is clear; the cut point honours it.
#include "skelnav/camera/segment_clearance.hpp"

#include <gtest/gtest.h>

#include "camera_fixtures.hpp"

namespace skelnav {
namespace {

TEST(SegmentClearance, AxialSegmentIsClearRadialIsCutAtThreshold) {
  auto w = camtest::straight_tube();
  const Vec3 a{10, 0, 0};
  EXPECT_TRUE(segment_is_clear(w->region, w->dfb, a, {30, 0, 0}, 1.0));
  for (double threshold : {0.5, 1.0, 2.0, 3.0}) {
    const Vec3 b{10, 20, 0};   // far outside the tube (radius 5)
    const double t = clear_fraction(w->region, w->dfb, a, b, threshold);
    ASSERT_GT(t, 0.0);
    ASSERT_LT(t, 1.0);
    const Vec3 cut = a + (b - a) * t;
    const double f = sample_region_field_mm(w->region, w->dfb, cut);
    EXPECT_GE(f, threshold - 1e-6);
    EXPECT_NEAR(f, threshold, 0.05) << "threshold " << threshold;
    // The crossing is the first one: everything before the cut is above threshold.
    for (int i = 0; i <= 200; ++i) {
      const Vec3 p = a + (cut - a) * (i / 200.0);
      ASSERT_GE(sample_region_field_mm(w->region, w->dfb, p), threshold - 0.09) << i;
    }
  }
}

TEST(SegmentClearance, StartBelowThresholdGivesZeroAndZeroLengthSegments) {
  auto w = camtest::straight_tube();
  EXPECT_EQ(clear_fraction(w->region, w->dfb, {10, 20, 0}, {10, 0, 0}, 0.5), 0.0);   // starts outside
  EXPECT_EQ(clear_fraction(w->region, w->dfb, {10, 0, 0}, {10, 0, 0}, 0.5), 1.0);
  EXPECT_FALSE(segment_is_clear(w->region, w->dfb, {10, 0, 0}, {10, 0, 0}, 100.0));
}

TEST(SegmentClearance, ChordAcrossTheTorusHoleIsBlocked) {
  auto w = camtest::torus_tube();
  // From the arc at angle 0 to the arc at 180 degrees: straight through the hole.
  EXPECT_FALSE(segment_is_clear(w->region, w->dfb, {14, 0, 0}, {-14, 0, 0}, 0.5));
  const double t = clear_fraction(w->region, w->dfb, {14, 0, 0}, {-14, 0, 0}, 0.5);
  EXPECT_GT(t, 0.05);
  EXPECT_LT(t, 0.5);
}

}  // namespace
}  // namespace skelnav
