// Transfer-function files: every preset survives a write and a read unchanged; malformed files
// are InputErrors that name the file and the fault; and a file makes a scan the presets do not
// fit renderable: an "MR-like" tube (lumen 20, wall 600, no HU) shows its wall at the analytic
// depth with a file, and nothing usable with the CT preset.

#include "skelnav/render/transfer_function_json.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "render_fixtures.hpp"
#include "skelnav/core/error.hpp"
#include "skelnav/render/render_frame.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

TEST(TransferFunctionJson, EveryPresetSurvivesAWriteAndARead) {
  const fs::path dir = testing::scratch_dir();
  for (TransferPreset p : {TransferPreset::endoluminal, TransferPreset::biopsy, TransferPreset::bone, TransferPreset::soft}) {
    const TransferFunction tf = preset_transfer_function(p);
    const fs::path file = dir / (std::string(transfer_preset_name(p)) + ".tf.json");
    write_transfer_function_json(tf, file);
    const TransferFunction back = read_transfer_function_json(file);
    ASSERT_EQ(back.points.size(), tf.points.size());
    for (size_t i = 0; i < tf.points.size(); ++i) {
      EXPECT_EQ(back.points[i].hu, tf.points[i].hu);
      EXPECT_EQ(back.points[i].r, tf.points[i].r);
      EXPECT_EQ(back.points[i].g, tf.points[i].g);
      EXPECT_EQ(back.points[i].b, tf.points[i].b);
      EXPECT_EQ(back.points[i].opacity, tf.points[i].opacity);
    }
    EXPECT_EQ(back.material.ambient, tf.material.ambient);
    EXPECT_EQ(back.material.diffuse, tf.material.diffuse);
    EXPECT_EQ(back.material.specular, tf.material.specular);
    EXPECT_EQ(back.material.shininess, tf.material.shininess);
    EXPECT_EQ(back.material.surface_gradient_hu_mm, tf.material.surface_gradient_hu_mm);
    EXPECT_EQ(back.unit_distance_mm, tf.unit_distance_mm);
    EXPECT_EQ(back.table, tf.table) << transfer_preset_name(p);
    EXPECT_EQ(back.first_opaque_hu, tf.first_opaque_hu);
  }
}

TEST(TransferFunctionJson, MalformedFilesNameTheFileAndTheFault) {
  const fs::path dir = testing::scratch_dir();
  const std::string head = R"({"format": "skelnav-transfer-function", "version": 1, )";
  const std::pair<std::string, std::string> cases[] = {
      {"{not json", "not valid JSON"},
      {R"({"format": "skelnav-skeleton", "version": 1, "points": []})", "not a skelnav transfer function"},
      {R"({"format": "skelnav-transfer-function", "version": 7, "points": []})", "version 7"},
      {R"({"format": 3, "version": 1, "points": []})", "not a skelnav transfer function"},
      {R"({"format": "skelnav-transfer-function", "version": "1", "points": []})", "version \"1\""},
      {head + R"("points": []})", "non-empty array"},
      {head + R"("points": [{"value": 0, "rgb": [1, 1], "opacity": 1}]})", "array of 3 numbers"},
      {head + R"("points": [{"rgb": [1, 1, 1], "opacity": 1}]})", "has no \"value\""},
      {head + R"("points": [{"value": 0, "rgb": [1, 1, 1], "opacity": 1.5}]})", "outside [0, 1]"},
      {head + R"("points": [{"value": 0, "rgb": [1, 1, 1], "opacity": 1}], "unit_distance_mm": 0})", "positive"},
      {head + R"("points": [{"value": 0, "rgb": [1, 1, 1], "opacity": 1}], "material": {"diffuse": -1}})", ">= 0"},
      // A misspelt material key would leave its default in place.
      {head + R"("points": [{"value": 0, "rgb": [1, 1, 1], "opacity": 1}], "material": {"ambient_light": 0.5}})",
       "unknown key \"ambient_light\""},
  };
  for (const auto& [text, fault] : cases) {
    const fs::path file = dir / "bad.tf.json";
    std::ofstream(file) << text;
    try {
      read_transfer_function_json(file);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(file.string()), std::string::npos) << message;
      EXPECT_NE(message.find(fault), std::string::npos) << message << " (expected: " << fault << ")";
    }
  }
  EXPECT_THROW(read_transfer_function_json(dir / "missing.tf.json"), InputError);
}

TEST(TransferFunctionJson, AFileRendersAScanTheCtPresetsDoNotFit) {
  // The tube in MR-like units: lumen 20, wall 600 (positive values, no HU).
  auto s = test::make_tube_scene(96, 40, {1, 1, 1}, 12.0);
  for (float& v : s.scan.voxels) v = v < -500 ? 20.0f : 600.0f;
  const RenderScene scene{s.scan, s.region, s.dfb_mm};
  CameraPose pose;
  pose.position_mm = s.axis_point_mm + Vec3{10.0, 0, 0};
  pose.view = {1, 0, 0};
  pose.up = {0, 0, 1};
  pose.fov_deg = 90;
  RenderOptions o;
  o.width = o.height = 64;

  // The CT preset reads the lumen (20 > -650 HU) as tissue: the rays stop near the lens.
  RenderOptions ct_options = o;
  ct_options.space_leaping = false;
  const FrameBuffers ct = render_frame_buffers(scene, pose, ct_options);

  // A file for these units: transparent up to 250, an opaque wall from 350.
  const fs::path file = testing::scratch_dir() / "mr.tf.json";
  std::ofstream(file) << R"({"format": "skelnav-transfer-function", "version": 1,
      "points": [{"value": 0, "rgb": [0, 0, 0], "opacity": 0},
                 {"value": 250, "rgb": [0.9, 0.6, 0.5], "opacity": 0},
                 {"value": 350, "rgb": [0.9, 0.6, 0.5], "opacity": 1},
                 {"value": 1000, "rgb": [0.8, 0.4, 0.3], "opacity": 1}]})";
  o.transfer = read_transfer_function_json(file);
  const FrameBuffers mr = render_frame_buffers(scene, pose, o);
  const auto wall = test::side_wall_pixels(s, pose, o.width, o.height);
  size_t ct_on_wall = 0;
  for (const auto& p : wall) {
    ASSERT_TRUE(std::isfinite(mr.depth_mm[p.index])) << "pixel " << p.index;
    EXPECT_NEAR(mr.depth_mm[p.index], p.expected_mm, p.tolerance_mm) << "pixel " << p.index;
    ct_on_wall += std::abs(ct.depth_mm[p.index] - p.expected_mm) <= p.tolerance_mm ? 1 : 0;
  }
  EXPECT_GT(wall.size(), 200u);
  EXPECT_LT(ct_on_wall, wall.size() / 20) << "with the CT preset the wall should not be where the tube's is";
  EXPECT_GT(mr.stats.leaps, 0) << "the lumen is transparent under the file's function, so rays leap";
  // Leaping stays exact under the file's function.
  o.space_leaping = false;
  EXPECT_EQ(render_frame_buffers(scene, pose, o).image.rgba, mr.image.rgba);
}

}  // namespace
}  // namespace skelnav
