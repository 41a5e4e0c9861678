// The viewer's core without a window: slices against the voxel values, input mapping and
// script parsing, findings files, and the Navigator on the colon phantom against the
// camera model driven directly (the viewer must move the camera exactly as the model says).

#include <gtest/gtest.h>

#include <fstream>

#include "findings.hpp"
#include "input.hpp"
#include "navigator.hpp"
#include "script.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/core/region_field.hpp"
#include "slices.hpp"
#include "testing/test_support.hpp"
#include "viewer/viewer_fixtures.hpp"

namespace skelnav::viewer {
namespace {

ScalarVolume ramp_volume() {
  Geometry g;
  g.dims = {20, 16, 12};
  g.spacing_mm = {0.5, 0.75, 2.0};
  g.origin_mm = {-5, 3, 10};
  ScalarVolume v(g);
  for (int64_t k = 0; k < 12; ++k)
    for (int64_t j = 0; j < 16; ++j)
      for (int64_t i = 0; i < 20; ++i) v.at(i, j, k) = static_cast<float>(i + 20 * j + 320 * k);
  return v;
}

TEST(Slices, PixelsAreTheVoxelsOfTheSliceThroughThePoint) {
  const ScalarVolume v = ramp_volume();
  const WindowLevel wl{4000, 2000};  // maps 0..4000 to 0..255
  const Vec3 p = v.geometry.index_to_mm({7, 5, 3});
  const Vec3 view = normalized(v.geometry.index_vector_to_mm({1, 0, 0}));
  const SliceImage axial = make_slice(v, SlicePlane::kAxial, p, view, wl);
  ASSERT_EQ(axial.image.width, 20);
  ASSERT_EQ(axial.image.height, 16);
  EXPECT_EQ(axial.slice_index, 3);
  EXPECT_EQ(axial.cursor_x, 7);
  EXPECT_EQ(axial.cursor_y, 5);
  EXPECT_DOUBLE_EQ(axial.width_mm, 10.0);
  EXPECT_DOUBLE_EQ(axial.height_mm, 12.0);
  // Far from the cross-hair every pixel is its voxel's grey.
  EXPECT_EQ(axial.image.at(0, 15).r, window_grey(v.at(0, 15, 3), wl));
  EXPECT_EQ(axial.image.at(19, 0).g, window_grey(v.at(19, 0, 3), wl));
  // Coronal: columns i, rows k with the largest k at the top.
  const SliceImage coronal = make_slice(v, SlicePlane::kCoronal, p, view, wl);
  ASSERT_EQ(coronal.image.height, 12);
  EXPECT_EQ(coronal.slice_index, 5);
  EXPECT_EQ(coronal.image.at(0, 0).r, window_grey(v.at(0, 5, 11), wl));
  EXPECT_EQ(coronal.image.at(19, 11).r, window_grey(v.at(19, 5, 0), wl));
  EXPECT_EQ(coronal.cursor_y, 11 - 3);
  // Sagittal: columns j.
  const SliceImage sagittal = make_slice(v, SlicePlane::kSagittal, p, view, wl);
  EXPECT_EQ(sagittal.image.width, 16);
  EXPECT_EQ(sagittal.slice_index, 7);
  EXPECT_EQ(sagittal.image.at(15, 11).r, window_grey(v.at(7, 15, 0), wl));
  // The view direction (+i) is drawn red to the right of the cross-hair in the axial slice.
  const Rgba8 right = axial.image.at(9, 5);
  EXPECT_GT(right.r, 200);
  EXPECT_LT(right.g, 100);
}

TEST(Slices, PointOffTheScanGivesTheMiddleSliceWithoutCrossHair) {
  const ScalarVolume v = ramp_volume();
  const SliceImage s = make_slice(v, SlicePlane::kAxial, {1000, 1000, 1000}, {1, 0, 0}, {});
  EXPECT_EQ(s.slice_index, -1);
  EXPECT_EQ(s.cursor_x, -1);
  EXPECT_EQ(s.image.width, 20);
  EXPECT_TRUE(make_slice(ScalarVolume{}, SlicePlane::kAxial, {}, {1, 0, 0}, {}).image.rgba.empty());
}

TEST(Slices, WindowLevel) {
  EXPECT_EQ(window_grey(-1000, {1000, -500}), 0);
  EXPECT_EQ(window_grey(0, {1000, -500}), 255);
  EXPECT_EQ(window_grey(-500, {1000, -500}), 128);
  EXPECT_EQ(window_grey(10, {0, 0}), 255);
}

ViewerEvent mouse(EventType t, MouseButton b = MouseButton::kLeft, double x = 0, double y = 0) {
  ViewerEvent e;
  e.type = t;
  e.button = b;
  e.x = x;
  e.y = y;
  return e;
}

TEST(Input, PaperControls) {
  InputState s;
  apply_input_event(s, mouse(EventType::kMouseDown, MouseButton::kLeft, 0.4, -0.2), false);
  ControlDemand d = take_control_demand(s);
  EXPECT_TRUE(d.forward);
  EXPECT_FALSE(d.backward);
  EXPECT_DOUBLE_EQ(d.yaw, 0.4);
  EXPECT_DOUBLE_EQ(d.pitch, -0.2);
  apply_input_event(s, mouse(EventType::kMouseDown, MouseButton::kMiddle), false);
  d = take_control_demand(s);
  EXPECT_TRUE(d.stop);
  EXPECT_FALSE(d.forward);  // stop wins
  apply_input_event(s, mouse(EventType::kMouseUp, MouseButton::kMiddle), false);
  apply_input_event(s, mouse(EventType::kMouseUp, MouseButton::kLeft), false);
  d = take_control_demand(s);
  EXPECT_FALSE(d.forward || d.stop);
  EXPECT_EQ(d.yaw, 0);  // the cursor steers only while a button is held
  apply_input_event(s, mouse(EventType::kMouseDown, MouseButton::kRight), false);
  EXPECT_TRUE(take_control_demand(s).backward);
  apply_input_event(s, mouse(EventType::kMouseUp, MouseButton::kRight), false);

  // Double click: automatic; another click hands control back and moves nothing until released.
  apply_input_event(s, mouse(EventType::kDoubleClick), false);
  d = take_control_demand(s);
  EXPECT_TRUE(d.toggle_automatic);
  EXPECT_FALSE(take_control_demand(s).toggle_automatic);  // one shot
  apply_input_event(s, mouse(EventType::kMouseUp), true);
  apply_input_event(s, mouse(EventType::kMouseDown), true);
  d = take_control_demand(s);
  EXPECT_TRUE(d.toggle_automatic);
  EXPECT_FALSE(d.forward);
  apply_input_event(s, mouse(EventType::kMouseUp), false);
  apply_input_event(s, mouse(EventType::kMouseDown), false);
  EXPECT_TRUE(take_control_demand(s).forward);
}

TEST(Input, KeyboardAlternatives) {
  InputState s;
  ViewerEvent k;
  k.type = EventType::kKeyDown;
  k.key = "w";
  apply_input_event(s, k, false);
  k.key = "left";
  apply_input_event(s, k, false);
  ControlDemand d = take_control_demand(s);
  EXPECT_TRUE(d.forward);
  EXPECT_DOUBLE_EQ(d.yaw, -0.5);
  k.key = "space";
  apply_input_event(s, k, false);
  k.key = "r";
  apply_input_event(s, k, false);
  d = take_control_demand(s);
  EXPECT_TRUE(d.toggle_automatic);
  EXPECT_TRUE(d.reverse_direction);
  k.type = EventType::kKeyUp;
  k.key = "w";
  apply_input_event(s, k, false);
  EXPECT_FALSE(take_control_demand(s).forward);
}

TEST(Script, ParsesTimelineInFrameOrder) {
  const InputScript s = parse_input_script(R"({"format": "skelnav-viewer-script", "version": 1, "fps": 25,
    "events": [{"frame": 5, "type": "mouse_up", "button": "left"},
               {"frame": 0, "type": "mouse_down", "button": "left", "x": 0.5, "y": -0.25},
               {"frame": 5, "type": "key_down", "key": "Space"},
               {"frame": 7, "type": "preset", "name": "biopsy"},
               {"frame": 8, "type": "window_level", "window": 400, "level": 40},
               {"frame": 9, "type": "ray_length", "mm": 60}]})");
  ASSERT_EQ(s.events.size(), 6u);
  EXPECT_EQ(*s.fps, 25);
  EXPECT_EQ(s.events[0].frame, 0);
  EXPECT_EQ(s.events[0].event.x, 0.5);
  const auto f5 = events_of_frame(s, 5);
  ASSERT_EQ(f5.size(), 2u);
  EXPECT_EQ(f5[0].type, EventType::kMouseUp);  // file order kept within a frame
  EXPECT_EQ(f5[1].key, "space");
  EXPECT_EQ(s.events[4].event.x, 400);
  EXPECT_EQ(s.events[5].event.type, EventType::kRayLength);
  EXPECT_EQ(s.events[5].event.x, 60);
  EXPECT_EQ(parse_input_script(R"([{"type": "double_click"}])").events.size(), 1u);
}

TEST(Script, BadScriptsSayWhatIsWrong) {
  auto message = [](const std::string& text) {
    try {
      parse_input_script(text, "s.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(message(R"([{"type": "jump_around"}])").find("unknown event type \"jump_around\""), std::string::npos);
  EXPECT_NE(message(R"([{"type": "mouse_down", "button": "fourth"}])").find("unknown button"), std::string::npos);
  EXPECT_NE(message(R"([{"type": "key_down", "key": "f9"}])").find("unknown key"), std::string::npos);
  EXPECT_NE(message(R"([{"type": "mouse_up", "frame": -1}])").find("frame"), std::string::npos);
  EXPECT_NE(message(R"([{"type": "preset"}])").find("needs \"name\""), std::string::npos);
  EXPECT_NE(message(R"([{"type": "preset", "name": "xray"}])").find("event 0"), std::string::npos);
  EXPECT_NE(message(R"([{"type": "ray_length", "mm": -5}])").find("needs \"mm\" >= 0"), std::string::npos);
  EXPECT_NE(message(R"([{"type": "ray_length"}])").find("needs \"mm\""), std::string::npos);
  EXPECT_NE(message(R"({"events": 3})").find("array"), std::string::npos);
  // Positions over the view are normalised; beyond [-1, 1] a mark would land elsewhere.
  EXPECT_NE(message(R"([{"type": "mark", "x": 5, "y": -7}])").find("from -1 to 1"), std::string::npos);
  EXPECT_NE(message(R"([{"type": "mouse_down", "button": "left", "x": 0.2, "y": 1.5}])").find("from -1 to 1"),
            std::string::npos);
  EXPECT_EQ(message(R"([{"type": "mouse_move", "x": 3, "y": 0, "inside": false}])"), "no error");
  // A misspelt field, a fractional or far-off frame, a version of the future, a zero window.
  EXPECT_NE(message(R"([{"frame": 0, "type": "mouse_down", "butt": "left"}])").find("unknown field \"butt\""),
            std::string::npos);
  EXPECT_NE(message(R"([{"frame": 1.5, "type": "double_click"}])").find("whole number"), std::string::npos);
  EXPECT_NE(message(R"([{"frame": 100000000, "type": "double_click"}])").find("is not in 0..108000"),
            std::string::npos);
  EXPECT_NE(message(R"({"format": "skelnav-viewer-script", "version": 2, "events": []})").find("\"version\" 2"),
            std::string::npos);
  EXPECT_NE(message(R"({"events": [], "speed": 3})").find("unknown field \"speed\""), std::string::npos);
  EXPECT_NE(message(R"([{"type": "window_level", "window": 0, "level": 40}])").find("\"window\" > 0"),
            std::string::npos);
  EXPECT_EQ(message(R"([{"type": "double_click"}])"), "no error");  // frame 0
  EXPECT_THROW(read_input_script("/nonexistent/script.json"), InputError);
}

TEST(Findings, RoundTripAndErrors) {
  const auto dir = skelnav::testing::scratch_dir();
  Findings f;
  f.scan = "ct.nrrd";
  f.marks.push_back({"polyp 1", {1.5, -2.25, 300.125}, 123.5});
  f.marks.push_back({next_finding_name(f), {4, 5, 6}, 0});
  EXPECT_EQ(f.marks[1].name, "finding 2");
  write_findings_json(f, dir / "f.json");
  const Findings g = read_findings_json(dir / "f.json");
  ASSERT_EQ(g.marks.size(), 2u);
  EXPECT_EQ(g.scan, "ct.nrrd");
  EXPECT_EQ(g.marks[0].name, "polyp 1");
  EXPECT_EQ(g.marks[0].xyz_mm, f.marks[0].xyz_mm);
  EXPECT_EQ(g.marks[0].dfs_mm, 123.5);
  EXPECT_NEAR(finding_distance_mm(g.marks[0], g.marks[1]), distance(f.marks[0].xyz_mm, f.marks[1].xyz_mm), 1e-12);
  std::ofstream(dir / "bad.json") << R"({"format": "skelnav-findings", "version": 1, "findings": [{"name": "x"}]})";
  EXPECT_THROW(read_findings_json(dir / "bad.json"), InputError);
  std::ofstream(dir / "other.json") << R"({"format": "skelnav-skeleton"})";
  EXPECT_THROW(read_findings_json(dir / "other.json"), InputError);
  EXPECT_THROW(read_findings_json(dir / "missing.json"), InputError);
  // Other units or axes would put every mark elsewhere.
  std::ofstream(dir / "cm.json") << R"({"format": "skelnav-findings", "version": 1, "units": "cm", "findings": []})";
  EXPECT_THROW(read_findings_json(dir / "cm.json"), InputError);
  std::ofstream(dir / "ras.json")
      << R"({"format": "skelnav-findings", "version": 1, "coordinate_system": "RAS", "findings": []})";
  EXPECT_THROW(read_findings_json(dir / "ras.json"), InputError);
}

// --- the Navigator on the colon phantom --------------------------------------------------

class NavigatorOnColon : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scene_ = new Scene(load_scene(testing::colon_scene_options())); }
  static void TearDownTestSuite() {
    delete scene_;
    scene_ = nullptr;
  }
  static NavigatorSettings small() {
    NavigatorSettings s;
    s.view_width = 96;
    s.view_height = 96;
    s.overview_size = 96;
    return s;
  }
  static Scene* scene_;
};
Scene* NavigatorOnColon::scene_ = nullptr;

