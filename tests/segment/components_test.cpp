// Connected components against a brute-force union-find on random masks, the
// deterministic labelling order, and the cost of a seeded flood.

#include "skelnav/segment/components.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>

namespace skelnav {
namespace {

struct UnionFind {
  std::vector<int64_t> parent;
  explicit UnionFind(int64_t n) : parent(static_cast<size_t>(n)) { std::iota(parent.begin(), parent.end(), 0); }
  int64_t find(int64_t x) {
    while (parent[static_cast<size_t>(x)] != x) x = parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
    return x;
  }
  void unite(int64_t a, int64_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
};

// Brute force: union every selected pair of neighbours; component of each voxel = its root.
std::vector<int64_t> brute_force_roots(const Geometry& g, const std::vector<uint8_t>& on, int connectivity) {
  UnionFind uf(g.voxel_count());
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const int64_t l = g.linear_index(i, j, k);
        if (!on[static_cast<size_t>(l)]) continue;
        for (int64_t dk = -1; dk <= 1; ++dk)
          for (int64_t dj = -1; dj <= 1; ++dj)
            for (int64_t di = -1; di <= 1; ++di) {
              const int order = (di != 0) + (dj != 0) + (dk != 0);
              if (order == 0 || (connectivity == 6 && order > 1)) continue;
              const Index3 n{i + di, j + dj, k + dk};
              if (!g.contains(n) || !on[static_cast<size_t>(g.linear_index(n))]) continue;
              uf.unite(l, g.linear_index(n));
            }
      }
  std::vector<int64_t> roots(static_cast<size_t>(g.voxel_count()), -1);
  for (int64_t l = 0; l < g.voxel_count(); ++l)
    if (on[static_cast<size_t>(l)]) roots[static_cast<size_t>(l)] = uf.find(l);
  return roots;
}

class Components : public ::testing::TestWithParam<std::tuple<int, double>> {};

TEST_P(Components, MatchBruteForceUnionFind) {
  const auto [connectivity, fill] = GetParam();
  Geometry g;
  g.dims = {13, 9, 7};
  g.spacing_mm = {0.5, 0.8, 2.0};
  std::mt19937 rng(17);
  std::bernoulli_distribution bit(fill);
  std::vector<uint8_t> on(static_cast<size_t>(g.voxel_count()));
  for (auto& v : on) v = bit(rng);
  const auto pred = [&](int64_t l) { return on[static_cast<size_t>(l)] != 0; };

  const std::vector<ComponentReport> comps = label_components(g, pred, connectivity);
  const std::vector<int64_t> roots = brute_force_roots(g, on, connectivity);
  // With the union-find keeping the smallest index as root, roots in ascending order
  // are exactly the first voxels of the components in scan order.
  std::map<int64_t, int64_t> size_of_root;
  for (int64_t r : roots)
    if (r >= 0) ++size_of_root[r];
  ASSERT_EQ(comps.size(), size_of_root.size());
  size_t n = 0;
  for (const auto& [root, size] : size_of_root) {
    const ComponentReport& c = comps[n++];
    EXPECT_EQ(c.label, static_cast<int64_t>(n));
    EXPECT_EQ(g.linear_index(c.first_ijk), root);
    EXPECT_EQ(c.voxels, size);
    EXPECT_NEAR(c.volume_ml, static_cast<double>(size) * 0.5 * 0.8 * 2.0 / 1000.0, 1e-12);
    // The flood from its first voxel collects exactly the voxels with that root.
    const FloodResult f = flood_component(g, pred, connectivity, c.first_ijk);
    ASSERT_EQ(static_cast<int64_t>(f.linear_indices.size()), size);
    EXPECT_TRUE(std::is_sorted(f.linear_indices.begin(), f.linear_indices.end()));
    Index3 lo = c.first_ijk, hi = c.first_ijk;
    bool border = false;
    for (int64_t l : f.linear_indices) {
      EXPECT_EQ(roots[static_cast<size_t>(l)], root);
      const Index3 p = g.ijk_of(l);
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[a]);
        hi[a] = std::max(hi[a], p[a]);
        border |= p[a] == 0 || p[a] == g.dims[a] - 1;
      }
    }
    EXPECT_EQ(c.min_ijk, lo);
    EXPECT_EQ(c.max_ijk, hi);
    EXPECT_EQ(c.touches_border, border);
    EXPECT_EQ(f.report.voxels, size);
  }
}

INSTANTIATE_TEST_SUITE_P(ConnectivityAndFill, Components,
                         ::testing::Combine(::testing::Values(6, 26), ::testing::Values(0.15, 0.3, 0.6)));

TEST(Components, DiagonalNeighboursJoinOnlyWith26Connectivity) {
  Geometry g;
  g.dims = {4, 4, 4};
  std::vector<uint8_t> on(64, 0);
  on[static_cast<size_t>(g.linear_index(1, 1, 1))] = 1;
  on[static_cast<size_t>(g.linear_index(2, 2, 2))] = 1;  // corner-touching
  const auto pred = [&](int64_t l) { return on[static_cast<size_t>(l)] != 0; };
  EXPECT_EQ(label_components(g, pred, 6).size(), 2u);
  EXPECT_EQ(label_components(g, pred, 26).size(), 1u);
  EXPECT_THROW(label_components(g, pred, 18), std::invalid_argument);
}

TEST(Components, SeededFloodCostFollowsTheComponentNotTheScan) {
  Geometry g;
  g.dims = {200, 200, 100};  // 4M voxels
  // A 5x5x5 cube of selected voxels somewhere inside.
  const auto pred = [&](int64_t l) {
    const Index3 p = g.ijk_of(l);
    return p[0] >= 50 && p[0] < 55 && p[1] >= 60 && p[1] < 65 && p[2] >= 70 && p[2] < 75;
  };
  const FloodResult f = flood_component(g, pred, 26, {52, 62, 72});
  EXPECT_EQ(f.report.voxels, 125);
  EXPECT_EQ(f.report.min_ijk, (Index3{50, 60, 70}));
  EXPECT_EQ(f.report.max_ijk, (Index3{54, 64, 74}));
  EXPECT_LE(f.voxels_tested, 27 * 125);  // never walks the 4M-voxel scan
  // An unselected or outside seed: empty.
  EXPECT_TRUE(flood_component(g, pred, 26, {0, 0, 0}).linear_indices.empty());
  EXPECT_TRUE(flood_component(g, pred, 26, {-1, 0, 0}).linear_indices.empty());
}

TEST(Components, RegionFromScanIndicesHoldsExactlyThoseVoxels) {
  Geometry g;
  g.dims = {6, 5, 4};
  g.spacing_mm = {0.7, 0.9, 1.6};
  g.origin_mm = {3, -4, 10};
  const std::vector<int64_t> idx = {g.linear_index(0, 0, 0), g.linear_index(3, 1, 0), g.linear_index(5, 4, 3)};
  const Region r = region_from_scan_indices(g, idx);
  ASSERT_EQ(r.size(), 3);
  for (int64_t v = 0; v < 3; ++v) EXPECT_EQ(g.linear_index(r.scan_ijk_of(v)), idx[static_cast<size_t>(v)]);
  EXPECT_EQ(r.box_min_ijk(), (Index3{-1, -1, -1}));
  EXPECT_EQ(r.box_dims(), (Index3{8, 7, 6}));
  EXPECT_TRUE(region_from_scan_indices(g, {}).empty());
}

}  // namespace
}  // namespace skelnav
