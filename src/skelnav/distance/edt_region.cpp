// Exact Euclidean DFB restricted to the region's runs (see edt_region.hpp).
//
// Sections: 1-D lower envelope of parabolas; run discovery; one axis pass;
// distance_from_boundary_mm.

#include "skelnav/distance/edt_region.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "skelnav/core/parallel.hpp"

namespace skelnav {
namespace {

// --- 1-D lower envelope of parabolas (Felzenszwalb & Huttenlocher) -------------
// Sites q = 0..n-1 with squared-distance values f[q]; f[0] and f[n-1] are the
// run's bounding non-region voxels (value 0). Writes, for q = 1..n-2,
//   d[q] = min_p f[p] + s2 * (q - p)^2.
// v and z are scratch of n and n + 1 entries. O(n).
void lower_envelope(const double* f, int n, double s2, int* v, double* z, double* d) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  int k = 0;
  v[0] = 0;
  z[0] = -kInf;
  z[1] = kInf;
  for (int q = 1; q < n; ++q) {
    const double fq = f[q] + s2 * double(q) * double(q);
    double s;
    for (;;) {
      const int p = v[k];
      s = (fq - (f[p] + s2 * double(p) * double(p))) / (2.0 * s2 * double(q - p));
      if (s > z[k]) break;
      --k;  // never below 0: z[0] is -inf
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 1; q < n - 1; ++q) {
    while (z[k + 1] < double(q)) ++k;
    const double dq = double(q - v[k]);
    d[q] = f[v[k]] + s2 * dq * dq;
  }
}

// --- run discovery -------------------------------------------------------------
// Region indices of the first voxel of every run along the axis of box-index
// stride `stride`: region voxels whose predecessor along that axis is not in the
// region. Ascending region index; computed in parallel blocks, concatenated in
// order, so the list does not depend on the thread count.
std::vector<int64_t> run_starts(const Region& region, int64_t stride, const RunContext& ctx,
                                std::atomic<int64_t>& visited) {
  const int64_t n = region.size();
  const std::vector<int64_t>& box = region.box_indices();
  constexpr int64_t kBlock = 1 << 16;
  const int64_t blocks = (n + kBlock - 1) / kBlock;
  std::vector<std::vector<int64_t>> found(static_cast<size_t>(blocks));
  parallel_for(ctx, 0, blocks, [&](int64_t b) {
    std::vector<int64_t>& out = found[static_cast<size_t>(b)];
    const int64_t end = std::min(n, (b + 1) * kBlock);
    for (int64_t r = b * kBlock; r < end; ++r)
      if (!region.contains_box_index(box[static_cast<size_t>(r)] - stride)) out.push_back(r);
    visited.fetch_add(end - b * kBlock, std::memory_order_relaxed);
  });
  std::vector<int64_t> starts;
  size_t total = 0;
  for (const auto& f : found) total += f.size();
  starts.reserve(total);
  for (const auto& f : found) starts.insert(starts.end(), f.begin(), f.end());
  return starts;
}

// --- one axis pass ---------------------------------------------------------------
enum class Pass { kFirst, kMiddle, kLast };

// Runs the 1-D transform along one axis (box-index stride `stride`, spacing s_mm)
// over every run. kFirst: g[r] = squared distance to the nearer run end (the
// distance to the nearest non-region voxel on the line). kMiddle: g <- lower
// envelope of g along the line. kLast: same, then out[r] = float(sqrt(g[r])).
// Returns the number of runs.
int64_t axis_pass(const Region& region, int64_t stride, int64_t max_run, double s_mm, Pass pass,
                  std::vector<double>& g, std::vector<float>& out, const RunContext& ctx,
                  std::atomic<int64_t>& visited) {
  const std::vector<int64_t> starts = run_starts(region, stride, ctx, visited);
  const int64_t runs = static_cast<int64_t>(starts.size());
  const double s2 = s_mm * s_mm;
  constexpr int64_t kBlock = 64;  // runs per parallel task
  const int64_t blocks = (runs + kBlock - 1) / kBlock;
  const size_t cap = static_cast<size_t>(max_run + 2);
  parallel_for(ctx, 0, blocks, [&](int64_t blk) {
    std::vector<int64_t> members(cap);
    std::vector<double> f(cap), d(cap), z(cap + 1);
    std::vector<int> v(cap);
    int64_t touched = 0;
    const int64_t end = std::min(runs, (blk + 1) * kBlock);
    for (int64_t s = blk * kBlock; s < end; ++s) {
      const int64_t r0 = starts[static_cast<size_t>(s)];
      // Walk the run: region voxels from r0 along the axis until a non-region voxel.
      int64_t len = 0;
      int64_t b = region.box_index_of(r0);
      for (;;) {
        members[static_cast<size_t>(len++)] = region.region_index(b);
        b += stride;
        if (!region.contains_box_index(b)) break;
      }
      touched += len + 1;
      const int n = static_cast<int>(len + 2);
      if (pass == Pass::kFirst) {
        for (int64_t t = 0; t < len; ++t) {
          const double m = double(std::min(t + 1, len - t));
          g[static_cast<size_t>(members[static_cast<size_t>(t)])] = s2 * m * m;
        }
        continue;
      }
      f[0] = 0.0;
      f[static_cast<size_t>(n - 1)] = 0.0;
      for (int64_t t = 0; t < len; ++t) f[static_cast<size_t>(t + 1)] = g[static_cast<size_t>(members[static_cast<size_t>(t)])];
      lower_envelope(f.data(), n, s2, v.data(), z.data(), d.data());
      if (pass == Pass::kMiddle) {
        for (int64_t t = 0; t < len; ++t) g[static_cast<size_t>(members[static_cast<size_t>(t)])] = d[static_cast<size_t>(t + 1)];
      } else {
        for (int64_t t = 0; t < len; ++t)
          out[static_cast<size_t>(members[static_cast<size_t>(t)])] =
              static_cast<float>(std::sqrt(d[static_cast<size_t>(t + 1)]));
      }
    }
    visited.fetch_add(touched, std::memory_order_relaxed);
  });
  return runs;
}

}  // namespace

std::vector<float> distance_from_boundary_mm(const Region& region, const RunContext& ctx, DfbWork& work) {
  work = {};
  std::vector<float> out(static_cast<size_t>(region.size()));
  if (region.empty()) return out;
  ctx.report("dfb", 0.0);
  const Index3& dims = region.box_dims();
  const Vec3& sp = region.scan_geometry().spacing_mm;
  std::vector<double> g(static_cast<size_t>(region.size()));
  std::atomic<int64_t> visited{0};
  // The box is padded by >= 1 non-region voxel on every side, so every walk stops
  // inside the box and every run's predecessor lies inside it.
  work.runs += axis_pass(region, 1, dims[0], sp[0], Pass::kFirst, g, out, ctx, visited);
  ctx.report("dfb", 1.0 / 3.0);
  work.runs += axis_pass(region, dims[0], dims[1], sp[1], Pass::kMiddle, g, out, ctx, visited);
  ctx.report("dfb", 2.0 / 3.0);
  work.runs += axis_pass(region, dims[0] * dims[1], dims[2], sp[2], Pass::kLast, g, out, ctx, visited);
  ctx.report("dfb", 1.0);
  work.voxels_visited = visited.load();
  return out;
}

std::vector<float> distance_from_boundary_mm(const Region& region, const RunContext& ctx) {
  DfbWork work;
  return distance_from_boundary_mm(region, ctx, work);
}

}  // namespace skelnav
