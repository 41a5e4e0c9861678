// Tubes and balls into a signed-distance buffer, slice by slice (see tube_raster.hpp).

#include "skelnav/phantom/tube_raster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "skelnav/core/parallel.hpp"
#include "skelnav/phantom/phantom_detail.hpp"

namespace skelnav::detail {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// The voxel box (inclusive, clipped to the grid) of an axis-aligned box in mm, from its 8
// corners (any direction matrix).
void index_box(const Geometry& grid, const Vec3& lo_mm, const Vec3& hi_mm, Index3& lo, Index3& hi) {
  Vec3 ilo{1e300, 1e300, 1e300}, ihi{-1e300, -1e300, -1e300};
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 c{(corner & 1) ? hi_mm.x : lo_mm.x, (corner & 2) ? hi_mm.y : lo_mm.y, (corner & 4) ? hi_mm.z : lo_mm.z};
    const Vec3 ijk = grid.mm_to_index(c);
    for (int ax = 0; ax < 3; ++ax) ilo[ax] = std::min(ilo[ax], ijk[ax]), ihi[ax] = std::max(ihi[ax], ijk[ax]);
  }
  for (int ax = 0; ax < 3; ++ax) {
    lo[ax] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(ilo[ax])));
    hi[ax] = std::min<int64_t>(grid.dims[ax] - 1, static_cast<int64_t>(std::ceil(ihi[ax])));
  }
}

// A slice's working buffers for the curve being drawn, kept per thread from one slice to the
// next (a slice-sized allocation per slice cost as much as the drawing): every entry is back at
// its initial value (inf, -1) once a slice is done.
struct SliceScratch {
  std::vector<float> nearest, own;  // distance to the nearest axis point so far; signed distance there
  std::vector<int32_t> near_seg;    // with a wall factor: the nearest segment, and its parameter
  std::vector<float> near_t;
  void prepare(size_t n, bool perturbed) {
    if (nearest.size() != n) nearest.assign(n, kInf), own.assign(n, kInf);
    if (perturbed && near_seg.size() != n) near_seg.assign(n, -1), near_t.assign(n, 0.f);
  }
};

}  // namespace

TubeRaster::TubeRaster(const std::vector<PhantomCurve>& curves, double outer_mm, const Geometry& grid,
                       WallFactor wall_factor)
    : grid_(grid), wall_factor_(std::move(wall_factor)) {
  const double seg_len = grid.min_spacing_mm();
  const double max_spacing = std::max({grid.spacing_mm.x, grid.spacing_mm.y, grid.spacing_mm.z});
  for (size_t curve_id = 0; curve_id < curves.size(); ++curve_id) {
    const PhantomCurve& curve = curves[curve_id];
    const size_t n = curve.points_mm.size();
    if (n < 2) continue;
    // Every `stride`-th point, always keeping the last one.
    const std::vector<double> s = arc_lengths(curve);
    const double step = s.back() / static_cast<double>(n - 1);
    const auto stride = static_cast<size_t>(std::max(1.0, std::floor(seg_len / std::max(step, 1e-9))));
    std::vector<size_t> picks;
    for (size_t i = 0; i < n - 1; i += stride) picks.push_back(i);
    picks.push_back(n - 1);
    const size_t first = segments_.size();
    for (size_t q = 0; q + 1 < picks.size(); ++q) {
      Segment seg;
      seg.curve = static_cast<int>(curve_id);
      seg.a = curve.points_mm[picks[q]];
      const Vec3 b = curve.points_mm[picks[q + 1]];
      seg.length = distance(seg.a, b);
      if (seg.length <= 1e-9) continue;
      seg.u = (b - seg.a) / seg.length;
      seg.ra = curve.radius_mm[picks[q]];
      seg.rb = curve.radius_mm[picks[q + 1]];
      seg.s0 = s[picks[q]];
      segments_.push_back(seg);
    }
    // Slab margins: the free ends get a full cap; interior joints cover the wedge
    // that opens on the outer side of a bend.
    for (size_t q = first; q < segments_.size(); ++q) {
      Segment& seg = segments_[q];
      const double reach = std::max(seg.ra, seg.rb) + outer_mm + max_spacing;
      if (q == first) {
        seg.margin_lo = reach;
      } else {
        const double angle = std::acos(std::clamp(dot(seg.u, segments_[q - 1].u), -1.0, 1.0));
        seg.margin_lo = segments_[q - 1].length + reach * std::sin(std::min(angle, std::numbers::pi / 2)) + max_spacing;
      }
      if (q + 1 == segments_.size()) {
        seg.margin_hi = reach;
      } else {
        const double angle = std::acos(std::clamp(dot(seg.u, segments_[q + 1].u), -1.0, 1.0));
        seg.margin_hi = segments_[q + 1].length + reach * std::sin(std::min(angle, std::numbers::pi / 2)) + max_spacing;
      }
      const Vec3 b = seg.a + seg.u * seg.length;
      const double r = std::max(seg.ra, seg.rb) + outer_mm;
      Vec3 lo_mm, hi_mm;
      for (int ax = 0; ax < 3; ++ax) {
        lo_mm[ax] = std::min(seg.a[ax], b[ax]) - r;
        hi_mm[ax] = std::max(seg.a[ax], b[ax]) + r;
      }
      index_box(grid, lo_mm, hi_mm, seg.lo, seg.hi);
    }
  }
  segments_of_slice_.resize(static_cast<size_t>(grid.dims[2]));
  for (size_t q = 0; q < segments_.size(); ++q)
    for (int64_t k = segments_[q].lo[2]; k <= segments_[q].hi[2]; ++k)
      segments_of_slice_[static_cast<size_t>(k)].push_back(static_cast<int32_t>(q));
}

