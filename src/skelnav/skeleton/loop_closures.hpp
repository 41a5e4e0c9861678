#pragma once
// Loops of the region that the spanning tree cut (issue 25, item 5). A tree has no loops: a
// vessel network's circle of Willis, or two loops of a colon whose walls touch in the scan,
// come out as two dead ends that nearly touch. Each voxel of the region hangs off the
// skeleton where its tree path first meets a path (its anchor). Two neighbouring voxels u, v
// whose anchors a, b are far apart along the skeleton but near through the lumen close a
// loop:
//     skeleton distance(a, b)  >  2 * (tree distance u->a + |u - v| + tree distance v->b
//                                      + dfb(a) + dfb(b)),
// i.e. going round by the skeleton is more than twice as long as the short way through u-v,
// plus the two lumens' radii (scale-free: adjacent voxels in one tube, or at a junction,
// never pass it). Of the contacts of one loop (a whole surface of them) the one with the
// shortest way through judges the loop; contacts whose anchors both lie within two radii of a
// judged one's are the same loop. A loop is kept unless the skeleton's way round from a to b
// goes there and back in one lumen: each half (a up to the common point, b up to it) lies in
// the other's lumen, within a diameter, 2 (dfb + the DFB's error), or a voxel diagonal, of one
// of its points. That is a branch running beside its parent in the parent's lumen before it
// leaves (a narrow fork, its voxels touching the parent's), no loop of the region: round a
// loop the halves part. Without this a tree phantom and real airways (no loops) got links at
// their forks: bench/accuracy/real_trees.py lists them.
//
// A region whose topology (core/region_topology.hpp) has no loop is not searched: it has none.
//
// Cost: O(N) over 13 neighbours a voxel (threaded over blocks of voxels), the skeleton
// distance only where anchors differ by more than the threshold along one path or lie on two
// paths; O(route points^2) a judged contact for the lumen test. The same links for any ctx.threads.

#include <span>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/skeleton/branches.hpp"
#include "skelnav/skeleton/skeleton.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace skelnav::detail {

/// The links closing the tree's loops between `paths` (as extract_branches returns them;
/// path ids are their indices). Links run from the lower path id to the higher.
std::vector<SkeletonLink> find_loop_closures(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                                             const std::vector<PathVoxels>& paths, const RunContext& ctx = {});

}  // namespace skelnav::detail
