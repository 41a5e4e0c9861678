// distance_from_boundary_mm against truth: a brute-force nearest non-region voxel
// search on random small volumes (blobs, noise, border-touching regions, isotropic
// and anisotropic), analytic spheres and tubes, thread-count invariance, and the
// work counter following the region rather than the box or the scan.

#include "skelnav/distance/edt_region.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "skelnav/core/error.hpp"

namespace skelnav {
namespace {

Geometry grid(const Index3& dims, const Vec3& spacing) {
  Geometry g;
  g.dims = dims;
  g.spacing_mm = spacing;
  g.origin_mm = {-12.5, 3.0, 40.0};
  return g;
}

MaskVolume noise_mask(const Geometry& g, double fill, unsigned seed) {
  MaskVolume m(g, 0);
  std::mt19937 rng(seed);
  std::bernoulli_distribution on(fill);
  for (auto& v : m.voxels) v = on(rng) ? 1 : 0;
  return m;
}

// Union of random ellipsoids (in voxel units), some of which cross the scan border.
MaskVolume blob_mask(const Geometry& g, int blobs, unsigned seed) {
  MaskVolume m(g, 0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int b = 0; b < blobs; ++b) {
    const Vec3 c{u(rng) * double(g.dims[0]), u(rng) * double(g.dims[1]), u(rng) * double(g.dims[2])};
    const Vec3 r{1.0 + u(rng) * 5.0, 1.0 + u(rng) * 5.0, 1.0 + u(rng) * 4.0};
    for (int64_t k = 0; k < g.dims[2]; ++k)
      for (int64_t j = 0; j < g.dims[1]; ++j)
        for (int64_t i = 0; i < g.dims[0]; ++i) {
          const double x = (double(i) - c[0]) / r[0], y = (double(j) - c[1]) / r[1], z = (double(k) - c[2]) / r[2];
          if (x * x + y * y + z * z <= 1.0) m.at(i, j, k) = 1;
        }
  }
  return m;
}

// Nearest non-region voxel centre by exhaustive search over the scan grown by one
// voxel on every side (voxels outside the scan are non-region; the nearest of
// them always lies in that first outside layer).
std::vector<double> brute_force_mm(const MaskVolume& mask, const Region& region) {
  const Geometry& g = mask.geometry;
  std::vector<Index3> outside;
  for (int64_t k = -1; k <= g.dims[2]; ++k)
    for (int64_t j = -1; j <= g.dims[1]; ++j)
      for (int64_t i = -1; i <= g.dims[0]; ++i)
        if (!g.contains({i, j, k}) || !mask.at(i, j, k)) outside.push_back({i, j, k});
  std::vector<double> out(static_cast<size_t>(region.size()));
  for (int64_t r = 0; r < region.size(); ++r) {
    const Index3 p = region.scan_ijk_of(r);
    double best = std::numeric_limits<double>::infinity();
    for (const Index3& q : outside) {
      const double dx = double(p[0] - q[0]) * g.spacing_mm[0], dy = double(p[1] - q[1]) * g.spacing_mm[1],
                   dz = double(p[2] - q[2]) * g.spacing_mm[2];
      best = std::min(best, dx * dx + dy * dy + dz * dz);
    }
    out[static_cast<size_t>(r)] = std::sqrt(best);
  }
  return out;
}

void expect_matches_brute_force(const MaskVolume& mask, int threads) {
  const Region region = Region::from_mask(mask);
  ASSERT_GT(region.size(), 0);
  RunContext ctx;
  ctx.threads = threads;
  const std::vector<float> dfb = distance_from_boundary_mm(region, ctx);
  const std::vector<double> truth = brute_force_mm(mask, region);
  ASSERT_EQ(dfb.size(), truth.size());
  int mismatches = 0;
  for (size_t r = 0; r < dfb.size(); ++r) {
    // Exact to float rounding: within one float ulp of the true distance.
    const double tol = std::max(1e-7, truth[r] * 1.2e-7);
    if (std::abs(double(dfb[r]) - truth[r]) > tol && ++mismatches <= 5)
      ADD_FAILURE() << "region voxel " << r << " at " << region.scan_ijk_of(r)[0] << ","
                    << region.scan_ijk_of(r)[1] << "," << region.scan_ijk_of(r)[2] << ": dfb " << dfb[r]
                    << " mm, brute force " << truth[r] << " mm";
  }
  EXPECT_EQ(mismatches, 0);
}

struct Case {
  Index3 dims;
  Vec3 spacing;
};

class EdtBruteForce : public ::testing::TestWithParam<Case> {};

TEST_P(EdtBruteForce, RandomBlobsMatchBruteForce) {
  const Geometry g = grid(GetParam().dims, GetParam().spacing);
  for (unsigned seed = 1; seed <= 3; ++seed) expect_matches_brute_force(blob_mask(g, 6, seed), 2);
}

TEST_P(EdtBruteForce, NoiseMasksMatchBruteForce) {
  const Geometry g = grid(GetParam().dims, GetParam().spacing);
  expect_matches_brute_force(noise_mask(g, 0.5, 11), 1);
  expect_matches_brute_force(noise_mask(g, 0.85, 12), 2);
  expect_matches_brute_force(noise_mask(g, 0.97, 13), 2);
}

TEST_P(EdtBruteForce, FullScanRegionCountsOutsideAsNonRegion) {
  // Every voxel is region: the nearest non-region voxels are just past the scan border.
  const Geometry g = grid(GetParam().dims, GetParam().spacing);
  expect_matches_brute_force(MaskVolume(g, 1), 2);
}

INSTANTIATE_TEST_SUITE_P(Spacings, EdtBruteForce,
                         ::testing::Values(Case{{17, 15, 13}, {1.0, 1.0, 1.0}}, Case{{16, 19, 11}, {0.7, 0.7, 1.0}},
                                           Case{{13, 14, 18}, {0.5, 2.5, 1.25}},
                                           Case{{20, 9, 14}, {3.0, 0.4, 0.9}}));

TEST(Edt, SingleVoxelAndThinLines) {
  const Geometry g = grid({7, 8, 9}, {0.6, 0.9, 1.7});
  MaskVolume one(g, 0);
  one.at(3, 4, 5) = 1;
  const Region r1 = Region::from_mask(one);
  const std::vector<float> d1 = distance_from_boundary_mm(r1);
  ASSERT_EQ(d1.size(), 1u);
  EXPECT_FLOAT_EQ(d1[0], 0.6f);  // the smallest spacing
  MaskVolume line(g, 0);
  for (int64_t k = 0; k < 9; ++k) line.at(2, 2, k) = 1;  // crosses the whole scan along z
  expect_matches_brute_force(line, 2);
}

TEST(Edt, EmptyRegionGivesEmptyField) {
  const Region empty = Region::from_mask(MaskVolume(grid({5, 5, 5}, {1, 1, 1}), 0));
  DfbWork work;
  EXPECT_TRUE(distance_from_boundary_mm(empty, {}, work).empty());
  EXPECT_EQ(work.voxels_visited, 0);
}

TEST(Edt, IdenticalBitsForAnyThreadCount) {
  const Geometry g = grid({70, 60, 50}, {0.7, 0.7, 1.0});
  const Region region = Region::from_mask(blob_mask(g, 40, 99));
  std::vector<std::vector<float>> results;
  std::vector<int64_t> work;
  for (int threads : {1, 2, 3, 0}) {
    RunContext ctx;
    ctx.threads = threads;
    DfbWork w;
    results.push_back(distance_from_boundary_mm(region, ctx, w));
    work.push_back(w.voxels_visited);
  }
  for (size_t t = 1; t < results.size(); ++t) {
    ASSERT_EQ(results[t].size(), results[0].size());
    EXPECT_EQ(std::memcmp(results[t].data(), results[0].data(), results[0].size() * sizeof(float)), 0)
        << "thread setting #" << t;
    EXPECT_EQ(work[t], work[0]);
  }
}

TEST(Edt, AnalyticSphere) {
  // Sphere of radius R mm about a voxel centre: DFB(p) = R - |p - c| up to the
  // voxel discretisation of the wall (the nearest outside centre lies beyond R, and
  // within one voxel diagonal of the true surface).
  const Geometry g = grid({61, 61, 45}, {0.7, 0.7, 1.0});
  const double R = 18.0;
  MaskVolume m(g, 0);
  const Index3 c{30, 30, 22};
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const double dx = double(i - c[0]) * 0.7, dy = double(j - c[1]) * 0.7, dz = double(k - c[2]) * 1.0;
        if (dx * dx + dy * dy + dz * dz <= R * R) m.at(i, j, k) = 1;
      }
  const Region region = Region::from_mask(m);
  const std::vector<float> dfb = distance_from_boundary_mm(region);
  const double diag = std::sqrt(0.7 * 0.7 * 2 + 1.0);
  for (int64_t r = 0; r < region.size(); ++r) {
    const Index3 p = region.scan_ijk_of(r);
    const double rho = std::sqrt(std::pow(double(p[0] - c[0]) * 0.7, 2) + std::pow(double(p[1] - c[1]) * 0.7, 2) +
                                 std::pow(double(p[2] - c[2]) * 1.0, 2));
    ASSERT_GE(dfb[static_cast<size_t>(r)], R - rho - 1e-4) << r;
    ASSERT_LE(dfb[static_cast<size_t>(r)], R - rho + diag) << r;
  }
  EXPECT_NEAR(dfb[static_cast<size_t>(region.region_index_scan_ijk(c))], R, 1.0);
}

TEST(Edt, AnalyticTubeAlongZReachesTheScanEnds) {
  // A straight tube through the whole scan along z, radius R: DFB(p) = min(R - rho,
  // distance to the scan end faces), up to the voxel discretisation of the wall.
  const Geometry g = grid({41, 45, 60}, {0.8, 0.8, 1.2});
  const double R = 12.0, cx = 20 * 0.8, cy = 22 * 0.8;
  MaskVolume m(g, 0);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const double dx = double(i) * 0.8 - cx, dy = double(j) * 0.8 - cy;
        if (dx * dx + dy * dy <= R * R) m.at(i, j, k) = 1;
      }
  const Region region = Region::from_mask(m);
  const std::vector<float> dfb = distance_from_boundary_mm(region);
  const double diag = 0.8 * std::sqrt(2.0);
  for (int64_t r = 0; r < region.size(); ++r) {
    const Index3 p = region.scan_ijk_of(r);
    const double rho = std::hypot(double(p[0]) * 0.8 - cx, double(p[1]) * 0.8 - cy);
    const double to_ends = 1.2 * double(std::min(p[2] + 1, g.dims[2] - p[2]));
    const double lo = std::min(R - rho, to_ends), hi = std::min(R - rho + diag, to_ends);
    ASSERT_GE(dfb[static_cast<size_t>(r)], lo - 1e-4) << r;
    ASSERT_LE(dfb[static_cast<size_t>(r)], hi + 1e-4) << r;
  }
}

