#pragma once
// How close points (a centerline, a flight path) keep to a phantom's analytic axis, and the
// best a voxel path can do (the floor): the scores of docs/accuracy.md's centerline table,
// shared by the benchmark (bench/accuracy/centerline_offsets.cpp) and the tests.
//
// All distances are in mm, to the axis polyline (nearest point on its segments). Points
// within `trim_mm` of either end of the axis are left out where a function says so: there
// a path turns into its end, which end_placement scores instead. Cost: O(points x axis
// points / 5) (the axis is thinned to about every 5th point; its segments then deviate from
// an arc of radius >= 10 mm by < 0.01 mm).

#include <vector>

#include "skelnav/core/geometry.hpp"
#include "skelnav/core/vec3.hpp"
#include "skelnav/phantom/phantom.hpp"

namespace skelnav {

struct AxisScores {
  double floor_mm = 0;       // mean distance of the voxel centres the axis passes through (trimmed)
  double mean_mm = 0;        // mean distance of the points (trimmed)
  double p95_mm = 0;         // 95th percentile of the points' distances (every point)
  double axis_near = 0;      // fraction of axis points (trimmed) within `near_mm` of a point
  double mean_over_floor() const { return floor_mm > 0 ? mean_mm / floor_mm : 0; }
};

/// Scores `points_mm` against `axis` on `grid`. near_mm: the radius of "axis_near".
AxisScores score_against_axis(const std::vector<Vec3>& points_mm, const PhantomCurve& axis, const Geometry& grid,
                              double trim_mm, double near_mm);

/// Distance (mm) from p to the axis polyline.
double distance_to_axis(const Vec3& p, const PhantomCurve& axis);

}  // namespace skelnav
