// Branch extraction (branches.hpp): Steps 1-3 of the paper's §2.3 with the scale-free
// salience test, level by level.
//
//   subtree_tips       the voxel of largest DFS under every voxel
//   covered            whether a point lies within some ball of some paths
//   placed_branch      a candidate's voxels with its tip moved onto its axis
//   branches_of        the candidates off one path, tested and accepted longest first
//   extract_branches   level by level

#include "skelnav/skeleton/branches.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

#include "skelnav/core/neighbourhood.hpp"
#include "skelnav/skeleton/path_ends.hpp"

namespace skelnav::detail {
namespace {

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

// Whether t lies within `by_mm` of some ball of `paths` (centre Q, radius ratio * dfb(Q)):
// |t - Q| <= ratio * dfb(Q) + by_mm. Stops at the first such ball; `near` (a path and an index)
// is looked at first, outward from the index: a candidate that is no branch is covered by the
// balls next to its attachment. O(path points) at worst.
struct PathPoint {
  const PathVoxels* path = nullptr;
  size_t index = 0;
};
bool covered(const Region& region, std::span<const float> dfb_mm, const std::vector<PathVoxels>& paths,
             const Vec3& t, double ratio, double by_mm, PathPoint near = {}) {
  const auto hit = [&](int64_t q) {
    const double reach = ratio * dfb_mm[static_cast<size_t>(q)] + by_mm;
    if (reach < 0) return false;
    const Vec3 d = t - region.mm_of(q);
    return dot(d, d) <= reach * reach;
  };
  if (near.path) {
    const auto& v = near.path->voxels;
    for (size_t step = 0; step < v.size(); ++step) {
      if (near.index + step < v.size() && hit(v[near.index + step])) return true;
      if (step > 0 && step <= near.index && hit(v[near.index - step])) return true;
      if (near.index + step >= v.size() && step > near.index) break;
    }
  }
  for (const PathVoxels& path : paths) {
    if (&path == near.path) continue;
    for (int64_t q : path.voxels)
      if (hit(q)) return true;
  }
  return false;
}

// The candidate's voxels from its tip T to the attachment C (excluded).
std::vector<int64_t> candidate_voxels(const McsTree& tree, int64_t t, int64_t c) {
  std::vector<int64_t> voxels;
  for (int64_t v = t; v != c; v = tree.parent[static_cast<size_t>(v)]) voxels.push_back(v);
  return voxels;
}

// An accepted branch's voxels with its tip moved onto its axis (path_ends.hpp): from the
// placed tip up the tree to where it meets the branch's own voxels, then on. When the placed
// tip's tree path meets another path first, the branch starts at the top of its DFB ramp
// (`top`, on its voxels) instead.
std::vector<int64_t> placed_branch(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                                   std::vector<int64_t> voxels, size_t top, int64_t c,
                                   const std::vector<uint8_t>& on_path) {
  std::vector<int64_t> to_attachment = voxels;
  to_attachment.push_back(c);
  const int64_t placed = axis_end_of_path(region, dfb_mm, to_attachment, /*whole_lumen=*/false);
  std::unordered_map<int64_t, size_t> position;
  for (size_t i = 0; i < voxels.size(); ++i) position.emplace(voxels[i], i);
  std::vector<int64_t> head;
  for (int64_t v = placed; v >= 0; v = tree.parent[static_cast<size_t>(v)]) {
    if (const auto hit = position.find(v); hit != position.end()) {
      head.insert(head.end(), voxels.begin() + static_cast<std::ptrdiff_t>(hit->second), voxels.end());
      return head;
    }
    if (v == c || on_path[static_cast<size_t>(v)]) break;
    head.push_back(v);
  }
  voxels.erase(voxels.begin(), voxels.begin() + static_cast<std::ptrdiff_t>(top));
  return voxels;
}

// Steps 1-3 for one path (see branches.hpp).
void branches_of(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                 const std::vector<int32_t>& tip, const std::vector<PathVoxels>& known, size_t parent,
                 const SkeletonOptions& options, std::vector<uint8_t>& on_path, std::vector<PathVoxels>& found) {
  const PathVoxels& parent_path = known[parent];
  const auto nbrs = neighbours26(region.box_geometry());
  const bool paper_length_test = options.min_branch_length_mm > 0;
  struct Candidate {
    size_t order;        // position in the scan of the parent path: the numbering
    size_t order_index;  // index of C in the parent path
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
      // The salience test's cheap bound: a sub-tree no longer than the radius at C cannot
      // reach past C's own ball.
      const double threshold = paper_length_test ? options.min_branch_length_mm : dfb_mm[static_cast<size_t>(c)];
      if (len > threshold) candidates.push_back({candidates.size(), index, c, t, len});
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.length_mm > b.length_mm; });
  std::vector<PathVoxels> accepted;
  std::vector<size_t> accepted_order;
  // Out of every ball (ratio * dfb) of the paths so far by more than by_mm; the parent's balls
  // next to the candidate's attachment first.
  size_t attachment_index = 0;
  const auto stands_out = [&](const Vec3& point, double ratio, double by_mm) {
    return !covered(region, dfb_mm, known, point, ratio, by_mm, {&parent_path, attachment_index}) &&
           !covered(region, dfb_mm, found, point, ratio, by_mm) && !covered(region, dfb_mm, accepted, point, ratio, by_mm);
  };
  for (const Candidate& k : candidates) {
    attachment_index = k.order_index;
    // (The paper's extension kept from before: the raw tip outside tip_clearance_ratio balls.)
    if (options.tip_clearance_ratio > 0 && !stands_out(region.mm_of(k.t), options.tip_clearance_ratio, 0)) continue;
    std::vector<int64_t> voxels = candidate_voxels(tree, k.t, k.c);
    std::vector<int64_t> to_attachment = voxels;
    to_attachment.push_back(k.c);
    const size_t top = std::min(ramp_top_of_path(region, dfb_mm, to_attachment), voxels.size() - 1);
    const int64_t tip_on_axis = voxels[top];
    bool loop_side = false;
    if (!paper_length_test &&
        !stands_out(region.mm_of(tip_on_axis), 1.0,
                    options.min_branch_salience * dfb_mm[static_cast<size_t>(tip_on_axis)])) {
      // A tip inside another path's lumen is no branch's end, unless the sub-tree runs long
      // out of every lumen on its way there: one side of a loop the tree cut (a ring's other
      // half ends beside the centerline's end). Its voxels sampled about every radius.
      double outside_mm = 0, since_sample = 0;
      for (size_t i = voxels.size(); i-- > 1;) {
        since_sample += distance(region.mm_of(voxels[i]), region.mm_of(voxels[i - 1]));
        const double r = dfb_mm[static_cast<size_t>(voxels[i])];
        if (since_sample < r) continue;
        if (stands_out(region.mm_of(voxels[i]), 1.0, options.min_branch_salience * r)) outside_mm += since_sample;
        since_sample = 0;
      }
      loop_side = outside_mm > 2 * (options.min_branch_salience + 1) * dfb_mm[static_cast<size_t>(k.c)];
      if (!loop_side) continue;
    }
    if (loop_side) voxels.erase(voxels.begin(), voxels.begin() + static_cast<std::ptrdiff_t>(top));
    PathVoxels branch{loop_side ? std::move(voxels)
                                : placed_branch(region, dfb_mm, tree, std::move(voxels), top, k.c, on_path),
                      0, parent_path.level + 1, static_cast<int>(parent)};
    for (int64_t v : branch.voxels) on_path[static_cast<size_t>(v)] = 1;
    branch.voxels.push_back(k.c);
    accepted.push_back(std::move(branch));
    accepted_order.push_back(k.order);
  }
  std::vector<size_t> by_order(accepted.size());
  for (size_t i = 0; i < by_order.size(); ++i) by_order[i] = i;
  std::sort(by_order.begin(), by_order.end(), [&](size_t a, size_t b) { return accepted_order[a] < accepted_order[b]; });
  for (size_t i : by_order) found.push_back(std::move(accepted[i]));
}

}  // namespace

