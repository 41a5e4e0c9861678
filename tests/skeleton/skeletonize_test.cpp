// The MCS tree, centerline and branches on analytic tube phantoms (paper §2),
// with a brute-force DFB so only the skeleton algorithms are under test.

#include "skelnav/skeleton/skeletonize.hpp"

#include <gtest/gtest.h>

#include <array>

#include <cmath>
#include <random>
#include <set>

#include "skelnav/core/neighbourhood.hpp"
#include "skeleton/tube_fixtures.hpp"

namespace skelnav {
namespace {

using testing::arc_polyline;
using testing::brute_force_dfb_mm;
using testing::distance_to_polyline;
using testing::rasterise_tubes;
using testing::segment_polyline;
using testing::TubeSpec;

Geometry grid(const Index3& dims, const Vec3& spacing) {
  Geometry g;
  g.dims = dims;
  g.spacing_mm = spacing;
  g.origin_mm = {-5, 3, 11};
  return g;
}

// Path properties the paper asks of a flight path (§2.1, properties 2 and 3).
void expect_valid_path(const Region& region, const SkeletonPath& path) {
  ASSERT_FALSE(path.ijk.empty());
  std::set<Index3> seen;
  for (size_t i = 0; i < path.ijk.size(); ++i) {
    EXPECT_GE(region.region_index_scan_ijk(path.ijk[i]), 0) << "point " << i << " outside the region";
    EXPECT_TRUE(seen.insert(path.ijk[i]).second) << "voxel visited twice at " << i;
    if (i > 0) {
      int64_t cheb = 0;
      for (int a = 0; a < 3; ++a) cheb = std::max(cheb, std::abs(path.ijk[i][a] - path.ijk[i - 1][a]));
      EXPECT_EQ(cheb, 1) << "not 26-connected between " << i - 1 << " and " << i;
    }
  }
  EXPECT_EQ(path.xyz_mm.size(), path.ijk.size());
  EXPECT_EQ(path.radius_mm.size(), path.ijk.size());
  EXPECT_EQ(path.dfs_mm.size(), path.ijk.size());
}

// Mean distance of the path's points to the analytic axis, in voxels. The axis of a
// capped tube is extended by the cap radius at both ends (pole to pole), where a
// centerline rightly ends.
double mean_offset_voxels(const SkeletonPath& path, std::vector<Vec3> truth, double voxel_mm, double r0_mm,
                          double r1_mm) {
  const Vec3 head = normalized(truth[0] - truth[1]), tail = normalized(truth.back() - truth[truth.size() - 2]);
  truth.insert(truth.begin(), truth.front() + head * r0_mm);
  truth.push_back(truth.back() + tail * r1_mm);
  double total = 0;
  for (const Vec3& p : path.xyz_mm) total += distance_to_polyline(p, truth);
  return total / static_cast<double>(path.xyz_mm.size()) / voxel_mm;
}

struct Case {
  Region region;
  std::vector<float> dfb;
};

Case make_case(const Geometry& g, const std::vector<TubeSpec>& tubes) {
  Case c{Region::from_mask(rasterise_tubes(g, tubes)), {}};
  c.dfb = brute_force_dfb_mm(c.region);
  return c;
}

TEST(McsTree, EveryVoxelHasTheMinimumCostAndItsDfsFollowsTheTree) {
  const Geometry g = grid({16, 14, 12}, {1.0, 0.8, 1.3});
  const Case c = make_case(g, {{segment_polyline({0, 8, 18}, {12, 8, 22}, 20), [](double) { return 4.0; }},
                               {segment_polyline({6, 8, 20}, {6, 12, 30}, 20), [](double) { return 3.0; }}});
  ASSERT_GT(c.region.size(), 100);
  for (EdgeCost cost : {EdgeCost::kInverseDfb, EdgeCost::kLengthOverDfb}) {
    const McsTree tree = build_mcs_tree(c.region, c.dfb, 0, cost);
    ASSERT_EQ(static_cast<int64_t>(tree.order.size()), c.region.size()) << "region is connected";
    // Cost of each voxel along its tree path to the source.
    std::vector<double> acc(static_cast<size_t>(c.region.size()), 0.0);
    const auto nbrs = neighbours26(c.region.box_geometry());
    auto weight = [&](int64_t from, int64_t to) {
      const double len = distance(c.region.mm_of(from), c.region.mm_of(to));
      return (cost == EdgeCost::kInverseDfb ? 1.0 : len) / c.dfb[static_cast<size_t>(to)];
    };
    for (int32_t v : tree.order) {
      const int32_t p = tree.parent[static_cast<size_t>(v)];
      if (p < 0) continue;
      acc[static_cast<size_t>(v)] = acc[static_cast<size_t>(p)] + weight(p, v);
      EXPECT_NEAR(tree.dfs_mm[static_cast<size_t>(v)],
                  tree.dfs_mm[static_cast<size_t>(p)] + distance(c.region.mm_of(p), c.region.mm_of(v)), 1e-4);
    }
    // Optimality certificate: no neighbour offers a cheaper way in.
    for (int64_t v = 0; v < c.region.size(); ++v) {
      for (const Neighbour& nb : nbrs) {
        const int64_t u = c.region.region_index(c.region.box_index_of(v) + nb.offset);
        if (u < 0 || v == tree.source) continue;
        EXPECT_LE(acc[static_cast<size_t>(v)], acc[static_cast<size_t>(u)] + weight(u, v) + 1e-9);
      }
    }
  }
}

TEST(Skeleton, StraightTubeCenterlineFollowsTheAxis) {
  const Geometry g = grid({24, 24, 48}, {1, 1, 1});
  const Vec3 a = g.index_to_mm({11, 11, 9}), b = g.index_to_mm({11, 11, 38});
  const Case c = make_case(g, {{segment_polyline(a, b, 40), [](double) { return 7.0; }}});
  const Skeleton s = skeletonize(c.region, c.dfb, {.levels = 1});
  ASSERT_EQ(s.paths.size(), 1u) << "a straight tube has no branch";
  expect_valid_path(c.region, s.centerline());
  EXPECT_LE(mean_offset_voxels(s.centerline(), {a, b}, 1.0, 7, 7), 0.6);
  EXPECT_GT(s.centerline().length_mm(), 0.9 * distance(a, b));
  // Path 0 runs from E to S: DFS decreases to 0 at the source.
  EXPECT_EQ(s.centerline().dfs_mm.back(), 0.0);
  EXPECT_EQ(s.centerline().ijk.back(), s.source_ijk);
  EXPECT_EQ(s.centerline().ijk.front(), s.end_ijk);
}

TEST(Skeleton, CurvedTubeWithAnisotropicSpacingAndVaryingRadius) {
  const Geometry g = grid({72, 44, 20}, {0.8, 0.8, 1.6});
  const Vec3 centre = g.index_to_mm({36, 4, 10});
  const std::vector<Vec3> axis = arc_polyline(centre, 22.0, 0.35, 2.8, 120);
  const Case c = make_case(g, {{axis, [](double f) { return 3.0 + 3.0 * f; }}});
  const Skeleton s = skeletonize(c.region, c.dfb, {.levels = 0});
  expect_valid_path(c.region, s.centerline());
  EXPECT_LE(mean_offset_voxels(s.centerline(), axis, 0.8, 3, 6), 0.6);
  // The centerline spans the tube: its ends lie near the two ends of the axis.
  const double near_front = std::min(distance(s.centerline().xyz_mm.front(), axis.front()),
                                     distance(s.centerline().xyz_mm.front(), axis.back()));
  EXPECT_LT(near_front, 7.0);
}

TEST(Skeleton, YShapeHasOneFirstLevelBranchEndingAtTheThirdTip) {
  const Geometry g = grid({50, 50, 16}, {1, 1, 1});
  const Vec3 hub = g.index_to_mm({25, 22, 8});
  const Vec3 tip_a = g.index_to_mm({25, 6, 8}), tip_b = g.index_to_mm({6, 44, 8}), tip_c = g.index_to_mm({44, 44, 8});
  const Case c = make_case(g, {{segment_polyline(tip_a, hub, 30), [](double) { return 4.5; }},
                               {segment_polyline(hub, tip_b, 30), [](double) { return 4.0; }},
                               {segment_polyline(hub, tip_c, 30), [](double) { return 4.0; }}});
  const Skeleton s = skeletonize(c.region, c.dfb, {.min_branch_length_mm = 10, .levels = 1});
  ASSERT_EQ(s.branch_count(1), 1);
  const SkeletonPath& branch = s.paths[1];
  expect_valid_path(c.region, branch);
  EXPECT_EQ(branch.parent, 0);
  ASSERT_TRUE(branch.parent_index.has_value());
  // The branch attaches to the centerline at its last point.
  EXPECT_EQ(branch.ijk.back(), s.centerline().ijk[static_cast<size_t>(*branch.parent_index)]);
  // Main path + branch end near the three tips (within the tube radius).
  std::vector<Vec3> ends{s.centerline().xyz_mm.front(), s.centerline().xyz_mm.back(), branch.xyz_mm.front()};
  for (const Vec3& tip : {tip_a, tip_b, tip_c}) {
    double best = 1e9;
    for (const Vec3& e : ends) best = std::min(best, distance(e, tip));
    EXPECT_LT(best, 5.0);
  }
}

TEST(Skeleton, TwoLevelTreeFindsEveryTipAndNothingElse) {
  const Geometry g = grid({60, 60, 14}, {1, 1, 1});
  auto p = [&](double i, double j) { return g.index_to_mm({i, j, 7}); };
  const Vec3 root = p(30, 6), fork = p(30, 24), left = p(14, 40), right = p(46, 40);
  const std::vector<Vec3> tips{p(4, 56), p(22, 56), p(38, 56), p(56, 56)};
  const Case c = make_case(g, {{segment_polyline(root, fork, 30), [](double) { return 4.0; }},
                               {segment_polyline(fork, left, 30), [](double) { return 3.2; }},
                               {segment_polyline(fork, right, 30), [](double) { return 3.2; }},
                               {segment_polyline(left, tips[0], 20), [](double) { return 2.5; }},
                               {segment_polyline(left, tips[1], 20), [](double) { return 2.5; }},
                               {segment_polyline(right, tips[2], 20), [](double) { return 2.5; }},
                               {segment_polyline(right, tips[3], 20), [](double) { return 2.5; }}});
  const Skeleton s = skeletonize(c.region, c.dfb, {.min_branch_length_mm = 9, .levels = 3});
  std::vector<Vec3> ends{s.centerline().xyz_mm.front(), s.centerline().xyz_mm.back()};
  for (size_t i = 1; i < s.paths.size(); ++i) {
    expect_valid_path(c.region, s.paths[i]);
    ends.push_back(s.paths[i].xyz_mm.front());
  }
  // 5 ends (root + 4 tips): the main path covers 2, so 3 branches, none spurious.
  EXPECT_EQ(s.paths.size(), 4u);
  std::vector<Vec3> truth = tips;
  truth.push_back(root);
  for (const Vec3& tip : truth) {
    double best = 1e9;
    for (const Vec3& e : ends) best = std::min(best, distance(e, tip));
    EXPECT_LT(best, 4.0) << "tip not found";
  }
  for (const Vec3& e : ends) {
    double best = 1e9;
    for (const Vec3& tip : truth) best = std::min(best, distance(e, tip));
    EXPECT_LT(best, 4.0) << "spurious end";
  }
}

TEST(Skeleton, SameInputGivesTheSameSkeleton) {
  const Geometry g = grid({30, 30, 30}, {1, 1, 1});
  const Case c = make_case(g, {{arc_polyline(g.index_to_mm({15, 15, 15}), 9, 0, 4.5, 60), [](double) { return 3.5; }}});
  const Skeleton a = skeletonize(c.region, c.dfb, {.levels = 2});
  const Skeleton b = skeletonize(c.region, c.dfb, {.levels = 2});
  ASSERT_EQ(a.paths.size(), b.paths.size());
  for (size_t i = 0; i < a.paths.size(); ++i) EXPECT_EQ(a.paths[i].ijk, b.paths[i].ijk);
}

TEST(Skeleton, GivenSourceAndEndAreHonoured) {
  const Geometry g = grid({20, 20, 40}, {1, 1, 1});
  const Case c = make_case(g, {{segment_polyline(g.index_to_mm({10, 10, 3}), g.index_to_mm({10, 10, 36}), 30),
                                [](double) { return 5.0; }}});
  const int64_t source = c.region.region_index_scan_ijk({10, 10, 20});
  const int64_t end = c.region.region_index_scan_ijk({10, 10, 30});
  ASSERT_GE(source, 0);
  ASSERT_GE(end, 0);
  const Skeleton s = skeletonize(c.region, c.dfb, {.source = source, .end = end, .levels = 0});
  EXPECT_EQ(s.source_ijk, (Index3{10, 10, 20}));
  EXPECT_EQ(s.centerline().ijk.front(), (Index3{10, 10, 30}));
  EXPECT_EQ(s.centerline().ijk.back(), (Index3{10, 10, 20}));
  EXPECT_NEAR(s.centerline().dfs_mm.front(), 10.0, 1e-4);
}

TEST(Skeleton, SourceSidePreferenceChoosesTheLowestSlice) {
  const Geometry g = grid({20, 20, 40}, {1, 1, 1});
  const Case c = make_case(g, {{segment_polyline(g.index_to_mm({10, 10, 3}), g.index_to_mm({10, 10, 36}), 30),
                                [](double) { return 5.0; }}});
  const Skeleton low = skeletonize(c.region, c.dfb, {.source_side = SourceSide::kLowestSlice, .levels = 0});
  const Skeleton high = skeletonize(c.region, c.dfb, {.source_side = SourceSide::kHighestSlice, .levels = 0});
  EXPECT_LT(low.source_ijk[2], 10);
  EXPECT_GT(high.source_ijk[2], 30);
}

// Lowest and highest mean the anatomy (LPS z), not the index: the same tube stored feet-first
// (k growing inferiorly), and acquired coronally (the head-foot axis along j), picks the same end.
TEST(Skeleton, SourceSideFollowsTheHeadFootAxisWhateverTheStorage) {
  struct Storage {
    const char* name;
    std::array<double, 9> direction;  // row-major; column c is index axis c
    int axis;                         // the index axis along the head-foot axis
  };
  const Storage storages[] = {{"axial, feet first", {1, 0, 0, 0, 1, 0, 0, 0, -1}, 2},
                              {"coronal", {1, 0, 0, 0, 0, 1, 0, 1, 0}, 1}};
  for (const Storage& st : storages) {
    SCOPED_TRACE(st.name);
    Geometry g = grid({20, 40, 40}, {1, 1, 1});
    g.direction = st.direction;
    Index3 a{10, 10, 10}, b{10, 10, 10};
    a[st.axis] = 3;
    b[st.axis] = 36;
    const Case c = make_case(g, {{segment_polyline(g.index_to_mm(to_vec3(a)), g.index_to_mm(to_vec3(b)), 30),
                                  [](double) { return 5.0; }}});
    const Skeleton high = skeletonize(c.region, c.dfb, {.source_side = SourceSide::kHighestSlice, .levels = 0});
    const Skeleton low = skeletonize(c.region, c.dfb, {.source_side = SourceSide::kLowestSlice, .levels = 0});
    const double z_high = g.index_to_mm(to_vec3(high.source_ijk)).z, z_low = g.index_to_mm(to_vec3(low.source_ijk)).z;
    const double z_top = std::max(g.index_to_mm(to_vec3(a)).z, g.index_to_mm(to_vec3(b)).z);
    const double z_bottom = std::min(g.index_to_mm(to_vec3(a)).z, g.index_to_mm(to_vec3(b)).z);
    EXPECT_GT(z_high, z_top - 8) << "the superior end";
    EXPECT_LT(z_low, z_bottom + 8) << "the inferior end";
  }
}

}  // namespace
}  // namespace skelnav