void TubeRaster::lower_slice(int64_t k, float* slice) const {
  const std::vector<int32_t>& bucket = segments_of_slice_[static_cast<size_t>(k)];
  if (bucket.empty()) return;
  const Geometry& grid = grid_;
  const int64_t nx = grid.dims[0], ny = grid.dims[1];
  const Vec3 step_i = grid.index_vector_to_mm({1, 0, 0});
  const bool perturbed = static_cast<bool>(wall_factor_);
  thread_local SliceScratch scratch;
  scratch.prepare(static_cast<size_t>(nx * ny), perturbed);
  std::vector<float>& nearest = scratch.nearest;
  std::vector<float>& own = scratch.own;
  std::vector<int32_t>& near_seg = scratch.near_seg;
  std::vector<float>& near_t = scratch.near_t;
  int current = -1;
  int64_t blo[2] = {nx, ny}, bhi[2] = {-1, -1};  // touched box (i, j) of the current curve
  // Merges the current curve into the slice (min), the signed distance computed once per voxel
  // and curve with a wall factor, and resets the scratch where it was touched.
  const auto flush = [&] {
    for (int64_t j = blo[1]; j <= bhi[1]; ++j) {
      for (int64_t i = blo[0]; i <= bhi[0]; ++i) {
        const auto v = static_cast<size_t>(i + nx * j);
        if (perturbed && near_seg[v] >= 0) {
          const Segment& seg = segments_[static_cast<size_t>(near_seg[v])];
          const double t = near_t[v];
          const Vec3 x = grid.index_to_mm({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
          const Vec3 offset = x - (seg.a + seg.u * t);
          const double r = seg.ra + (seg.rb - seg.ra) * t / seg.length;
          own[v] = static_cast<float>(norm(offset) - r * (1 + wall_factor_(seg.curve, seg.s0 + t, offset)));
          near_seg[v] = -1;
        }
        slice[v] = std::min(slice[v], own[v]);
        own[v] = kInf;
        nearest[v] = kInf;
      }
    }
    blo[0] = nx, blo[1] = ny, bhi[0] = -1, bhi[1] = -1;
  };
  for (const int32_t q : bucket) {
    const Segment& seg = segments_[static_cast<size_t>(q)];
    if (seg.curve != current) flush(), current = seg.curve;
    const double du = dot(step_i, seg.u);
    const double slab_lo = -seg.margin_lo, slab_hi = seg.length + seg.margin_hi;
    const double dr = (seg.rb - seg.ra) / seg.length;
    for (int64_t j = seg.lo[1]; j <= seg.hi[1]; ++j) {
      const Vec3 w0 = grid.index_to_mm({0, static_cast<double>(j), static_cast<double>(k)}) - seg.a;
      const double c = dot(w0, seg.u);
      int64_t ilo = seg.lo[0], ihi = seg.hi[0];
      if (std::abs(du) > 1e-12) {
        double ta = (slab_lo - c) / du, tb = (slab_hi - c) / du;
        if (ta > tb) std::swap(ta, tb);
        ilo = std::max(ilo, static_cast<int64_t>(std::ceil(ta)));
        ihi = std::min(ihi, static_cast<int64_t>(std::floor(tb)));
      } else if (c < slab_lo || c > slab_hi) {
        continue;
      }
      if (ilo > ihi) continue;
      blo[0] = std::min(blo[0], ilo), bhi[0] = std::max(bhi[0], ihi);
      blo[1] = std::min(blo[1], j), bhi[1] = std::max(bhi[1], j);
      float* own_row = own.data() + nx * j;
      float* near_row = nearest.data() + nx * j;
      int32_t* seg_row = perturbed ? near_seg.data() + nx * j : nullptr;
      float* t_row = perturbed ? near_t.data() + nx * j : nullptr;
      for (int64_t i = ilo; i <= ihi; ++i) {
        const Vec3 w = w0 + step_i * static_cast<double>(i);
        const double t = std::clamp(dot(w, seg.u), 0.0, seg.length);
        const auto d = static_cast<float>(norm(w - seg.u * t));
        if (d < near_row[i]) {
          near_row[i] = d;
          own_row[i] = static_cast<float>(d - (seg.ra + dr * t));
          if (seg_row) seg_row[i] = q, t_row[i] = static_cast<float>(t);
        }
      }
    }
  }
  flush();
}

void rasterize_tubes(const std::vector<PhantomCurve>& curves, double outer_mm, const Geometry& grid, float* sd,
                     const RunContext& ctx, const WallFactor& wall_factor) {
  const TubeRaster tubes(curves, outer_mm, grid, wall_factor);
  const int64_t slice = grid.dims[0] * grid.dims[1];
  parallel_for(ctx, 0, grid.dims[2], [&](int64_t k) { tubes.lower_slice(k, sd + slice * k); });
}

BallRaster::BallRaster(std::vector<Vec3> centres_mm, std::vector<double> radii_mm, double outer_mm, const Geometry& grid)
    : centres_mm_(std::move(centres_mm)), radii_mm_(std::move(radii_mm)), outer_mm_(outer_mm), grid_(grid) {
  for (size_t b = 0; b < centres_mm_.size(); ++b) {
    const double reach = radii_mm_[b] + outer_mm_;
    const Vec3 r{reach, reach, reach};
    Index3 lo, hi;
    index_box(grid_, centres_mm_[b] - r, centres_mm_[b] + r, lo, hi);
    lo_.push_back(lo);
    hi_.push_back(hi);
  }
}

void BallRaster::lower_slice(int64_t k, float* slice) const {
  const int64_t nx = grid_.dims[0];
  for (size_t b = 0; b < centres_mm_.size(); ++b) {
    if (k < lo_[b][2] || k > hi_[b][2]) continue;
    const double reach = radii_mm_[b] + outer_mm_;
    for (int64_t j = lo_[b][1]; j <= hi_[b][1]; ++j)
      for (int64_t i = lo_[b][0]; i <= hi_[b][0]; ++i) {
        const double d = distance(
            grid_.index_to_mm({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)}), centres_mm_[b]);
        if (d > reach) continue;
        float& v = slice[i + nx * j];
        v = std::min(v, static_cast<float>(d - radii_mm_[b]));
      }
  }
}

void rasterize_balls(const std::vector<Vec3>& centres_mm, const std::vector<double>& radii_mm, double outer_mm,
                     const Geometry& grid, float* sd) {
  const BallRaster balls(centres_mm, radii_mm, outer_mm, grid);
  const int64_t slice = grid.dims[0] * grid.dims[1];
  for (int64_t k = 0; k < grid.dims[2]; ++k) balls.lower_slice(k, sd + slice * k);
}

}  // namespace skelnav::detail
