// Centerline and branch extraction from the MCS tree (paper §2.3), and the
// automatic choice of the source.
//
//   automatic_source       two-sweep farthest points
//   extract_branches       Steps 1-3, recursively by level
//   skeletonize            the whole pipeline with stage timings

#include <algorithm>
#include <cmath>
#include <cassert>
#include <chrono>

#include "skelnav/core/neighbourhood.hpp"
#include "skelnav/core/number_text.hpp"
#include "skelnav/skeleton/branches.hpp"
#include "skelnav/skeleton/far_end.hpp"
#include "skelnav/skeleton/loop_closures.hpp"
#include "skelnav/skeleton/path_ends.hpp"
#include "skelnav/skeleton/skeletonize.hpp"

namespace skelnav {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// A JSON string literal of plain text (our option names need no escaping).
std::string json_string(std::string text) {
  text.insert(text.begin(), '"');
  text.push_back('"');
  return text;
}

int64_t deepest_voxel(std::span<const float> dfb_mm) {
  // First maximum in region order: deterministic.
  return std::max_element(dfb_mm.begin(), dfb_mm.end()) - dfb_mm.begin();
}

SkeletonPath make_path(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                       const std::vector<int64_t>& voxels) {
  SkeletonPath path;
  path.ijk.reserve(voxels.size());
  for (int64_t v : voxels) {
    path.ijk.push_back(region.scan_ijk_of(v));
    path.xyz_mm.push_back(region.mm_of(v));
    path.radius_mm.push_back(dfb_mm[static_cast<size_t>(v)]);
    path.dfs_mm.push_back(tree.dfs_mm[static_cast<size_t>(v)]);
  }
  return path;
}

}  // namespace

int64_t automatic_source(const Region& region, std::span<const float> dfb_mm, SourceSide side, EdgeCost cost,
                         const RunContext& ctx, McsTree* tree_from_source) {
  assert(!region.empty());
  int64_t chosen = -1;
  std::vector<int64_t> end_path;  // from the chosen voxel inward, along a tree
  if (side == SourceSide::kFarthest) {
    // The far end of the tree from the deepest voxel is an end of the region (the tree's
    // DFS follows the lumen's axis, in mm, whatever the voxels' shape: a search in steps
    // ended 14-29 mm short of a tube's end on 1.6-2 mm slices).
    // (Found on blocks of voxels, far_end.hpp: a fraction of a tree's cost.)
    end_path = far_end_path(region, dfb_mm, deepest_voxel(dfb_mm), cost, ctx);
    chosen = end_path.front();
  } else {
    // Slices across the index axis closest to the patient's head-foot axis (LPS z: superior),
    // taken at the end the anatomy asks for, whichever way the volume is stored.
    const Geometry& g = region.scan_geometry();
    int axis = 2;
    for (int a = 0; a < 3; ++a)
      if (std::abs(g.direction[6 + a]) > std::abs(g.direction[6 + axis]) + 1e-9) axis = a;
    const bool toward_head = g.direction[6 + axis] >= 0;  // the index grows superiorly
    const bool want_max_index = (side == SourceSide::kHighestSlice) == toward_head;
    int64_t extreme = region.box_ijk_of(0)[axis];
    for (int64_t r = 1; r < region.size(); ++r) {
      const int64_t i = region.box_ijk_of(r)[axis];
      extreme = want_max_index ? std::max(extreme, i) : std::min(extreme, i);
    }
    Vec3 centroid;
    int64_t count = 0;
    for (int64_t r = 0; r < region.size(); ++r)
      if (region.box_ijk_of(r)[axis] == extreme) centroid += region.mm_of(r), ++count;
    centroid = centroid / static_cast<double>(count);
    double best = 1e300;
    for (int64_t r = 0; r < region.size(); ++r) {
      if (region.box_ijk_of(r)[axis] != extreme) continue;
      const double d = distance(region.mm_of(r), centroid);
      if (d < best) best = d, chosen = r;
    }
  }
  McsTree tree;
  if (end_path.empty()) {
    tree = build_mcs_tree(region, dfb_mm, chosen, cost, ctx);
    end_path = trace_to_source(tree, farthest_voxel(tree));
    std::reverse(end_path.begin(), end_path.end());
  }
  // That end voxel lies on the wall of its end (the farthest voxel of a rounded end, the
  // bottom of the lowest slice's dome): the source is where the axis ends.
  const int64_t on_axis = axis_end_of_path(region, dfb_mm, end_path);
  if (on_axis >= 0) chosen = on_axis;
  if (tree_from_source) {
    if (tree.source != chosen) tree = build_mcs_tree(region, dfb_mm, chosen, cost, ctx);
    *tree_from_source = std::move(tree);
  }
  return chosen;
}

