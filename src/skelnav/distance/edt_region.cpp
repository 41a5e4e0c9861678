// Exact Euclidean DFB restricted to the region's runs (see edt_region.hpp).
//
// Sections: 1-D lower envelope of parabolas; one axis pass (runs found and solved);
// distance_from_boundary_mm.

#include "skelnav/distance/edt_region.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include "skelnav/core/huge_pages.hpp"
#include "skelnav/core/parallel.hpp"

namespace skelnav {
namespace {

// --- 1-D lower envelope of parabolas (Felzenszwalb & Huttenlocher) -------------
// Sites q = 0..n-1 with squared-distance values f[q]; f[0] and f[n-1] are the
// run's bounding non-region voxels (value 0). Writes, for q = 1..n-2,
//   d[q] = min_p f[p] + s2 * (q - p)^2.
// The parabolas of sites p < q cross at x = (h[q] - h[p]) / (2 s2 (q - p)) with
// h[p] = f[p] + s2 p^2; breakpoints are kept as fractions (num, den > 0) and
// compared by cross-multiplication, so the loop has no division.
// v, zn, zd are scratch of n entries (zn, zd: n + 1). O(n).
void lower_envelope(const double* f, int n, double s2, int* v, double* zn, double* zd, double* d) {
  int k = 0;
  v[0] = 0;
  for (int q = 1; q < n; ++q) {
    const double hq = f[q] + s2 * double(q) * double(q);
    double num, den;
    for (;;) {
      const int p = v[k];
      num = hq - (f[p] + s2 * double(p) * double(p));
      den = 2.0 * s2 * double(q - p);
      // Keep p while the new breakpoint lies right of p's left breakpoint (k = 0: -inf).
      if (k == 0 || num * zd[k] > zn[k] * den) break;
      --k;
    }
    ++k;
    v[k] = q;
    zn[k] = num;
    zd[k] = den;
  }
  const int last = k;
  k = 0;
  for (int q = 1; q < n - 1; ++q) {
    // Advance while the next breakpoint lies left of q.
    while (k < last && zn[k + 1] < double(q) * zd[k + 1]) ++k;
    const double dq = double(q - v[k]);
    d[q] = f[v[k]] + s2 * dq * dq;
  }
}

// --- one axis pass ---------------------------------------------------------------
enum class Pass { kFirst, kMiddle, kLast };

// Scratch for one block (sized for the longest possible run + 2 sites).
struct LineScratch {
  explicit LineScratch(size_t cap) : members(cap), f(cap), d(cap), zn(cap + 1), zd(cap + 1), v(cap) {}
  std::vector<int64_t> members;
  std::vector<double> f, d, zn, zd;
  std::vector<int> v;
};

struct BlockCount {
  int64_t runs = 0;
  int64_t lookups = 0;
};

// The hot loop of a pass: every run whose first voxel has a region index in
// [first, last) (a run starts where the predecessor along the axis is not in the
// region). Cloned for CPUs with POPCNT (Region::region_index is a popcount; without
// the clone it is a libgcc call).
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("popcnt", "default")))
#endif
BlockCount process_runs(const Region& region, int64_t first, int64_t last, int64_t stride, double s2, Pass pass,
                        double* g, float* out, LineScratch& sc) {
  BlockCount count;
  int64_t* members = sc.members.data();
  double* f = sc.f.data();
  double* d = sc.d.data();
  const int64_t* box = region.box_indices().data();
  const int64_t n_region = region.size();
  count.lookups = last - first;  // one run-start test per voxel
  for (int64_t r0 = first; r0 < last; ++r0) {
    if (region.contains_box_index(box[r0] - stride)) continue;  // not the first voxel of its run
    ++count.runs;
    // Walk the run: region voxels from r0 along the axis until a non-region voxel.
    int64_t len = 0;
    if (stride == 1) {
      // Along x a run is a range of consecutive region indices.
      do {
        members[len] = r0 + len;
        ++len;
      } while (r0 + len < n_region && box[r0 + len] == box[r0] + len);
    } else {
      int64_t b = box[r0];
      for (;;) {
        members[len++] = region.region_index(b);
        b += stride;
        if (!region.contains_box_index(b)) break;
      }
    }
    count.lookups += len + 1;
    if (pass == Pass::kFirst) {
      for (int64_t t = 0; t < len; ++t) {
        const double m = double(std::min(t + 1, len - t));
        g[members[t]] = s2 * m * m;
      }
      continue;
    }
    const int n = static_cast<int>(len + 2);
    f[0] = 0.0;
    f[n - 1] = 0.0;
    for (int64_t t = 0; t < len; ++t) f[t + 1] = g[members[t]];
    lower_envelope(f, n, s2, sc.v.data(), sc.zn.data(), sc.zd.data(), d);
    if (pass == Pass::kMiddle) {
      for (int64_t t = 0; t < len; ++t) g[members[t]] = d[t + 1];
    } else {
      for (int64_t t = 0; t < len; ++t) out[members[t]] = static_cast<float>(std::sqrt(d[t + 1]));
    }
  }
  return count;
}

