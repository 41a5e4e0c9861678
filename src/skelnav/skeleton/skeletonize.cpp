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

int64_t max_dfs_voxel(const McsTree& tree) {
  int64_t best = tree.source;
  for (int32_t v : tree.order)
    if (tree.dfs_mm[static_cast<size_t>(v)] > tree.dfs_mm[static_cast<size_t>(best)] ||
        (tree.dfs_mm[static_cast<size_t>(v)] == tree.dfs_mm[static_cast<size_t>(best)] && v < best))
      best = v;
  return best;
}

// For every reached voxel, the voxel of largest DFS in its sub-tree (ties: smaller
// index). One pass over the heap order backwards: children leave the heap after
// their parents. O(N).
std::vector<int32_t> subtree_tips(const McsTree& tree) {
  std::vector<int32_t> tip(tree.parent.size());
  for (size_t v = 0; v < tip.size(); ++v) tip[v] = static_cast<int32_t>(v);
  for (auto it = tree.order.rbegin(); it != tree.order.rend(); ++it) {
    const int32_t v = *it;
    const int32_t p = tree.parent[static_cast<size_t>(v)];
    if (p < 0) continue;
    const int32_t tv = tip[static_cast<size_t>(v)], tp = tip[static_cast<size_t>(p)];
    const float dv = tree.dfs_mm[static_cast<size_t>(tv)], dp = tree.dfs_mm[static_cast<size_t>(tp)];
    if (dv > dp || (dv == dp && tv < tp)) tip[static_cast<size_t>(p)] = tv;
  }
  return tip;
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

struct PathVoxels {
  std::vector<int64_t> voxels;  // region indices, as ordered in the SkeletonPath
  int id;
  int level;
};

// True when the tip lies outside every ball (centre Q, radius ratio * dfb(Q)) of the
// paths found so far. O(total path points).
bool tip_is_clear(const Region& region, std::span<const float> dfb_mm, const std::vector<PathVoxels>& paths,
                  int64_t tip, double ratio) {
  if (ratio <= 0) return true;
  const Vec3 t = region.mm_of(tip);
  for (const PathVoxels& path : paths)
    for (int64_t q : path.voxels) {
      const double reach = ratio * dfb_mm[static_cast<size_t>(q)];
      const Vec3 d = t - region.mm_of(q);
      if (dot(d, d) <= reach * reach) return false;
    }
  return true;
}

// Steps 1-3 for one path: every tree child B of a path voxel C that is not on a
// path roots a side sub-tree whose tip T has the largest DFS; it is a branch when
// dfs(T) - dfs(B) > min_length_mm and T is clear of the paths already known and of the
// branches accepted before it. The branch runs from T back to C.
//
// Candidates are accepted longest first: in a wide tube the tree runs in parallel chains,
// and a short side sub-tree rooted next to a long one ends in the same lumen beside it. Taken
// in path order, the short one came first, its tip was clear of everything found so far, and
// the long one, whose tip lies far from it, was kept too: two branches side by side (the tree
// phantom at scale 0.5 had 4 at level 1 instead of 2). Longest first, the short one's tip lies
// within the clearance of the long branch and is dropped. The branches are then numbered in
// path order, as before.
void find_branches_of(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                      const std::vector<int32_t>& tip, const std::vector<PathVoxels>& known, size_t parent,
                      const SkeletonOptions& options, double min_length_mm, std::vector<uint8_t>& on_path,
                      std::vector<PathVoxels>& found, int& next_id) {
  const PathVoxels& parent_path = known[parent];
  const auto nbrs = neighbours26(region.box_geometry());
  struct Candidate {
    size_t order;  // position in the scan of the parent path: the numbering
    int64_t c, t;
    double length_mm;
  };
  std::vector<Candidate> candidates;
  // The attachment voxel of a branch (last entry) belongs to its parent path: skip it.
  const size_t scan_end = parent_path.level == 0 ? parent_path.voxels.size() : parent_path.voxels.size() - 1;
  for (size_t index = 0; index < scan_end; ++index) {
    const int64_t c = parent_path.voxels[index];
    const int64_t box_c = region.box_index_of(c);
    for (const Neighbour& nb : nbrs) {
      const int64_t b = region.region_index(box_c + nb.offset);
      if (b < 0 || tree.parent[static_cast<size_t>(b)] != c || on_path[static_cast<size_t>(b)]) continue;
      const int32_t t = tip[static_cast<size_t>(b)];
      const double len = tree.dfs_mm[static_cast<size_t>(t)] - tree.dfs_mm[static_cast<size_t>(b)];
      // Automatic threshold (min_length_mm <= 0): longer than the diameter of the tube at C.
      const double threshold = min_length_mm > 0 ? min_length_mm : 2.0 * dfb_mm[static_cast<size_t>(c)];
      if (len > threshold) candidates.push_back({candidates.size(), c, t, len});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.length_mm > b.length_mm; });
  std::vector<PathVoxels> accepted;
  std::vector<size_t> accepted_order;
  for (const Candidate& k : candidates) {
    if (!tip_is_clear(region, dfb_mm, known, k.t, options.tip_clearance_ratio) ||
        !tip_is_clear(region, dfb_mm, found, k.t, options.tip_clearance_ratio) ||
        !tip_is_clear(region, dfb_mm, accepted, k.t, options.tip_clearance_ratio))
      continue;
    PathVoxels branch{{}, 0, parent_path.level + 1};
    for (int64_t v = k.t; v != k.c; v = tree.parent[static_cast<size_t>(v)]) {
      branch.voxels.push_back(v);
      on_path[static_cast<size_t>(v)] = 1;
    }
    branch.voxels.push_back(k.c);
    accepted.push_back(std::move(branch));
    accepted_order.push_back(k.order);
  }
  std::vector<size_t> by_order(accepted.size());
  for (size_t i = 0; i < by_order.size(); ++i) by_order[i] = i;
  std::sort(by_order.begin(), by_order.end(), [&](size_t a, size_t b) { return accepted_order[a] < accepted_order[b]; });
  for (size_t i : by_order) {
    accepted[i].id = next_id++;
    found.push_back(std::move(accepted[i]));
  }
}

}  // namespace

