// The tour of the missed patches (render/missed_patch_tour.hpp, the viewer's tour.hpp) on the
// colon phantom with its haustral folds: after both-way flights a few percent of the wall
// stay hidden behind the folds; the tour's detours show at least 99% of it, never leave the
// region, and are ordered along the path. Also the patches' labels against a brute force.

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>

#include "skelnav/render/coverage.hpp"
#include "skelnav/render/flythrough.hpp"
#include "skelnav/render/missed_patch_tour.hpp"
#include "tour.hpp"
#include "viewer/viewer_fixtures.hpp"
#include "workflow.hpp"

namespace skelnav::viewer {
namespace {

class TourOnColon : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scene_ = new Scene(load_scene(testing::colon_scene_options())); }
  static void TearDownTestSuite() {
    delete scene_;
    scene_ = nullptr;
  }
  static Scene* scene_;
};
Scene* TourOnColon::scene_ = nullptr;

TEST_F(TourOnColon, ShowsAtLeast99PercentOfTheWallAndNeverLeavesTheRegion) {
  const Scene& scene = *scene_;
  CameraParams params;
  RunContext ctx;
  ctx.threads = 2;
  const PatchTour tour = make_patch_tour(scene, params, 4, 3, ctx);
  const PatchTourPlan& plan = tour.plan;
  // The flights alone leave patches behind the folds; the tour shows them.
  EXPECT_LT(plan.percent_before, 99.0);
  EXPECT_GT(plan.percent_before, 80.0);
  EXPECT_GE(plan.percent_after, 99.0) << "before " << plan.percent_before << "%, " << plan.stops.size() << " stops, "
                                      << plan.patches_unreached << " unreached";
  ASSERT_FALSE(plan.stops.empty());
  std::printf("colon phantom 0.3: wall seen %.2f%% both ways, %.2f%% with the tour (%zu stops, %zu frames, %d rounds, "
              "%lld patches unreached)\n",
              plan.percent_before, plan.percent_after, plan.stops.size(), plan.frames.size(), plan.rounds_run,
              static_cast<long long>(plan.patches_unreached));
  // The measure is honest: seen_faces of the flights and every tour frame, from scratch.
  const std::vector<CameraFrame> flights =
      fly_through_frames(scene.region, scene.dfb_mm, scene.path, FlyDirection::both, 10.0, params);
  std::vector<CameraPose> poses;
  for (const CameraFrame& f : flights) poses.push_back(f.pose);
  poses.insert(poses.end(), plan.frames.begin(), plan.frames.end());
  CoverageOptions co;
  co.width = 4;
  co.height = 3;
  const std::vector<uint8_t> seen = seen_faces(tour.surface, scene.region, scene.dfb_mm, poses, co, ctx);
  const CoverageSummary s = summarize_coverage(tour.surface, scene.region, seen, 25);
  EXPECT_NEAR(s.percent_seen, plan.percent_after, 1e-9);
  // Every frame, and every step between consecutive frames of a detour, lies in the region.
  for (const PatchTourStop& stop : plan.stops) {
    ASSERT_GT(stop.frame_count, 0);
    const Vec3 leave = scene.path.point_at(stop.leave_arc_mm);
    EXPECT_LT(distance(plan.frames[static_cast<size_t>(stop.first_frame)].position_mm, leave), 1e-9);
    EXPECT_LT(distance(plan.frames[static_cast<size_t>(stop.first_frame + stop.frame_count - 1)].position_mm, leave),
              plan.frames.size() > 0 ? 3.01 : 0);  // back within one step of where it left
    for (int64_t f = stop.first_frame; f + 1 < stop.first_frame + stop.frame_count; ++f)
      EXPECT_TRUE(segment_in_region(scene.region, scene.dfb_mm, plan.frames[static_cast<size_t>(f)].position_mm,
                                    plan.frames[static_cast<size_t>(f + 1)].position_mm, 1e-6));
    EXPECT_GT(stop.seen_area_mm2, 0);
    EXPECT_GE(stop.patch.area_mm2, 25);
  }
  for (size_t i = 1; i < plan.stops.size(); ++i) EXPECT_LE(plan.stops[i - 1].leave_arc_mm, plan.stops[i].leave_arc_mm);
  // The frames as a poses file (the format `skelnav navigate` writes): every camera in the region.
  const std::vector<CameraFrame> cf = patch_tour_camera_frames(plan, camera_world(scene), params, 3.0);
  ASSERT_EQ(cf.size(), plan.frames.size());
  for (size_t i = 0; i < cf.size(); ++i) {
    EXPECT_GT(cf[i].dfb_mm, 0) << i;
    if (i) EXPECT_GT(cf[i].t_s, cf[i - 1].t_s);
  }
  const nlohmann::json poses_file = nlohmann::json::parse(camera_frames_to_json(cf, camera_world(scene), params, 20.0 / 3.0));
  EXPECT_EQ(poses_file["format"], "skelnav-camera-poses");
  // Visiting every stop in the viewer reaches the plan's figure (within the stop test's coarser maps).
  PatchTour flown = tour;
  std::fill(flown.visited.begin(), flown.visited.end(), uint8_t{1});
  EXPECT_GT(tour_percent_seen(flown), plan.percent_before);
  EXPECT_NEAR(tour_percent_seen(flown), plan.percent_after, 1.0);
  EXPECT_EQ(next_tour_stop(flown, 0), -1);
  EXPECT_EQ(next_tour_stop(tour, plan.stops.back().leave_arc_mm), static_cast<int>(plan.stops.size()) - 1);
}

