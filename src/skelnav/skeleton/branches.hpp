#pragma once
// The paper's §2.3 Steps 1-3, recursively by level: the branches of a centerline in the
// MCS tree (internal to skeletonize.cpp; the contract of the options is in skeletonize.hpp).
//
// Every tree child B of a path voxel C that is not on a path roots a side sub-tree whose
// voxel of largest DFS, T, is a candidate tip. By default (no minimum length given) a
// candidate is a branch when it stands out of the lumen of the paths already found, relative
// to its own size (scale-free): its tip, placed on its axis (path_ends.hpp), lies outside
// every inscribed ball of those paths (centre Q, radius dfb(Q)) by more than
// `min_branch_salience` times its own radius there:
//     min over Q of (|T' - Q| - dfb(Q))  >  salience * dfb(T').
// A haustral pocket, a bulge or a bump of the wall is about as deep as it is wide: its tip's
// ball lies within one or two of its own radii of the parent's balls. A branch (default
// salience 2) is a tube that reaches at least three of its radii beyond its parent's balls. With a minimum length given, the paper's
// test instead: dfs(T) - dfs(B) > that length.
//
// Candidates are accepted longest first: in a wide tube the tree runs in parallel chains,
// and a short side sub-tree rooted next to a long one ends in the same lumen beside it; taken
// longest first, the short one's tip lies inside the long branch's balls and is dropped. The
// branches are then numbered in path order. Levels: breadth first, until options.levels or
// until a level finds none.
//
// Cost: O(candidates x path points) for the ball tests, O(N) for the sub-tree tips.

#include <cstdint>
#include <span>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace skelnav::detail {

struct PathVoxels {
  std::vector<int64_t> voxels;  // region indices, from the tip (or E) to the attachment (or S)
  int id = 0;
  int level = 0;
  int parent = -1;              // index in the returned list of the path it leaves
};

/// All paths: [0] = the main centerline `main_voxels`, then the branches level by level.
std::vector<PathVoxels> extract_branches(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                                         std::vector<int64_t> main_voxels, const SkeletonOptions& options,
                                         const RunContext& ctx);

}  // namespace skelnav::detail
