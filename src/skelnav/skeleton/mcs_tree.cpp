// Minimum-cost spanning tree (paper §2.2): Dijkstra over the region's 26-neighbour
// graph with the DFB cost, accumulating the distance from source.

#include <cassert>
#include <limits>

#include "skelnav/core/neighbourhood.hpp"
#include "skelnav/skeleton/radix_heap.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace skelnav {
namespace {

McsTree empty_tree(int64_t n, int64_t source) {
  McsTree tree;
  tree.source = source;
  tree.parent.assign(static_cast<size_t>(n), -1);
  tree.dfs_mm.assign(static_cast<size_t>(n), -1.0f);
  tree.order.reserve(static_cast<size_t>(n));
  return tree;
}

// The paper's cost: every edge into B weighs 1/dfb(B), so the first discovery of B
// (from the first of its neighbours to leave the heap) already has its final cost.
// Each voxel is pushed exactly once; no decrease-key, no stale entries.
void dijkstra_inverse_dfb(const Region& region, std::span<const float> dfb_mm, McsTree& tree,
                          const RunContext& ctx) {
  const auto nbrs = neighbours26(region.box_geometry());
  const int64_t n = region.size();
  detail::RadixHeap heap;
  // Region voxels not reached yet (the region's bits, cleared as the search finds them).
  std::vector<uint64_t> undiscovered = region.box_bits();
  const int64_t box_source = region.box_index_of(tree.source);
  undiscovered[static_cast<size_t>(box_source >> 6)] &= ~(uint64_t{1} << (box_source & 63));
  tree.dfs_mm[static_cast<size_t>(tree.source)] = 0.0f;
  heap.push(1.0 / dfb_mm[static_cast<size_t>(tree.source)], static_cast<int32_t>(tree.source), box_source, 0.0f);
  const int64_t report_every = std::max<int64_t>(1, n / 100);
  int64_t until_report = report_every;
  while (!heap.empty()) {
    const auto [cost_c, c, box_c, dfs_c] = heap.pop();
    tree.order.push_back(c);
    if (--until_report == 0) {  // (a countdown: a division per voxel cost more than the heap)
      until_report = report_every;
      ctx.report("minimum-cost tree", static_cast<double>(tree.order.size()) / static_cast<double>(n));
    }
    for (const Neighbour& nb : nbrs) {
      // Of a voxel's 26 neighbours all but about one were found before: one bit tells.
      const int64_t box_b = box_c + nb.offset;
      uint64_t& word = undiscovered[static_cast<size_t>(box_b >> 6)];
      const uint64_t bit = uint64_t{1} << (box_b & 63);
      if (!(word & bit)) continue;
      word &= ~bit;
      const int64_t b = region.region_index(box_b);
      tree.parent[static_cast<size_t>(b)] = c;
      const float dfs_b = dfs_c + static_cast<float>(nb.length_mm);
      tree.dfs_mm[static_cast<size_t>(b)] = dfs_b;
      heap.push(cost_c + 1.0 / dfb_mm[static_cast<size_t>(b)], static_cast<int32_t>(b), box_b, dfs_b);
    }
  }
}

// Edge weights that depend on the edge: the textbook Dijkstra with lazy deletion.
void dijkstra_length_over_dfb(const Region& region, std::span<const float> dfb_mm, McsTree& tree,
                              const RunContext& ctx) {
  const auto nbrs = neighbours26(region.box_geometry());
  const int64_t n = region.size();
  std::vector<double> cost(static_cast<size_t>(n), std::numeric_limits<double>::infinity());
  std::vector<uint8_t> settled(static_cast<size_t>(n), 0);
  detail::RadixHeap heap;
  cost[static_cast<size_t>(tree.source)] = 0;
  tree.dfs_mm[static_cast<size_t>(tree.source)] = 0.0f;
  heap.push(0.0, static_cast<int32_t>(tree.source));
  const int64_t report_every = std::max<int64_t>(1, n / 100);
  int64_t until_report = report_every;
  while (!heap.empty()) {
    const auto [cost_c, c, unused_box, unused_dfs] = heap.pop();
    if (settled[static_cast<size_t>(c)]) continue;
    settled[static_cast<size_t>(c)] = 1;
    tree.order.push_back(c);
    if (--until_report == 0) {  // (a countdown: a division per voxel cost more than the heap)
      until_report = report_every;
      ctx.report("minimum-cost tree", static_cast<double>(tree.order.size()) / static_cast<double>(n));
    }
    const int64_t box_c = region.box_index_of(c);
    for (const Neighbour& nb : nbrs) {
      const int64_t b = region.region_index(box_c + nb.offset);
      if (b < 0 || settled[static_cast<size_t>(b)]) continue;
      const double candidate = cost_c + nb.length_mm / dfb_mm[static_cast<size_t>(b)];
      // Equal costs keep the earlier parent: the one that left the heap first.
      if (candidate < cost[static_cast<size_t>(b)]) {
        cost[static_cast<size_t>(b)] = candidate;
        tree.parent[static_cast<size_t>(b)] = c;
        tree.dfs_mm[static_cast<size_t>(b)] = tree.dfs_mm[static_cast<size_t>(c)] + static_cast<float>(nb.length_mm);
        heap.push(candidate, static_cast<int32_t>(b));
      }
    }
  }
}

}  // namespace

McsTree build_mcs_tree(const Region& region, std::span<const float> dfb_mm, int64_t source, EdgeCost cost,
                       const RunContext& ctx) {
  assert(source >= 0 && source < region.size());
  assert(static_cast<int64_t>(dfb_mm.size()) == region.size());
  assert(region.size() < std::numeric_limits<int32_t>::max());
  McsTree tree = empty_tree(region.size(), source);
  if (cost == EdgeCost::kInverseDfb)
    dijkstra_inverse_dfb(region, dfb_mm, tree, ctx);
  else
    dijkstra_length_over_dfb(region, dfb_mm, tree, ctx);
  ctx.report("minimum-cost tree", 1.0);
  return tree;
}

std::vector<int64_t> trace_to_source(const McsTree& tree, int64_t end) {
  std::vector<int64_t> path;
  if (end != tree.source && tree.parent[static_cast<size_t>(end)] < 0) return path;
  for (int64_t v = end; v >= 0; v = tree.parent[static_cast<size_t>(v)]) path.push_back(v);
  return path;
}

std::string to_string(EdgeCost cost) {
  return cost == EdgeCost::kInverseDfb ? "inverse-dfb" : "length-over-dfb";
}

std::string to_string(SourceSide side) {
  switch (side) {
    case SourceSide::kLowestSlice: return "lowest-slice";
    case SourceSide::kHighestSlice: return "highest-slice";
    default: return "farthest";
  }
}

}  // namespace skelnav
