// Scores of points against a phantom's axis (axis_offsets.hpp).

#include "skelnav/phantom/axis_offsets.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

namespace skelnav {
namespace {

std::vector<Vec3> thinned(const PhantomCurve& axis) {
  std::vector<Vec3> out;
  for (size_t i = 0; i < axis.points_mm.size(); i += 5) out.push_back(axis.points_mm[i]);
  if (out.back() != axis.points_mm.back()) out.push_back(axis.points_mm.back());
  return out;
}

double distance_to_polyline(const Vec3& p, const std::vector<Vec3>& line) {
  if (line.size() == 1) return distance(p, line[0]);
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < line.size(); ++i) {
    const Vec3 a = line[i - 1], ab = line[i] - a;
    const double len2 = dot(ab, ab);
    const double t = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
    best = std::min(best, norm(p - (a + ab * t)));
  }
  return best;
}

}  // namespace

double distance_to_axis(const Vec3& p, const PhantomCurve& axis) { return distance_to_polyline(p, thinned(axis)); }

AxisScores score_against_axis(const std::vector<Vec3>& points_mm, const PhantomCurve& axis, const Geometry& grid,
                              double trim_mm, double near_mm) {
  AxisScores s;
  const std::vector<Vec3> line = thinned(axis);
  const Vec3 front = line.front(), back = line.back();
  const auto interior = [&](const Vec3& p) { return distance(p, front) >= trim_mm && distance(p, back) >= trim_mm; };
  // The floor: every voxel the dense axis passes through (nearest centre), once.
  std::set<Index3> voxels;
  for (const Vec3& p : axis.points_mm) {
    const Vec3 q = grid.mm_to_index(p);
    voxels.insert({std::llround(q.x), std::llround(q.y), std::llround(q.z)});
  }
  double sum = 0;
  size_t count = 0;
  for (const Index3& v : voxels) {
    const Vec3 p = grid.index_to_mm(to_vec3(v));
    if (interior(p)) sum += distance_to_polyline(p, line), ++count;
  }
  s.floor_mm = count ? sum / static_cast<double>(count) : 0;
  std::vector<double> all;
  sum = 0, count = 0;
  for (const Vec3& p : points_mm) {
    const double d = distance_to_polyline(p, line);
    all.push_back(d);
    if (interior(p)) sum += d, ++count;
  }
  s.mean_mm = count ? sum / static_cast<double>(count) : 0;
  if (!all.empty()) {
    std::sort(all.begin(), all.end());
    s.p95_mm = all[std::min(all.size() - 1, static_cast<size_t>(0.95 * static_cast<double>(all.size())))];
  }
  size_t near = 0, counted = 0;
  for (size_t i = 0; i < axis.points_mm.size(); i += 10) {
    if (!interior(axis.points_mm[i])) continue;
    ++counted;
    for (const Vec3& q : points_mm)
      if (distance(q, axis.points_mm[i]) <= near_mm) {
        ++near;
        break;
      }
  }
  s.axis_near = counted ? static_cast<double>(near) / static_cast<double>(counted) : 0;
  return s;
}

}  // namespace skelnav
