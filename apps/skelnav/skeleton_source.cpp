#include "skeleton_source.hpp"

#include <cstdio>

#include "skelnav/core/error.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/skeleton/path_length.hpp"

namespace skelnav::cli {

void add_skeleton_source_options(CLI::App& sub, SkeletonSourceOptions& o) {
  sub.add_option("--skeleton", o.path, "Skeleton (*.skel.json); computed from the region when absent");
  sub.add_option("--source-side", o.source_side,
                 "Where a computed skeleton starts: 'farthest' (an end of a two-sweep farthest-point search), "
                 "'lowest-slice' or 'highest-slice' (the centre of the region's most inferior/superior slice: the rectum, "
                 "the trachea); default farthest")
      ->check(CLI::IsMember(kSourceSideNames));
}

SourceSide parse_source_side(const std::string& text) {
  if (text.empty() || text == "farthest") return SourceSide::kFarthest;
  if (text == "lowest-slice" || text == "lowest") return SourceSide::kLowestSlice;
  if (text == "highest-slice" || text == "highest") return SourceSide::kHighestSlice;
  throw InputError("--source-side " + text + " is not valid: give farthest, lowest-slice or highest-slice");
}

std::optional<Skeleton> read_given_skeleton(const SkeletonSourceOptions& o) {
  if (o.path.empty()) return std::nullopt;
  if (!o.source_side.empty())
    throw InputError("--source-side chooses where a computed skeleton starts, but --skeleton " + o.path +
                     " was given, whose source is fixed: drop one of them");
  return read_skeleton_json(o.path);
}

Skeleton read_or_compute_skeleton(const SkeletonSourceOptions& o, std::optional<Skeleton> given, const Region& region,
                                  std::span<const float> dfb_mm, const CommonOptions& common, const RunContext& ctx) {
  const SourceSide side = parse_source_side(o.source_side);
  if (!given && !o.path.empty()) given = read_given_skeleton(o);
  if (!given) {
    SkeletonOptions options;
    options.source_side = side;
    Skeleton skeleton = skeletonize(region, dfb_mm, options, ctx);
    const Index3& src = skeleton.source_ijk;
    char line[220];
    std::snprintf(line, sizeof line,
                  "computed the skeleton: source S at voxel (%lld,%lld,%lld), the %s, centerline %.1f mm; "
                  "--source-side or --skeleton choose another",
                  static_cast<long long>(src[0]), static_cast<long long>(src[1]), static_cast<long long>(src[2]),
                  side == SourceSide::kFarthest      ? "end of a farthest-point search"
                  : side == SourceSide::kLowestSlice ? "centre of the region's most inferior slice"
                                                     : "centre of the region's most superior slice",
                  skeleton.paths.empty() ? 0.0 : smoothed_length_mm(skeleton.centerline()));
    say(common, line);
    return skeleton;
  }
  require_skeleton_on_region_grid(o, given, region);
  return std::move(*given);
}

void require_skeleton_on_region_grid(const SkeletonSourceOptions& o, const std::optional<Skeleton>& given,
                                     const Region& region) {
  if (!given || same_grid(given->volume, region.scan_geometry())) return;
  const Index3& d = given->volume.dims;
  throw InputError("--skeleton " + o.path + " was computed on another grid (" + std::to_string(d[0]) + "x" +
                   std::to_string(d[1]) + "x" + std::to_string(d[2]) + ") than this scan: " +
                   grid_difference_text(given->volume, region.scan_geometry()) +
                   "; pass the scan it came from, or omit --skeleton to compute one");
}

}  // namespace skelnav::cli