// The same small region placed in a small scan and in a huge one (never allocated:
// the Region is built from box indices) does the same work, bounded by the region.
TEST(Edt, WorkFollowsTheRegionNotTheScan) {
  const Geometry small = grid({30, 28, 26}, {0.7, 0.7, 1.0});
  const MaskVolume mask = blob_mask(small, 8, 5);
  const Region in_small = Region::from_mask(mask);
  Geometry huge = small;
  huge.dims = {4096, 4096, 4096};  // 6.9e10 voxels
  const Region in_huge = Region::from_box_indices(huge, {2000, 3000, 1000}, in_small.box_dims(), in_small.box_indices());
  DfbWork w_small, w_huge;
  const std::vector<float> a = distance_from_boundary_mm(in_small, {}, w_small);
  const std::vector<float> b = distance_from_boundary_mm(in_huge, {}, w_huge);
  EXPECT_EQ(a, b);
  EXPECT_EQ(w_small.voxels_visited, w_huge.voxels_visited);
  EXPECT_GT(w_small.voxels_visited, 6 * in_small.size());
  EXPECT_LE(w_small.voxels_visited, 9 * in_small.size());

  // A thin tube in a big box: work stays proportional to the region, far below the box.
  Geometry box_geom = small;
  box_geom.dims = {200, 200, 200};
  MaskVolume diag(box_geom, 0);
  for (int64_t t = 0; t < 200; ++t)
    for (int64_t dj = -1; dj <= 1; ++dj)
      for (int64_t dk = -1; dk <= 1; ++dk) {
        const int64_t j = std::clamp<int64_t>(t + dj, 0, 199), k = std::clamp<int64_t>(t + dk, 0, 199);
        diag.at(t, j, k) = 1;
      }
  const Region tube = Region::from_mask(diag);
  DfbWork w_tube;
  distance_from_boundary_mm(tube, {}, w_tube);
  EXPECT_LE(w_tube.voxels_visited, 9 * tube.size());
  EXPECT_LT(w_tube.voxels_visited, tube.box_dims()[0] * tube.box_dims()[1] * tube.box_dims()[2] / 100);
}

TEST(Edt, ProgressCanCancel) {
  const Region region = Region::from_mask(blob_mask(grid({20, 20, 20}, {1, 1, 1}), 4, 3));
  std::vector<double> seen;
  RunContext ctx;
  ctx.progress = [&](std::string_view stage, double f) {
    EXPECT_EQ(stage, "dfb");
    seen.push_back(f);
    return f < 0.5;
  };
  EXPECT_THROW(distance_from_boundary_mm(region, ctx), Cancelled);
  EXPECT_EQ(seen.size(), 3u);  // 0, 1/3, then 2/3 cancels
}

}  // namespace
}  // namespace skelnav
