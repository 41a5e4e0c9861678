// Minimum-cost spanning tree (paper §2.2): Dijkstra over the region's 26-neighbour
// graph with a DFB cost (EdgeCost, skeletonize.hpp), accumulating the distance from source.
//
//   dijkstra_inverse_dfb      costs of the voxel entered: one push a voxel
//   dijkstra_length_weighted  costs times the step's length: decrease-key by lazy deletion

#include <array>
#include <bit>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>

#include "skelnav/core/huge_pages.hpp"
#include "skelnav/core/neighbourhood.hpp"
#include "skelnav/skeleton/radix_heap.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace skelnav {
namespace {

McsTree empty_tree(int64_t n, int64_t source) {
  McsTree tree;
  tree.source = source;
  // (written at random by the search: on huge pages, see huge_pages.hpp)
  reserve_on_huge_pages(tree.parent, static_cast<size_t>(n));
  reserve_on_huge_pages(tree.dfs_mm, static_cast<size_t>(n));
  reserve_on_huge_pages(tree.order, static_cast<size_t>(n));
  tree.parent.assign(static_cast<size_t>(n), -1);
  tree.dfs_mm.assign(static_cast<size_t>(n), -1.0f);
  return tree;
}

// Costs that depend only on the voxel entered, 1/dfb(B)^Power: the first discovery of B
// (from the first of its neighbours to leave the heap) already has its final cost. Each
// voxel is pushed exactly once; no decrease-key, no stale entries.
template <int Power>
double inverse_power(float dfb_mm) {
  const double d = dfb_mm;
  if constexpr (Power == 1) return 1.0 / d;
  else return 1.0 / (d * d);
}

template <int Power, class Id>
void dijkstra_inverse_dfb(const Region& region, std::span<const float> dfb_mm, McsTree& tree, const RunContext& ctx) {
  // The 9 rows of a voxel's 3x3x3 neighbourhood: the offset of each row's middle voxel and the
  // lengths of the steps to its three voxels (i - 1, i, i + 1).
  struct Row {
    int64_t offset;
    std::array<float, 3> length_mm;
  };
  std::array<Row, 9> rows{};
  {
    const Geometry& g = region.box_geometry();
    size_t r = 0;
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj, ++r) {
        rows[r].offset = g.dims[0] * (dj + g.dims[1] * dk);
        for (int di = -1; di <= 1; ++di) {
          const double x = di * g.spacing_mm.x, y = dj * g.spacing_mm.y, z = dk * g.spacing_mm.z;
          rows[r].length_mm[static_cast<size_t>(di + 1)] = static_cast<float>(std::sqrt(x * x + y * y + z * z));
        }
      }
  }
  const int64_t n = region.size();
  detail::RadixHeap<Id> heap;  // ids: box indices
  // Region voxels not reached yet (the region's bits, cleared as the search finds them).
  std::vector<uint64_t> undiscovered;
  reserve_on_huge_pages(undiscovered, region.box_bits().size() + 1);  // (as the region's own bits)
  undiscovered.assign(region.box_bits().begin(), region.box_bits().end());
  undiscovered.push_back(0);  // (a row's read below may load up to 7 bytes past the last word)
  const auto* undiscovered_bytes = reinterpret_cast<const unsigned char*>(undiscovered.data());
  // The three bits of a row starting at box index `first`: 8 bytes loaded from the byte that
  // holds bit `first` always hold all three (little-endian: no branch for a row across words,
  // read 18 times a voxel).
  const auto row_bits = [&](int64_t first) -> uint64_t {
    if constexpr (std::endian::native == std::endian::little) {
      uint64_t word;
      std::memcpy(&word, undiscovered_bytes + (first >> 3), sizeof word);
      return (word >> (first & 7)) & 7;
    } else {
      const size_t w = static_cast<size_t>(first >> 6);
      const int shift = static_cast<int>(first & 63);
      uint64_t bits = undiscovered[w] >> shift;
      if (shift > 61) bits |= undiscovered[w + 1] << (64 - shift);
      return bits & 7;
    }
  };
  // The undiscovered voxels of box's 3x3x3 neighbourhood as 27 bits (3 a row, rows in order):
  // built without a branch, so the loop below runs once per voxel found, not once per row.
  const auto undiscovered_around = [&](int64_t box) {
    uint64_t bits = 0;
    for (size_t r = 0; r < rows.size(); ++r) bits |= row_bits(box + rows[r].offset - 1) << (3 * r);
    return bits;
  };
  const int64_t box_source = region.box_index_of(tree.source);
  undiscovered[static_cast<size_t>(box_source >> 6)] &= ~(uint64_t{1} << (box_source & 63));
  tree.dfs_mm[static_cast<size_t>(tree.source)] = 0.0f;
  heap.push(inverse_power<Power>(dfb_mm[static_cast<size_t>(tree.source)]), static_cast<Id>(box_source), 0.0f);
  const int64_t report_every = std::max<int64_t>(1, n / 100);
  int64_t until_report = report_every;
  while (!heap.empty()) {
    const auto [cost_c, id_c, dfs_c] = heap.pop();
    const auto box_c = static_cast<int64_t>(id_c);
    const auto c = static_cast<int32_t>(region.region_index(box_c));
    tree.order.push_back(c);
    if (--until_report == 0) {  // (a countdown: a division per voxel cost more than the heap)
      until_report = report_every;
      ctx.report("minimum-cost tree", static_cast<double>(tree.order.size()) / static_cast<double>(n));
    }
    // Of a voxel's 26 neighbours all but about one were found before: the three bits of each
    // of its 9 rows tell at once (a row's test, not a neighbour's, and fewer mispredictions).
    // (The centre row's middle bit is c itself, discovered. Clearing a found voxel's bit
    // leaves the others' as they are: each lies in its own row, read before any is cleared.)
    for (uint64_t around = undiscovered_around(box_c); around; around &= around - 1) {
      const auto bit = static_cast<size_t>(std::countr_zero(around));
      const Row& row = rows[bit / 3];
      const size_t di = bit % 3;
      const int64_t box_b = box_c + row.offset - 1 + static_cast<int64_t>(di);
      undiscovered[static_cast<size_t>(box_b >> 6)] &= ~(uint64_t{1} << (box_b & 63));
      const int64_t b = region.region_index(box_b);
      tree.parent[static_cast<size_t>(b)] = c;
      const float dfs_b = dfs_c + row.length_mm[di];
      tree.dfs_mm[static_cast<size_t>(b)] = dfs_b;
      // (Every voxel goes through the heap. Putting one whose neighbours were all found already
      // straight into the order, as a leaf, spared few pushes (such voxels are rare) and cost a
      // second neighbourhood test for every voxel: over the 120 tubes of
      // bench/python/labels_stages.py the trees took 10% longer.)
      heap.push(cost_c + inverse_power<Power>(dfb_mm[static_cast<size_t>(b)]), static_cast<Id>(box_b), dfs_b);
    }
  }
}

