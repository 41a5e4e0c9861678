#pragma once
// The skeleton a navigation command works on: read from --skeleton (and checked to
// belong to the scan's grid) or, when none is given, computed from the region with
// the paper's defaults and the source end --source-side chooses.

#include <CLI/CLI.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "cli_common.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/core/run_context.hpp"
#include "skelnav/skeleton/skeleton.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace skelnav::cli {

struct SkeletonSourceOptions {
  std::string path;                     // --skeleton; empty: compute one
  std::string source_side;  // --source-side, for a computed skeleton; empty: not given (farthest)
};

/// The values --source-side takes (with the short forms lowest and highest).
inline const std::vector<std::string> kSourceSideNames{"farthest", "lowest-slice", "highest-slice", "lowest",
                                                       "highest"};

/// Adds --skeleton and --source-side to a subcommand.
void add_skeleton_source_options(CLI::App& sub, SkeletonSourceOptions& options);

/// farthest (also empty: not given) | lowest-slice | highest-slice (also lowest | highest);
/// InputError otherwise.
SourceSide parse_source_side(const std::string& text);

/// The --skeleton file, read before the scan (so that a bad file, or --source-side given with
/// it, fails at once instead of after the read and the distance field); nullopt without one.
std::optional<Skeleton> read_given_skeleton(const SkeletonSourceOptions& options);

/// InputError when the given skeleton (from read_given_skeleton; none: nothing to check) was
/// computed on another grid than the region's scan, naming what differs. (For a command to say
/// so before checks of its own on the region; read_or_compute_skeleton calls it too.)
void require_skeleton_on_region_grid(const SkeletonSourceOptions& options, const std::optional<Skeleton>& given,
                                     const Region& region);

/// The given skeleton (from read_given_skeleton; InputError when it was computed on another
/// grid than the region's scan), or, without one, the region skeletonized, saying (unless
/// --quiet) which source it starts from.
Skeleton read_or_compute_skeleton(const SkeletonSourceOptions& options, std::optional<Skeleton> given,
                                  const Region& region, std::span<const float> dfb_mm, const CommonOptions& common,
                                  const RunContext& ctx);

}  // namespace skelnav::cli
