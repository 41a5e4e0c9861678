// The radix heap pops (cost, voxel) in exactly the order of a binary heap ordered by cost,
// then voxel, for Dijkstra-like (monotone) pushes, ties included.

#include "skelnav/skeleton/radix_heap.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <queue>
#include <random>

namespace skelnav::detail {
namespace {

struct Smaller {
  bool operator()(const std::pair<double, int32_t>& a, const std::pair<double, int32_t>& b) const {
    return a > b;  // std::priority_queue pops the largest: the smallest pair comes first
  }
};

TEST(RadixHeap, PopsInCostThenVoxelOrderLikeABinaryHeap) {
  for (const bool coarse_costs : {false, true}) {
    std::mt19937 random(7);
    RadixHeap<int32_t> heap;
    std::priority_queue<std::pair<double, int32_t>, std::vector<std::pair<double, int32_t>>, Smaller> truth;
    std::uniform_int_distribution<int32_t> voxel(0, 1 << 20);
    std::uniform_real_distribution<double> step(0.01, 3.0);
    std::uniform_int_distribution<int> small_step(0, 3);  // coarse costs: many exact ties, and 0 steps
    auto push = [&](double cost) {
      const int32_t v = voxel(random);
      heap.push(cost, v, 0.5f * static_cast<float>(v));
      truth.emplace(cost, v);
    };
    push(0.0);
    int64_t popped = 0;
    while (!truth.empty()) {
      ASSERT_FALSE(heap.empty());
      const auto expected = truth.top();
      truth.pop();
      const auto got = heap.pop();
      ASSERT_EQ(got.cost, expected.first) << "pop " << popped;
      ASSERT_EQ(got.id, expected.second) << "pop " << popped;
      ASSERT_EQ(got.dfs_mm, 0.5f * static_cast<float>(got.id)) << "pop " << popped;  // the payload travels with it
      ++popped;
      // Like Dijkstra: new entries cost at least the popped one.
      if (popped < 20000)
        for (int k = 0; k < 3; ++k) push(got.cost + (coarse_costs ? 0.5 * small_step(random) : step(random)));
    }
    EXPECT_TRUE(heap.empty());
    EXPECT_GT(popped, 20000);
  }
}

// Costs over many orders of magnitude (each of the 16 digit positions of a key in use, from
// denormals to 1e300), with exact ties: still the binary heap's order.
TEST(RadixHeap, PopsInOrderOverTheWholeRangeOfCosts) {
  std::mt19937 random(11);
  RadixHeap<int64_t> heap;
  std::priority_queue<std::pair<double, int32_t>, std::vector<std::pair<double, int32_t>>, Smaller> truth;
  std::uniform_int_distribution<int32_t> voxel(0, 1 << 20);
  std::uniform_real_distribution<double> exponent(-320, 300);
  std::uniform_int_distribution<int> kind(0, 3);
  int64_t popped = 0;
  double last = 0;
  const auto push = [&](double cost) {
    const int32_t v = voxel(random);
    heap.push(cost, v);
    truth.emplace(cost, v);
  };
  push(0.0);
  while (!truth.empty()) {
    const auto expected = truth.top();
    truth.pop();
    const auto got = heap.pop();
    ASSERT_EQ(got.cost, expected.first) << "pop " << popped;
    ASSERT_EQ(got.id, expected.second) << "pop " << popped;
    last = got.cost;
    if (++popped < 20000)
      for (int k = 0; k < 3; ++k) {
        const int what = kind(random);
        const double step = std::pow(10.0, exponent(random));
        push(what == 0 ? last : what == 1 ? std::nextafter(last, 1e308) : std::min(last + step, 1e300));
      }
  }
  EXPECT_TRUE(heap.empty());
}

}  // namespace
}  // namespace skelnav::detail
