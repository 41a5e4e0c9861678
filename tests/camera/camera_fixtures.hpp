#pragma once
// Small analytic worlds for the camera tests: a tube around a polyline axis (straight,
// a 270-degree torus arc, a Y), its region, its DFB (distance_from_boundary_mm) and a
// flight path built by hand from the analytic axis (equal arc samples, DFS decreasing
// toward the far end, so "toward the source" is increasing arc).

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "skelnav/camera/camera_model.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/core/region_field.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/skeleton/flight_path.hpp"

namespace skelnav::camtest {

inline double point_segment_distance(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double dd = dot(d, d);
  const double t = dd > 0 ? std::clamp(dot(p - a, d) / dd, 0.0, 1.0) : 0.0;
  return distance(p, a + d * t);
}

inline double point_polyline_distance(const Vec3& p, const std::vector<Vec3>& line) {
  if (line.size() == 1) return distance(p, line[0]);
  double best = 1e300;
  for (size_t i = 1; i < line.size(); ++i) best = std::min(best, point_segment_distance(p, line[i - 1], line[i]));
  return best;
}

/// A world that owns its data (keep it in a unique_ptr: CameraWorld refers into it).
struct TubeWorld {
  Region region;
  std::vector<float> dfb;
  FlightPath path;
  std::vector<std::vector<Vec3>> axes;   // analytic axes (mm)
  double radius_mm = 0;
  CameraWorld world() const { return {region, dfb, path}; }
};

/// Tube of radius_mm around the union of polylines `axes` on a grid of `spacing`, with the
/// flight path along axes[0] (resampled at step_mm).
inline std::unique_ptr<TubeWorld> make_tube_world(const std::vector<std::vector<Vec3>>& axes, double radius_mm,
                                                   const Vec3& spacing = {1, 1, 1}, double step_mm = 0.5) {
  auto w = std::make_unique<TubeWorld>();
  w->axes = axes;
  w->radius_mm = radius_mm;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& axis : axes)
    for (const Vec3& p : axis)
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
  Geometry g;
  g.spacing_mm = spacing;
  for (int a = 0; a < 3; ++a) {
    g.origin_mm[a] = lo[a] - radius_mm - 2 * spacing[a];
    g.dims[a] = static_cast<int64_t>(std::ceil((hi[a] - lo[a] + 2 * radius_mm + 4 * spacing[a]) / spacing[a])) + 1;
  }
  MaskVolume mask(g, 0);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const Vec3 p = g.index_to_mm(Vec3{double(i), double(j), double(k)});
        for (const auto& axis : axes)
          if (point_polyline_distance(p, axis) <= radius_mm) {
            mask.at(i, j, k) = 1;
            break;
          }
      }
  w->region = Region::from_mask(mask);
  w->dfb = distance_from_boundary_mm(w->region);
  // Flight path: axes[0] resampled at equal arc length.
  const auto& axis = axes[0];
  std::vector<double> cum(axis.size(), 0.0);
  for (size_t i = 1; i < axis.size(); ++i) cum[i] = cum[i - 1] + distance(axis[i - 1], axis[i]);
  const double length = cum.back();
  const int n = std::max(1, static_cast<int>(std::floor(length / step_mm + 1e-9)));
  FlightPath& fp = w->path;
  fp.step_mm = length / n;
  size_t seg = 1;
  for (int s = 0; s <= n; ++s) {
    const double arc = fp.step_mm * s;
    while (seg + 1 < axis.size() && cum[seg] < arc) ++seg;
    const double t = std::clamp((arc - cum[seg - 1]) / std::max(cum[seg] - cum[seg - 1], 1e-12), 0.0, 1.0);
    const Vec3 p = axis[seg - 1] + (axis[seg] - axis[seg - 1]) * t;
    fp.points_mm.push_back(p);
    fp.arc_mm.push_back(arc);
    fp.radius_mm.push_back(sample_region_field_mm(w->region, w->dfb, p));
    fp.dfs_mm.push_back(length - arc);
  }
  return w;
}

inline std::vector<Vec3> straight_axis(const Vec3& a, const Vec3& b) { return {a, b}; }

/// 270-degree arc of a circle of radius major_mm in the plane z = 0 around the origin.
inline std::vector<Vec3> torus_arc_axis(double major_mm, double degrees = 270, int pieces = 72) {
  std::vector<Vec3> out;
  for (int i = 0; i <= pieces; ++i) {
    const double a = degrees * 3.14159265358979323846 / 180.0 * i / pieces;
    out.push_back({major_mm * std::cos(a), major_mm * std::sin(a), 0});
  }
  return out;
}

inline std::unique_ptr<TubeWorld> straight_tube(const Vec3& spacing = {1, 1, 1}) {
  return make_tube_world({straight_axis({0, 0, 0}, {40, 0, 0})}, 5.0, spacing);
}
inline std::unique_ptr<TubeWorld> torus_tube(const Vec3& spacing = {1, 1, 1}) {
  return make_tube_world({torus_arc_axis(14.0)}, 4.0, spacing);
}
/// A Y: trunk along x, then two arms; the flight path runs trunk -> upper arm.
inline std::unique_ptr<TubeWorld> y_tube(const Vec3& spacing = {1, 1, 1}) {
  return make_tube_world({{{0, 0, 0}, {16, 0, 0}, {30, 10, 0}}, {{16, 0, 0}, {30, -10, 0}}}, 3.5, spacing);
}

}  // namespace skelnav::camtest