TEST_F(NavigatorOnColon, MovesTheCameraAsTheCameraModelSays) {
  Navigator nav = make_navigator(*scene_, small());
  const double dt = 1.0 / 30;
  for (int f = 0; f < 45; ++f) {
    if (f == 0) handle_event(nav, mouse(EventType::kMouseDown, MouseButton::kLeft, 0.3, 0.2));
    if (f == 30) handle_event(nav, mouse(EventType::kMouseUp));
    advance_navigator(nav, dt);
  }
  const CameraState expected = testing::replay_camera(*scene_, 45, dt, [](int f) {
    CameraInput in;
    in.forward = f < 30;
    in.cursor_x = f < 30 ? 0.3 : 0;
    in.cursor_y = f < 30 ? 0.2 : 0;
    return in;
  });
  EXPECT_EQ(nav.camera.position_mm, expected.position_mm);
  EXPECT_EQ(nav.camera.view, expected.view);
  const CameraState start = testing::replay_camera(*scene_, 0, dt, [](int) { return CameraInput{}; });
  EXPECT_GT(distance(start.position_mm, nav.camera.position_mm), 5.0);  // it did move
  EXPECT_LT(dot(start.view, nav.camera.view), 0.99);                  // and turned
}

TEST_F(NavigatorOnColon, DoubleClickFliesTowardTheSourceAndAClickHandsBack) {
  Navigator nav = make_navigator(*scene_, small());
  const CameraWorld world = camera_world(*scene_);
  const double dfs0 = camera_dfs_mm(nav.camera, world);
  handle_event(nav, mouse(EventType::kDoubleClick));
  handle_event(nav, mouse(EventType::kMouseUp));
  for (int f = 0; f < 90; ++f) advance_navigator(nav, 1.0 / 30);
  EXPECT_EQ(mode_name(nav), "automatic");
  EXPECT_LT(camera_dfs_mm(nav.camera, world), dfs0 - 10);
  handle_event(nav, mouse(EventType::kMouseDown));
  advance_navigator(nav, 1.0 / 30);
  EXPECT_EQ(mode_name(nav), "manual");
  EXPECT_FALSE(nav.input.mouse_left);  // the hand-back click does not drive
}

