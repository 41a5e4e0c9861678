// The camera model against its promises (camera_model.hpp): the potential of Eq. 2, the
// walk-through physics (max speed, stop), walls (stops short, bounces, never passes, never
// sticks), the hard safety guard with huge steps, gimbal-free loops, automatic flight to
// the far end on the path with bounded turning, dual-mode continuity, determinism and
// frame-rate independence, and thousands of random input scripts on tube/torus/Y worlds.
#include "skelnav/camera/camera_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "camera_fixtures.hpp"
#include "skelnav/camera/camera_script.hpp"
#include "skelnav/camera/segment_clearance.hpp"
#include "skelnav/core/error.hpp"

namespace skelnav {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTraceTolerance = 1.7320508075688772 * 0.05;   // voxel units, see segment_clearance.hpp

ReplayOptions at_fps(double fps) {
  ReplayOptions o;
  o.fps = fps;
  return o;
}

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(dot(normalized(a), normalized(b)), -1.0, 1.0)) * 180 / kPi;
}

void expect_sane_pose(const CameraState& s, const CameraWorld& world, double margin_mm, double spacing_mm) {
  ASSERT_TRUE(is_finite(s.position_mm) && is_finite(s.view) && is_finite(s.up) && is_finite(s.momentum_mm_s));
  ASSERT_NEAR(norm(s.view), 1.0, 1e-9);
  ASSERT_NEAR(norm(s.up), 1.0, 1e-9);
  ASSERT_NEAR(dot(s.view, s.up), 0.0, 1e-9);
  const double f = camera_dfb_mm(s, world);
  ASSERT_GT(f, 0.0);
  ASSERT_GE(f, margin_mm - kTraceTolerance * spacing_mm);
}

TEST(CameraModel, RepulsionPotentialIsEquation2) {
  EXPECT_EQ(repulsion_potential(3.0, 2.5, 10), 0.0);
  EXPECT_EQ(repulsion_potential(2.5, 2.5, 10), 0.0);
  EXPECT_NEAR(repulsion_potential(1.25, 2.5, 10), 10.0, 1e-12);   // (2 - 1)^2 * 10
  EXPECT_EQ(repulsion_potential(0.0, 2.5, 10), 0.0);
  // The derivative against a central difference.
  for (double x : {0.3, 0.8, 1.5, 2.2}) {
    const double h = 1e-6;
    const double fd = (repulsion_potential(x + h, 2.5, 7) - repulsion_potential(x - h, 2.5, 7)) / (2 * h);
    EXPECT_NEAR(repulsion_potential_derivative(x, 2.5, 7), fd, 1e-4 * std::fabs(fd) + 1e-6);
    EXPECT_LT(repulsion_potential_derivative(x, 2.5, 7), 0.0);   // pushes away from the wall
  }
}

TEST(CameraModel, InitialStateIsOnThePathLookingTowardTheSource) {
  auto w = camtest::straight_tube();
  const CameraWorld world = w->world();
  const CameraParams p;
  const CameraState s = initial_camera_state(world, p);
  EXPECT_NEAR(distance(s.position_mm, Vec3{0, 0, 0}), 0.0, 1e-9);
  EXPECT_NEAR(angle_deg(s.view, {1, 0, 0}), 0.0, 1e-6);
  EXPECT_EQ(s.mode, CameraMode::manual);
  // Level: up is the (default) vertical, patient anterior (-y).
  EXPECT_NEAR(distance(s.up, Vec3{0, -1, 0}), 0.0, 1e-9);
}

// A path that starts with a hook (an end on the rim of a flat cap: a few mm across it, then
// along the tube) is entered looking at the point look_ahead_mm on, not along the hook.
TEST(CameraModel, TheFirstViewLooksAlongThePathNotAcrossAHookAtItsEnd) {
  FlightPath path;
  for (int i = 0; i <= 10; ++i) path.points_mm.push_back({0, 5.0 - 0.5 * i, 0});   // 5 mm across
  for (int i = 1; i <= 100; ++i) path.points_mm.push_back({0.5 * i, 0, 0});        // 50 mm along x
  path.arc_mm.push_back(0);
  for (size_t i = 1; i < path.points_mm.size(); ++i)
    path.arc_mm.push_back(path.arc_mm.back() + distance(path.points_mm[i - 1], path.points_mm[i]));
  CameraParams p;
  const Vec3 view = view_along_path(path, 0, +1, p);
  EXPECT_NEAR(norm(view), 1.0, 1e-12);
  EXPECT_NEAR(angle_deg(view, Vec3{10, -5, 0}), 0.0, 1e-6);  // toward (10, 0, 0), 15 mm along
  EXPECT_GT(angle_deg(path.tangent_at(0), Vec3{1, 0, 0}), 80.0);  // what the local direction was
  // From the other end, back along the path.
  EXPECT_NEAR(angle_deg(view_along_path(path, path.length_mm(), -1, p), Vec3{-1, 0, 0}), 0.0, 1e-6);
  // A path shorter than the look-ahead: toward its far end.
  p.look_ahead_mm = 1000;
  EXPECT_NEAR(angle_deg(view_along_path(path, 0, +1, p), Vec3{50, -5, 0}), 0.0, 1e-6);
}

