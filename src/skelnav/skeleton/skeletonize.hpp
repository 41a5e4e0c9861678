#pragma once
// The paper's §2: a minimum-cost spanning (MCS) tree over the region's 26-neighbour
// graph (Dijkstra from a source S, each edge direction weighted by the DFB cost
// 1/dfb of the voxel it points to), the distance from source (DFS) accumulated as
// dfs(B) = dfs(C) + |B - C| in mm, then the main centerline (trace back from the end E
// to S) and its branches (Steps 1-3, O(N)), recursively to a chosen level.
//
// Index space: region indices (core/region.hpp). Ties are broken by region index,
// so the result is deterministic.

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

/// How an edge C -> B is weighted. Measured on bent-tube phantoms (bends of 1.5-5 tube
/// radii, haustral folds, a radius changing 3x, slices up to 2 mm; docs/accuracy.md), the
/// voxel centerline's mean offset from the true axis, over the floor (the axis rounded to
/// voxel centres), and the tree's time on the paper-scale colon:
///   inverse-dfb-squared     0.88-1.11 x the floor   1.07-1.35 x the paper's time   (default)
///   inverse-dfb             1.12-1.73 x             1                              (paper)
///   length-over-dfb         0.97-1.33 x             2.1 x
///   length-over-dfb-squared 0.88-0.95 x             3.4 x
/// (skelnav-centerline-offsets, and its --colon-timing 5; 1.35 x is the thresholded colon CT of
/// skelnav-bench-stages.)
/// The paper's 1/dfb is too weak a pull to the axis against the path's length: in wide
/// lumens the path cuts the inside of bends (its flight path's 95th percentile offset 1.3-3.0 mm
/// on those phantoms, against 0.4-1.4 mm with the square).
/// Squaring it makes a step off the axis by d cost about 2d/R more instead of d/R, which
/// keeps the path on the ridge of the DFB for any bend wider than about 1.5 radii, while
/// the cost still depends only on the voxel entered, so the search stays the paper's fast one.
enum class EdgeCost {
  kInverseDfbSquared,     // 1 / dfb(B)^2, whatever the edge's length (default)
  kInverseDfb,            // the paper: 1 / dfb(B), whatever the edge's length
  kLengthOverDfb,         // |B - C| / dfb(B), a true path integral of 1/dfb
  kLengthOverDfbSquared,  // |B - C| / dfb(B)^2
};
/// The power of 1/dfb in a cost (1 or 2).
int dfb_power(EdgeCost cost);
/// Whether a cost multiplies by the step's length |B - C| (a slower search: a voxel's cost
/// can drop after it was first found).
bool weighs_step_length(EdgeCost cost);
/// Every cost, the default first.
std::vector<EdgeCost> all_edge_costs();

/// The minimum-cost spanning tree from a source voxel. Indices are region indices.
/// Memory: 12 bytes per region voxel.
struct McsTree {
  int64_t source = -1;
  std::vector<int32_t> parent;      // -1 for the source and for voxels not reached
  std::vector<float> dfs_mm;        // distance from source along the tree (mm); -1 if not reached
  std::vector<int32_t> order;       // reached region indices, every voxel after its parent (the heap's order)
};

/// Dijkstra from `source` over the 26-neighbour graph of the region. With the costs
/// that ignore the step's length every voxel's cost is final when first discovered (all
/// edges into a voxel weigh the same), so each voxel enters the heap once: O(N) time with the
/// radix heap; the length-weighted costs push a voxel about 2.3 times.
/// Voxels not connected to the source stay unreached (parent -1, dfs -1).
/// `dfb_mm` holds one positive value per region voxel. Serial (Dijkstra is).
McsTree build_mcs_tree(const Region& region, std::span<const float> dfb_mm, int64_t source,
                       EdgeCost cost = EdgeCost::kInverseDfbSquared, const RunContext& ctx = {});

/// Which end of the region an automatic source prefers.
enum class SourceSide {
  kFarthest,      // no preference: an end of a two-sweep farthest-point search (default)
  kLowestSlice,   // the centre of the region's most inferior slice (e.g. the rectum)
  kHighestSlice,  // the centre of the region's most superior slice (e.g. the trachea leaving a chest CT)
};

/// SkeletonOptions::levels that follows a tree to its last level.
inline constexpr int kAllLevels = 64;