// Runs the 1-D transform along one axis (box-index stride `stride`, spacing s_mm)
// over every run. kFirst: g[r] = squared distance to the nearer run end (the
// distance to the nearest non-region voxel on the line). kMiddle: g <- lower
// envelope of g along the line. kLast: same, then out[r] = float(sqrt(g[r])).
// Parallel over blocks of region indices; a run belongs to the block holding its
// first voxel and writes only its own voxels, so the result ignores the thread count.
void axis_pass(const Region& region, int64_t stride, int64_t max_run, double s_mm, Pass pass,
               std::vector<double>& g, std::vector<float>& out, const RunContext& ctx, DfbWork& work) {
  const int64_t n = region.size();
  const double s2 = s_mm * s_mm;
  constexpr int64_t kBlock = 4096;  // region voxels per parallel task
  const int64_t blocks = (n + kBlock - 1) / kBlock;
  const size_t cap = static_cast<size_t>(max_run + 2);
  std::atomic<int64_t> runs{0}, lookups{0};
  parallel_for(ctx, 0, blocks, [&](int64_t blk) {
    LineScratch sc(cap);
    const BlockCount c = process_runs(region, blk * kBlock, std::min(n, (blk + 1) * kBlock), stride, s2, pass,
                                      g.data(), out.data(), sc);
    runs.fetch_add(c.runs, std::memory_order_relaxed);
    lookups.fetch_add(c.lookups, std::memory_order_relaxed);
  });
  work.runs += runs.load();
  work.voxels_visited += lookups.load();
}

}  // namespace

std::vector<float> distance_from_boundary_mm(const Region& region, const RunContext& ctx, DfbWork& work) {
  work = {};
  // (read at random by the tree's search and the branch search: on huge pages, huge_pages.hpp)
  std::vector<float> out;
  reserve_on_huge_pages(out, static_cast<size_t>(region.size()));
  out.resize(static_cast<size_t>(region.size()));
  if (region.empty()) return out;
  ctx.report("dfb", 0.0);
  const Index3& dims = region.box_dims();
  const Vec3& sp = region.scan_geometry().spacing_mm;
  std::vector<double> g(static_cast<size_t>(region.size()));  // fully written by the x pass
  // The box is padded by >= 1 non-region voxel on every side, so every run's
  // predecessor and every walk's stopping voxel lie inside the box.
  axis_pass(region, 1, dims[0], sp[0], Pass::kFirst, g, out, ctx, work);
  ctx.report("dfb", 1.0 / 3.0);
  axis_pass(region, dims[0], dims[1], sp[1], Pass::kMiddle, g, out, ctx, work);
  ctx.report("dfb", 2.0 / 3.0);
  axis_pass(region, dims[0] * dims[1], dims[2], sp[2], Pass::kLast, g, out, ctx, work);
  ctx.report("dfb", 1.0);
  return out;
}

std::vector<float> distance_from_boundary_mm(const Region& region, const RunContext& ctx) {
  DfbWork work;
  return distance_from_boundary_mm(region, ctx, work);
}

}  // namespace skelnav
