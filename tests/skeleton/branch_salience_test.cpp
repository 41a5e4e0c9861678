// The default branch test (branches.hpp) is scale-free: every tip of tree phantoms with wall
// noise, bulges and side pockets, no branch on colons with deep folds and pockets; a level
// limit or the paper's length test still apply when asked for; loops the spanning tree cut
// come out as links.

#include <gtest/gtest.h>

#include <numbers>

#include "skelnav/core/region.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/phantom/tip_scores.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "skeleton/tube_fixtures.hpp"

namespace skelnav {
namespace {

struct Result {
  Skeleton skeleton;
  TipScores tips;
};

Result skeleton_of(const Phantom& ph, SkeletonOptions options = {}) {
  const Region region = Region::from_mask(ph.lumen);
  const std::vector<float> dfb = distance_from_boundary_mm(region);
  const Vec3 s = ph.ct.geometry.mm_to_index(ph.truth.source_mm);
  options.source = region.region_index_scan_ijk({std::llround(s.x), std::llround(s.y), std::llround(s.z)});
  EXPECT_GE(*options.source, 0);
  Result r{skeletonize(region, dfb, options), {}};
  std::vector<Vec3> ends;  // the free ends: E and the branch tips, but not the ends of a loop's cut
  for (size_t i = 0; i < r.skeleton.paths.size(); ++i)
    if (!r.skeleton.end_is_linked(i)) ends.push_back(r.skeleton.paths[i].xyz_mm.front());
  const Vec3& sp = ph.ct.geometry.spacing_mm;
  r.tips = score_tips(ends, ph.truth.tips_mm, truth_tip_radii_mm(ph.truth), std::max({sp.x, sp.y, sp.z}));
  return r;
}

TEST(BranchSalience, EveryTipOfNoisyTreesWithPocketsAndNoOther) {
  for (uint32_t seed : {0u, 1u}) {
    TreePhantomOptions o;
    o.seed = seed;
    o.levels = 3;
    o.wall_noise = 0.15;
    o.side_pockets = 3;
    o.pocket_depth = 0.5;
    const Result r = skeleton_of(make_tree_phantom(o));
    SCOPED_TRACE("seed " + std::to_string(seed));
    EXPECT_EQ(r.tips.recall, 1.0);
    EXPECT_EQ(r.tips.precision, 1.0);
    EXPECT_EQ(r.skeleton.max_level(), 3);  // every level, by default
  }
}

TEST(BranchSalience, ALevelLimitAndThePapersLengthTestStillApply) {
  TreePhantomOptions o;
  o.levels = 3;
  const Phantom ph = make_tree_phantom(o);
  SkeletonOptions one_level;
  one_level.levels = 1;
  EXPECT_EQ(skeleton_of(ph, one_level).skeleton.max_level(), 1);
  // A length no branch reaches: none.
  SkeletonOptions long_branches;
  long_branches.min_branch_length_mm = 1000;
  EXPECT_EQ(skeleton_of(ph, long_branches).skeleton.paths.size(), 1u);
}

TEST(BranchSalience, NoBranchOnAColonWithDeepFoldsAndPockets) {
  ColonPhantomOptions o;
  o.scale = 0.5;
  o.fold_depth = 0.6;
  o.pockets = 12;
  o.pocket_depth = 1.0;
  const Phantom ph = make_colon_phantom(o);
  EXPECT_EQ(skeleton_of(ph).skeleton.paths.size(), 1u);
  // The paper's length test (40 mm) does grow some: the colon's zero comes from the salience
  // test, not from a level limit.
  SkeletonOptions paper;
  paper.min_branch_length_mm = 40;
  paper.levels = 1;
  EXPECT_GT(skeleton_of(ph, paper).skeleton.paths.size(), 1u);
}

TEST(BranchSalience, ARingComesOutAsAPathAndALinkNotTwoTips) {
  // A torus (axis a circle of radius 30 mm, tube radius 5 mm) on 1 mm voxels: the tree cuts
  // it once; the two dead ends meet through the lumen and are linked.
  Geometry g;
  g.dims = {80, 80, 20};
  std::vector<Vec3> circle;
  for (int i = 0; i <= 720; ++i) {
    const double a = 2 * std::numbers::pi * i / 720;
    circle.push_back({40 + 30 * std::cos(a), 40 + 30 * std::sin(a), 10});
  }
  const Region region = Region::from_mask(testing::rasterise_tubes(g, {{circle, [](double) { return 5.0; }}}));
  const std::vector<float> dfb = distance_from_boundary_mm(region);
  const Skeleton s = skeletonize(region, dfb);
  ASSERT_EQ(s.links.size(), 1u);
  const SkeletonLink& link = s.links[0];
  EXPECT_GE(link.ijk.size(), 2u);
  // The link joins the two ends of the cut, which lie near each other.
  const Vec3 a = s.paths[static_cast<size_t>(link.path_a)].xyz_mm[static_cast<size_t>(link.index_a)];
  const Vec3 b = s.paths[static_cast<size_t>(link.path_b)].xyz_mm[static_cast<size_t>(link.index_b)];
  EXPECT_LT(distance(a, b), 4 * 5.0);
  // The cut's two dead ends are linked, not free ends (tips) of the lumen.
  ASSERT_EQ(s.paths.size(), 2u);  // the centerline one way round, the ring's other half
  for (size_t p = 0; p < s.paths.size(); ++p) EXPECT_TRUE(s.end_is_linked(p)) << p;
  // Every path point and link point lies on the ring's axis within 2 voxels.
  for (const SkeletonPath& p : s.paths)
    for (const Vec3& x : p.xyz_mm) EXPECT_LT(testing::distance_to_polyline(x, circle), 2.0);
}

TEST(BranchSalience, NoLinkInATreeWithoutLoops) {
  TreePhantomOptions o;
  o.levels = 3;
  EXPECT_TRUE(skeleton_of(make_tree_phantom(o)).skeleton.links.empty());
}

TEST(BranchSalience, NoLinkAtNarrowForksWhereABranchRunsBesideItsParent) {
  // On this coarser tree (1.67 mm voxels) two branches leave their parents at narrow forks and
  // run a few voxels beside them in the parents' lumens: their voxels touch the parents' and
  // the way round by the skeleton is long enough for a loop, but it goes there and back in one
  // lumen. (Before the lumen test: 1 link here, 2 from its CT with --auto-lumen.)
  TreePhantomOptions o;
  o.seed = 23;
  o.scale = 0.6;
  const Result r = skeleton_of(make_tree_phantom(o));
  EXPECT_TRUE(r.skeleton.links.empty()) << r.skeleton.links.size() << " links";
  EXPECT_EQ(r.tips.recall, 1.0);
}

}  // namespace
}  // namespace skelnav
