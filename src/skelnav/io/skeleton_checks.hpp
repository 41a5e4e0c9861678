#pragma once
// What a skeleton read from a file must satisfy before any tool uses it (issue 28): a broken
// or edited *.skel.json is refused with the first thing wrong, never half-used.
//
//   grid        dims >= 1 with at most 2^40 voxels; spacing finite and > 0; origin finite;
//               direction finite with |det| near 1 (a rotation or reflection, as we write)
//   ends        source_ijk and end_ijk inside the grid
//   paths       at least one; path i has id i; path 0 is the centerline (level 0, no parent);
//               a branch names an earlier path as parent, a parent_index inside it, has the
//               parent's level + 1, and ends at that point of its parent
//   points      inside the grid, each a 26-neighbour of the one before (one-voxel-wide);
//               radius_mm and dfs_mm finite and not negative
//   links       name existing path points; their points inside the grid and 26-connected
//
// Cost: O(points). Throws InputError naming the path, the point and the field.

#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

void require_consistent_skeleton(const Skeleton& skeleton);

}  // namespace skelnav
