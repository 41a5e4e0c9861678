// `skelnav render` / `coverage` on a small tube written to disk: a good pose gives a PNG, bad
// poses (NaN, outside the volume, zero view) and a negative --max-distance are clear errors
// with exit status 2 and no output; --max-distance ends the rays; a transfer-function file
// written from a preset renders the preset's frame.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "render_fixtures.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/render/image.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

struct Files {
  fs::path scan, mask, dir;
  Vec3 axis_mm;
};

Files write_tube(const fs::path& dir) {
  const auto s = test::make_tube_scene(48, 26, {1, 1, 1}, 8.0);
  Files f;
  f.dir = dir;
  f.scan = dir / "tube.nrrd";
  f.mask = dir / "tube_mask.nrrd";
  write_volume(s.scan, f.scan);
  write_volume(s.region.to_scan_mask(), f.mask);
  f.axis_mm = s.axis_point_mm;
  return f;
}

void write_pose(const fs::path& path, const std::string& position, const std::string& view) {
  std::ofstream(path) << "{\"position_mm\": " << position << ", \"view\": " << view
                      << ", \"up\": [0, 0, 1], \"fov_deg\": 90}\n";
}

// Joins arguments with spaces (building it with += keeps GCC 12's -Wrestrict false positive away).
std::string join(std::initializer_list<std::string> parts) {
  std::string out;
  for (const std::string& p : parts) {
    if (!out.empty()) out += ' ';
    out += p;
  }
  return out;
}

std::string vec(const Vec3& v) {
  char text[128];
  std::snprintf(text, sizeof text, "[%.6f, %.6f, %.6f]", v.x, v.y, v.z);
  return text;
}