int64_t automatic_source(const Region& region, std::span<const float> dfb_mm, SourceSide side, EdgeCost cost,
                         const RunContext& ctx, McsTree* tree_from_source) {
  assert(!region.empty());
  int64_t chosen = -1;
  if (side == SourceSide::kFarthest) {
    // The far end of the tree from the deepest voxel is an end of the region (the tree's
    // DFS follows the lumen's axis, in mm, whatever the voxels' shape: a search in steps
    // ended 14-29 mm short of a tube's end on 1.6-2 mm slices).
    const McsTree from_deepest = build_mcs_tree(region, dfb_mm, deepest_voxel(dfb_mm), cost, ctx);
    chosen = max_dfs_voxel(from_deepest);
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
  McsTree tree = build_mcs_tree(region, dfb_mm, chosen, cost, ctx);
  std::vector<int64_t> end_path = trace_to_source(tree, max_dfs_voxel(tree));
  std::reverse(end_path.begin(), end_path.end());  // from the chosen voxel inward
  // That end voxel lies on the wall of its end (the farthest voxel of a rounded end, the
  // bottom of the lowest slice's dome): the source is where the axis ends.
  const int64_t on_axis = axis_end_of_path(region, dfb_mm, end_path);
  if (on_axis >= 0 && on_axis != chosen) {
    chosen = on_axis;
    if (tree_from_source) tree = build_mcs_tree(region, dfb_mm, chosen, cost, ctx);
  }
  if (tree_from_source) *tree_from_source = std::move(tree);
  return chosen;
}

Skeleton skeletonize_with_tree(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                               const SkeletonOptions& options, const RunContext& ctx) {
  Skeleton skeleton;
  skeleton.volume = region.scan_geometry();
  skeleton.region_voxels = region.size();
  // The far end: the voxel of largest DFS lies on the wall of its end; the path ends where
  // the axis does (a given end stays as given).
  int64_t end = options.end ? *options.end : max_dfs_voxel(tree);
  if (!options.end) {
    const int64_t on_axis = axis_end_of_path(region, dfb_mm, trace_to_source(tree, end));
    if (on_axis >= 0 && !trace_to_source(tree, on_axis).empty()) end = on_axis;
  }
  skeleton.source_ijk = region.scan_ijk_of(tree.source);
  skeleton.end_ijk = region.scan_ijk_of(end);

  auto t0 = Clock::now();
  PathVoxels main{trace_to_source(tree, end), 0, 0};
  skeleton.paths.push_back(make_path(region, dfb_mm, tree, main.voxels));
  skeleton.timings_s["centerline"] = seconds_since(t0);

  t0 = Clock::now();
  const double min_length_mm = options.min_branch_length_mm;
  skeleton.options["min_branch_length_mm_used"] =
      min_length_mm > 0 ? number_text(min_length_mm, 15) : json_string("2 x DFB at the attachment");
  if (options.levels > 0 && !main.voxels.empty()) {
    std::vector<uint8_t> on_path(static_cast<size_t>(region.size()), 0);
    for (int64_t v : main.voxels) on_path[static_cast<size_t>(v)] = 1;
    const std::vector<int32_t> tip = subtree_tips(tree);
    std::vector<PathVoxels> all{main};
    int next_id = 1;
    // Breadth first over levels: the paths of level L are scanned for level L + 1.
    size_t level_begin = 0;
    for (int level = 1; level <= options.levels; ++level) {
      const size_t level_end = all.size();
      for (size_t p = level_begin; p < level_end; ++p) {
        std::vector<PathVoxels> found;
        find_branches_of(region, dfb_mm, tree, tip, all, p, options, min_length_mm, on_path, found, next_id);
        for (PathVoxels& branch : found) {
          SkeletonPath path = make_path(region, dfb_mm, tree, branch.voxels);
          path.id = branch.id;
          path.level = branch.level;
          path.parent = all[p].id;
          const int64_t attach = branch.voxels.back();
          path.parent_index =
              std::find(all[p].voxels.begin(), all[p].voxels.end(), attach) - all[p].voxels.begin();
          skeleton.paths.push_back(std::move(path));
          all.push_back(std::move(branch));
        }
      }
      level_begin = level_end;
      ctx.report("branches", static_cast<double>(level) / options.levels);
    }
  }
  skeleton.timings_s["branches"] = seconds_since(t0);
  skeleton.options["levels"] = std::to_string(options.levels);
  skeleton.options["tip_clearance_ratio"] = std::to_string(options.tip_clearance_ratio);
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
