#pragma once
// The priority queue of the minimum-cost tree's Dijkstra (mcs_tree.cpp): a radix heap
// (Ahuja, Mehlhorn, Orlin and Tarjan, 1990) over the bit patterns of the costs.

#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cstdint>
#include <utility>
#include <vector>

namespace skelnav::detail {

/// Pops (cost, id) pairs in increasing order of cost, then of id: the order of a binary heap
/// ordered so, so the tree does not depend on which of the two holds the queue. The tree's
/// ids are box indices, which order region voxels as their region indices do; a box index
/// needs no lookup to find a voxel's neighbours, and as a 32-bit Id (boxes below 2^32 voxels)
/// keeps an entry at 16 bytes, moved in a pop's redistribution. Each entry carries `dfs_mm`,
/// which the search would otherwise look up. Monotone: a pushed cost must not be below the
/// last popped one (Dijkstra's, whose edge costs are not negative). Costs are finite and not
/// negative: their bit patterns, as unsigned integers, are ordered as they are. An entry moves
/// to a lower bucket at most 64 times, in practice a few: O(1) amortised a push, O(64) a pop at
/// worst; memory: 16 bytes an entry (24 with a 64-bit Id).
template <class Id>
class RadixHeap {
 public:
  bool empty() const { return size_ == 0; }

  void push(double cost, Id id, float dfs_mm = 0) {
    const uint64_t key = std::bit_cast<uint64_t>(cost);
    assert(cost >= 0 && key >= last_);
    const int b = bucket_of(key);
    const Entry e{key, id, dfs_mm};
    if (b == 0) {
      // Equal to the last cost popped (ties are rare): kept in descending id order.
      auto& ties = buckets_[0];
      ties.insert(std::upper_bound(ties.begin(), ties.end(), e, [](const Entry& x, const Entry& y) { return x.id > y.id; }), e);
    } else {
      buckets_[static_cast<size_t>(b)].push_back(e);
      nonempty_ |= uint64_t{1} << b;
      smallest_[static_cast<size_t>(b)] = std::min(smallest_[static_cast<size_t>(b)], key);
    }
    ++size_;
  }

  /// The entry of smallest (cost, id). Not empty().
  struct Popped {
    double cost;
    Id id;
    float dfs_mm;
  };
  Popped pop() {
    assert(size_ > 0);
    auto& ties = buckets_[0];
    if (ties.empty()) {
      // The first non-empty bucket holds the smallest cost: it becomes the last one, and the
      // bucket's entries, all within its bit range, spread over the buckets below.
      assert(nonempty_ != 0);
      const int b = std::countr_zero(nonempty_);
      auto& from = buckets_[static_cast<size_t>(b)];
      last_ = smallest_[static_cast<size_t>(b)];  // (kept as entries came: no pass to find it)
      for (const Entry& e : from) {
        const int to = bucket_of(e.key);
        assert(to < b);  // the new last agrees with them above bit b - 1
        buckets_[static_cast<size_t>(to)].push_back(e);
        nonempty_ |= uint64_t{1} << to;
        smallest_[static_cast<size_t>(to)] = std::min(smallest_[static_cast<size_t>(to)], e.key);
      }
      from.clear();
      smallest_[static_cast<size_t>(b)] = kNone;
      nonempty_ &= ~(uint64_t{1} << b) & ~uint64_t{1};  // (bucket 0 is not in the mask)
      if (ties.size() > 1)  // (usually the one smallest)
        std::sort(ties.begin(), ties.end(), [](const Entry& x, const Entry& y) { return x.id > y.id; });
    }
    const Entry e = ties.back();
    ties.pop_back();
    --size_;
    return {std::bit_cast<double>(e.key), e.id, e.dfs_mm};
  }

 private:
  struct Entry {
    uint64_t key;
    Id id;
    float dfs_mm;
  };
  static constexpr std::array<uint64_t, 64> filled(uint64_t x) {
    std::array<uint64_t, 64> a{};
    a.fill(x);
    return a;
  }
  // 0: equal to the last popped; b >= 1: the highest bit in which it differs is bit b - 1
  // (b <= 63: bit 63, the sign, is 0 in every cost).
  int bucket_of(uint64_t key) const { return key == last_ ? 0 : 64 - std::countl_zero(key ^ last_); }

  static constexpr uint64_t kNone = ~uint64_t{0};
  std::array<std::vector<Entry>, 64> buckets_;
  std::array<uint64_t, 64> smallest_ = filled(kNone);  // the smallest key in each bucket (b >= 1)
  uint64_t nonempty_ = 0;  // bit b: buckets_[b] (b >= 1) holds entries
  uint64_t last_ = 0;
  size_t size_ = 0;
};

}  // namespace skelnav::detail
