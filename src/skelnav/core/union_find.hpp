#pragma once
// Disjoint sets over 0..n-1 held as a parent array (parent[i] == i: a root), for grouping
// faces into patches (render/coverage.cpp, render/missed_patch_tour.cpp). Path halving on
// every find; no ranks (the sets are small surface patches). Not thread safe.

#include <cstdint>
#include <vector>

namespace skelnav::detail {

/// The root of a's set, halving the path on the way.
inline int64_t find_root(std::vector<int64_t>& parent, int64_t a) {
  while (parent[static_cast<size_t>(a)] != a) {
    parent[static_cast<size_t>(a)] = parent[static_cast<size_t>(parent[static_cast<size_t>(a)])];
    a = parent[static_cast<size_t>(a)];
  }
  return a;
}

}  // namespace skelnav::detail