struct SkeletonOptions {
  std::optional<int64_t> source;         // region index of S, kept exactly; automatic when absent
  std::optional<int64_t> end;            // region index of E, kept exactly; when absent the voxel of
                                         // maximum DFS moved to where the axis ends (path_ends.hpp)
  SourceSide source_side = SourceSide::kFarthest;
  /// > 0: the paper's length test, a branch is kept when dfs(T) - dfs(B) exceeds this (mm).
  /// <= 0 (default): the salience test instead (branches.hpp): the branch's tip, placed on
  /// its axis, lies out of the inscribed balls of the paths found so far by more than
  /// min_branch_salience times its own radius: scale-free, so the same test serves a colon
  /// (its haustral pockets and bulges are no deeper than wide: no branch) and an airway tree.
  /// 2: a branch stands out of its parent's lumen by at least 3 of its radii. On 62 hard
  /// phantoms (skelnav-branch-accuracy: trees of 2-4 levels with wall noise, bulges, pockets one
  /// radius deep; colons with deep folds, pockets, bulges) 1 gave 18 false tips, 1.5 gave 4,
  /// 2 gave 1 and missed 1 real tip (docs/accuracy.md).
  double min_branch_length_mm = 0;
  double min_branch_salience = 2.0;
  /// Our first addition to the paper's length test: the tip T must also lie outside the
  /// tube of the paths found so far, |T - Q| > ratio * dfb(Q) for every path point Q. 0
  /// (default): off, the salience test covers it; the paper's pure length test with
  /// min_branch_length_mm > 0 and this 0.
  double tip_clearance_ratio = 0;
  /// Branch levels: 0 centerline only; 1 the paper's first-level skeleton; the default
  /// follows the tree to its last level (a level that finds no branch ends the search).
  int levels = kAllLevels;
  EdgeCost edge_cost = EdgeCost::kInverseDfbSquared;
};

/// The automatic source.
/// kFarthest: two sweeps of farthest points. The MCS tree from the voxel of largest DFB
/// reaches an end of the region as its voxel of largest DFS, A; the tree from A then
/// reaches the other end. The first sweep runs on blocks of 2x2x2 voxels, its end redone at
/// full resolution within a few radii (far_end.hpp): the same S as a full sweep on the real
/// and phantom masks of the tests, at a fraction of its cost.
/// kLowestSlice / kHighestSlice: on the region's most inferior (superior) slice, the voxel
/// nearest the centroid of that slice's region voxels, A: e.g. the bottom of the rectum
/// in a supine abdominal CT, or the centre of the trachea where it leaves a chest CT.
/// Slices are across the index axis closest to the patient's head-foot axis (LPS z), so a
/// volume stored feet-first or acquired coronally picks the same anatomy.
/// A lies on the wall of its end (the rim of a rounded end, the bottom of a dome): S is
/// where the axis ends there, axis_end_of_path (path_ends.hpp) along the tree path from A
/// inward (a cut at the scan's border stays on it).
/// Ties: the smallest region index.
/// `tree_from_source`, when given, receives the MCS tree from S.
/// Cost: one MCS tree to find S (kFarthest: over the blocks, about N / 8 of them, and the
/// voxels near the end; otherwise from A over all N), one more from S when tree_from_source is
/// given (unless S = A); O(N) each.
int64_t automatic_source(const Region& region, std::span<const float> dfb_mm, SourceSide side, EdgeCost cost,
                         const RunContext& ctx = {}, McsTree* tree_from_source = nullptr);

/// The tree's voxel of largest DFS (ties: the smallest region index); the source when it
/// reached nothing else.
int64_t farthest_voxel(const McsTree& tree);

/// Main centerline from `end` to the tree's source: region indices, 26-connected,
/// no voxel twice. Empty when `end` was not reached.
std::vector<int64_t> trace_to_source(const McsTree& tree, int64_t end);

/// The whole §2 pipeline: MCS tree, centerline, branches to options.levels.
/// Timings of each stage go to skeleton.timings_s ("mcs", "centerline", "branches").
/// The region must be non-empty; voxels not connected to S are ignored (a region is
/// expected to be one connected component, as the paper assumes). `tree_out`, when
/// given, receives the MCS tree (e.g. to save every voxel's DFS).
Skeleton skeletonize(const Region& region, std::span<const float> dfb_mm, const SkeletonOptions& options = {},
                     const RunContext& ctx = {}, McsTree* tree_out = nullptr);

/// Same, reusing an MCS tree already built from options.source.
Skeleton skeletonize_with_tree(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                               const SkeletonOptions& options = {}, const RunContext& ctx = {});

std::string to_string(EdgeCost cost);
/// The cost named as in to_string (the CLI's --edge-cost); none for an unknown name.
std::optional<EdgeCost> parse_edge_cost(std::string_view name);
std::string to_string(SourceSide side);

}  // namespace skelnav
