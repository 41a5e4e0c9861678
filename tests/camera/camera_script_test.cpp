// Camera scripts: parsing (events sorted, parameters applied, every kind of mistake an
// InputError naming where it is), replay timing (an event acts from the first internal
// step at or after its time) and the poses JSON (format, counts, determinism).
#include "skelnav/camera/camera_script.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "camera_fixtures.hpp"
#include "skelnav/core/error.hpp"

namespace skelnav {
namespace {

void expect_input_error(const std::string& text, const std::string& fragment) {
  try {
    parse_camera_script(text);
    ADD_FAILURE() << "no error for " << text;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(CameraScript, ParsesSortsAndAppliesParams) {
  const CameraScript s = parse_camera_script(R"({
    "format": "skelnav-camera-script", "version": 1, "duration_s": 5,
    "params": {"fly_speed_mm_s": 33, "look_mode": "first_disappear", "vertical": [0, 0, 1]},
    "events": [
      {"t_s": 2.0, "event": "toggle_automatic"},
      {"t_s": 0.5, "event": "cursor", "x": 0.25, "y": -1},
      {"t_s": 0.0, "event": "forward_down"},
      {"t_s": 2.0, "event": "reverse_direction"}]})");
  ASSERT_EQ(s.events.size(), 4u);
  EXPECT_EQ(s.events[0].type, CameraEventType::forward_down);
  EXPECT_EQ(s.events[1].type, CameraEventType::cursor);
  EXPECT_EQ(s.events[1].x, 0.25);
  EXPECT_EQ(s.events[1].y, -1);
  EXPECT_EQ(s.events[2].type, CameraEventType::toggle_automatic);   // stable for equal times
  EXPECT_EQ(s.events[3].type, CameraEventType::reverse_direction);
  EXPECT_EQ(*s.duration_s, 5);
  CameraParams p;
  apply_script_params(s, p);
  EXPECT_EQ(p.fly_speed_mm_s, 33);
  EXPECT_EQ(p.look_mode, LookMode::first_disappear);
  EXPECT_EQ(p.vertical, (Vec3{0, 0, 1}));
}

TEST(CameraScript, MistakesAreInputErrorsSayingWhere) {
  expect_input_error("not json", "not valid JSON");
  expect_input_error(R"({"events": [{"t_s": -1, "event": "forward_down"}]})", "events[0].t_s");
  expect_input_error(R"({"events": [{"t_s": 1, "event": "jump"}]})", "unknown event \"jump\"");
  expect_input_error(R"({"events": [{"t_s": 1, "event": "cursor", "x": 2, "y": 0}]})", "[-1, 1]");
  expect_input_error(R"({"events": [{"t_s": 1, "event": "cursor", "x": 0}]})", "needs x and y");
  expect_input_error(R"({"events": [{"t_s": 1, "event": "forward_down", "x": 0}]})", "cursor events only");
  expect_input_error(R"({"events": [{"event": "forward_down"}]})", "needs t_s");
  expect_input_error(R"({"events": [{"t": 1, "event": "forward_down"}]})", "events[0].t: unknown key");
  expect_input_error(R"({"evnts": []})", "unknown key \"evnts\"");
  expect_input_error(R"({"format": "other", "events": []})", "format");
  expect_input_error(R"({"params": {"fly_sped": 3}, "events": []})", "params.fly_sped: unknown camera parameter");
  expect_input_error(R"({"params": {"time_step_s": 0}, "events": []})", "time_step_s");
  expect_input_error(R"({"start": {"view": [1, 0, 0]}, "events": []})", "needs position_mm");
  // Issue 28: times that would make a replay run for days, numbers beyond double, deep nesting.
  expect_input_error(R"({"events": [{"t_s": 1000000, "event": "forward_down"}]})", "events[0].t_s: 1e+06 s is beyond");
  expect_input_error(R"({"duration_s": 1e20, "events": []})", "duration_s: 1e+20 s is beyond");
  expect_input_error(R"({"events": [{"t_s": 1e999, "event": "forward_down"}]})", "out of range");
  expect_input_error(R"({"params": {"fly_speed_mm_s": 1e999}, "events": []})", "out of range");
  expect_input_error("{\"params\": " + std::string(100000, '[') + std::string(100000, ']') + "}", "deeper than");
}

TEST(CameraScript, EventActsFromTheFirstStepAtOrAfterItsTime) {
  auto w = camtest::straight_tube();
  const CameraWorld world = w->world();
  CameraParams p;
  p.time_step_s = 0.01;
  CameraScript s;
  s.events.push_back({0.105, CameraEventType::forward_down, 0, 0});   // acts from step 11 (t = 0.11)
  s.duration_s = 0.2;
  ReplayOptions o;
  o.fps = 100;   // one frame per step
  const auto frames = replay_camera_script(s, world, p, o);
  ASSERT_EQ(frames.size(), 21u);
  for (int n = 0; n <= 11; ++n) EXPECT_EQ(frames[n].speed_mm_s, 0.0) << n;
  EXPECT_GT(frames[12].speed_mm_s, 0.0);
}

TEST(CameraScript, PosesJsonHasOneRecordPerFrame) {
  auto w = camtest::torus_tube();
  const CameraWorld world = w->world();
  const CameraScript s = parse_camera_script(
      R"({"duration_s": 2, "events": [{"t_s": 0, "event": "forward_down"}, {"t_s": 1, "event": "toggle_automatic"}]})");
  ReplayOptions o;
  o.fps = 10;
  const CameraParams p;
  const auto frames = replay_camera_script(s, world, p, o);
  const auto doc = nlohmann::json::parse(camera_frames_to_json(frames, world, p, 10));
  EXPECT_EQ(doc["format"], "skelnav-camera-poses");
  ASSERT_EQ(doc["frames"].size(), 21u);
  EXPECT_EQ(doc["frames"][0]["mode"], "manual");
  EXPECT_EQ(doc["frames"][20]["mode"], "automatic");
  EXPECT_DOUBLE_EQ(doc["frames"][20]["t_s"].get<double>(), 2.0);
  EXPECT_EQ(doc["frames"][3]["position_mm"].size(), 3u);
  EXPECT_GT(doc["summary"]["min_dfb_mm"].get<double>(), 0.0);
  // DFS decreases along the flight toward the source.
  EXPECT_LT(doc["frames"][20]["dfs_mm"].get<double>(), doc["frames"][0]["dfs_mm"].get<double>());
}

}  // namespace
}  // namespace skelnav