TEST_F(TourOnColon, TheNavigatorFliesToTheNextPatchAndBack) {
  WorkflowSettings s;
  s.scene = testing::colon_scene_options();
  s.navigator.view_width = 64;
  s.navigator.view_height = 48;
  s.navigator.overview_size = 96;
  s.threads = 2;
  Workflow wf;
  start_workflow(wf, s);
  wait_for_job(wf);
  ASSERT_EQ(wf.stage, WorkflowStage::kFlying) << wf.failure;
  ViewerEvent next;
  next.type = EventType::kKeyDown;
  next.key = "n";
  handle_workflow_event(wf, next);
  wait_for_job(wf);  // the plan
  ASSERT_TRUE(wf.tour);
  ASSERT_GE(wf.tour->current, 0) << wf.nav->message;
  const PatchTourStop stop = wf.tour->plan.stops[static_cast<size_t>(wf.tour->current)];
  double nearest = 1e9;
  for (int f = 0; f < 2000 && wf.tour->current >= 0; ++f) {
    advance_workflow(wf, 1.0 / 30);
    const Vec3 p = camera_pose(wf.nav->camera, wf.nav->params).position_mm;
    nearest = std::min(nearest, distance(p, stop.viewpoint_mm));
    EXPECT_GT(camera_dfb_mm(wf.nav->camera, camera_world(*wf.scene)), 0);
  }
  EXPECT_EQ(wf.tour->current, -1);
  EXPECT_LT(nearest, 1e-6);  // it reached the viewpoint
  EXPECT_EQ(tour_visited_count(*wf.tour), 1);
  EXPECT_NE(wf.nav->message.find("1 of"), std::string::npos) << wf.nav->message;
  render_workflow(wf, false);
  // The overview shows unseen wall in magenta.
  int magenta = 0;
  const Image& o = wf.nav->overview_image;
  for (int y = 0; y < o.height; ++y)
    for (int x = 0; x < o.width; ++x) magenta += o.at(x, y).r == 255 && o.at(x, y).g == 0 && o.at(x, y).b == 200;
  EXPECT_GT(magenta, 0);
}

// The labels against a brute-force flood over the same adjacency (faces of equal or
// 26-neighbouring voxels), on a small box region with a band of faces unseen.
TEST(PatchLabels, MatchABruteForceFlood) {
  Geometry g;
  g.dims = {12, 10, 8};
  MaskVolume m(g, 0);
  for (int k = 2; k < 6; ++k)
    for (int j = 2; j < 8; ++j)
      for (int i = 2; i < 10; ++i) m.at(i, j, k) = 1;
  const Region r = Region::from_mask(m);
  const WallSurface s = extract_wall_surface(r);
  std::vector<uint8_t> seen(static_cast<size_t>(s.size()), 1);
  for (int64_t f = 0; f < s.size(); ++f) {
    const Index3 q = r.scan_ijk_of(s.voxel[static_cast<size_t>(f)]);
    if (q[0] == 2 || q[0] == 9 || (q[2] == 5 && q[1] < 4 && q[0] > 3 && q[0] < 8)) seen[static_cast<size_t>(f)] = 0;
  }
  int32_t count = 0;
  const std::vector<int32_t> label = label_unseen_patches(s, r, seen, &count);
  std::vector<int32_t> brute(label.size(), -1);
  int32_t next = 0;
  for (size_t f = 0; f < label.size(); ++f) {
    if (seen[f] || brute[f] >= 0) continue;
    std::vector<size_t> stack{f};
    brute[f] = next;
    while (!stack.empty()) {
      const size_t a = stack.back();
      stack.pop_back();
      const Index3 qa = r.scan_ijk_of(s.voxel[a]);
      for (size_t b = 0; b < label.size(); ++b) {
        if (seen[b] || brute[b] >= 0) continue;
        const Index3 qb = r.scan_ijk_of(s.voxel[b]);
        if (std::abs(qa[0] - qb[0]) <= 1 && std::abs(qa[1] - qb[1]) <= 1 && std::abs(qa[2] - qb[2]) <= 1) {
          brute[b] = next;
          stack.push_back(b);
        }
      }
    }
    ++next;
  }
  EXPECT_EQ(count, next);
  EXPECT_EQ(label, brute);
  EXPECT_GE(count, 2);
}

}  // namespace
}  // namespace skelnav::viewer
