#pragma once
// The skeleton a navigation command works on: read from --skeleton (and checked to
// belong to the scan's grid) or, when none is given, computed from the region with
// the paper's defaults.

#include <span>
#include <string>

#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav::cli {

/// Reads `skeleton_path` (InputError when it was computed on another grid than the
/// region's scan), or skeletonizes the region when the path is empty.
Skeleton read_or_compute_skeleton(const std::string& skeleton_path, const Region& region,
                                  std::span<const float> dfb_mm, const RunContext& ctx);

}  // namespace skelnav::cli
