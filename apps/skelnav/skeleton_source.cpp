#include "skeleton_source.hpp"

#include "skelnav/core/error.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace skelnav::cli {

Skeleton read_or_compute_skeleton(const std::string& skeleton_path, const Region& region,
                                  std::span<const float> dfb_mm, const RunContext& ctx) {
  if (skeleton_path.empty()) return skeletonize(region, dfb_mm, {}, ctx);
  Skeleton skeleton = read_skeleton_json(skeleton_path);
  if (!same_grid(skeleton.volume, region.scan_geometry())) {
    const Index3& d = skeleton.volume.dims;
    throw InputError("--skeleton " + skeleton_path + " was computed on another grid (" + std::to_string(d[0]) + "x" +
                     std::to_string(d[1]) + "x" + std::to_string(d[2]) +
                     ") than this scan; pass the scan it came from, or omit --skeleton to compute one");
  }
  return skeleton;
}

}  // namespace skelnav::cli
