// region_topology against brute force (every vertex, edge, face and cube of the voxels' cubes
// listed; components and cavities by flood fill) on random masks, and the loops of shapes
// whose topology is known.

#include "skelnav/core/region_topology.hpp"

#include <gtest/gtest.h>

#include <array>
#include <functional>
#include <queue>
#include <random>
#include <set>

namespace skelnav {
namespace {

MaskVolume empty_mask(const Index3& dims) {
  Geometry g;
  g.dims = dims;
  return MaskVolume(g, 0);
}

// chi = V - E + F - C with each cell named by its doubled coordinates (odd: the cell spans
// that axis), counted once whatever the number of cubes sharing it.
int64_t brute_euler(const MaskVolume& m) {
  std::set<std::array<int64_t, 3>> cells[4];  // by dimension
  const Index3& d = m.geometry.dims;
  for (int64_t k = 0; k < d[2]; ++k)
    for (int64_t j = 0; j < d[1]; ++j)
      for (int64_t i = 0; i < d[0]; ++i) {
        if (!m.at({i, j, k})) continue;
        for (int64_t a = 0; a <= 2; ++a)
          for (int64_t b = 0; b <= 2; ++b)
            for (int64_t c = 0; c <= 2; ++c) {
              const std::array<int64_t, 3> cell{2 * i + a, 2 * j + b, 2 * k + c};
              cells[(a == 1) + (b == 1) + (c == 1)].insert(cell);
            }
      }
  return static_cast<int64_t>(cells[0].size()) - static_cast<int64_t>(cells[1].size()) +
         static_cast<int64_t>(cells[2].size()) - static_cast<int64_t>(cells[3].size());
}

// Components of the voxels where `in` holds, by flood fill with the given neighbour offsets,
// over the mask's grid grown by one voxel on every side (all outside); `touches_outside`
// counts the ones that reach that border.
int64_t flood_components(const MaskVolume& m, bool want_in, int connectivity, int64_t* touching_border) {
  const Index3& d = m.geometry.dims;
  const Index3 n{d[0] + 2, d[1] + 2, d[2] + 2};
  const auto in = [&](int64_t i, int64_t j, int64_t k) {
    const bool inside = i >= 1 && j >= 1 && k >= 1 && i <= d[0] && j <= d[1] && k <= d[2];
    const bool region = inside && m.at({i - 1, j - 1, k - 1}) != 0;
    return region == want_in;
  };
  std::vector<char> seen(static_cast<size_t>(n[0] * n[1] * n[2]), 0);
  const auto id = [&](int64_t i, int64_t j, int64_t k) { return static_cast<size_t>(i + n[0] * (j + n[1] * k)); };
  int64_t count = 0, border = 0;
  for (int64_t k = 0; k < n[2]; ++k)
    for (int64_t j = 0; j < n[1]; ++j)
      for (int64_t i = 0; i < n[0]; ++i) {
        if (!in(i, j, k) || seen[id(i, j, k)]) continue;
        ++count;
        bool reaches = false;
        std::queue<Index3> q;
        q.push({i, j, k});
        seen[id(i, j, k)] = 1;
        while (!q.empty()) {
          const Index3 p = q.front();
          q.pop();
          reaches |= p[0] == 0 || p[1] == 0 || p[2] == 0 || p[0] == n[0] - 1 || p[1] == n[1] - 1 || p[2] == n[2] - 1;
          for (int64_t dk = -1; dk <= 1; ++dk)
            for (int64_t dj = -1; dj <= 1; ++dj)
              for (int64_t di = -1; di <= 1; ++di) {
                const int64_t steps = (di != 0) + (dj != 0) + (dk != 0);
                if (steps == 0 || (connectivity == 6 && steps > 1)) continue;
                const int64_t a = p[0] + di, b = p[1] + dj, c = p[2] + dk;
                if (a < 0 || b < 0 || c < 0 || a >= n[0] || b >= n[1] || c >= n[2]) continue;
                if (!in(a, b, c) || seen[id(a, b, c)]) continue;
                seen[id(a, b, c)] = 1;
                q.push({a, b, c});
              }
        }
        border += reaches;
      }
  if (touching_border) *touching_border = border;
  return count;
}

TEST(RegionTopology, MatchesBruteForceOnRandomMasks) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 60; ++trial) {
    const Index3 dims{3 + trial % 7, 2 + trial % 5, 2 + trial % 6};
    MaskVolume m = empty_mask(dims);
    std::bernoulli_distribution on(0.25 + 0.5 * (trial % 3) / 2.0);
    for (auto& v : m.voxels) v = on(rng) ? 1 : 0;
    const Region region = Region::from_mask(m);
    if (region.empty()) continue;
    SCOPED_TRACE("trial " + std::to_string(trial));
    const RegionTopology t = region_topology(region);
    EXPECT_EQ(t.euler_characteristic, brute_euler(m));
    EXPECT_EQ(t.components, flood_components(m, true, 26, nullptr));
    int64_t outside = 0;
    const int64_t background = flood_components(m, false, 6, &outside);
    EXPECT_EQ(outside, 1);  // (the grown border joins every part that reaches it)
    EXPECT_EQ(t.cavities, background - outside);
    EXPECT_EQ(t.loops, t.components + t.cavities - t.euler_characteristic);
    EXPECT_GE(t.loops, 0);
  }
}

