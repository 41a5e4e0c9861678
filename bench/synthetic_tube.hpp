#pragma once
// A tortuous tube mask for benchmarks: a two-turn helix with a sinusoidal wobble,
// climbing through the scan, radius varying along it with periodic "fold"
// constrictions, scaled so the tube holds about `target_voxels` voxels.
// Benchmark fixture only (the analytic phantoms with ground truth live in
// src/skelnav/phantom); it needs no ground truth beyond its voxel count.
//
// Cost: O(tube voxels * overlap of consecutive capsules) time, the mask is the
// caller's scan-sized byte volume. Deterministic (no randomness).

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "skelnav/core/volume.hpp"

namespace skelnav::bench {

struct TubeOptions {
  Index3 dims{512, 512, 361};
  Vec3 spacing_mm{0.7, 0.7, 1.0};
  int64_t target_voxels = 3'000'000;
};

namespace detail {

struct TubePoint {
  Vec3 p_mm;         // box-aligned physical offset from the scan origin (mm)
  double radius_mm;  // before scaling
};

// The curve in mm (origin at voxel (0,0,0), axes along i, j, k), about 1.7 m long.
inline std::vector<TubePoint> tube_curve(const TubeOptions& o) {
  const double ex = double(o.dims[0] - 1) * o.spacing_mm[0], ey = double(o.dims[1] - 1) * o.spacing_mm[1],
               ez = double(o.dims[2] - 1) * o.spacing_mm[2];
  const double cx = ex / 2, cy = ey / 2, ring = 0.33 * std::min(ex, ey);
  const double pi = 3.14159265358979323846;
  std::vector<TubePoint> pts;
  const int n = 4000;
  for (int s = 0; s <= n; ++s) {
    const double t = double(s) / n;          // 0..1
    const double a = 2.0 * 2.0 * pi * t;     // two turns
    const double wob = 0.18 * ring * std::sin(7.0 * a);
    const Vec3 p{cx + (ring + wob) * std::cos(a), cy + (ring + wob) * std::sin(a),
                 0.15 * ez + 0.7 * ez * t + 0.05 * ez * std::sin(5.0 * a)};
    // 8..25 mm, slowly varying, with folds every ~30 mm of arc (here: 56 per length).
    const double base = 16.5 + 8.5 * std::sin(3.0 * pi * t);
    const double fold = 1.0 - 0.25 * std::pow(std::max(0.0, std::cos(56.0 * pi * t)), 8.0);
    pts.push_back({p, base * fold});
  }
  return pts;
}

}  // namespace detail

/// Voxel (ijk) of the tube's first axis point: a natural source S.
inline Index3 tube_start_ijk(const TubeOptions& o) {
  const Vec3 p = detail::tube_curve(o).front().p_mm;
  return {std::llround(p[0] / o.spacing_mm[0]), std::llround(p[1] / o.spacing_mm[1]),
          std::llround(p[2] / o.spacing_mm[2])};
}

/// Rasterises the tube into a new scan-sized mask (1 inside).
inline MaskVolume make_tube_mask(const TubeOptions& o) {
  Geometry g;
  g.dims = o.dims;
  g.spacing_mm = o.spacing_mm;
  std::vector<detail::TubePoint> pts = detail::tube_curve(o);
  // Scale the radius so that the capsule volume sum_i pi r_i^2 ds_i matches the target.
  double vol_mm3 = 0;
  for (size_t i = 1; i < pts.size(); ++i) {
    const Vec3 d = pts[i].p_mm - pts[i - 1].p_mm;
    const double r = 0.5 * (pts[i].radius_mm + pts[i - 1].radius_mm);
    vol_mm3 += 3.14159265358979323846 * r * r * std::sqrt(dot(d, d));
  }
  const double voxel_mm3 = o.spacing_mm[0] * o.spacing_mm[1] * o.spacing_mm[2];
  const double scale = std::sqrt(double(o.target_voxels) * voxel_mm3 / vol_mm3);
  for (auto& p : pts) p.radius_mm *= scale;

  MaskVolume mask(g, 0);
  for (size_t s = 1; s < pts.size(); ++s) {
    const Vec3 a = pts[s - 1].p_mm, b = pts[s].p_mm;
    const double ra = pts[s - 1].radius_mm, rb = pts[s].radius_mm, rmax = std::max(ra, rb);
    const Vec3 ab = b - a;
    const double len2 = std::max(1e-12, dot(ab, ab));
    int64_t lo[3], hi[3];
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::max<int64_t>(0, int64_t(std::floor((std::min(a[c], b[c]) - rmax) / o.spacing_mm[c])));
      hi[c] = std::min<int64_t>(o.dims[c] - 1, int64_t(std::ceil((std::max(a[c], b[c]) + rmax) / o.spacing_mm[c])));
    }
    for (int64_t k = lo[2]; k <= hi[2]; ++k)
      for (int64_t j = lo[1]; j <= hi[1]; ++j)
        for (int64_t i = lo[0]; i <= hi[0]; ++i) {
          uint8_t& v = mask.at(i, j, k);
          if (v) continue;
          const Vec3 p{double(i) * o.spacing_mm[0], double(j) * o.spacing_mm[1], double(k) * o.spacing_mm[2]};
          const double t = std::clamp(dot(p - a, ab) / len2, 0.0, 1.0);
          const Vec3 q = a + ab * t - p;
          const double r = ra + (rb - ra) * t;
          if (dot(q, q) <= r * r) v = 1;
        }
  }
  return mask;
}

}  // namespace skelnav::bench