std::vector<PathVoxels> extract_branches(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                                         std::vector<int64_t> main_voxels, const SkeletonOptions& options,
                                         const RunContext& ctx) {
  std::vector<PathVoxels> all{{std::move(main_voxels), 0, 0, -1}};
  if (options.levels <= 0 || all[0].voxels.empty()) return all;
  std::vector<uint8_t> on_path(static_cast<size_t>(region.size()), 0);
  for (int64_t v : all[0].voxels) on_path[static_cast<size_t>(v)] = 1;
  const std::vector<int32_t> tip = subtree_tips(tree);
  // Breadth first over levels: the paths of level L are scanned for level L + 1.
  size_t level_begin = 0;
  for (int level = 1; level <= options.levels; ++level) {
    const size_t level_end = all.size();
    for (size_t p = level_begin; p < level_end; ++p) {
      std::vector<PathVoxels> found;
      branches_of(region, dfb_mm, tree, tip, all, p, options, on_path, found);
      for (PathVoxels& branch : found) {
        branch.id = static_cast<int>(all.size());
        all.push_back(std::move(branch));
      }
    }
    ctx.report("branches", static_cast<double>(level) / options.levels);
    if (all.size() == level_end) break;  // the tree's last level
    level_begin = level_end;
  }
  return all;
}

}  // namespace skelnav::detail
