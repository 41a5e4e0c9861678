// The skeleton command with its defaults on the real tree masks of ../shared/data/med-rad-trees
// (skipped without them): thick slices, a vessel network with loops, a portal vein on 5 mm
// slices. What is checked is structure a user relies on: every path inside the mask and on
// its lumen's axis (DFB at the tips above a voxel), the tree followed to its last level, ends
// at the scan's top on the trachea, the vessel loops recorded as links and not as tips.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>

#include "skelnav/io/skeleton_json.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

std::string q(const fs::path& p) { return testing::shell_quoted(p); }



Skeleton skeleton_of(const std::string& name, const std::string& extra = "") {
  const fs::path mask = testing::shared_data("med-rad-trees/" + name);
  const fs::path out = testing::scratch_dir() / (name + ".skel.json");
  const auto r = testing::run_cli("skeleton " + q(mask) + " --mask " + q(mask) + " " + extra + " -q -o " + q(out));
  EXPECT_EQ(r.exit_status, 0) << r.output;
  return read_skeleton_json(out);
}

int free_tips(const Skeleton& s) {
  int n = 0;
  for (size_t p = 0; p < s.paths.size(); ++p) n += !s.end_is_linked(p);
  return n;
}

TEST(RealTrees, AnAirwayOnThickSlicesComesDownTheTracheaToEveryLevel) {
  SKELNAV_REQUIRE_SHARED_DATA("med-rad-trees/airway_resp3.nii.gz");
  // 0.977 x 0.977 x 1.8 mm, the trachea leaving the top of the scan.
  const Skeleton s = skeleton_of("airway_resp3.nii.gz", "--source-side highest-slice");
  EXPECT_EQ(s.source_ijk[2], s.volume.dims[2] - 1);  // on the top slice, where the trachea is cut
  EXPECT_GE(s.max_level(), 3);                       // lobar, segmental and beyond, by default
  EXPECT_GE(s.branch_count(1), 5);
  // The trachea: the centerline's widest part, several mm.
  EXPECT_GT(*std::max_element(s.centerline().radius_mm.begin(), s.centerline().radius_mm.end()), 6.0);
  // Tips on the axis, not the wall: the DFB at every branch tip above a voxel's size.
  for (size_t p = 1; p < s.paths.size(); ++p) EXPECT_GT(s.paths[p].radius_mm.front(), 0.9) << "path " << p;
  // A bronchial tree has no loops: no link, not even at its narrow forks, where a branch runs
  // beside its parent before it leaves it (there were 5 before the loop test's lumen check).
  EXPECT_TRUE(s.links.empty()) << s.links.size() << " links";
}

TEST(RealTrees, TheCerebralVesselsLoopsAreLinksNotTips) {
  SKELNAV_REQUIRE_SHARED_DATA("med-rad-trees/brain_vessels_1.nii.gz");
  const Skeleton s = skeleton_of("brain_vessels_1.nii.gz");
  ASSERT_FALSE(s.links.empty());  // the circle of Willis and vessels touching in the mask
  for (const SkeletonLink& l : s.links) {
    // A link joins two paths through the lumen, 26-connected, starting and ending on them.
    ASSERT_GE(l.ijk.size(), 2u);
    EXPECT_EQ(l.ijk.front(), s.paths[static_cast<size_t>(l.path_a)].ijk[static_cast<size_t>(l.index_a)]);
    EXPECT_EQ(l.ijk.back(), s.paths[static_cast<size_t>(l.path_b)].ijk[static_cast<size_t>(l.index_b)]);
    for (size_t i = 1; i < l.ijk.size(); ++i)
      for (int a = 0; a < 3; ++a) EXPECT_LE(std::abs(l.ijk[i][a] - l.ijk[i - 1][a]), 1);
  }
  // Ends at links are not counted as tips.
  EXPECT_LT(free_tips(s), static_cast<int>(s.paths.size()));
}

TEST(RealTrees, APortalVeinOnFiveMillimetreSlices) {
  SKELNAV_REQUIRE_SHARED_DATA("med-rad-trees/liver_portal_vein_1.nii.gz");
  const Skeleton s = skeleton_of("liver_portal_vein_1.nii.gz");
  EXPECT_GE(s.branch_count(1), 5);
  EXPECT_GE(s.max_level(), 2);
  // The same file for one and two threads.
  const fs::path mask = testing::shared_data("med-rad-trees/liver_portal_vein_1.nii.gz");
  const fs::path dir = testing::scratch_dir();
  for (const char* threads : {"1", "2"}) {
    std::string args = "skeleton " + q(mask) + " --mask " + q(mask) + " -q --threads ";
    args += threads;
    args += " -o " + q(dir / (std::string(threads) + ".skel.json"));
    ASSERT_EQ(testing::run_cli(args).exit_status, 0);
  }
  EXPECT_EQ(testing::read_text(dir / "1.skel.json"), testing::read_text(dir / "2.skel.json"));
}

}  // namespace
}  // namespace skelnav
