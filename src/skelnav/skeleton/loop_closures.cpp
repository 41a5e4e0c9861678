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

 private:
  const McsTree& tree_;
  const std::vector<PathVoxels>& paths_;
  std::vector<int32_t> attach_;
};

std::vector<Anchor> anchors(const Region& region, const McsTree& tree, const std::vector<PathVoxels>& paths) {
  std::vector<Anchor> anchor(static_cast<size_t>(region.size()));
  for (size_t p = 0; p < paths.size(); ++p) {
    const auto& v = paths[p].voxels;
    // (A branch's last voxel is its parent's: the parent set it first.)
    const size_t own = paths[p].parent < 0 ? v.size() : v.size() - 1;
    for (size_t i = 0; i < own; ++i)
      if (anchor[static_cast<size_t>(v[i])].path < 0)
        anchor[static_cast<size_t>(v[i])] = {static_cast<int32_t>(p), static_cast<int32_t>(i)};
  }
  for (int32_t v : tree.order) {
    Anchor& a = anchor[static_cast<size_t>(v)];
    const int32_t parent = tree.parent[static_cast<size_t>(v)];
    if (a.path < 0 && parent >= 0) a = anchor[static_cast<size_t>(parent)];
  }
  return anchor;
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

}  // namespace

std::vector<SkeletonLink> find_loop_closures(const Region& region, std::span<const float> dfb_mm, const McsTree& tree,
                                             const std::vector<PathVoxels>& paths, const RunContext& ctx) {
  if (paths.empty() || paths[0].voxels.empty()) return {};
  const std::vector<Anchor> anchor = anchors(region, tree, paths);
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
  parallel_for(ctx, 0, blocks, [&](int64_t block) {
    std::vector<Contact>& contacts = found[static_cast<size_t>(block)];
    for (int64_t u = block * kBlock; u < std::min(region.size(), (block + 1) * kBlock); ++u) {
      const Anchor au = anchor[static_cast<size_t>(u)];
      if (au.path < 0) continue;
      const int64_t box_u = region.box_index_of(u);
      // What the test reads of u and its anchor, once for its 13 neighbours (the same floats).
      const int64_t pa = point(au);
      const float dfs_pa = tree.dfs_mm[static_cast<size_t>(pa)];
      const float up_u = tree.dfs_mm[static_cast<size_t>(u)] - dfs_pa;
      const float dfb_pa = dfb_mm[static_cast<size_t>(pa)];
      for (const Neighbour& nb : forward) {
        const int64_t v = region.region_index(box_u + nb.offset);
        if (v < 0) continue;
        const Anchor av = anchor[static_cast<size_t>(v)];
        if (av.path < 0 || (av.path == au.path && av.index == au.index)) continue;
        const int64_t pb = point(av);
        const float dfs_pb = tree.dfs_mm[static_cast<size_t>(pb)];
        const double radii = static_cast<double>(dfb_pa) + dfb_mm[static_cast<size_t>(pb)];
        const double through = (up_u + nb.length_mm) + (tree.dfs_mm[static_cast<size_t>(v)] - dfs_pb);
        const double threshold = 2 * (through + radii);
        // Cheap first: along one path the skeleton distance is the DFS difference.
        if (av.path == au.path && std::abs(dfs_pa - dfs_pb) <= threshold) continue;
        if (skeleton_distance(au, av) <= threshold) continue;
        Contact c{au, av, u, v, through};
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
  std::vector<Contact> kept;
  for (const Contact& c : contacts) {
    const Vec3 a = region.mm_of(point(c.a)), b = region.mm_of(point(c.b));
    bool same_loop = false;
    for (const Contact& k : kept) {
      const double reach_a = 2 * (dfb_mm[static_cast<size_t>(point(k.a))] + dfb_mm[static_cast<size_t>(point(c.a))]);
      const double reach_b = 2 * (dfb_mm[static_cast<size_t>(point(k.b))] + dfb_mm[static_cast<size_t>(point(c.b))]);
      if (distance(a, region.mm_of(point(k.a))) <= reach_a && distance(b, region.mm_of(point(k.b))) <= reach_b) {
        same_loop = true;
        break;
      }
    }
    if (!same_loop) kept.push_back(c);
  }
  std::vector<SkeletonLink> links;
  for (const Contact& c : kept) links.push_back(make_link(region, dfb_mm, tree, paths, c));
  return links;
}

}  // namespace skelnav::detail
