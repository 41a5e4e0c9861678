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

struct Skeleton {
  Geometry volume;                       // geometry of the scan the indices refer to
  Index3 source_ijk{0, 0, 0};
  Index3 end_ijk{0, 0, 0};
  std::map<std::string, std::string> options;   // everything that shaped the result (JSON values as text)
  std::vector<SkeletonPath> paths;       // paths[0]: main centerline from E to S; branches: tip -> attachment
  int64_t region_voxels = 0;
  std::map<std::string, double> timings_s;

  const SkeletonPath& centerline() const { return paths.at(0); }
  /// Number of branch paths of a level (>= 1).
  int branch_count(int level) const {
    return static_cast<int>(std::count_if(paths.begin(), paths.end(), [&](const SkeletonPath& p) { return p.level == level; }));
  }
  int max_level() const {
    int m = 0;
    for (const auto& p : paths) m = std::max(m, p.level);
    return m;
  }
};

}  // namespace skelnav