TEST(CameraModel, HeldForwardReachesTheMaximumSpeedAndStopsAfterRelease) {
  auto w = camtest::make_tube_world({camtest::straight_axis({0, 0, 0}, {200, 0, 0})}, 6.0, {2, 2, 2});
  const CameraWorld world = w->world();
  const CameraParams p;
  CameraState s = initial_camera_state(world, p);
  CameraInput in;
  in.forward = true;
  advance_camera(s, in, 3.0, world, p);   // 12 time constants
  EXPECT_NEAR(dot(s.momentum_mm_s, s.view), p.user_force_mm_s2 / p.viscosity_per_s, 1e-3);
  const double x_at_release = s.position_mm.x;
  in.forward = false;
  advance_camera(s, in, 3.0, world, p);
  EXPECT_LT(norm(s.momentum_mm_s), 1e-3);
  // Coasting distance of a first-order system: v / k (discrete Euler: v dt / (1 - (1 - k dt))).
  EXPECT_NEAR(s.position_mm.x - x_at_release, 25.0 / 4.0, 0.2);
  EXPECT_NEAR(s.position_mm.y, 0.0, 1e-9);
  // Stop button brakes much faster.
  in.forward = true;
  advance_camera(s, in, 2.0, world, p);
  in.forward = false;
  in.stop = true;
  const double x0 = s.position_mm.x;
  advance_camera(s, in, 2.0, world, p);
  EXPECT_LT(s.position_mm.x - x0, 25.0 / (p.viscosity_per_s + p.stop_brake_per_s) + 0.2);
}

TEST(CameraModel, ForwardIntoAWallStopsShortBouncesAndDoesNotStick) {
  auto w = camtest::straight_tube();
  const CameraWorld world = w->world();
  const CameraParams p;
  const ResolvedCameraParams r = resolve_camera_params(world, p);
  // At the tube's middle, facing the wall (+y) head-on.
  CameraState s = camera_state_at(world, p, {20, 0, 0}, {0, 1, 0});
  CameraInput in;
  in.forward = true;
  double max_y = -1e9, min_dfb = 1e9;
  bool moved_back = false;
  for (int frame = 0; frame < 120; ++frame) {   // 4 s at 30 fps
    advance_camera(s, in, 1.0 / 30, world, p);
    expect_sane_pose(s, world, r.margin_mm, 1.0);
    if (s.position_mm.y < max_y - 1e-3) moved_back = true;
    max_y = std::max(max_y, s.position_mm.y);
    min_dfb = std::min(min_dfb, camera_dfb_mm(s, world));
  }
  EXPECT_TRUE(moved_back) << "the camera should bounce back off the wall";
  // The last region voxels are at y = 5 (radius 5 mm), the wall at their faces, y = 5.5.
  EXPECT_LT(max_y, 5.5 - r.margin_mm + 1e-9) << "never passes the wall";
  EXPECT_GT(min_dfb, r.margin_mm);
  // Settled against the wall under the held force: the push balances F (about 0.68 rho).
  EXPECT_NEAR(camera_dfb_mm(s, world), 0.68 * r.rho_mm, 0.25 * r.rho_mm);
  EXPECT_LT(norm(s.momentum_mm_s), 0.5);
  // Release: the potential pushes it out of its reach (does not stick) ...
  in.forward = false;
  advance_camera(s, in, 3.0, world, p);
  EXPECT_GT(camera_dfb_mm(s, world), r.rho_mm - 0.2);
  // ... and backward moves away freely.
  in.backward = true;
  const double y0 = s.position_mm.y;
  advance_camera(s, in, 0.3, world, p);
  EXPECT_LT(s.position_mm.y, y0 - 2.0);
}

