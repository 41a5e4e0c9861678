#pragma once
// The skeleton of a navigable region: the main centerline and its branches, as the
// paper's §2.3 extracts them from the minimum-cost spanning tree. This is the data
// every tool of ours reads and writes (*.skel.json, see docs/formats.md). Plain data,
// header only, so io/ can read and write it without depending on the algorithms.

#include <algorithm>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "skelnav/core/geometry.hpp"

namespace skelnav {

struct SkeletonPath {
  int id = 0;
  int level = 0;                         // 0: main centerline; >= 1: branch level
  std::optional<int> parent;             // id of the path it grows from
  std::optional<int64_t> parent_index;   // index of the attachment point in that path
  std::vector<Index3> ijk;               // scan voxel indices, one-voxel-wide, 26-connected
  std::vector<Vec3> xyz_mm;              // same points, physical (LPS)
  std::vector<double> radius_mm;         // DFB at each point
  std::vector<double> dfs_mm;            // distance from source along the MCS tree

  /// Length along the polyline (mm).
  double length_mm() const {
    double total = 0;
    for (size_t i = 1; i < xyz_mm.size(); ++i) total += distance(xyz_mm[i - 1], xyz_mm[i]);
    return total;
  }
};

/// A loop the spanning tree cut: two paths that meet through the lumen where their tree
/// paths meet only far away (a vessel network's circle of Willis, two walls of a colon that
/// touch in the scan). The link runs through the lumen from point index_a of path_a to
/// point index_b of path_b; its voxels are 26-connected, from the first to the second.
struct SkeletonLink {
  int path_a = 0;
  int64_t index_a = 0;
  int path_b = 0;
  int64_t index_b = 0;
  std::vector<Index3> ijk;
  std::vector<Vec3> xyz_mm;
  std::vector<double> radius_mm;  // DFB at each point
};

struct Skeleton {
  Geometry volume;                       // geometry of the scan the indices refer to
  Index3 source_ijk{0, 0, 0};
  Index3 end_ijk{0, 0, 0};
  std::map<std::string, std::string> options;   // everything that shaped the result (JSON values as text)
  std::vector<SkeletonPath> paths;       // paths[0]: main centerline from E to S; branches: tip -> attachment
  std::vector<SkeletonLink> links;       // loops the tree cut (none in a region without loops)
  int64_t region_voxels = 0;
  std::map<std::string, double> timings_s;

  const SkeletonPath& centerline() const { return paths.at(0); }
  /// Number of branch paths of a level (>= 1).
  int branch_count(int level) const {
    return static_cast<int>(std::count_if(paths.begin(), paths.end(), [&](const SkeletonPath& p) { return p.level == level; }));
  }
  /// Whether path p's first point (a branch's tip, or E for path 0) ends at a link: a loop the
  /// tree cut, not a free end of the lumen (a link's point on that path lies within two radii
  /// of it). Tips to count against an anatomy are the ends that are not.
  bool end_is_linked(size_t p) const {
    const SkeletonPath& path = paths.at(p);
    for (const SkeletonLink& l : links)
      for (const auto& [on, index] : {std::pair{l.path_a, l.index_a}, std::pair{l.path_b, l.index_b}})
        if (static_cast<size_t>(on) == p &&
            distance(path.xyz_mm[static_cast<size_t>(index)], path.xyz_mm.front()) <= 2 * path.radius_mm.front() + 1e-9)
          return true;
    return false;
  }
  int max_level() const {
    int m = 0;
    for (const auto& p : paths) m = std::max(m, p.level);
    return m;
  }
};

}  // namespace skelnav
