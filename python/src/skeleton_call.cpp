#include "skeleton_call.hpp"

#include <chrono>
#include <cmath>

#include "skelnav/core/error.hpp"
#include "skelnav/distance/edt_region.hpp"

namespace skelnav::python {
namespace {

std::string ijk_text(const Index3& v) {
  // (Appended in place: "(" + std::to_string(..) trips GCC 12's false -Wrestrict warning.)
  std::string text = "(";
  text.append(std::to_string(v[0])).append(", ").append(std::to_string(v[1])).append(", ");
  text.append(std::to_string(v[2])).append(")");
  return text;
}

int64_t voxel_keyword(const Region& region, const std::optional<Index3>& ijk, const std::string& name) {
  if (!ijk) return -1;
  const Geometry& g = region.scan_geometry();
  const std::string given = name + "=" + ijk_text(*ijk);
  if (!g.contains(*ijk))
    throw InputError(given + " lies outside the volume (" + std::to_string(g.dims[0]) + "x" + std::to_string(g.dims[1]) +
                     "x" + std::to_string(g.dims[2]) + " voxels); give a voxel inside the navigable region");
  const int64_t r = region.region_index_scan_ijk(*ijk);
  if (r < 0)
    throw InputError(given + " lies outside the navigable region; pick a voxel inside it, or omit " + name +
                     "= to choose it automatically");
  return r;
}

SourceSide source_side_of(const std::string& text) {
  if (text.empty() || text == "farthest") return SourceSide::kFarthest;
  if (text == "lowest-slice" || text == "lowest") return SourceSide::kLowestSlice;
  if (text == "highest-slice" || text == "highest") return SourceSide::kHighestSlice;
  throw InputError("source_side=\"" + text + "\" is not valid: give \"farthest\", \"lowest-slice\" or \"highest-slice\"");
}

}  // namespace

SkeletonOptions skeleton_options(const SkeletonCall& call, const Region& region) {
  SkeletonOptions o;
  const int64_t source = voxel_keyword(region, call.source_ijk, "source");
  const int64_t end = voxel_keyword(region, call.end_ijk, "end");
  if (source >= 0 && source == end)
    throw InputError("source= and end= name the same voxel " + ijk_text(*call.end_ijk) +
                     "; give two different voxels, or omit end= to take the voxel farthest from the source");
  if (source >= 0 && call.source_side != "farthest")
    throw InputError("source_side= chooses the source when none is given, but source=" + ijk_text(*call.source_ijk) +
                     " gives one: drop one of them");
  if (source >= 0) o.source = source;
  if (end >= 0) o.end = end;
  o.source_side = source_side_of(call.source_side);
  const std::optional<EdgeCost> cost = parse_edge_cost(call.edge_cost);
  if (!cost) {
    std::string names;
    for (EdgeCost c : all_edge_costs()) names += (names.empty() ? "\"" : ", \"") + to_string(c) + "\"";
    throw InputError("edge_cost=\"" + call.edge_cost + "\" is not a known cost: give one of " + names);
  }
  o.edge_cost = *cost;
  const auto non_negative = [](double x, const std::string& name) {
    if (!(x >= 0) || !std::isfinite(x))
      throw InputError(name + "=" + std::to_string(x) + " is not valid: give a finite number >= 0");
    return x;
  };
  o.min_branch_length_mm = non_negative(call.min_branch_length_mm.value_or(0), "min_branch_length_mm");
  o.min_branch_salience = non_negative(call.min_branch_salience, "min_branch_salience");
  o.tip_clearance_ratio = non_negative(call.tip_clearance_ratio, "tip_clearance");
  o.levels = call.levels.value_or(kAllLevels);
  if (o.levels < 0 || o.levels > kAllLevels)
    throw InputError("levels=" + std::to_string(o.levels) + " is not valid: give 0 (centerline only) to " +
                     std::to_string(kAllLevels) + ", or None for every level");
  return o;
}

SkeletonResult skeletonize_region(Region region, const SkeletonCall& call, const RunContext& ctx) {
  const SkeletonOptions options = skeleton_options(call, region);  // (before the work)
  SkeletonResult out;
  const auto t0 = std::chrono::steady_clock::now();
  auto dfb = std::make_shared<std::vector<float>>(distance_from_boundary_mm(region, ctx));
  const double edt_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.skeleton = skeletonize(region, *dfb, options, ctx);
  if (out.skeleton.centerline().ijk.size() < 2 && options.end)
    throw InputError("end=" + ijk_text(*call.end_ijk) + " is not connected to the source inside the region");
  out.skeleton.timings_s["edt"] = edt_s;
  out.skeleton.options["min_branch_length_mm"] = std::to_string(options.min_branch_length_mm);
  out.region = std::make_shared<const Region>(std::move(region));
  out.dfb_mm = std::move(dfb);
  return out;
}

}  // namespace skelnav::python