TEST(CameraModel, HardGuardHoldsWithHugeForceNoRepulsionAndLargeSteps) {
  auto w = camtest::torus_tube({0.8, 0.8, 1.2});
  const CameraWorld world = w->world();
  CameraParams p;
  p.user_force_mm_s2 = 20000;   // max speed 5 m/s: 100+ mm per step
  p.repulsion_cs_mm2_s2 = 1e-9; // (almost) no potential
  p.time_step_s = 1.0 / 40;
  p.stop_brake_per_s = 0;
  const ResolvedCameraParams r = resolve_camera_params(world, p);
  CameraState s = initial_camera_state(world, p);
  CameraInput in;
  in.forward = true;
  in.cursor_x = 0.7;
  for (int frame = 0; frame < 400; ++frame) {
    in.cursor_y = std::sin(frame * 0.1);
    advance_camera(s, in, 1.0 / 40, world, p);
    expect_sane_pose(s, world, r.margin_mm, 0.8);
  }
  EXPECT_GT(s.bounces, 10);
}

TEST(CameraModel, PitchingRoundAndRoundHasNoGimbalLockNorUpFlips) {
  auto w = camtest::make_tube_world({camtest::straight_axis({0, 0, 0}, {30, 0, 0})}, 8.0);
  const CameraWorld world = w->world();
  const CameraParams p;
  CameraState s = camera_state_at(world, p, {15, 0, 0}, {1, 0, 0});
  CameraInput in;
  in.cursor_y = 1.0;   // keep pitching up: loops through the vertical repeatedly
  in.cursor_x = 0.2;
  double total_pitch_deg = 0, worst_up_change_deg = 0;
  Vec3 prev_view = s.view, prev_up = s.up;
  for (int step = 0; step < 240 * 10; ++step) {
    advance_camera_steps(s, in, 1, world, p);
    ASSERT_TRUE(is_finite(s.view) && is_finite(s.up));
    ASSERT_NEAR(dot(s.view, s.up), 0.0, 1e-9);
    total_pitch_deg += angle_deg(prev_view, s.view);
    worst_up_change_deg = std::max(worst_up_change_deg, angle_deg(prev_up, s.up));
    prev_view = s.view;
    prev_up = s.up;
  }
  EXPECT_GT(total_pitch_deg, 720.0) << "the view should loop at least twice";
  EXPECT_LT(worst_up_change_deg, 2.0) << "no up flips at the vertical";
}

TEST(CameraModel, AutomaticFlightReachesTheFarEndOnThePathWithBoundedTurning) {
  for (LookMode mode : {LookMode::ahead, LookMode::first_disappear}) {
    auto w = camtest::torus_tube();
    const CameraWorld world = w->world();
    CameraParams p;
    p.look_mode = mode;
    const auto frames = replay_fly_through(world, p, PathDirection::toward_source, at_fps(30));
    ASSERT_GT(frames.size(), 10u);
    const CameraFrame& last = frames.back();
    EXPECT_NEAR(last.arc_mm, w->path.length_mm(), 1e-6);
    EXPECT_NEAR(distance(last.pose.position_mm, w->path.points_mm.back()), 0.0, 1e-6);
    double worst_offset = 0;
    for (const auto& f : frames) {
      worst_offset = std::max(worst_offset, camtest::point_polyline_distance(f.pose.position_mm, w->axes[0]));
      EXPECT_EQ(f.mode, CameraMode::automatic);
    }
    EXPECT_LT(worst_offset, 0.05) << "positions stay on the flight path (voxel 1 mm)";
    const double turn = max_view_change_deg(frames);
    // 20 mm/s around a 14 mm radius bend: the path turns 2.7 deg per frame at 30 fps; the
    // view's turn rate is capped at max_turn_deg_s (4 deg per frame), plus the up's transport.
    EXPECT_LE(turn, p.max_turn_deg_s / 30 + 1e-9) << "look mode " << static_cast<int>(mode);
    RecordProperty(mode == LookMode::ahead ? "max_turn_deg_ahead" : "max_turn_deg_first_disappear",
                   std::to_string(turn));
    std::printf("[camera] fly-through torus (look mode %d): %zu frames, max view change %.3f deg/frame\n",
                static_cast<int>(mode), frames.size(), turn);
  }
}

