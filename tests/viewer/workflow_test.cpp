// The reading workflow without a window (workflow.hpp, region_choice.hpp, slices.hpp's
// orientation): a scan opened with no region, seeded by an event or a click on a slice, the
// camera starting at the source inside the region; cancelling; an organ mask whose inside is
// not air (no mark at the camera, a warning, the soft preset); slices in the radiological
// convention whatever the direction matrix.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "region_choice.hpp"
#include "script.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/segment/navigable_region.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/render/lumen_contents.hpp"
#include "slices.hpp"
#include "testing/test_support.hpp"
#include "viewer/viewer_fixtures.hpp"
#include "workflow.hpp"

namespace skelnav::viewer {
namespace {

// --- slices: orientation ---------------------------------------------------------------

ScalarVolume ramp(const Geometry& g) {
  ScalarVolume v(g);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) v.at(i, j, k) = static_cast<float>(i + 20 * j + 320 * k);
  return v;
}

/// The same voxels stored with direction (-1,-1,1): voxel (i,j,k) of the twin is voxel
/// (nx-1-i, ny-1-j, k) of `a`, at the same physical point.
ScalarVolume mirrored_twin(const ScalarVolume& a) {
  Geometry g = a.geometry;
  const Index3 d = g.dims;
  g.origin_mm = a.geometry.index_to_mm({static_cast<double>(d[0] - 1), static_cast<double>(d[1] - 1), 0});
  g.direction = {-1, 0, 0, 0, -1, 0, 0, 0, 1};
  ScalarVolume b(g);
  for (int64_t k = 0; k < d[2]; ++k)
    for (int64_t j = 0; j < d[1]; ++j)
      for (int64_t i = 0; i < d[0]; ++i) b.at(i, j, k) = a.at(d[0] - 1 - i, d[1] - 1 - j, k);
  return b;
}

TEST(SliceOrientation, AMirroredDirectionMatrixGivesTheSamePictureAsItsTwin) {
  Geometry g;
  g.dims = {20, 16, 12};
  g.spacing_mm = {0.5, 0.75, 2.0};
  g.origin_mm = {-5, 3, 10};
  const ScalarVolume a = ramp(g);
  const ScalarVolume b = mirrored_twin(a);
  const Vec3 p = a.geometry.index_to_mm({7, 5, 3});
  ASSERT_LT(distance(b.geometry.index_to_mm({12, 10, 3}), p), 1e-9);  // the twin's voxel at the same point
  const WindowLevel wl{8000, 4000};
  for (SlicePlane plane : {SlicePlane::kAxial, SlicePlane::kCoronal, SlicePlane::kSagittal}) {
    const SliceImage sa = make_slice(a, plane, p, {0, 0, 1}, wl);
    const SliceImage sb = make_slice(b, plane, p, {0, 0, 1}, wl);
    ASSERT_EQ(sa.image.width, sb.image.width) << to_string(plane);
    ASSERT_EQ(sa.image.height, sb.image.height);
    EXPECT_EQ(sa.cursor_x, sb.cursor_x) << to_string(plane);
    EXPECT_EQ(sa.cursor_y, sb.cursor_y);
    EXPECT_EQ(sa.image.rgba, sb.image.rgba) << to_string(plane) << " slice is mirrored";
    // A pixel maps back to the voxel drawn there, in either storage.
    const Index3 va = slice_pixel_voxel(a.geometry, plane, sa.slice_index, 2.5, 1.5);
    const Index3 vb = slice_pixel_voxel(b.geometry, plane, sb.slice_index, 2.5, 1.5);
    EXPECT_EQ(a.at(va), b.at(vb));
    EXPECT_EQ(sa.image.at(2, 1).r, window_grey(a.at(va), wl));
  }
  // Radiological: the patient's left (+x, higher i here) on the right of the axial picture.
  const SliceImage axial = make_slice(a, SlicePlane::kAxial, p, {0, 0, 1}, wl);
  EXPECT_GT(axial.image.at(19, 15).r, axial.image.at(0, 15).r);
  EXPECT_STREQ(slice_edge_labels(SlicePlane::kAxial).left, "R");
  EXPECT_STREQ(slice_edge_labels(SlicePlane::kAxial).top, "A");
  EXPECT_STREQ(slice_edge_labels(SlicePlane::kSagittal).left, "A");
  EXPECT_STREQ(slice_edge_labels(SlicePlane::kCoronal).top, "S");
}

TEST(SliceOrientation, TheCrossHairSpansTheSliceAndIsWiderOnLargeSlices) {
  Geometry g;
  g.dims = {400, 400, 3};
  ScalarVolume v(g, -1000.0f);
  const SliceImage s = make_slice(v, SlicePlane::kAxial, g.index_to_mm({200, 100, 1}), {0, 0, 1}, {});
  auto yellow = [&](int x, int y) {
    const Rgba8 c = s.image.at(x, y);
    return c.r > 200 && c.g > 150 && c.b < 80;
  };
  EXPECT_TRUE(yellow(5, 100));     // far left on the cursor's row
  EXPECT_TRUE(yellow(395, 100));   // far right
  EXPECT_TRUE(yellow(200, 390));   // far down its column
  int wide = 0;                    // two pixels or more wide on a 400-voxel slice
  for (int y = 95; y <= 105; ++y) wide += yellow(5, y);
  EXPECT_GE(wide, 2);
  EXPECT_LE(wide, 4);
  EXPECT_FALSE(yellow(5, 110));
}

// --- script events of the workflow -------------------------------------------------------------

TEST(WorkflowScript, ParsesTheNewEventsAndSaysWhatIsWrong) {
  const InputScript s = parse_input_script(R"([
    {"frame": 0, "type": "slice_scroll", "plane": "coronal", "steps": -3},
    {"frame": 1, "type": "slice_click", "plane": "sagittal", "x": 0.25, "y": -0.5},
    {"frame": 2, "type": "seed", "ijk": [10, 20, 30]},
    {"frame": 3, "type": "auto_lumen"},
    {"frame": 4, "type": "region_mask", "file": "colon.nii.gz"},
    {"frame": 5, "type": "next_patch"},
    {"frame": 6, "type": "key_down", "key": "n"}])");
  ASSERT_EQ(s.events.size(), 7u);
  EXPECT_EQ(s.events[0].event.type, EventType::kSliceScroll);
  EXPECT_EQ(s.events[0].event.plane, 1);
  EXPECT_EQ(s.events[0].event.index, -3);
  EXPECT_EQ(s.events[1].event.type, EventType::kSliceClick);
  EXPECT_EQ(s.events[1].event.plane, 2);
  EXPECT_DOUBLE_EQ(s.events[1].event.x, 0.25);
  EXPECT_DOUBLE_EQ(s.events[1].event.y, -0.5);
  EXPECT_EQ(s.events[2].event.ijk, (std::array<int64_t, 3>{10, 20, 30}));
  EXPECT_EQ(s.events[3].event.type, EventType::kAutoLumen);
  EXPECT_EQ(s.events[4].event.text, "colon.nii.gz");
  EXPECT_EQ(s.events[5].event.type, EventType::kNextPatch);
  EXPECT_EQ(s.events[6].event.key, "n");
  const std::pair<const char*, const char*> bad[] = {
      {R"([{"type": "slice_click", "x": 0, "y": 0}])", "plane"},
      {R"([{"type": "slice_click", "plane": "oblique", "x": 0, "y": 0}])", "oblique"},
      {R"([{"type": "slice_click", "plane": "axial", "x": 1.5, "y": 0}])", "-1 to 1"},
      {R"([{"type": "slice_click", "plane": "axial"}])", "\"x\" and \"y\""},
      {R"([{"type": "slice_scroll", "plane": "axial"}])", "steps"},
      {R"([{"type": "slice_scroll", "plane": "axial", "steps": 1.5}])", "steps"},
      {R"([{"type": "seed", "ijk": [1, 2]}])", "ijk"},
      {R"([{"type": "seed", "ijk": [1, 2, 3.5]}])", "whole"},
      {R"([{"type": "region_mask"}])", "file"},
      {R"([{"type": "seed", "ijk": [1, 2, 3], "ikj": 1}])", "ikj"}};
  for (const auto& [text, word] : bad) {
    try {
      parse_input_script(text);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    }
  }
}

