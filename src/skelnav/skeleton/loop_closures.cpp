// Loops the spanning tree cut, found as contacts between far parts of the skeleton
// (loop_closures.hpp).
//
//   anchors             where each voxel's tree path first meets a path
//   SkeletonDistance    distance between two path points along the skeleton
//   find_loop_closures  the contacts, clustered, as links

#include "skelnav/skeleton/loop_closures.hpp"

#include <algorithm>
#include <cmath>

#include "skelnav/core/neighbourhood.hpp"
#include "skelnav/core/parallel.hpp"
#include "skelnav/core/region_topology.hpp"
#include "skelnav/skeleton/path_ends.hpp"

namespace skelnav::detail {
namespace {

struct Anchor {
  int32_t path = -1;
  int32_t index = -1;
};

// Distance along the skeleton tree between two path points: each path is a tree path, so
// with `dfs` of the MCS tree it is dfs(a) + dfs(b) - 2 dfs(their lowest common point).
class SkeletonDistance {
 public:
  SkeletonDistance(const McsTree& tree, const std::vector<PathVoxels>& paths) : tree_(tree), paths_(paths) {
    // A branch's last voxel is its attachment on the parent path.
    for (const PathVoxels& p : paths_) {
      if (p.parent < 0) {
        attach_.push_back(-1);
        continue;
      }
      const auto& parent = paths_[static_cast<size_t>(p.parent)].voxels;
      attach_.push_back(static_cast<int32_t>(std::find(parent.begin(), parent.end(), p.voxels.back()) - parent.begin()));
    }
  }
  double dfs(const Anchor& a) const {
    return tree_.dfs_mm[static_cast<size_t>(paths_[static_cast<size_t>(a.path)].voxels[static_cast<size_t>(a.index)])];
  }
  double operator()(Anchor a, Anchor b) const {
    const double both = dfs(a) + dfs(b);
    // Walk the deeper path up to its parent until both lie on one path (levels tell depth).
    while (a.path != b.path) {
      Anchor& deeper = paths_[static_cast<size_t>(a.path)].level >= paths_[static_cast<size_t>(b.path)].level ? a : b;
      const int32_t parent = paths_[static_cast<size_t>(deeper.path)].parent;
      deeper = {parent, attach_[static_cast<size_t>(deeper.path)]};
    }
    // Higher indices lie nearer the source: the common point is the higher of the two.
    return both - 2 * dfs({a.path, std::max(a.index, b.index)});
  }
  /// The two halves of the skeleton's route between a and b: each point's region voxel, from
  /// a (and from b) up to their common point, which ends both.
  void route_halves(Anchor a, Anchor b, std::vector<int64_t>& from_a, std::vector<int64_t>& from_b) const {
    from_a.clear();
    from_b.clear();
    const auto climb = [&](Anchor& x, std::vector<int64_t>& out, int32_t up_to) {
      const auto& v = paths_[static_cast<size_t>(x.path)].voxels;
      for (int32_t i = x.index; i <= up_to; ++i) out.push_back(v[static_cast<size_t>(i)]);
    };
    while (a.path != b.path) {
      const bool a_deeper = paths_[static_cast<size_t>(a.path)].level >= paths_[static_cast<size_t>(b.path)].level;
      Anchor& deeper = a_deeper ? a : b;
      // Up to the branch's last voxel but one: the last is its attachment, the parent's point.
      climb(deeper, a_deeper ? from_a : from_b,
            static_cast<int32_t>(paths_[static_cast<size_t>(deeper.path)].voxels.size()) - 2);
      deeper = {paths_[static_cast<size_t>(deeper.path)].parent, attach_[static_cast<size_t>(deeper.path)]};
    }
    const int32_t common = std::max(a.index, b.index);
    climb(a, from_a, common);
    climb(b, from_b, common);
  }