TEST_F(NavigatorOnColon, StartAtTheSourceFliesAwayFromIt) {
  NavigatorSettings settings = small();
  settings.start_at_source = true;
  Navigator nav = make_navigator(*scene_, settings);
  const CameraWorld world = camera_world(*scene_);
  EXPECT_LT(distance(nav.camera.position_mm, scene_->path.points_mm.back()), 1e-9);
  EXPECT_EQ(direction_name(nav), "away from source");
  const double dfs0 = camera_dfs_mm(nav.camera, world);
  handle_event(nav, mouse(EventType::kDoubleClick));
  handle_event(nav, mouse(EventType::kMouseUp));
  for (int f = 0; f < 90; ++f) advance_navigator(nav, 1.0 / 30);
  EXPECT_EQ(mode_name(nav), "automatic");
  EXPECT_GT(camera_dfs_mm(nav.camera, world), dfs0 + 10);
}

TEST_F(NavigatorOnColon, MarksPickTheWallAndRenderTheViews) {
  Navigator nav = make_navigator(*scene_, small());
  // A quarter along the flight path, in open lumen. (The start is the path's end voxel, which at
  // this coarse scale lies within the partial-volume ramp the endoluminal preset shows opaque.)
  const CameraWorld world = camera_world(*scene_);
  const double arc = 0.25 * scene_->path.length_mm();
  nav.camera = camera_state_at(world, nav.params, scene_->path.point_at(arc), scene_->path.tangent_at(arc));
  render_views(nav, true);
  EXPECT_EQ(nav.frame.image.width, 96);
  EXPECT_TRUE(nav.times.full_quality);
  EXPECT_EQ(nav.overview_image.width, 96);
  EXPECT_GT(nav.slices[0].image.width, 0);
  ViewerEvent m;
  m.type = EventType::kMark;
  m.text = "ahead";
  handle_event(nav, m);
  m.text = "";
  m.x = 0.5;
  handle_event(nav, m);
  ASSERT_EQ(nav.findings.marks.size(), 2u) << nav.message;
  EXPECT_EQ(nav.findings.marks[0].name, "ahead");
  EXPECT_EQ(nav.findings.marks[1].name, "finding 2");
  for (const Finding& f : nav.findings.marks) {
    // On the wall: the DFB there is within a couple of voxels of zero.
    const float dfb = sample_region_field_mm(scene_->region, scene_->dfb_mm, f.xyz_mm);
    EXPECT_LT(dfb, 2.5 * scene_->scan.geometry.spacing_mm.z) << f.name;
    EXPECT_GE(f.dfs_mm, 0);
  }
  // A ray length shorter than the nearest wall: no ray reaches the wall (only the centerline
  // overlay is left); back to unlimited, the frame returns. A negative length is an InputError.
  const Image unlimited = nav.frame.image;
  ViewerEvent ray_length;
  ray_length.type = EventType::kRayLength;
  ray_length.x = 0.5;
  handle_event(nav, ray_length);
  render_views(nav, true);
  int64_t hits = 0;
  for (const float d : nav.frame.depth_mm) hits += std::isfinite(d);
  EXPECT_EQ(hits, 0);
  ray_length.x = 0;
  handle_event(nav, ray_length);
  render_views(nav, true);
  EXPECT_EQ(nav.frame.image.rgba, unlimited.rgba);
  ray_length.x = -1;
  EXPECT_THROW(handle_event(nav, ray_length), InputError);
  // The picked point projects back onto the clicked pixel of the frame (same pose, same size).
  const CameraPose pose = camera_pose(nav.camera, nav.params);
  const auto back = project_point(pose, 96, 96, nav.findings.marks[1].xyz_mm);
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->x_px, (0.5 + 1) / 2 * 96, 0.01);
  EXPECT_NEAR(back->y_px, 48, 0.01);
  // Jump to a finding: the camera lands on the flight path, looking at it.
  handle_event(nav, ViewerEvent{EventType::kJumpToFinding, MouseButton::kLeft, 0, 0, true, "", "", 0});
  const Vec3 to = normalized(nav.findings.marks[0].xyz_mm - nav.camera.position_mm);
  EXPECT_GT(dot(to, nav.camera.view), 0.99);
  EXPECT_LT(distance(scene_->path.point_at(scene_->path.nearest_arc_mm(nav.camera.position_mm)), nav.camera.position_mm),
            1e-6);
  // Presets switch the transfer function; an unknown one is an InputError.
  handle_event(nav, ViewerEvent{EventType::kPreset, MouseButton::kLeft, 0, 0, true, "", "biopsy", -1});
  EXPECT_EQ(nav.settings.preset, TransferPreset::biopsy);
  EXPECT_THROW(handle_event(nav, ViewerEvent{EventType::kPreset, MouseButton::kLeft, 0, 0, true, "", "xray", -1}),
               InputError);
}