// --- the workflow on the colon phantom ------------------------------------------------------

WorkflowSettings colon_without_region() {
  WorkflowSettings s;
  s.scene.input = testing::colon_phantom_files().ct.string();
  s.navigator.view_width = s.navigator.view_height = 96;
  s.navigator.overview_size = 96;
  s.navigator.start_at_source = true;
  s.threads = 2;
  return s;
}

ViewerEvent seed_event(const Index3& q) {
  ViewerEvent e;
  e.type = EventType::kSeed;
  e.ijk = {q[0], q[1], q[2]};
  return e;
}

TEST(Workflow, OpensAScanWithoutARegionAndShowsItsSlices) {
  Workflow wf;
  start_workflow(wf, colon_without_region());
  EXPECT_EQ(wf.stage, WorkflowStage::kOpening);
  wait_for_job(wf);
  ASSERT_EQ(wf.stage, WorkflowStage::kNoRegion) << wf.failure;
  ASSERT_NE(shown_scan(wf), nullptr);
  render_workflow(wf, false);
  for (const SliceImage& s : wf.slices) {
    EXPECT_GT(s.image.width, 0);
    EXPECT_GE(s.slice_index, 0);
  }
  // Scrolling moves the axial slice; navigator events are refused with a message.
  const int k0 = wf.slices[0].slice_index;
  ViewerEvent scroll;
  scroll.type = EventType::kSliceScroll;
  scroll.plane = 0;
  scroll.index = 4;
  handle_workflow_event(wf, scroll);
  render_workflow(wf, false);
  EXPECT_EQ(wf.slices[0].slice_index, k0 + 4);
  ViewerEvent dbl;
  dbl.type = EventType::kDoubleClick;
  handle_workflow_event(wf, dbl);
  EXPECT_NE(wf.message.find("no region yet"), std::string::npos) << wf.message;
  const nlohmann::json state = nlohmann::json::parse(workflow_state_json(wf));
  EXPECT_EQ(state["stage"], "no region");
  EXPECT_FALSE(state.contains("skeleton_paths"));
}

