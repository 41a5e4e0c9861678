// The camera on the colon phantom and on a real colon mask, with the whole pipeline
// upstream (region -> DFB -> skeleton -> flight path): the automatic flight reaches the
// other end staying on the flight path with bounded turning (largest turn printed), and
// random input scripts never take the camera out of the region.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "camera_fixtures.hpp"
#include "skelnav/camera/camera_script.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/segment/navigable_region.hpp"
#include "skelnav/skeleton/flight_path.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

struct Anatomy {
  Region region;
  std::vector<float> dfb;
  FlightPath path;
  CameraWorld world() const { return {region, dfb, path}; }
};

std::unique_ptr<Anatomy> anatomy_from_region(Region region) {
  auto a = std::make_unique<Anatomy>();
  a->region = std::move(region);
  a->dfb = distance_from_boundary_mm(a->region);
  SkeletonOptions options;
  options.levels = 0;
  const Skeleton skeleton = skeletonize(a->region, a->dfb, options);
  a->path = make_flight_path(skeleton.centerline(), a->region, a->dfb);
  return a;
}

ReplayOptions at_fps(double fps) {
  ReplayOptions o;
  o.fps = fps;
  return o;
}

void check_fly_through(const Anatomy& a, const char* name, double spacing_mm) {
  const CameraWorld world = a.world();
  ASSERT_GT(a.path.length_mm(), 20.0);
  for (LookMode mode : {LookMode::ahead, LookMode::first_disappear}) {
    CameraParams p;
    p.look_mode = mode;
    const auto frames = replay_fly_through(world, p, PathDirection::toward_source, at_fps(30));
    ASSERT_FALSE(frames.empty());
    const double sign = a.path.dfs_mm.back() <= a.path.dfs_mm.front() ? 1.0 : -1.0;
    const double end_arc = sign > 0 ? a.path.length_mm() : 0.0;
    EXPECT_NEAR(frames.back().arc_mm, end_arc, 1e-6) << name << ": reaches the other end";
    double worst_offset = 0, min_dfb = 1e9;
    for (const auto& f : frames) {
      worst_offset = std::max(worst_offset, camtest::point_polyline_distance(f.pose.position_mm, a.path.points_mm));
      min_dfb = std::min(min_dfb, f.dfb_mm);
    }
    EXPECT_LT(worst_offset, 0.1 * spacing_mm) << name;
    EXPECT_GT(min_dfb, 0.5 * spacing_mm) << name;
    const double turn = max_view_change_deg(frames);
    EXPECT_LE(turn, p.max_turn_deg_s / 30 + 1e-9) << name;
    std::printf("[camera] %s fly-through (look %s): path %.1f mm, %zu frames, max view change %.2f deg/frame, "
                "min DFB %.2f mm\n",
                name, mode == LookMode::ahead ? "ahead" : "first-disappear", a.path.length_mm(), frames.size(), turn,
                min_dfb);
  }
}

void check_random_scripts(const Anatomy& a, int count, double spacing_mm) {
  const CameraWorld world = a.world();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> t(0, 2.0), c(-1, 1);
  for (int i = 0; i < count; ++i) {
    CameraScript script;
    script.duration_s = 2.0;
    script.events.push_back({0.0, CameraEventType::forward_down, 0, 0});
    for (int e = 0; e < 8; ++e) {
      CameraEvent ev;
      ev.t_s = t(rng);
      ev.type = static_cast<CameraEventType>(rng() % 9);
      if (ev.type == CameraEventType::cursor) ev.x = c(rng), ev.y = c(rng);
      script.events.push_back(ev);
    }
    std::stable_sort(script.events.begin(), script.events.end(),
                     [](const CameraEvent& x, const CameraEvent& y) { return x.t_s < y.t_s; });
    CameraParams p;
    p.user_force_mm_s2 = 100 + 900 * std::abs(c(rng));
    p.look_mode = rng() % 2 ? LookMode::ahead : LookMode::first_disappear;
    const double margin = resolve_camera_params(world, p).margin_mm;
    for (const auto& f : replay_camera_script(script, world, p, at_fps(30))) {
      ASSERT_TRUE(is_finite(f.pose.position_mm) && is_finite(f.pose.view) && is_finite(f.pose.up));
      ASSERT_GT(f.dfb_mm, 0.0);
      ASSERT_GE(f.dfb_mm, margin - 0.09 * spacing_mm) << "script " << i;
    }
  }
}