TEST_F(NavigatorOnColon, OverviewPickMovesTheCameraToThatSkeletonPoint) {
  Navigator nav = make_navigator(*scene_, small());
  const SkeletonPath& c = scene_->skeleton.centerline();
  const size_t i = c.xyz_mm.size() / 2;
  const auto p = project_point(nav.overview.eye, nav.overview.base.width, nav.overview.base.height, c.xyz_mm[i]);
  ASSERT_TRUE(p);
  ViewerEvent e;
  e.type = EventType::kOverviewPick;
  e.x = p->x_px / nav.overview.base.width * 2 - 1;
  e.y = 1 - p->y_px / nav.overview.base.height * 2;
  handle_event(nav, e);
  // The picked point projects onto the clicked pixel; the camera is at a skeleton point there.
  const auto q = project_point(nav.overview.eye, nav.overview.base.width, nav.overview.base.height,
                               nav.camera.position_mm);
  ASSERT_TRUE(q);
  EXPECT_LT(std::hypot(q->x_px - p->x_px, q->y_px - p->y_px), 1.5) << nav.message;
  bool on_skeleton = false;
  for (const auto& path : scene_->skeleton.paths)
    for (const Vec3& x : path.xyz_mm) on_skeleton = on_skeleton || distance(x, nav.camera.position_mm) < 1e-9;
  EXPECT_TRUE(on_skeleton);
  EXPECT_EQ(nav.camera.mode, CameraMode::manual);
}