TEST(RenderCli, GoodPoseWritesAFrameAndBadPosesExitWithStatus2) {
  const fs::path dir = testing::scratch_dir();
  const Files f = write_tube(dir);
  const std::string base = join({f.scan.string(), "--mask", f.mask.string(), "--size 48x32 -q"});
  write_pose(dir / "good.json", vec(f.axis_mm + Vec3{10, 0, 0}), "[1, 0, 0]");
  auto r = testing::run_cli(join({"render", base, "--pose", (dir / "good.json").string(), "-o",
                                  (dir / "frame.png").string(), "--overview", (dir / "overview.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const Image frame = read_png(dir / "frame.png");
  EXPECT_EQ(frame.width, 48);
  EXPECT_EQ(frame.height, 32);
  EXPECT_TRUE(fs::exists(dir / "overview.png"));
  // A ray per pixel: the same picture up to the adaptive refinement's small differences.
  r = testing::run_cli(join({"render", base, "--pose", (dir / "good.json").string(), "--quality every-pixel", "-o",
                             (dir / "every.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const Image every = read_png(dir / "every.png");
  ASSERT_EQ(every.rgba.size(), frame.rgba.size());
  double diff = 0;
  for (size_t i = 0; i < every.rgba.size(); ++i) diff += std::abs(every.rgba[i] - frame.rgba[i]);
  EXPECT_LT(diff / every.rgba.size(), 2.0);
  // The same output again without --force: refused before any work.
  r = testing::run_cli(join({"render", base, "--pose", (dir / "good.json").string(), "-o", (dir / "frame.png").string()}));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("already exists"), std::string::npos) << r.output;

  write_pose(dir / "outside.json", vec(f.axis_mm + Vec3{10, 500, 0}), "[1, 0, 0]");
  write_pose(dir / "zero.json", vec(f.axis_mm + Vec3{10, 0, 0}), "[0, 0, 0]");
  std::ofstream(dir / "nan.json") << "{\"position_mm\": [NaN, 0, 0], \"view\": [1, 0, 0]}\n";  // not even JSON
  // A good pose followed by more text is not a JSON file either.
  std::ofstream(dir / "trailing.json") << "{\"position_mm\": " << vec(f.axis_mm + Vec3{10, 0, 0})
                                       << ", \"view\": [1, 0, 0], \"up\": [0, 1, 0]} garbage\n";
  for (const char* name_c : {"outside", "zero", "nan", "trailing"}) {
    const std::string name = name_c;
    fs::path out = dir / name;
    out += ".png";
    fs::path pose_file = dir / name;
    pose_file += ".json";
    r = testing::run_cli(join({"render", base, "--pose", pose_file.string(), "-o", out.string()}));
    EXPECT_EQ(r.exit_status, 2) << name << ": " << r.output;
    EXPECT_NE(r.output.find("error"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << name;
  }
  EXPECT_NE(testing::run_cli(join({"render", base, "--pose", (dir / "outside.json").string(), "-o",
                                   (dir / "o2.png").string()}))
                .output.find("outside the scan"),
            std::string::npos);
  // What is wrong with the pose itself is said before the scan is read (here it could not be).
  std::ofstream(dir / "no_up.json") << "{\"position_mm\": [1, 2, 3], \"view\": [1, 0, 0], \"up\": [0, 0, 0]}";
  r = testing::run_cli(join({"render", (dir / "missing.nrrd").string(), "--mask", f.mask.string(), "--pose",
                             (dir / "no_up.json").string(), "-o", (dir / "u.png").string()}));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("up vector (0, 0, 0) is zero"), std::string::npos) << r.output;
}

TEST(RenderCli, MaxDistanceEndsTheRaysAndANegativeOneIsRefused) {
  // On the tube's axis, 4 mm from the end cap, looking at it: the nearest wall is 4 mm away
  // (the cap), the tube's side farther than 8 mm for every pixel of a 30 degree view.
  const fs::path dir = testing::scratch_dir();
  const Files f = write_tube(dir);
  const std::string base = join({f.scan.string(), "--mask", f.mask.string(), "--size 32x32 --fov 30 -q --no-overlay"});
  write_pose(dir / "pose.json", vec(f.axis_mm + Vec3{41, 0, 0}), "[1, 0, 0]");
  const std::string pose = join({"--pose", (dir / "pose.json").string()});
  auto r = testing::run_cli(join({"render", base, pose, "-o", (dir / "all.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  r = testing::run_cli(join({"render", base, pose, "--max-distance 2", "-o", (dir / "near.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const Image all = read_png(dir / "all.png"), near = read_png(dir / "near.png");
  int64_t background_all = 0, background_near = 0;
  for (size_t i = 0; i < all.rgba.size(); i += 4) {
    background_all += all.rgba[i] == 0 && all.rgba[i + 1] == 0 && all.rgba[i + 2] == 0;
    background_near += near.rgba[i] == 0 && near.rgba[i + 1] == 0 && near.rgba[i + 2] == 0;
  }
  EXPECT_EQ(background_all, 0);          // the cap fills the view
  EXPECT_EQ(background_near, 32 * 32);   // nothing within 2 mm: the black background
  r = testing::run_cli(join({"render", base, pose, "--max-distance -1", "-o", (dir / "bad.png").string()}));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("--max-distance: -1 is negative"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad.png"));
}

TEST(RenderCli, ATransferFileWrittenFromAPresetRendersAsThePresetAndBadOnesExitWithStatus2) {
  const fs::path dir = testing::scratch_dir();
  const Files f = write_tube(dir);
  const std::string base = join({f.scan.string(), "--mask", f.mask.string(), "--size 32x32 -q --no-overlay"});
  write_pose(dir / "pose.json", vec(f.axis_mm + Vec3{10, 0, 0}), "[1, 0, 0]");
  const std::string pose = join({"--pose", (dir / "pose.json").string()});
  const fs::path tf = dir / "biopsy.tf.json";
  auto r = testing::run_cli(join({"transfer biopsy -q -o", tf.string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  r = testing::run_cli(join({"transfer biopsy -q -o", tf.string()}));
  EXPECT_EQ(r.exit_status, 2) << "an existing file is not overwritten without --force: " << r.output;
  r = testing::run_cli(join({"render", base, pose, "--preset biopsy -o", (dir / "preset.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  r = testing::run_cli(join({"render", base, pose, "--transfer", tf.string(), "-o", (dir / "file.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(read_png(dir / "file.png").rgba, read_png(dir / "preset.png").rgba);
  // Both at once, or a broken file: status 2, a message, no frame.
  r = testing::run_cli(join({"render", base, pose, "--preset bone --transfer", tf.string(), "-o", (dir / "both.png").string()}));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir / "both.png"));
  std::ofstream(dir / "broken.tf.json") << R"({"format": "skelnav-transfer-function", "version": 1, "points": [{"value": 0}]})";
  r = testing::run_cli(join({"render", base, pose, "--transfer", (dir / "broken.tf.json").string(), "-o",
                             (dir / "broken.png").string()}));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("broken.tf.json is not a valid transfer function"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "broken.png"));
}

// A tube along the slice axis k: --source-side lowest-slice / highest-slice put the computed
// skeleton's source (and the camera at DFS 0) at its one end or the other, and say so; with a
// --skeleton file, whose source is fixed, --source-side is refused.
TEST(RenderCli, SourceSideChoosesTheEndOfAComputedSkeleton) {
  const fs::path dir = testing::scratch_dir();
  Geometry g;
  g.dims = {21, 21, 48};
  ScalarVolume scan(g, 40.0f);
  MaskVolume mask(g, 0);
  for (int64_t k = 2; k < 46; ++k)
    for (int64_t j = 0; j < 21; ++j)
      for (int64_t i = 0; i < 21; ++i)
        if ((i - 10) * (i - 10) + (j - 10) * (j - 10) < 36) {
          scan.at(i, j, k) = -1000.0f;
          mask.at(i, j, k) = 1;
        }
  write_volume(scan, dir / "z.nrrd");
  write_volume(mask, dir / "z_mask.nrrd");
  const std::string base = "render " + (dir / "z.nrrd").string() + " --mask " + (dir / "z_mask.nrrd").string() +
                           " --at-dfs 0 --size 32x32";
  // The k of "source S at voxel (i,j,k)" in the command's output.
  auto source_k = [](const std::string& output) {
    const size_t at = output.find("source S at voxel (");
    if (at == std::string::npos) return -1;
    int i = 0, j = 0, k = 0;
    return std::sscanf(output.c_str() + at, "source S at voxel (%d,%d,%d)", &i, &j, &k) == 3 ? k : -1;
  };
  auto r = testing::run_cli(base + " --source-side lowest-slice -o " + (dir / "low.png").string());
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(source_k(r.output), 2) << r.output;
  EXPECT_NE(r.output.find("most inferior slice"), std::string::npos) << r.output;
  r = testing::run_cli(base + " --source-side highest-slice -o " + (dir / "high.png").string());
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(source_k(r.output), 45) << r.output;
  EXPECT_NE(read_png(dir / "low.png").rgba, read_png(dir / "high.png").rgba);
  // A skeleton file's source is fixed.
  r = testing::run_cli("skeleton " + (dir / "z.nrrd").string() + " --mask " + (dir / "z_mask.nrrd").string() +
                       " -q -o " + (dir / "z.skel.json").string());
  ASSERT_EQ(r.exit_status, 0) << r.output;
  r = testing::run_cli(base + " --skeleton " + (dir / "z.skel.json").string() + " --source-side highest-slice -o " +
                       (dir / "both.png").string());
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("drop one of them"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "both.png"));
  // An --at-dfs outside the given skeleton's centerline, or below 0, is said before the scan is
  // read (here it could not be).
  const std::string missing_scan = "render " + (dir / "missing.nrrd").string() + " --mask " +
                                   (dir / "z_mask.nrrd").string() + " --size 32x32 -o " + (dir / "far.png").string();
  r = testing::run_cli(missing_scan + " --skeleton " + (dir / "z.skel.json").string() + " --at-dfs 1000");
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("--at-dfs 1000 mm lies outside the centerline, whose DFS runs from 0 to"), std::string::npos)
      << r.output;
  r = testing::run_cli(missing_scan + " --at-dfs -5");
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("0 mm or more"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "far.png"));
}

// A region that is not air (its scan all soft tissue, as a collapsed colon): under the
// endoluminal preset the frame is one flat colour, and the command says why and what to try;
// an air lumen, or a translucent preset, gets no such note.
TEST(RenderCli, ACameraInOpaqueMaterialIsNoted) {
  const fs::path dir = testing::scratch_dir();
  const Files f = write_tube(dir);
  write_pose(dir / "pose.json", vec(f.axis_mm + Vec3{10, 0, 0}), "[1, 0, 0]");
  const auto s = test::make_tube_scene(48, 26, {1, 1, 1}, 8.0);
  ScalarVolume tissue = s.scan;
  std::fill(tissue.voxels.begin(), tissue.voxels.end(), 40.0f);
  write_volume(tissue, dir / "tissue.nrrd");
  const std::string pose = join({"--pose", (dir / "pose.json").string(), "--no-overlay --size 32x32"});
  // The region's inside is not air: without a preset chosen, a warning and the soft preset
  // (apps/skelnav/lumen_check.hpp), which is not opaque there.
  auto r = testing::run_cli(join({"render", (dir / "tissue.nrrd").string(), "--mask", f.mask.string(), pose, "-o",
                                  (dir / "tissue.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("inside is not air"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("32x32, soft,"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("nearly opaque"), std::string::npos) << r.output;
  // The endoluminal preset asked for: the camera in opaque material is noted.
  r = testing::run_cli(join({"render", (dir / "tissue.nrrd").string(), "--mask", f.mask.string(), pose,
                             "--preset endoluminal -o", (dir / "endo.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("nearly opaque"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--preset soft"), std::string::npos) << r.output;
  r = testing::run_cli(join({"render", (dir / "tissue.nrrd").string(), "--mask", f.mask.string(), pose,
                             "--preset soft -o", (dir / "soft.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(r.output.find("nearly opaque"), std::string::npos) << r.output;
  r = testing::run_cli(join({"render", f.scan.string(), "--mask", f.mask.string(), pose, "-o",
                             (dir / "air.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(r.output.find("nearly opaque"), std::string::npos) << r.output;
}

// Numbers that are not finite, and options of the other way to place the camera, are refused
// rather than replaced by a default or ignored (exit 2, no frame).
TEST(RenderCli, NonFiniteNumbersAndContradictoryOptionsAreRefused) {
  const fs::path dir = testing::scratch_dir();
  const Files f = write_tube(dir);
  const std::string base = join({"render", f.scan.string(), "--mask", f.mask.string(), "--size 32x32 -q"});
  write_pose(dir / "good.json", vec(f.axis_mm + Vec3{10, 0, 0}), "[1, 0, 0]");
  std::ofstream(dir / "wide.json") << "{\"position_mm\": " << vec(f.axis_mm + Vec3{10, 0, 0})
                                   << ", \"view\": [1, 0, 0], \"up\": [0, 0, 1], \"fov_deg\": \"wide\"}\n";
  const std::string pose = "--pose " + (dir / "good.json").string();
  const fs::path out = dir / "frame.png";
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases{
      {pose + " --fov nan", "not a finite number"},
      {pose + " --threads 100000", "not in range"},
      {pose + " --step 1e-9", "under a hundredth of the smallest voxel spacing"},
      {pose + " --direction retrograde", "drop --direction"},
      {"--at-dfs 10 --frame 1", "drop --frame"},
      {"--pose " + (dir / "wide.json").string(), "\"fov_deg\" must be a number"},
  };
  for (const Case& c : cases) {
    const auto r = testing::run_cli(join({base, c.args, "-o", out.string()}));
    EXPECT_EQ(r.exit_status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // A frame in which no ray took a sample is written, with a note saying why it is empty.
  auto r = testing::run_cli(join({base, pose, "--max-distance 0.001 -o", out.string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("no ray took a sample"), std::string::npos) << r.output;
  r = testing::run_cli(join({base, pose, "-o", (dir / "normal.png").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(r.output.find("no ray took a sample"), std::string::npos) << r.output;
}

// NaN voxels (a registered volume's padding) are read as the scan's lowest value, with a note:
// the frame is the one of the scan with those voxels set so (they used to draw opaque plates).
TEST(RenderCli, NanVoxelsAreReadAsTheLowestValueWithANote) {
  const fs::path dir = testing::scratch_dir();
  const auto s = test::make_tube_scene(48, 26, {1, 1, 1}, 8.0);
  ScalarVolume with_nan = s.scan, lowest = s.scan;
  const float low = *std::min_element(s.scan.voxels.begin(), s.scan.voxels.end());
  for (size_t i = 0; i < with_nan.voxels.size(); i += 37) {
    with_nan.voxels[i] = std::nanf("");
    lowest.voxels[i] = low;
  }
  write_volume(with_nan, dir / "nan.nrrd");
  write_volume(lowest, dir / "lowest.nrrd");
  write_volume(s.region.to_scan_mask(), dir / "mask.nrrd");
  write_pose(dir / "pose.json", vec(s.axis_point_mm + Vec3{10, 0, 0}), "[1, 0, 0]");
  std::string outputs[2];
  for (int i = 0; i < 2; ++i) {
    const fs::path scan = dir / (i == 0 ? "nan.nrrd" : "lowest.nrrd"), out = dir / (i == 0 ? "nan.png" : "lowest.png");
    const auto r = testing::run_cli(join({"render", scan.string(), "--mask", (dir / "mask.nrrd").string(), "--pose",
                                          (dir / "pose.json").string(), "--size 32x32 --no-overlay -o", out.string()}));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    EXPECT_EQ(r.output.find("NaN or infinite") != std::string::npos, i == 0) << r.output;
    std::ifstream in(out, std::ios::binary);
    outputs[i].assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  EXPECT_EQ(outputs[0], outputs[1]);
}

TEST(RenderCli, CoverageReportOnATube) {
  const fs::path dir = testing::scratch_dir();
  const Files f = write_tube(dir);
  const auto r = testing::run_cli(join({"coverage", f.scan.string(), "--mask", f.mask.string(),
                                        "--depth-size 48 --fps 5 -q -o", (dir / "coverage.json").string()}));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  std::ifstream in(dir / "coverage.json");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"antegrade\""), std::string::npos);
  EXPECT_NE(text.find("\"both\""), std::string::npos);
  EXPECT_NE(text.find("percent_seen"), std::string::npos);
  // The summary gives the whole missed area even when no patch reaches --min-patch.
  const auto big = testing::run_cli(join({"coverage", f.scan.string(), "--mask", f.mask.string(),
                                          "--depth-size 48 --fps 5 --direction antegrade --min-patch 1e9"}));
  ASSERT_EQ(big.exit_status, 0) << big.output;
  EXPECT_NE(big.output.find("0 patches of at least 1e+09 mm^2"), std::string::npos) << big.output;
  EXPECT_EQ(big.output.find("missed 0 mm^2"), std::string::npos) << big.output;
  EXPECT_NE(big.output.find("missed "), std::string::npos) << big.output;
  // A speed so low that the flight would take more than a million frames is refused up front.
  const auto slow = testing::run_cli(join({"coverage", f.scan.string(), "--mask", f.mask.string(), "--speed 1e-9"}));
  EXPECT_EQ(slow.exit_status, 2) << slow.output;
  EXPECT_NE(slow.output.find("more than 1,000,000"), std::string::npos) << slow.output;
}

}  // namespace
}  // namespace skelnav
