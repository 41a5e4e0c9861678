#pragma once
// What the Python calls share: the skeleton options as keywords (the CLI's defaults), a
// skeleton with the region and DFB it came from (for its preview), and the CLI's pipeline on
// one region (skeleton_command.cpp's order: DFB, then skeletonize with the same options).

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/skeleton/skeleton.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace skelnav::python {

/// skeletonize()'s keywords. Unset values take the CLI's defaults (skelnav skeleton --help).
struct SkeletonCall {
  std::optional<Index3> source_ijk;    // source=: voxel (i, j, k) of S; automatic when absent
  std::optional<Index3> end_ijk;       // end=: voxel of E; automatic when absent
  std::string source_side = "farthest";  // farthest | lowest-slice | highest-slice
  std::optional<int> levels;           // None: every level (kAllLevels)
  std::string edge_cost = to_string(EdgeCost::kInverseDfbSquared);
  std::optional<double> min_branch_length_mm;  // None or 0: the salience test
  double min_branch_salience = SkeletonOptions{}.min_branch_salience;
  double tip_clearance_ratio = SkeletonOptions{}.tip_clearance_ratio;
};

/// A skeleton and, when computed here, the region and DFB it was computed from.
struct SkeletonResult {
  Skeleton skeleton;
  std::shared_ptr<const Region> region;             // null for a skeleton read from a file
  std::shared_ptr<const std::vector<float>> dfb_mm; // per region voxel
};

/// The SkeletonOptions of a call on `region`; InputError (the CLI's messages, with the Python
/// keyword names) for a bad name, level, or a voxel outside the region.
SkeletonOptions skeleton_options(const SkeletonCall& call, const Region& region);

/// DFB then skeletonize(region, dfb, options), as `skelnav skeleton` does; the timings "edt"
/// and the stages' own. InputError when end= is not connected to the source.
SkeletonResult skeletonize_region(Region region, const SkeletonCall& call, const RunContext& ctx);

}  // namespace skelnav::python