TEST(CameraModel, FlyThroughAwayFromTheSourceRunsBackward) {
  auto w = camtest::torus_tube();
  const CameraWorld world = w->world();
  const auto frames = replay_fly_through(world, CameraParams{}, PathDirection::away_from_source, at_fps(30));
  EXPECT_NEAR(frames.front().arc_mm, w->path.length_mm(), 1e-6);
  EXPECT_NEAR(frames.back().arc_mm, 0.0, 1e-6);
  EXPECT_GT(frames.back().dfs_mm, frames.front().dfs_mm);
}

TEST(CameraModel, SwitchingModesIsSmoothBothWays) {
  auto w = camtest::torus_tube();
  const CameraWorld world = w->world();
  const CameraParams p;
  CameraState s = initial_camera_state(world, p);
  // Wander off the centre manually: turn toward the outer wall and move.
  CameraInput in;
  in.cursor_x = 0.6;
  in.forward = true;
  advance_camera(s, in, 0.8, world, p);
  in = {};
  advance_camera(s, in, 0.2, world, p);
  const double off = camtest::point_polyline_distance(s.position_mm, w->axes[0]);
  ASSERT_GT(off, 0.5) << "the test needs the camera off the path";
  CameraInput toggle;
  toggle.toggle_automatic = true;
  Vec3 prev = s.position_mm, prev_view = s.view, prev_up = s.up;
  advance_camera(s, toggle, 1.0 / 30, world, p);
  double worst_jump = 0, worst_turn = 0, worst_up = 0;
  for (int frame = 0; frame < 90; ++frame) {
    worst_jump = std::max(worst_jump, distance(prev, s.position_mm));
    worst_turn = std::max(worst_turn, angle_deg(prev_view, s.view));
    worst_up = std::max(worst_up, angle_deg(prev_up, s.up));
    prev = s.position_mm, prev_view = s.view, prev_up = s.up;
    advance_camera(s, in, 1.0 / 30, world, p);
  }
  EXPECT_EQ(s.mode, CameraMode::automatic);
  EXPECT_EQ(s.phase, AutoPhase::on_path);
  EXPECT_LT(camtest::point_polyline_distance(s.position_mm, w->axes[0]), 0.05);
  EXPECT_LT(worst_jump, p.fly_speed_mm_s / 30 * 1.2 + 0.01) << "no position jump when joining";
  EXPECT_LE(worst_turn, p.max_turn_deg_s / 30 + 1e-9);
  EXPECT_LT(worst_up, 10.0);
  // Back to manual: pose unchanged by the switch, the speed along the view kept.
  const CameraState before = s;
  advance_camera(s, toggle, 0.0, world, p);
  EXPECT_EQ(s.mode, CameraMode::manual);
  EXPECT_EQ(s.position_mm, before.position_mm);
  EXPECT_NEAR(distance(s.view, before.view), 0.0, 1e-12);
  EXPECT_NEAR(distance(s.up, before.up), 0.0, 1e-9);
  EXPECT_NEAR(dot(s.momentum_mm_s, s.view), dot(before.momentum_mm_s, before.view), 1e-9);
  prev_view = s.view;
  advance_camera(s, in, 1.0 / 30, world, p);
  EXPECT_LT(angle_deg(prev_view, s.view), 1e-6) << "no turn without cursor input";
}

TEST(CameraModel, SwitchingToAutomaticInAHiddenSidePocketRoutesBackToThePath) {
  // Main path along x; an L-shaped side branch whose far arm sees no path point.
  auto w = camtest::make_tube_world({camtest::straight_axis({0, 0, 0}, {40, 0, 0}), {{20, 0, 0}, {20, 14, 0}, {34, 14, 0}}},
                                    3.0);
  const CameraWorld world = w->world();
  const CameraParams p;
  const ResolvedCameraParams r = resolve_camera_params(world, p);
  CameraState s = camera_state_at(world, p, {31, 14, 0}, {1, 0, 0});
  for (size_t i = 0; i < w->path.points_mm.size(); i += 4)
    ASSERT_FALSE(segment_is_clear(w->region, w->dfb, s.position_mm, w->path.points_mm[i], r.margin_mm));
  CameraInput toggle;
  toggle.toggle_automatic = true;
  advance_camera(s, toggle, 0.0, world, p);
  EXPECT_EQ(s.phase, AutoPhase::routing);
  EXPECT_FALSE(s.route_mm.empty());
  Vec3 prev = s.position_mm;
  double worst_jump = 0;
  const CameraInput idle;
  bool on_path = false;
  for (int frame = 0; frame < 30 * 6 && !on_path; ++frame) {
    advance_camera(s, idle, 1.0 / 30, world, p);
    expect_sane_pose(s, world, r.margin_mm, 1.0);
    worst_jump = std::max(worst_jump, distance(prev, s.position_mm));
    prev = s.position_mm;
    on_path = s.phase == AutoPhase::on_path;
  }
  EXPECT_TRUE(on_path) << "the camera should reach the path within 6 s";
  EXPECT_LT(camtest::point_polyline_distance(s.position_mm, w->axes[0]), 0.05);
  EXPECT_LT(worst_jump, p.fly_speed_mm_s / 30 * 1.2 + 0.01);
}