// A mask of the voxels where shape(i, j, k) holds, on an n^3 grid.
MaskVolume shape_mask(int64_t n, const std::function<bool(int64_t, int64_t, int64_t)>& shape) {
  MaskVolume m = empty_mask({n, n, n});
  for (int64_t k = 0; k < n; ++k)
    for (int64_t j = 0; j < n; ++j)
      for (int64_t i = 0; i < n; ++i) m.at({i, j, k}) = shape(i, j, k) ? 1 : 0;
  return m;
}

TEST(RegionTopology, CountsTheLoopsOfKnownShapes) {
  const auto loops = [](const MaskVolume& m) { return region_topology(Region::from_mask(m)).loops; };
  const auto cavities = [](const MaskVolume& m) { return region_topology(Region::from_mask(m)).cavities; };
  // A solid ball, and a bent tube: no loop.
  EXPECT_EQ(loops(shape_mask(20, [](int64_t i, int64_t j, int64_t k) {
              return (i - 10) * (i - 10) + (j - 10) * (j - 10) + (k - 10) * (k - 10) < 64;
            })),
            0);
  EXPECT_EQ(loops(shape_mask(20, [](int64_t i, int64_t j, int64_t k) {
              return (k > 3 && k < 7 && i > 2 && i < 17 && j > 2 && j < 6) || (i > 13 && i < 17 && j > 2 && j < 6 && k > 3 && k < 16);
            })),
            0);
  // A ring (a torus of square section): one loop; two rings apart: two.
  const auto ring = [](int64_t i, int64_t j, int64_t k, int64_t c) {
    const int64_t r2 = (i - c) * (i - c) + (j - 10) * (j - 10);
    return k > 8 && k < 12 && r2 >= 9 && r2 <= 36;
  };
  EXPECT_EQ(loops(shape_mask(20, [&](int64_t i, int64_t j, int64_t k) { return ring(i, j, k, 10); })), 1);
  EXPECT_EQ(loops(shape_mask(30, [&](int64_t i, int64_t j, int64_t k) {
              return ring(i, j, k, 8) || ring(i, j, k, 22);
            })),
            2);
  // A hollow cube: one cavity, no loop.
  const MaskVolume hollow = shape_mask(12, [](int64_t i, int64_t j, int64_t k) {
    const bool in_box = i >= 2 && j >= 2 && k >= 2 && i <= 9 && j <= 9 && k <= 9;
    const bool in_hole = i >= 4 && j >= 4 && k >= 4 && i <= 7 && j <= 7 && k <= 7;
    return in_box && !in_hole;
  });
  EXPECT_EQ(cavities(hollow), 1);
  EXPECT_EQ(loops(hollow), 0);
  // Two tubes that touch only at one corner voxel (26-adjacent) close a loop with a bend.
  EXPECT_EQ(loops(shape_mask(12, [](int64_t i, int64_t j, int64_t k) {
              const bool u = (k == 2 && j == 2 && i >= 2 && i <= 8) || (i == 2 && j == 2 && k >= 2 && k <= 8) ||
                             (i == 8 && j == 2 && k >= 2 && k <= 7) || (k == 8 && j == 2 && i >= 2 && i <= 7);
              return u;
            })),
            1);
}

}  // namespace
}  // namespace skelnav