TEST_F(NavigatorOnColon, ATransferFileIsUsedFromTheStartAndStaysInTheMenu) {
  NavigatorSettings settings = small();
  EXPECT_THROW(
      {
        Navigator plain = make_navigator(*scene_, settings);
        handle_event(plain, ViewerEvent{EventType::kPreset, MouseButton::kLeft, 0, 0, true, "", "file", -1});
      },
      InputError)
      << "\"file\" without a --transfer file";
  // A function unlike every preset: one opaque step at 0 HU, green.
  settings.file_transfer = make_transfer_function({{-1024, 0, 0, 0, 0}, {-1, 0, 1, 0, 0}, {0, 0, 1, 0, 1}, {3000, 0, 1, 0, 1}});
  Navigator nav = make_navigator(*scene_, settings);
  EXPECT_TRUE(nav.transfer_from_file);
  EXPECT_EQ(nav.transfer.table, settings.file_transfer->table);
  EXPECT_NE(navigator_state_json(nav).find("\"preset\": \"file\""), std::string::npos);
  handle_event(nav, ViewerEvent{EventType::kPreset, MouseButton::kLeft, 0, 0, true, "", "bone", -1});
  EXPECT_FALSE(nav.transfer_from_file);
  EXPECT_EQ(nav.transfer.table, preset_transfer_function(TransferPreset::bone).table);
  EXPECT_EQ(nav.empty_space.first_opaque_hu, nav.transfer.first_opaque_hu) << "the skip map follows the function";
  handle_event(nav, ViewerEvent{EventType::kPreset, MouseButton::kLeft, 0, 0, true, "", "file", -1});
  EXPECT_TRUE(nav.transfer_from_file);
  EXPECT_EQ(nav.transfer.table, settings.file_transfer->table);
  EXPECT_EQ(nav.empty_space.first_opaque_hu, nav.transfer.first_opaque_hu);
}