TEST(Workflow, ASeedPutsTheCameraInsideTheRegionAtTheSourceAndAClickOnASliceGivesTheSameRegion) {
  const Index3 seed = testing::colon_seed();
  Workflow wf;
  start_workflow(wf, colon_without_region());
  wait_for_job(wf);
  ASSERT_EQ(wf.stage, WorkflowStage::kNoRegion);
  handle_workflow_event(wf, seed_event(seed));
  EXPECT_EQ(wf.stage, WorkflowStage::kComputing);
  wait_for_job(wf);
  ASSERT_EQ(wf.stage, WorkflowStage::kFlying) << wf.message;
  ASSERT_TRUE(wf.nav);
  EXPECT_TRUE(wf.warning.empty()) << wf.warning;  // the phantom's lumen is air
  const nlohmann::json state = nlohmann::json::parse(workflow_state_json(wf));
  EXPECT_GT(state["skeleton_paths"].get<int>(), 0);
  EXPECT_GT(state["region_voxels"].get<int64_t>(), 1000);
  EXPECT_GT(state["dfb_mm"].get<double>(), 0.5);  // inside the region
  EXPECT_NE(wf.scene->description.find("air"), std::string::npos) << wf.scene->description;
  // The source is the lowest slice (the rectum) and the camera starts there, looking along the path.
  const FlightPath& path = wf.scene->path;
  EXPECT_LT(distance(camera_pose(wf.nav->camera, wf.nav->params).position_mm, path.points_mm.back()), 1e-6);
  EXPECT_GT(dot(wf.nav->camera.view, path.points_mm[path.points_mm.size() - 5] - path.points_mm.back()), 0);
  // The region is the phantom's lumen, near enough (air below -800 HU against the truth mask).
  const Region truth = region_from_mask(read_scan(testing::colon_phantom_files().lumen)).regions.front();
  const int64_t n = wf.scene->region.size();
  EXPECT_GT(n, truth.size() * 8 / 10);
  EXPECT_LT(n, truth.size() * 12 / 10);

  // A click on the axial slice through the seed, at the seed's pixel: the same region.
  Workflow clicked;
  start_workflow(clicked, colon_without_region());
  wait_for_job(clicked);
  render_workflow(clicked, false);
  const Geometry& g = shown_scan(clicked)->geometry;
  ViewerEvent scroll;
  scroll.type = EventType::kSliceScroll;
  scroll.plane = 0;
  scroll.index = static_cast<int>(seed[2] - clicked.slices[0].slice_index);
  handle_workflow_event(clicked, scroll);
  render_workflow(clicked, false);
  ASSERT_EQ(clicked.slices[0].slice_index, seed[2]);
  const SliceAxes a = slice_axes(g, SlicePlane::kAxial);
  const double col = a.flip_columns ? g.dims[a.column_axis] - 1 - seed[a.column_axis] : seed[a.column_axis];
  const double row = a.flip_rows ? g.dims[a.row_axis] - 1 - seed[a.row_axis] : seed[a.row_axis];
  ViewerEvent click;
  click.type = EventType::kSliceClick;
  click.plane = 0;
  click.x = (col + 0.5) / clicked.slices[0].image.width * 2 - 1;
  click.y = 1 - (row + 0.5) / clicked.slices[0].image.height * 2;
  handle_workflow_event(clicked, click);
  wait_for_job(clicked);
  ASSERT_EQ(clicked.stage, WorkflowStage::kFlying) << clicked.message;
  EXPECT_EQ(clicked.scene->region.size(), n);
  EXPECT_EQ(clicked.scene->region.box_bits(), wf.scene->region.box_bits());
}