TEST(CameraModel, FrameRateDoesNotChangeTheTrajectory) {
  auto w = camtest::torus_tube();
  const CameraWorld world = w->world();
  const CameraParams p;
  CameraInput in;
  in.forward = true;
  in.cursor_x = 0.3;
  CameraState a = initial_camera_state(world, p), b = a;
  for (int i = 0; i < 30; ++i) advance_camera(a, in, 1.0 / 30, world, p);
  for (int i = 0; i < 60; ++i) advance_camera(b, in, 1.0 / 60, world, p);
  EXPECT_EQ(a.steps, b.steps);
  EXPECT_EQ(a.position_mm, b.position_mm);
  EXPECT_EQ(a.view, b.view);
}

TEST(CameraModel, EmptyPathRefusesAutomaticAndBadParamsAreInputErrors) {
  auto w = camtest::straight_tube();
  FlightPath empty;
  const CameraWorld world{w->region, w->dfb, empty};
  const CameraParams p;
  CameraState s = initial_camera_state(world, p);
  EXPECT_GT(camera_dfb_mm(s, world), 4.0);   // the deepest voxel
  CameraInput toggle;
  toggle.toggle_automatic = true;
  advance_camera(s, toggle, 0.1, world, p);
  EXPECT_EQ(s.mode, CameraMode::manual);
  EXPECT_EQ(camera_dfs_mm(s, world), -1.0);
  CameraParams bad;
  bad.time_step_s = 0;
  EXPECT_THROW(validate_camera_params(bad), InputError);
  bad = {};
  bad.rebase_pitch_deg = 90;
  EXPECT_THROW(validate_camera_params(bad), InputError);
  bad = {};
  bad.safety_margin_mm = 10;   // >= rho
  EXPECT_THROW(resolve_camera_params(world, bad), InputError);
  EXPECT_THROW(camera_state_at(world, p, {10, 30, 0}, {1, 0, 0}), InputError);
}

// ---------------------------------------------------------------- random scripts

CameraScript random_script(std::mt19937& rng, double duration_s) {
  std::uniform_real_distribution<double> t(0, duration_s), c(-1, 1);
  std::uniform_int_distribution<int> kind(0, 8), count(3, 14);
  CameraScript script;
  const int n = count(rng);
  for (int i = 0; i < n; ++i) {
    CameraEvent e;
    e.t_s = t(rng);
    e.type = static_cast<CameraEventType>(kind(rng));
    if (e.type == CameraEventType::cursor) e.x = c(rng), e.y = c(rng);
    script.events.push_back(e);
  }
  // Bias toward motion: forward from the start most of the time.
  if (rng() % 4 != 0) script.events.push_back({0.0, CameraEventType::forward_down, 0, 0});
  std::stable_sort(script.events.begin(), script.events.end(),
                   [](const CameraEvent& a, const CameraEvent& b) { return a.t_s < b.t_s; });
  script.duration_s = duration_s;
  return script;
}

CameraParams random_params(std::mt19937& rng) {
  CameraParams p;
  std::uniform_real_distribution<double> u(0, 1);
  p.user_force_mm_s2 = 50 + 950 * u(rng) * u(rng);   // up to 10x: max speed up to 250 mm/s
  const double steps[] = {1.0 / 240, 1.0 / 120, 1.0 / 60, 1.0 / 30};
  p.time_step_s = steps[rng() % 4];
  p.look_mode = rng() % 2 ? LookMode::ahead : LookMode::first_disappear;
  p.rho_voxels = 2.0 + u(rng);
  p.fly_speed_mm_s = 10 + 40 * u(rng);
  p.yaw_torque_rad_s2 = 2 + 10 * u(rng);
  p.pitch_torque_rad_s2 = 2 + 10 * u(rng);
  return p;
}

