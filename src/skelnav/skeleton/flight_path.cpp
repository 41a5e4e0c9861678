// Flight path: the voxel centerline smoothed to sub-voxel precision and resampled
// by arc length, pulled back wherever smoothing would bring it nearer the wall.
//
//   Polyline            cumulative arc length + linear interpolation
//   smooth_gaussian     (smooth_polyline.hpp) Gaussian in arc length, ends held
//   pull_back           bisection toward the voxel path until the DFB is no smaller
//   make_flight_path    the pipeline; FlightPath's accessors

#include "skelnav/skeleton/flight_path.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "skelnav/core/region_field.hpp"
#include "skelnav/skeleton/smooth_polyline.hpp"

namespace skelnav {
namespace {

// A polyline with its cumulative arc length; values carried along interpolate linearly.
struct Polyline {
  std::vector<Vec3> points;
  std::vector<double> arc;  // arc[0] = 0

  explicit Polyline(std::vector<Vec3> p) : points(std::move(p)), arc(points.size(), 0.0) {
    for (size_t i = 1; i < points.size(); ++i) arc[i] = arc[i - 1] + distance(points[i - 1], points[i]);
  }
  double length() const { return arc.empty() ? 0.0 : arc.back(); }
  // Fractional index of arc length s (clamped).
  double parameter_at(double s) const {
    if (points.size() < 2 || s <= 0) return 0;
    if (s >= arc.back()) return static_cast<double>(points.size() - 1);
    const size_t hi = static_cast<size_t>(std::upper_bound(arc.begin(), arc.end(), s) - arc.begin());
    const size_t lo = hi - 1;
    const double seg = arc[hi] - arc[lo];
    return static_cast<double>(lo) + (seg > 0 ? (s - arc[lo]) / seg : 0.0);
  }
};

template <class T>
T interpolate(const std::vector<T>& values, double parameter) {
  const size_t lo = static_cast<size_t>(std::floor(parameter));
  if (lo + 1 >= values.size()) return values.back();
  const double t = parameter - static_cast<double>(lo);
  return values[lo] * (1 - t) + values[lo + 1] * t;
}

// Value at arc length s of samples at cumulative arc lengths `arc` (clamped, linear).
template <class T>
T value_at_arc(const std::vector<double>& arc, const std::vector<T>& values, double s) {
  if (values.size() == 1 || s <= arc.front()) return values.front();
  if (s >= arc.back()) return values.back();
  const size_t hi = static_cast<size_t>(std::upper_bound(arc.begin(), arc.end(), s) - arc.begin());
  const size_t lo = hi - 1;
  const double seg = arc[hi] - arc[lo];
  const double t = seg > 0 ? (s - arc[lo]) / seg : 0.0;
  return values[lo] * (1 - t) + values[hi] * t;
}

// Moves `candidate` toward `anchor` until the DFB there is at least `required`.
// The anchor itself satisfies it by construction (required is its own DFB).
Vec3 pull_back(const Region& region, std::span<const float> dfb_mm, const Vec3& anchor, const Vec3& candidate,
               double required) {
  if (sample_region_field_mm(region, dfb_mm, candidate) >= required) return candidate;
  double good = 0, bad = 1;
  for (int it = 0; it < 20; ++it) {
    const double mid = 0.5 * (good + bad);
    if (sample_region_field_mm(region, dfb_mm, anchor + (candidate - anchor) * mid) >= required)
      good = mid;
    else
      bad = mid;
  }
  return anchor + (candidate - anchor) * good;
}

}  // namespace

FlightPath make_flight_path(const SkeletonPath& path, const Region& region, std::span<const float> dfb_mm,
                            const FlightPathOptions& options) {
  FlightPath out;
  const double spacing = region.scan_geometry().min_spacing_mm();
  out.step_mm = options.step_mm > 0 ? options.step_mm : 0.5 * spacing;
  const double sigma_mm = options.smoothing_mm > 0 ? options.smoothing_mm : 2 * spacing;
  if (path.xyz_mm.empty()) return out;
  const Polyline voxel_path(path.xyz_mm);
  if (voxel_path.length() <= 0) {
    out.points_mm = {path.xyz_mm.front()};
    out.arc_mm = {0.0};
    out.radius_mm = {sample_region_field_mm(region, dfb_mm, path.xyz_mm.front())};
    out.dfs_mm = {path.dfs_mm.front()};
    return out;
  }

  // 1. The voxel path, resampled at equal arc length: the anchors q_m.
  const int64_t count = std::max<int64_t>(1, static_cast<int64_t>(std::ceil(voxel_path.length() / out.step_mm)) + 1);
  std::vector<Vec3> anchors(static_cast<size_t>(count));
  std::vector<double> anchor_parameter(static_cast<size_t>(count));
  for (int64_t m = 0; m < count; ++m) {
    const double s = count == 1 ? 0.0 : voxel_path.length() * static_cast<double>(m) / static_cast<double>(count - 1);
    anchor_parameter[static_cast<size_t>(m)] = voxel_path.parameter_at(s);
    anchors[static_cast<size_t>(m)] = interpolate(voxel_path.points, anchor_parameter[static_cast<size_t>(m)]);
  }
  std::vector<double> anchor_dfb(static_cast<size_t>(count));
  for (int64_t m = 0; m < count; ++m)
    anchor_dfb[static_cast<size_t>(m)] = sample_region_field_mm(region, dfb_mm, anchors[static_cast<size_t>(m)]);

  // 2. Smooth, then 3. pull back wherever the smoothed point is nearer the wall than the voxel
  //    path anywhere within the smoothing window (not than its own anchor: the voxel path's
  //    staircase touches the ridge of the DFB at every step, and holding the smooth curve to it
  //    point by point would put the staircase back).
  const double anchor_step = voxel_path.length() / std::max<int64_t>(1, count - 1);
  std::vector<Vec3> smoothed = smooth_gaussian(anchors, anchor_step, sigma_mm);
  const int64_t window = anchor_step > 0 ? static_cast<int64_t>(std::ceil(3 * sigma_mm / anchor_step)) : 0;
  std::vector<double> required(static_cast<size_t>(count));
  for (int64_t m = 0; m < count; ++m) {
    double lowest = anchor_dfb[static_cast<size_t>(m)];
    for (int64_t d = std::max<int64_t>(0, m - window); d <= std::min(count - 1, m + window); ++d)
      lowest = std::min(lowest, anchor_dfb[static_cast<size_t>(d)]);
    required[static_cast<size_t>(m)] = lowest;
  }
  for (int64_t m = 0; m < count; ++m) {
    const size_t i = static_cast<size_t>(m);
    smoothed[i] = pull_back(region, dfb_mm, anchors[i], smoothed[i], required[i]);
  }

  // 4. Resample the smooth curve at equal arc length, carrying the anchor parameter;
  //    a point between two samples is checked (and pulled back) again.
  const Polyline smooth_curve(smoothed);
  const int64_t final_count =
      std::max<int64_t>(1, static_cast<int64_t>(std::ceil(smooth_curve.length() / out.step_mm)) + 1);
  for (int64_t f = 0; f < final_count; ++f) {
    const double s =
        final_count == 1 ? 0.0 : smooth_curve.length() * static_cast<double>(f) / static_cast<double>(final_count - 1);
    const double u = smooth_curve.parameter_at(s);  // fractional index into anchors/smoothed
    const Vec3 anchor = interpolate(anchors, u);
    // (The anchor between two anchors has at least the lower of their DFBs less what the
    // trilinear field dips between them; the windowed requirement is below both.)
    const double need = std::min<double>(interpolate(required, u), sample_region_field_mm(region, dfb_mm, anchor));
    const Vec3 point = pull_back(region, dfb_mm, anchor, interpolate(smoothed, u), need);
    out.points_mm.push_back(point);
    out.dfs_mm.push_back(interpolate(path.dfs_mm, interpolate(anchor_parameter, u)));
  }
  out.arc_mm = Polyline(out.points_mm).arc;
  for (const Vec3& p : out.points_mm) out.radius_mm.push_back(sample_region_field_mm(region, dfb_mm, p));
  return out;
}

Vec3 FlightPath::point_at(double s_mm) const {
  assert(!points_mm.empty());
  return value_at_arc(arc_mm, points_mm, s_mm);
}

Vec3 FlightPath::tangent_at(double s_mm) const {
  if (points_mm.size() < 2) return {1, 0, 0};
  const double h = std::max(step_mm, 1e-6);
  const double a = std::clamp(s_mm - h, 0.0, length_mm()), b = std::clamp(s_mm + h, 0.0, length_mm());
  return normalized(point_at(b) - point_at(a));
}

double FlightPath::dfs_at(double s_mm) const { return dfs_mm.empty() ? 0.0 : value_at_arc(arc_mm, dfs_mm, s_mm); }

double FlightPath::nearest_arc_mm(const Vec3& xyz_mm) const {
  double best = 0, best_d2 = 1e300;
  for (size_t i = 0; i < points_mm.size(); ++i) {
    const Vec3 d = points_mm[i] - xyz_mm;
    const double d2 = dot(d, d);
    if (d2 < best_d2) best_d2 = d2, best = arc_mm[i];
  }
  return best;
}

}  // namespace skelnav