// Edge weights that depend on the edge, |B - C| / dfb(B)^power: Dijkstra with lazy deletion.
// What a relaxation reads of B, its cost so far and its weight per mm, sits in one 8-byte
// record. The voxels settled are bits over the box (as `undiscovered` above), so the about
// 13 of 26 neighbours already settled cost one bit test each, not a region-index lookup;
// each heap entry carries its box index and DFS, so a stale pop needs no lookup either.
struct CostAndWeight {
  float cost;           // lowest cost found so far (+inf: not reached)
  float weight_per_mm;  // 1 / dfb^power
};

template <class Id>
void dijkstra_length_weighted(const Region& region, std::span<const float> dfb_mm, int power, McsTree& tree,
                              const RunContext& ctx) {
  const auto nbrs = neighbours26(region.box_geometry());
  const int64_t n = region.size();
  std::vector<CostAndWeight> state(static_cast<size_t>(n));
  for (size_t v = 0; v < state.size(); ++v) {
    const double inv = 1.0 / dfb_mm[v];
    double w = inv;
    for (int p = 1; p < power; ++p) w *= inv;
    state[v] = {std::numeric_limits<float>::infinity(), static_cast<float>(w)};
  }
  std::vector<uint64_t> unsettled;
  reserve_on_huge_pages(unsettled, region.box_bits().size());  // (as the region's own bits)
  unsettled.assign(region.box_bits().begin(), region.box_bits().end());
  detail::RadixHeap<Id> heap;  // ids: box indices
  state[static_cast<size_t>(tree.source)].cost = 0;
  tree.dfs_mm[static_cast<size_t>(tree.source)] = 0.0f;
  heap.push(0.0, static_cast<Id>(region.box_index_of(tree.source)), 0.0f);
  const int64_t report_every = std::max<int64_t>(1, n / 100);
  int64_t until_report = report_every;
  while (!heap.empty()) {
    const auto [cost_c, id_c, dfs_c] = heap.pop();
    const auto box_c = static_cast<int64_t>(id_c);
    uint64_t& word_c = unsettled[static_cast<size_t>(box_c >> 6)];
    const uint64_t bit_c = uint64_t{1} << (box_c & 63);
    if (!(word_c & bit_c)) continue;  // a stale entry: c was settled at a lower cost
    word_c &= ~bit_c;
    const auto c = static_cast<int32_t>(region.region_index(box_c));
    tree.order.push_back(c);
    if (--until_report == 0) {  // (a countdown: a division per voxel cost more than the heap)
      until_report = report_every;
      ctx.report("minimum-cost tree", static_cast<double>(tree.order.size()) / static_cast<double>(n));
    }
    const auto cost_from_c = static_cast<float>(cost_c);
    for (const Neighbour& nb : nbrs) {
      const int64_t box_b = box_c + nb.offset;
      if (!((unsettled[static_cast<size_t>(box_b >> 6)] >> (box_b & 63)) & 1u)) continue;
      const int64_t b = region.region_index(box_b);
      CostAndWeight& sb = state[static_cast<size_t>(b)];
      const float candidate = cost_from_c + static_cast<float>(nb.length_mm) * sb.weight_per_mm;
      // Equal costs keep the earlier parent: the one that left the heap first.
      if (candidate < sb.cost) {
        sb.cost = candidate;
        tree.parent[static_cast<size_t>(b)] = c;
        const float dfs_b = dfs_c + static_cast<float>(nb.length_mm);
        tree.dfs_mm[static_cast<size_t>(b)] = dfs_b;
        heap.push(candidate, static_cast<Id>(box_b), dfs_b);
      }
    }
  }
}