Skeleton skeletonize_with_tree(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                               const SkeletonOptions& options, const RunContext& ctx) {
  Skeleton skeleton;
  skeleton.volume = region.scan_geometry();
  skeleton.region_voxels = region.size();
  // The far end: the voxel of largest DFS lies on the wall of its end; the path ends where
  // the axis does (a given end stays as given).
  int64_t end = options.end ? *options.end : farthest_voxel(tree);
  if (!options.end) {
    const int64_t on_axis = axis_end_of_path(region, dfb_mm, trace_to_source(tree, end));
    if (on_axis >= 0 && !trace_to_source(tree, on_axis).empty()) end = on_axis;
  }
  skeleton.source_ijk = region.scan_ijk_of(tree.source);
  skeleton.end_ijk = region.scan_ijk_of(end);

  auto t0 = Clock::now();
  std::vector<int64_t> main_voxels = trace_to_source(tree, end);
  skeleton.paths.push_back(make_path(region, dfb_mm, tree, main_voxels));
  skeleton.timings_s["centerline"] = seconds_since(t0);

  t0 = Clock::now();
  const double min_length_mm = options.min_branch_length_mm;
  skeleton.options["min_branch_length_mm_used"] =
      min_length_mm > 0 ? number_text(min_length_mm, 15)
                        : json_string("none: the salience test (" + number_text(options.min_branch_salience, 6) +
                                      " x the tip's radius out of the parent's balls)");
  const std::vector<detail::PathVoxels> all =
      detail::extract_branches(region, dfb_mm, tree, std::move(main_voxels), options, ctx);
  for (size_t p = 1; p < all.size(); ++p) {
    const detail::PathVoxels& branch = all[p];
    const detail::PathVoxels& parent = all[static_cast<size_t>(branch.parent)];
    SkeletonPath path = make_path(region, dfb_mm, tree, branch.voxels);
    path.id = branch.id;
    path.level = branch.level;
    path.parent = parent.id;
    path.parent_index =
        std::find(parent.voxels.begin(), parent.voxels.end(), branch.voxels.back()) - parent.voxels.begin();
    skeleton.paths.push_back(std::move(path));
  }
  skeleton.timings_s["branches"] = seconds_since(t0);
  t0 = Clock::now();
  skeleton.links = detail::find_loop_closures(region, dfb_mm, tree, all, ctx);
  skeleton.timings_s["links"] = seconds_since(t0);
  skeleton.options["levels"] = std::to_string(options.levels);
  skeleton.options["tip_clearance_ratio"] = std::to_string(options.tip_clearance_ratio);
  skeleton.options["min_branch_salience"] = std::to_string(options.min_branch_salience);
  skeleton.options["edge_cost"] = json_string(to_string(options.edge_cost));
  return skeleton;
}

Skeleton skeletonize(const Region& region, std::span<const float> dfb_mm, const SkeletonOptions& options,
                     const RunContext& ctx, McsTree* tree_out) {
  assert(!region.empty());
  auto t0 = Clock::now();
  McsTree tree;
  int64_t source = -1;
  if (options.source) {
    source = *options.source;
  } else {
    source = automatic_source(region, dfb_mm, options.source_side, options.edge_cost, ctx, &tree);
  }
  if (tree.source != source) tree = build_mcs_tree(region, dfb_mm, source, options.edge_cost, ctx);
  const double mcs_s = seconds_since(t0);
  Skeleton skeleton = skeletonize_with_tree(region, dfb_mm, tree, options, ctx);
  skeleton.timings_s["mcs"] = mcs_s;
  // (Only when it chose the source: a given source makes it meaningless.)
  if (!options.source) skeleton.options["source_side"] = json_string(to_string(options.source_side));
  skeleton.options["source_given"] = options.source ? "true" : "false";
  skeleton.options["end_given"] = options.end ? "true" : "false";
  if (tree_out) *tree_out = std::move(tree);
  return skeleton;
}

}  // namespace skelnav
