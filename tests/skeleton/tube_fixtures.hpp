#pragma once
// Small analytic tube phantoms for the skeleton tests, and a brute-force DFB
// (nearest non-region voxel by exhaustive search) so these tests do not depend
// on the distance module's own algorithm.

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "skelnav/core/region.hpp"

namespace skelnav::testing {

struct TubeSpec {
  std::vector<Vec3> axis_mm;        // dense polyline
  std::function<double(double)> radius_mm;  // radius as a function of the arc fraction in [0, 1]
};

inline double distance_to_segment(const Vec3& p, const Vec3& a, const Vec3& b, double* t_out) {
  const Vec3 ab = b - a;
  const double len2 = dot(ab, ab);
  double t = len2 > 0 ? std::clamp(dot(p - a, ab) / len2, 0.0, 1.0) : 0.0;
  if (t_out) *t_out = t;
  return distance(p, a + ab * t);
}

/// Distance from p to a polyline, and the arc fraction of the nearest point.
inline double distance_to_polyline(const Vec3& p, const std::vector<Vec3>& line, double* fraction = nullptr) {
  double total = 0;
  std::vector<double> arc(line.size(), 0.0);
  for (size_t i = 1; i < line.size(); ++i) arc[i] = total += distance(line[i - 1], line[i]);
  double best = std::numeric_limits<double>::infinity(), best_arc = 0;
  for (size_t i = 1; i < line.size(); ++i) {
    double t = 0;
    const double d = distance_to_segment(p, line[i - 1], line[i], &t);
    if (d < best) best = d, best_arc = arc[i - 1] + t * (arc[i] - arc[i - 1]);
  }
  if (fraction) *fraction = total > 0 ? best_arc / total : 0;
  return best;
}

/// Union of tubes rasterised into a grid (voxel in when its centre is inside a tube).
inline MaskVolume rasterise_tubes(const Geometry& grid, const std::vector<TubeSpec>& tubes) {
  MaskVolume mask(grid, 0);
  for (int64_t k = 0; k < grid.dims[2]; ++k)
    for (int64_t j = 0; j < grid.dims[1]; ++j)
      for (int64_t i = 0; i < grid.dims[0]; ++i) {
        const Vec3 p = grid.index_to_mm({double(i), double(j), double(k)});
        for (const TubeSpec& tube : tubes) {
          double f = 0;
          if (distance_to_polyline(p, tube.axis_mm, &f) < tube.radius_mm(f)) {
            mask.at(i, j, k) = 1;
            break;
          }
        }
      }
  return mask;
}

/// Brute-force DFB: distance from each region voxel to the nearest non-region voxel
/// (the nearest one always has a region voxel among its 6 neighbours, so only those
/// candidates are searched; the box padding covers voxels outside the scan).
inline std::vector<float> brute_force_dfb_mm(const Region& region) {
  const Geometry& box = region.box_geometry();
  std::vector<Vec3> candidates;
  for (int64_t k = 0; k < box.dims[2]; ++k)
    for (int64_t j = 0; j < box.dims[1]; ++j)
      for (int64_t i = 0; i < box.dims[0]; ++i) {
        if (region.region_index_box_ijk(i, j, k) >= 0) continue;
        const bool touches = region.region_index_box_ijk(i - 1, j, k) >= 0 || region.region_index_box_ijk(i + 1, j, k) >= 0 ||
                             region.region_index_box_ijk(i, j - 1, k) >= 0 || region.region_index_box_ijk(i, j + 1, k) >= 0 ||
                             region.region_index_box_ijk(i, j, k - 1) >= 0 || region.region_index_box_ijk(i, j, k + 1) >= 0;
        if (touches) candidates.push_back(box.index_to_mm({double(i), double(j), double(k)}));
      }
  std::vector<float> dfb(static_cast<size_t>(region.size()));
  for (int64_t r = 0; r < region.size(); ++r) {
    const Vec3 p = region.mm_of(r);
    double best = std::numeric_limits<double>::infinity();
    for (const Vec3& c : candidates) best = std::min(best, dot(p - c, p - c));
    dfb[static_cast<size_t>(r)] = static_cast<float>(std::sqrt(best));
  }
  return dfb;
}

/// Points of a circular arc in the x-y plane (centre c, radius R, angles a0..a1 rad).
inline std::vector<Vec3> arc_polyline(const Vec3& c, double radius, double a0, double a1, int n) {
  std::vector<Vec3> out;
  for (int i = 0; i <= n; ++i) {
    const double a = a0 + (a1 - a0) * i / n;
    out.push_back(c + Vec3{radius * std::cos(a), radius * std::sin(a), 0});
  }
  return out;
}

inline std::vector<Vec3> segment_polyline(const Vec3& a, const Vec3& b, int n) {
  std::vector<Vec3> out;
  for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * (double(i) / n));
  return out;
}

}  // namespace skelnav::testing