template <class Id>
void run_dijkstra(const Region& region, std::span<const float> dfb_mm, EdgeCost cost, McsTree& tree, const RunContext& ctx) {
  if (cost == EdgeCost::kInverseDfb)
    dijkstra_inverse_dfb<1, Id>(region, dfb_mm, tree, ctx);
  else if (cost == EdgeCost::kInverseDfbSquared)
    dijkstra_inverse_dfb<2, Id>(region, dfb_mm, tree, ctx);
  else
    dijkstra_length_weighted<Id>(region, dfb_mm, dfb_power(cost), tree, ctx);
}

}  // namespace

McsTree build_mcs_tree(const Region& region, std::span<const float> dfb_mm, int64_t source, EdgeCost cost,
                       const RunContext& ctx) {
  assert(source >= 0 && source < region.size());
  assert(static_cast<int64_t>(dfb_mm.size()) == region.size());
  assert(region.size() < std::numeric_limits<int32_t>::max());
  McsTree tree = empty_tree(region.size(), source);
  // Heap ids are box indices: 32 bits for boxes below 2^32 voxels (16-byte entries).
  if (region.box_geometry().voxel_count() <= int64_t{std::numeric_limits<uint32_t>::max()})
    run_dijkstra<uint32_t>(region, dfb_mm, cost, tree, ctx);
  else
    run_dijkstra<int64_t>(region, dfb_mm, cost, tree, ctx);
  ctx.report("minimum-cost tree", 1.0);
  return tree;
}

int64_t farthest_voxel(const McsTree& tree) {
  int64_t best = tree.source;
  for (const int32_t v : tree.order)
    if (tree.dfs_mm[static_cast<size_t>(v)] > tree.dfs_mm[static_cast<size_t>(best)] ||
        (tree.dfs_mm[static_cast<size_t>(v)] == tree.dfs_mm[static_cast<size_t>(best)] && v < best))
      best = v;
  return best;
}

std::vector<int64_t> trace_to_source(const McsTree& tree, int64_t end) {
  std::vector<int64_t> path;
  if (end != tree.source && tree.parent[static_cast<size_t>(end)] < 0) return path;
  for (int64_t v = end; v >= 0; v = tree.parent[static_cast<size_t>(v)]) path.push_back(v);
  return path;
}

int dfb_power(EdgeCost cost) {
  switch (cost) {
    case EdgeCost::kInverseDfb:
    case EdgeCost::kLengthOverDfb: return 1;
    default: return 2;
  }
}

bool weighs_step_length(EdgeCost cost) {
  return cost == EdgeCost::kLengthOverDfb || cost == EdgeCost::kLengthOverDfbSquared;
}

std::string to_string(EdgeCost cost) {
  switch (cost) {
    case EdgeCost::kInverseDfb: return "inverse-dfb";
    case EdgeCost::kInverseDfbSquared: return "inverse-dfb-squared";
    case EdgeCost::kLengthOverDfb: return "length-over-dfb";
    default: return "length-over-dfb-squared";
  }
}

std::vector<EdgeCost> all_edge_costs() {
  return {EdgeCost::kInverseDfbSquared, EdgeCost::kInverseDfb, EdgeCost::kLengthOverDfb,
          EdgeCost::kLengthOverDfbSquared};
}

std::optional<EdgeCost> parse_edge_cost(std::string_view name) {
  for (EdgeCost c : all_edge_costs())
    if (to_string(c) == name) return c;
  return std::nullopt;
}

std::string to_string(SourceSide side) {
  switch (side) {
    case SourceSide::kLowestSlice: return "lowest-slice";
    case SourceSide::kHighestSlice: return "highest-slice";
    default: return "farthest";
  }
}

}  // namespace skelnav