 private:
  const McsTree& tree_;
  const std::vector<PathVoxels>& paths_;
  std::vector<int32_t> attach_;
};

// What the contact test reads of a path point (one record per point of the paths, a few
// thousand: they stay in cache while the voxels stream past).
struct PathPoint {
  Anchor anchor;
  float dfs_mm;
  float dfb_mm;
};

// What the contact test reads of a voxel, in 8 bytes: the path point it hangs off (an index
// into the PathPoint table, -1: none) and its tree distance up to that point.
struct Hang {
  int32_t point = -1;
  float up_mm = 0;
};

struct HangTable {
  std::vector<PathPoint> points;      // path by path, each from its first voxel
  std::vector<int32_t> first_point;   // of each path; [paths] = points.size()
  std::vector<Hang> voxels;           // by region index
  float max_step_mm = 0;              // the largest DFS step between consecutive points of a path
};

// Each voxel hangs off the point where its tree path first meets a path: a path's own voxels
// off themselves (a branch's last voxel is its parent's: the parent's claim comes first), every
// other voxel off its tree parent's point (tree.order lists parents first).
HangTable hang_table(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                     const std::vector<PathVoxels>& paths, const RunContext& ctx) {
  HangTable t;
  std::vector<int32_t>& first_point = t.first_point;
  first_point.assign(paths.size() + 1, 0);
  for (size_t p = 0; p < paths.size(); ++p)
    first_point[p + 1] = first_point[p] + static_cast<int32_t>(paths[p].voxels.size());
  t.points.resize(static_cast<size_t>(first_point.back()));
  t.voxels.resize(static_cast<size_t>(region.size()));
  for (size_t p = 0; p < paths.size(); ++p) {
    const auto& v = paths[p].voxels;
    const size_t own = paths[p].parent < 0 ? v.size() : v.size() - 1;
    for (size_t i = 0; i < v.size(); ++i) {
      const auto x = static_cast<size_t>(v[i]);
      const int32_t point = first_point[p] + static_cast<int32_t>(i);
      t.points[static_cast<size_t>(point)] = {{static_cast<int32_t>(p), static_cast<int32_t>(i)}, tree.dfs_mm[x], dfb_mm[x]};
      if (i > 0) t.max_step_mm = std::max(t.max_step_mm, std::abs(tree.dfs_mm[x] - tree.dfs_mm[static_cast<size_t>(v[i - 1])]));
      if (i < own && t.voxels[x].point < 0) t.voxels[x].point = point;
    }
  }
  for (const int32_t v : tree.order) {
    Hang& h = t.voxels[static_cast<size_t>(v)];
    const int32_t parent = tree.parent[static_cast<size_t>(v)];
    if (h.point < 0 && parent >= 0) h.point = t.voxels[static_cast<size_t>(parent)].point;
  }
  constexpr int64_t kBlock = 1 << 16;
  parallel_for(ctx, 0, (region.size() + kBlock - 1) / kBlock, [&](int64_t block) {
    for (int64_t u = block * kBlock; u < std::min(region.size(), (block + 1) * kBlock); ++u) {
      Hang& h = t.voxels[static_cast<size_t>(u)];
      if (h.point >= 0) h.up_mm = tree.dfs_mm[static_cast<size_t>(u)] - t.points[static_cast<size_t>(h.point)].dfs_mm;
    }
  });
  return t;
}

struct Contact {
  Anchor a, b;
  int64_t u, v;        // the neighbouring voxels (u hangs off a, v off b)
  double through_mm;   // tree u->a + |u - v| + tree v->b
};

// The link's voxels: from a's path point down the tree to u, then v up the tree to b's.
SkeletonLink make_link(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                       const std::vector<PathVoxels>& paths, const Contact& c) {
  std::vector<int64_t> voxels;
  const int64_t a = paths[static_cast<size_t>(c.a.path)].voxels[static_cast<size_t>(c.a.index)];
  const int64_t b = paths[static_cast<size_t>(c.b.path)].voxels[static_cast<size_t>(c.b.index)];
  for (int64_t x = c.u; x >= 0; x = tree.parent[static_cast<size_t>(x)]) {
    voxels.push_back(x);
    if (x == a) break;
  }
  std::reverse(voxels.begin(), voxels.end());
  for (int64_t x = c.v; x >= 0; x = tree.parent[static_cast<size_t>(x)]) {
    voxels.push_back(x);
    if (x == b) break;
  }
  SkeletonLink link{c.a.path, c.a.index, c.b.path, c.b.index, {}, {}, {}};
  for (int64_t x : voxels) {
    link.ijk.push_back(region.scan_ijk_of(x));
    link.xyz_mm.push_back(region.mm_of(x));
    link.radius_mm.push_back(dfb_mm[static_cast<size_t>(x)]);
  }
  return link;
}

// Whether every voxel of `inner` lies in the lumen around some voxel q of `outer`: within its
// diameter, |x - q| <= max(2 (dfb(q) + slack_mm), neighbour_mm) (two voxels of one lumen lie at
// most a diameter apart; slack_mm: the DFB's own error at voxel centres; neighbour_mm: a voxel's
// diagonal, for tubes a voxel or two wide). Tried from the middle of `inner` out: round a loop
// the middle of a half is the farthest from the other half, and fails first.
bool within_lumen_of(const Region& region, std::span<const float> dfb_mm, const std::vector<int64_t>& inner,
                     const std::vector<int64_t>& outer, double slack_mm, double neighbour_mm) {
  const size_t mid = inner.size() / 2;
  for (size_t k = 0; k < 2 * inner.size(); ++k) {
    const size_t i = k % 2 ? mid + (k + 1) / 2 : mid - k / 2;  // mid, mid + 1, mid - 1, mid + 2...
    if (i >= inner.size()) continue;                           // (below 0 wraps above too)
    const Vec3 x = region.mm_of(inner[i]);
    const auto near = [&](int64_t q) {
      const double r = std::max(2 * (dfb_mm[static_cast<size_t>(q)] + slack_mm), neighbour_mm);
      const Vec3 d = x - region.mm_of(q);
      return dot(d, d) <= r * r;
    };
    if (std::none_of(outer.begin(), outer.end(), near)) return false;
  }
  return true;
}

}  // namespace

std::vector<SkeletonLink> find_loop_closures(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                                             const std::vector<PathVoxels>& paths, const RunContext& ctx) {
  if (paths.empty() || paths[0].voxels.empty()) return {};
  // A region without a loop (a handle) has none for the tree to have cut: nothing to look for.
  if (region_topology(region).loops == 0) return {};
  const SkeletonDistance skeleton_distance(tree, paths);
  const auto nbrs = neighbours26(region.box_geometry());
  const auto point = [&](const Anchor& a) {
    return paths[static_cast<size_t>(a.path)].voxels[static_cast<size_t>(a.index)];
  };
  // Threads take blocks of voxels; the contacts are gathered in block order, then sorted by a
  // total order: the same links for any thread count.
  constexpr int64_t kBlock = 1 << 16;
  const int64_t blocks = (region.size() + kBlock - 1) / kBlock;
  std::vector<std::vector<Contact>> found(static_cast<size_t>(blocks));
  std::vector<Neighbour> forward;  // each pair once
  for (const Neighbour& nb : nbrs)
    if (nb.offset > 0) forward.push_back(nb);
  const HangTable hang = hang_table(region, dfb_mm, tree, paths, ctx);
  double shortest_step_mm = forward[0].length_mm;
  for (const Neighbour& nb : forward) shortest_step_mm = std::min(shortest_step_mm, nb.length_mm);
  // (A single-voxel skeleton has no step: any positive bound serves.)
  const double max_step_mm = hang.max_step_mm > 0 ? hang.max_step_mm : 1.0;
  parallel_for(ctx, 0, blocks, [&](int64_t block) {
    std::vector<Contact>& contacts = found[static_cast<size_t>(block)];
    for (int64_t u = block * kBlock; u < std::min(region.size(), (block + 1) * kBlock); ++u) {
      const Hang hu = hang.voxels[static_cast<size_t>(u)];
      if (hu.point < 0) continue;
      const PathPoint& pa = hang.points[static_cast<size_t>(hu.point)];
      // Points of u's path this near u's need no test: their DFS differs from a's by at most
      // max_step a point, and the threshold is at least 2 (up_u + shortest step + dfb(a))
      // (up_v and dfb(b) are not negative). 1% below the bound, for the floats' rounding.
      const double least_threshold = 2 * (hu.up_mm + shortest_step_mm + static_cast<double>(pa.dfb_mm));
      const auto reach = static_cast<int32_t>(std::min(0.99 * least_threshold / max_step_mm, 1e9));
      const int32_t path_first = hang.first_point[static_cast<size_t>(pa.anchor.path)];
      const int32_t path_last = hang.first_point[static_cast<size_t>(pa.anchor.path) + 1] - 1;
      const int32_t near_first = std::max(path_first, hu.point - reach);
      const int32_t near_last = std::min(path_last, hu.point + reach);
      const int64_t box_u = region.box_index_of(u);
      for (const Neighbour& nb : forward) {
        const int64_t v = region.region_index(box_u + nb.offset);
        if (v < 0) continue;
        const Hang hv = hang.voxels[static_cast<size_t>(v)];
        // (Most neighbours hang off the same point or one near it: two compares.)
        if ((hv.point >= near_first && hv.point <= near_last) || hv.point < 0) continue;
        const PathPoint& pb = hang.points[static_cast<size_t>(hv.point)];
        const double radii = static_cast<double>(pa.dfb_mm) + pb.dfb_mm;
        const double through = (hu.up_mm + nb.length_mm) + hv.up_mm;
        const double threshold = 2 * (through + radii);
        // Cheap first: along one path the skeleton distance is the DFS difference.
        if (pb.anchor.path == pa.anchor.path && std::abs(pa.dfs_mm - pb.dfs_mm) <= threshold) continue;
        if (skeleton_distance(pa.anchor, pb.anchor) <= threshold) continue;
        Contact c{pa.anchor, pb.anchor, u, v, through};
        if (std::make_pair(c.b.path, c.b.index) < std::make_pair(c.a.path, c.a.index)) {
          std::swap(c.a, c.b);
          std::swap(c.u, c.v);
        }
        contacts.push_back(c);
      }
    }
  });
  std::vector<Contact> contacts;
  for (const auto& block : found) contacts.insert(contacts.end(), block.begin(), block.end());
  std::sort(contacts.begin(), contacts.end(), [](const Contact& x, const Contact& y) {
    return x.through_mm != y.through_mm ? x.through_mm < y.through_mm : x.u != y.u ? x.u < y.u : x.v < y.v;
  });
  // Clusters of contacts, each judged by its contact with the shortest way through: a loop
  // (kept), or two paths side by side in one lumen (dropped with its cluster).
  std::vector<Contact> kept, side_by_side;
  std::vector<int64_t> half_a, half_b;
  const double slack_mm = dfb_slack_mm(region), neighbour_mm = norm(region.scan_geometry().spacing_mm);
  for (const Contact& c : contacts) {
    const Vec3 a = region.mm_of(point(c.a)), b = region.mm_of(point(c.b));
    const auto same_cluster = [&](const Contact& k) {
      const double reach_a = 2 * (dfb_mm[static_cast<size_t>(point(k.a))] + dfb_mm[static_cast<size_t>(point(c.a))]);
      const double reach_b = 2 * (dfb_mm[static_cast<size_t>(point(k.b))] + dfb_mm[static_cast<size_t>(point(c.b))]);
      return distance(a, region.mm_of(point(k.a))) <= reach_a && distance(b, region.mm_of(point(k.b))) <= reach_b;
    };
    if (std::any_of(kept.begin(), kept.end(), same_cluster) ||
        std::any_of(side_by_side.begin(), side_by_side.end(), same_cluster))
      continue;
    // The skeleton's way round from a to b closes no loop when it goes there and back in one
    // lumen: a branch that runs beside its parent inside the parent's lumen before it leaves it
    // (a narrow fork), whose voxels touch the parent's. Then each half of the way lies in the
    // other half's lumen; round a loop the halves part.
    skeleton_distance.route_halves(c.a, c.b, half_a, half_b);
    if (within_lumen_of(region, dfb_mm, half_a, half_b, slack_mm, neighbour_mm) &&
        within_lumen_of(region, dfb_mm, half_b, half_a, slack_mm, neighbour_mm))
      side_by_side.push_back(c);
    else
      kept.push_back(c);
  }
  std::vector<SkeletonLink> links;
  for (const Contact& c : kept) links.push_back(make_link(region, dfb_mm, tree, paths, c));
  return links;
}

}  // namespace skelnav::detail