TEST(CameraAnatomy, ColonPhantomFlyThroughAndRandomScripts) {
  ColonPhantomOptions options;
  options.scale = 0.3;
  options.noise_hu = 0;
  const Phantom phantom = make_colon_phantom(options);
  const auto a = anatomy_from_region(Region::from_mask(phantom.lumen));
  const double spacing = a->region.scan_geometry().min_spacing_mm();
  check_fly_through(*a, "colon phantom", spacing);
  check_random_scripts(*a, 60, spacing);
}

TEST(CameraAnatomy, RealColonMaskFlyThroughAndRandomScripts) {
  SKELNAV_REQUIRE_SHARED_DATA("totalsegmentator-example/masks/colon.nii.gz");
  const ScalarVolume mask = read_scan(testing::shared_data("totalsegmentator-example/masks/colon.nii.gz"));
  Segmentation seg = region_from_mask(mask);
  const auto a = anatomy_from_region(std::move(seg.regions.at(0)));
  const double spacing = a->region.scan_geometry().min_spacing_mm();
  check_fly_through(*a, "real colon (TotalSegmentator, largest component)", spacing);
  check_random_scripts(*a, 150, spacing);
}

// A straight tube cut by two planes that hold one voxel each, diagonal neighbours: the
// region stays connected through a bridge whose trilinear DFB dips to a quarter of a voxel,
// below the camera's safety margin (half a voxel). The automatic flight must still pass it, at
// no less than a tenth of the margin, and reach the other end; a flight cut short must say so.
TEST(CameraAnatomy, AutomaticFlightPassesAPinchNarrowerThanTheMarginAndSaysWhenItStopsShort) {
  Geometry g;
  g.dims = {41, 13, 13};
  MaskVolume mask(g, 0);
  for (int64_t k = 0; k < 13; ++k)
    for (int64_t j = 0; j < 13; ++j)
      for (int64_t i = 1; i < 40; ++i) {
        const bool in_tube = (j - 6) * (j - 6) + (k - 6) * (k - 6) <= 16;
        const bool bridge = (i == 20 && j == 6 && k == 6) || (i == 21 && j == 7 && k == 7);
        if (i == 20 || i == 21 ? bridge : in_tube) mask.at(i, j, k) = 1;
      }
  const auto a = anatomy_from_region(Region::from_mask(mask));
  const CameraWorld world = a->world();
  const CameraParams p;
  const double margin = resolve_camera_params(world, p).margin_mm;
  for (PathDirection direction : {PathDirection::toward_source, PathDirection::away_from_source}) {
    const auto frames = replay_fly_through(world, p, direction, at_fps(30));
    ASSERT_FALSE(frames.empty());
    double min_dfb = 1e9;
    for (const auto& f : frames) min_dfb = std::min(min_dfb, f.dfb_mm);
    EXPECT_LT(min_dfb, margin) << "the bridge is narrower than the margin";
    EXPECT_GE(min_dfb, 0.1 * margin - 0.09);
    EXPECT_EQ(unfinished_flight_note(a->path, frames, direction), "") << "reaches the other end";
    // The same flight stopped at its middle frame.
    const std::vector<CameraFrame> half(frames.begin(), frames.begin() + static_cast<std::ptrdiff_t>(frames.size() / 2));
    const std::string note = unfinished_flight_note(a->path, half, direction);
    EXPECT_NE(note.find("the camera stopped at DFS"), std::string::npos) << note;
    EXPECT_NE(note.find("short of the path's end"), std::string::npos) << note;
  }
}

}  // namespace
}  // namespace skelnav
