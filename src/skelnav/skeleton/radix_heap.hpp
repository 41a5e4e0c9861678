#pragma once
// The priority queue of the minimum-cost tree's Dijkstra (mcs_tree.cpp): a radix heap
// (Ahuja, Mehlhorn, Orlin and Tarjan, 1990) over the bit patterns of the costs, with 4-bit
// digits.
//
// Why digits: with one bucket per bit, an entry falls one bit at a time toward the last popped
// cost, and is moved again at each. With a bucket per (digit position, digit value), it falls at
// least a whole digit each time: the trees 6% faster over the 120 tubes of
// bench/python/labels_stages.py (2, 3, 5, 6 and 8 bits were slower than 4).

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
/// to a lower bucket at most 16 times (once per digit), in practice a few: O(1) amortised a
/// push, O(16) a pop at worst; memory: 16 bytes an entry (24 with a 64-bit Id).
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
      add(b, e);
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
      // bucket's entries, which agree with it on this bucket's digit and every higher one,
      // spread over the buckets below.
      const int b = lowest_nonempty_bucket();
      auto& from = buckets_[static_cast<size_t>(b)];
      last_ = smallest_[static_cast<size_t>(b)];  // (kept as entries came: no pass to find it)
      for (const Entry& e : from) {
        const int to = bucket_of(e.key);
        assert(to < b);
        if (to == 0)
          ties.push_back(e);
        else
          add(to, e);
      }
      from.clear();
      smallest_[static_cast<size_t>(b)] = kNone;
      nonempty_[static_cast<size_t>(b - 1) / 64] &= ~(uint64_t{1} << ((b - 1) % 64));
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
  static constexpr int kDigitBits = 4;
  static constexpr int kDigitValues = 1 << kDigitBits;
  static constexpr int kDigits = (64 + kDigitBits - 1) / kDigitBits;
  static constexpr int kBuckets = 1 + kDigits * kDigitValues;  // the ties, then (digit, value)
  static constexpr uint64_t kNone = ~uint64_t{0};

  // 0: equal to the last popped. Otherwise the highest digit d in which it differs from the
  // last popped, and its value v there: 1 + d * 16 + v. A bucket's keys all exceed every key of
  // the buckets before it, and agree with one another in digits d and above.
  int bucket_of(uint64_t key) const {
    if (key == last_) return 0;
    const int digit = (63 - std::countl_zero(key ^ last_)) / kDigitBits;
    const int value = static_cast<int>((key >> (digit * kDigitBits)) & (kDigitValues - 1));
    return 1 + digit * kDigitValues + value;
  }
  void add(int b, const Entry& e) {
    buckets_[static_cast<size_t>(b)].push_back(e);
    nonempty_[static_cast<size_t>(b - 1) / 64] |= uint64_t{1} << ((b - 1) % 64);
    smallest_[static_cast<size_t>(b)] = std::min(smallest_[static_cast<size_t>(b)], e.key);
  }
  int lowest_nonempty_bucket() const {
    for (size_t w = 0; w < nonempty_.size(); ++w)
      if (nonempty_[w]) return 1 + static_cast<int>(w * 64) + std::countr_zero(nonempty_[w]);
    assert(false && "pop() on an empty heap");
    return 0;
  }
  static constexpr std::array<uint64_t, kBuckets> filled(uint64_t x) {
    std::array<uint64_t, kBuckets> a{};
    a.fill(x);
    return a;
  }

  std::array<std::vector<Entry>, kBuckets> buckets_;
  std::array<uint64_t, kBuckets> smallest_ = filled(kNone);  // the smallest key in each bucket (b >= 1)
  std::array<uint64_t, (kBuckets - 1 + 63) / 64> nonempty_{};  // bit b - 1: buckets_[b] (b >= 1) holds entries
  uint64_t last_ = 0;
  size_t size_ = 0;
};

}  // namespace skelnav::detail