// Findings from a file: a point outside the scan refuses the file (nothing taken), each DFS is
// this skeleton's, and a file of another scan's name is noted.
TEST_F(NavigatorOnColon, FindingsFromAFileAreCheckedAgainstTheScan) {
  Navigator nav = make_navigator(*scene_, small());
  const Geometry& g = scene_->scan.geometry;
  const Vec3 inside = scene_->path.points_mm[scene_->path.points_mm.size() / 2];
  Findings file;
  file.scan = nav.findings.scan;
  file.marks.push_back({"polyp", inside, 1.0});  // a stale DFS
  EXPECT_EQ(adopt_findings(nav, file), "");
  ASSERT_EQ(nav.findings.marks.size(), 1u);
  EXPECT_NEAR(nav.findings.marks[0].dfs_mm, scene_->path.dfs_at(scene_->path.nearest_arc_mm(inside)), 1e-9);
  EXPECT_GT(nav.findings.marks[0].dfs_mm, 10.0);
  file.scan = "/elsewhere/other_patient.nrrd";
  EXPECT_NE(adopt_findings(nav, file).find("other_patient.nrrd"), std::string::npos);
  EXPECT_EQ(nav.findings.scan, scene_->input) << "saved findings name the scan they are on";
  Findings far = file;
  far.marks.push_back({"elsewhere", g.index_to_mm({-50.0, 0.0, 0.0}), 0.0});
  EXPECT_THROW(adopt_findings(nav, far), InputError);
  EXPECT_EQ(nav.findings.marks.size(), 1u) << "a refused file leaves the findings as they were";
}

TEST_F(NavigatorOnColon, StateJsonAndStatus) {
  Navigator nav = make_navigator(*scene_, small());
  const std::string s = status_line(nav);
  EXPECT_NE(s.find("manual"), std::string::npos);
  EXPECT_NE(s.find("DFS"), std::string::npos);
  EXPECT_NE(s.find(" mm |"), std::string::npos) << "DFS in mm, as in the command-line tool: " << s;
  const std::string j = navigator_state_json(nav);
  EXPECT_NE(j.find("\"skelnav-viewer-state\""), std::string::npos);
  EXPECT_NE(j.find("\"position_mm\""), std::string::npos);
}

}  // namespace
}  // namespace skelnav::viewer