void run_random_scripts(const camtest::TubeWorld& w, double spacing_mm, int count, uint32_t seed) {
  const CameraWorld world = w.world();
  std::mt19937 rng(seed);
  double worst_margin_ratio = 1e9;
  int automatic_frames = 0;
  for (int i = 0; i < count; ++i) {
    const CameraScript script = random_script(rng, 1.5);
    const CameraParams p = random_params(rng);
    const ResolvedCameraParams r = resolve_camera_params(world, p);
    const auto frames = replay_camera_script(script, world, p, at_fps(30));
    ASSERT_EQ(frames.size(), 46u);
    for (const auto& f : frames) {
      ASSERT_TRUE(is_finite(f.pose.position_mm) && is_finite(f.pose.view) && is_finite(f.pose.up)) << i;
      ASSERT_TRUE(std::isfinite(f.dfb_mm) && std::isfinite(f.dfs_mm) && std::isfinite(f.speed_mm_s)) << i;
      ASSERT_NEAR(norm(f.pose.view), 1.0, 1e-9);
      ASSERT_NEAR(dot(f.pose.view, f.pose.up), 0.0, 1e-9);
      ASSERT_GT(f.dfb_mm, 0.0) << "script " << i;
      ASSERT_GE(f.dfb_mm, r.margin_mm - kTraceTolerance * spacing_mm) << "script " << i << " t " << f.t_s;
      worst_margin_ratio = std::min(worst_margin_ratio, f.dfb_mm / r.margin_mm);
      automatic_frames += f.mode == CameraMode::automatic;
    }
  }
  std::printf("[camera] %d random scripts: smallest DFB / margin = %.4f; %d automatic frames\n", count,
              worst_margin_ratio, automatic_frames);
  EXPECT_GT(automatic_frames, 0);
}

TEST(CameraModelProperty, RandomScriptsStayInsideStraightTube) {
  auto w = camtest::straight_tube();
  run_random_scripts(*w, 1.0, 700, 1);
}

TEST(CameraModelProperty, RandomScriptsStayInsideAnisotropicTorus) {
  auto w = camtest::torus_tube({0.8, 0.8, 1.2});
  run_random_scripts(*w, 0.8, 700, 2);
}

TEST(CameraModelProperty, RandomScriptsStayInsideY) {
  auto w = camtest::y_tube();
  run_random_scripts(*w, 1.0, 700, 3);
}

TEST(CameraModelProperty, RandomScriptsStayInsideAWorldWithAHiddenPocket) {
  auto w = camtest::make_tube_world({camtest::straight_axis({0, 0, 0}, {40, 0, 0}), {{20, 0, 0}, {20, 14, 0}, {34, 14, 0}}},
                                    3.0);
  run_random_scripts(*w, 1.0, 400, 4);
}

// ---------------------------------------------------------------- determinism

TEST(CameraModel, SameScriptSamePosesBitwiseAndFrameRateIndependent) {
  auto w = camtest::y_tube();
  const CameraWorld world = w->world();
  std::mt19937 rng(7);
  for (int i = 0; i < 20; ++i) {
    const CameraScript script = random_script(rng, 3.0);
    CameraParams p;
    p.look_mode = LookMode::first_disappear;
    const auto a = replay_camera_script(script, world, p, at_fps(30));
    const auto b = replay_camera_script(script, world, p, at_fps(30));
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) {
      ASSERT_EQ(std::memcmp(&a[k].pose, &b[k].pose, sizeof(CameraPose)), 0);
      ASSERT_EQ(a[k].dfb_mm, b[k].dfb_mm);
    }
    EXPECT_EQ(camera_frames_to_json(a, world, p, 30), camera_frames_to_json(b, world, p, 30));
    // 60 fps samples the same trajectory: every other frame equals the 30 fps frame.
    const auto c = replay_camera_script(script, world, p, at_fps(60));
    for (size_t k = 0; k < a.size(); ++k) {
      ASSERT_EQ(a[k].pose.position_mm, c[2 * k].pose.position_mm) << "script " << i << " frame " << k;
      ASSERT_EQ(a[k].pose.view, c[2 * k].pose.view);
    }
  }
}

}  // namespace
}  // namespace skelnav