TEST(Workflow, CancelGoesBackToTheSlicesAndASeedInTissueIsRefused) {
  Workflow wf;
  start_workflow(wf, colon_without_region());
  wait_for_job(wf);
  ASSERT_EQ(wf.stage, WorkflowStage::kNoRegion);
  handle_workflow_event(wf, seed_event(testing::colon_seed()));
  cancel_job(wf);  // Esc
  wait_for_job(wf);
  EXPECT_EQ(wf.stage, WorkflowStage::kNoRegion);
  EXPECT_NE(wf.message.find("cancelled"), std::string::npos) << wf.message;
  ASSERT_NE(shown_scan(wf), nullptr);  // the scan came back to the window
  EXPECT_FALSE(wf.nav);
  // A voxel of the body wall, not air: refused with what to do, the scan still shown.
  const ScalarVolume& scan = *shown_scan(wf);
  Index3 tissue{-1, -1, -1};
  for (int64_t i = 0; i < scan.geometry.voxel_count() && tissue[0] < 0; i += 97) {
    const Index3 q = scan.geometry.ijk_of(i);
    if (scan.at(q) > 0) tissue = q;
  }
  ASSERT_GE(tissue[0], 0);
  handle_workflow_event(wf, seed_event(tissue));
  wait_for_job(wf);
  EXPECT_EQ(wf.stage, WorkflowStage::kNoRegion);
  EXPECT_NE(wf.message.find("not air"), std::string::npos) << wf.message;
  EXPECT_NE(shown_scan(wf), nullptr);
}

// --- an organ mask around stool: no wall, no mark ------------------------------------------------

TEST(Workflow, AnOrganMaskWhoseInsideIsNotAirWarnsUsesTheSoftPresetAndRefusesMarks) {
  SKELNAV_REQUIRE_SHARED_DATA("totalsegmentator-example/ct.nii.gz");
  WorkflowSettings s;
  s.scene.input = skelnav::testing::shared_data("totalsegmentator-example/ct.nii.gz").string();
  s.scene.region.mask_path = skelnav::testing::shared_data("totalsegmentator-example/masks/colon.nii.gz").string();
  s.scene.source_side = SourceSide::kLowestSlice;
  s.navigator.view_width = s.navigator.view_height = 96;
  s.navigator.overview_size = 96;
  s.threads = 2;
  Workflow wf;
  start_workflow(wf, s);
  wait_for_job(wf);
  ASSERT_EQ(wf.stage, WorkflowStage::kFlying) << wf.failure;
  const LumenContents c = lumen_contents(wf.scene->scan, wf.scene->region);
  EXPECT_FALSE(c.air);
  EXPECT_GT(c.median_hu, -500);
  EXPECT_NE(wf.warning.find("not air"), std::string::npos) << wf.warning;
  EXPECT_EQ(wf.nav->settings.preset, TransferPreset::soft);
  // Shift+click with the soft preset: whatever is marked lies at the organ's boundary (the soft
  // preset shows its wall through the contents), never at the camera.
  const Vec3 eye = camera_pose(wf.nav->camera, wf.nav->params).position_mm;
  for (double x : {0.0, 0.4, -0.6}) {
    ViewerEvent mark;
    mark.type = EventType::kMark;
    mark.x = x;
    mark.y = 0.1;
    handle_workflow_event(wf, mark);
  }
  const size_t soft_marks = wf.nav->findings.marks.size();
  for (const Finding& f : wf.nav->findings.marks) EXPECT_GT(distance(f.xyz_mm, eye), 3.0);  // one voxel: 3 mm
  // With the endoluminal preset (what the issue saw: marks at the camera, 0.0 mm apart) the
  // stool is opaque at the camera: refused, nothing saved.
  ViewerEvent preset;
  preset.type = EventType::kPreset;
  preset.text = "endoluminal";
  handle_workflow_event(wf, preset);
  for (double x : {0.0, 0.3}) {
    ViewerEvent mark;
    mark.type = EventType::kMark;
    mark.x = x;
    handle_workflow_event(wf, mark);
    EXPECT_EQ(wf.nav->findings.marks.size(), soft_marks) << wf.nav->message;
    EXPECT_NE(wf.nav->message.find("nothing marked"), std::string::npos) << wf.nav->message;
  }
  // No coverage of a wall the view never shows: the tour is refused, nothing is planned.
  ViewerEvent next;
  next.type = EventType::kNextPatch;
  handle_workflow_event(wf, next);
  EXPECT_FALSE(wf.job);
  EXPECT_FALSE(wf.tour);
  EXPECT_NE(wf.nav->message.find("no tour"), std::string::npos) << wf.nav->message;
}

TEST(LumenContents, AirLumenAgainstStool) {
  const Scene scene = load_scene(testing::colon_scene_options());
  const LumenContents c = lumen_contents(scene.scan, scene.region);
  EXPECT_TRUE(c.air);
  EXPECT_LT(c.median_hu, -800);
  EXPECT_TRUE(lumen_warning(c).empty());
  LumenContents stool = c;
  stool.median_hu = -46;
  stool.air = false;
  EXPECT_NE(lumen_warning(stool).find("not air"), std::string::npos);
}

}  // namespace
}  // namespace skelnav::viewer
