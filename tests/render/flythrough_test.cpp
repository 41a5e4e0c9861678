// Fly-through movies, library and command line, on a curved analytic tube (half a torus):
//   1. The scene (built here, written to disk with its skeleton for the CLI).
//   2. Library (render/flythrough.hpp): frame times, DFS monotone along the flight in each
//      direction, the camera always inside the region, `both` = antegrade then retrograde,
//      pose_at_dfs, argument errors.
//   3. CLI, PNG frames: count consistent with path length / speed * fps (and equal to the
//      library's), size, non-blank, consecutive frames differ, the DFS caption exactly as
//      draw_text draws it, `--direction both`.
//   4. CLI, MP4 through ffmpeg (skipped without it): frame count and size by ffprobe.
//   5. CLI, bad input: exit status 2, a clear message, nothing written; no overwrite without --force.

#include "skelnav/render/flythrough.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <regex>
#include <string>
#include <vector>

#include "skelnav/core/error.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "skelnav/render/image.hpp"
#include "skelnav/skeleton/skeletonize.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

namespace fs = std::filesystem;

// ---- 1. The scene ------------------------------------------------------------------------------
// Centerline: the circle of radius 30 mm in z = 0 for angles [0, pi] (94 mm), lumen radius
// 6 mm, closed round ends; air -1000 HU, tissue 40 HU; 1 mm voxels, 82 x 46 x 18.

constexpr double kBend = 30.0, kRadius = 6.0;

struct Scene {
  ScalarVolume scan;
  Region region;
  std::vector<float> dfb_mm;
  Skeleton skeleton;
  FlightPath path;
};

Scene make_scene() {
  Geometry g;
  g.dims = {82, 46, 18};
  g.origin_mm = {-40.5, -9.5, -8.5};
  Scene s;
  s.scan = ScalarVolume(g, 40.0f);
  MaskVolume mask(g, 0);
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const Vec3 p = g.index_to_mm({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
        double phi = std::atan2(p.y, p.x);
        if (phi < -std::numbers::pi / 2) phi += 2 * std::numbers::pi;
        phi = std::clamp(phi, 0.0, std::numbers::pi);
        const Vec3 q{kBend * std::cos(phi), kBend * std::sin(phi), 0.0};
        if (distance(p, q) < kRadius) {
          s.scan.at(i, j, k) = -1000.0f;
          mask.at(i, j, k) = 1;
        }
      }
  s.region = Region::from_mask(mask);
  s.dfb_mm = distance_from_boundary_mm(s.region);
  s.skeleton = skeletonize(s.region, s.dfb_mm);
  s.path = centerline_flight_path(s.skeleton, s.region, s.dfb_mm);
  return s;
}

class Flythrough : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = std::make_unique<Scene>(make_scene());
    files_ = fs::temp_directory_path() / ("skelnav-flythrough-test-" + std::to_string(getpid()));
    fs::create_directories(files_);
    write_volume(scene_->scan, files_ / "tube.nrrd");
    write_volume(scene_->region.to_scan_mask(), files_ / "tube_mask.nrrd");
    write_skeleton_json(scene_->skeleton, files_ / "tube.skel.json");
  }
  static void TearDownTestSuite() {
    scene_.reset();
    std::error_code ignored;
    fs::remove_all(files_, ignored);
  }
  static const Scene& scene() { return *scene_; }
  // The scan, its region and its skeleton as CLI arguments.
  static std::string inputs() {
    return (files_ / "tube.nrrd").string() + " --mask " + (files_ / "tube_mask.nrrd").string() + " --skeleton " +
           (files_ / "tube.skel.json").string();
  }

 private:
  static std::unique_ptr<Scene> scene_;
  static fs::path files_;
};

std::unique_ptr<Scene> Flythrough::scene_;
fs::path Flythrough::files_;

// Frame settings of the CLI tests: small frames, fast flight, few frames (~30 per direction).
constexpr double kFps = 10, kSpeed = 40;
constexpr int kWidth = 64, kHeight = 48;

CameraParams cli_params() {
  CameraParams p;
  p.fly_speed_mm_s = kSpeed;
  return p;
}

std::vector<fs::path> frame_files(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

int differing_pixels(const Image& a, const Image& b) {
  int n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) n += !(a.at(x, y) == b.at(x, y));
  return n;
}

// ---- 2. Library --------------------------------------------------------------------------------

TEST_F(Flythrough, FlightPathCoversTheTube) {
  const FlightPath& path = scene().path;
  // The centerline runs between the round ends: about the arc (94 mm) plus up to a radius at each end.
  EXPECT_GT(path.length_mm(), std::numbers::pi * kBend - 2);
  // (The voxel path wiggles around the circle: allow 5% more.)
  EXPECT_LT(path.length_mm(), (std::numbers::pi * kBend + 2 * kRadius) * 1.05);
  const auto [lo, hi] = std::minmax_element(path.dfs_mm.begin(), path.dfs_mm.end());
  EXPECT_NEAR(*lo, 0.0, 1.0);
  EXPECT_NEAR(*hi - *lo, path.length_mm(), 0.1 * path.length_mm());
}

TEST_F(Flythrough, FramesAdvanceAlongThePathInsideTheRegion) {
  const Scene& s = scene();
  const double fps = 12;
  const auto [lo, hi] = std::minmax_element(s.path.dfs_mm.begin(), s.path.dfs_mm.end());
  const double margin = 0.5 * s.scan.geometry.min_spacing_mm();  // CameraParams' default safety margin
  for (FlyDirection d : {FlyDirection::antegrade, FlyDirection::retrograde}) {
    const std::vector<CameraFrame> frames = fly_through_frames(s.region, s.dfb_mm, s.path, d, fps);
    ASSERT_GT(frames.size(), 10u);
    const bool ante = d == FlyDirection::antegrade;
    SCOPED_TRACE(std::string(fly_direction_name(d)));
    // Starts at one end of the path and ends at the other.
    EXPECT_NEAR(frames.front().dfs_mm, ante ? *lo : *hi, 3.0);
    EXPECT_NEAR(frames.back().dfs_mm, ante ? *hi : *lo, 3.0);
    for (size_t i = 0; i < frames.size(); ++i) {
      const CameraFrame& f = frames[i];
      EXPECT_NEAR(f.t_s, i / fps, 1e-9) << i;
      // Inside the region, never closer to the wall than the safety margin.
      const Vec3 ijk = s.scan.geometry.mm_to_index(f.pose.position_mm);
      const Index3 nearest{std::llround(ijk.x), std::llround(ijk.y), std::llround(ijk.z)};
      EXPECT_GE(s.region.region_index_scan_ijk(nearest), 0) << "frame " << i << " outside the region";
      EXPECT_GE(f.dfb_mm, margin - 1e-6) << i;
      EXPECT_NEAR(norm(f.pose.view), 1.0, 1e-6);
      if (i == 0) continue;
      const double step = f.dfs_mm - frames[i - 1].dfs_mm;
      if (ante) {
        EXPECT_GE(step, -1e-6) << "antegrade DFS decreased at frame " << i;
      } else {
        EXPECT_LE(step, 1e-6) << "retrograde DFS increased at frame " << i;
      }
      // Never faster than the flight speed (20 mm/s default) by more than a voxel-scale path wiggle.
      EXPECT_LE(std::abs(step), CameraParams{}.fly_speed_mm_s / fps * 1.3 + 0.5) << i;
      // The view looks along the flight: moving it forward changes DFS the right way.
      const double ahead = s.path.dfs_at(s.path.nearest_arc_mm(f.pose.position_mm + f.pose.view * 5.0));
      if (i > 5 && i + 5 < frames.size()) {
        EXPECT_EQ(ahead > f.dfs_mm, ante) << "frame " << i << " looks backwards";
      }
    }
  }
}

TEST_F(Flythrough, BothIsAntegradeThenRetrograde) {
  const Scene& s = scene();
  const double fps = 8;
  const auto a = fly_through_frames(s.region, s.dfb_mm, s.path, FlyDirection::antegrade, fps);
  const auto r = fly_through_frames(s.region, s.dfb_mm, s.path, FlyDirection::retrograde, fps);
  const auto b = fly_through_frames(s.region, s.dfb_mm, s.path, FlyDirection::both, fps);
  ASSERT_EQ(b.size(), a.size() + r.size());
  for (size_t i = 0; i < b.size(); ++i) {
    const CameraFrame& expected = i < a.size() ? a[i] : r[i - a.size()];
    EXPECT_EQ(b[i].pose.position_mm, expected.pose.position_mm) << i;
    EXPECT_DOUBLE_EQ(b[i].dfs_mm, expected.dfs_mm) << i;
    EXPECT_NEAR(b[i].t_s, i / fps, 1e-9) << "times continue across the turn, frame " << i;
  }
  // Deterministic.
  const auto again = fly_through_frames(s.region, s.dfb_mm, s.path, FlyDirection::both, fps);
  ASSERT_EQ(again.size(), b.size());
  for (size_t i = 0; i < b.size(); ++i) EXPECT_EQ(again[i].pose.view, b[i].pose.view);
}

TEST_F(Flythrough, PoseAtDfsLooksTheRightWay) {
  const FlightPath& path = scene().path;
  const auto [lo, hi] = std::minmax_element(path.dfs_mm.begin(), path.dfs_mm.end());
  for (double dfs : {*lo + 10, (*lo + *hi) / 2, *hi - 10}) {
    for (FlyDirection d : {FlyDirection::antegrade, FlyDirection::retrograde}) {
      const CameraPose pose = pose_at_dfs(path, dfs, d, 75.0);
      EXPECT_EQ(pose.fov_deg, 75.0);
      EXPECT_NEAR(path.dfs_at(path.nearest_arc_mm(pose.position_mm)), dfs, path.step_mm + 0.5);
      EXPECT_NEAR(norm(pose.view), 1.0, 1e-9);
      EXPECT_NEAR(dot(pose.view, pose.up), 0.0, 1e-9);
      const double ahead = path.dfs_at(path.nearest_arc_mm(pose.position_mm + pose.view * 5.0));
      EXPECT_EQ(ahead > dfs, d == FlyDirection::antegrade) << fly_direction_name(d) << " at " << dfs;
      // Level: up is the vertical (0, -1, 0) made orthogonal to the view (the view is never vertical here).
      const Vec3 vertical{0, -1, 0};
      const Vec3 level = normalized(vertical - pose.view * dot(vertical, pose.view));
      EXPECT_NEAR(distance(pose.up, level), 0.0, 1e-9);
    }
  }
  EXPECT_THROW(pose_at_dfs(path, *hi + 5, FlyDirection::antegrade, 90), InputError);
  EXPECT_THROW(pose_at_dfs(path, *lo - 5, FlyDirection::antegrade, 90), InputError);
  EXPECT_THROW(pose_at_dfs(path, std::nan(""), FlyDirection::antegrade, 90), InputError);
  EXPECT_THROW(pose_at_dfs(FlightPath{}, 0, FlyDirection::antegrade, 90), InputError);
}

TEST_F(Flythrough, ArgumentErrors) {
  const Scene& s = scene();
  for (double fps : {0.0, -1.0, 1001.0, std::nan("")})
    EXPECT_THROW(fly_through_frames(s.region, s.dfb_mm, s.path, FlyDirection::antegrade, fps), InputError) << fps;
  EXPECT_THROW(fly_through_frames(s.region, s.dfb_mm, FlightPath{}, FlyDirection::antegrade, 10), InputError);
  // A speed that is not a positive number, or so low that the flight would need more than a
  // million frames (held in memory), is refused before simulating.
  for (double speed : {0.0, std::nan(""), 1e-9}) {
    CameraParams slow;
    slow.fly_speed_mm_s = speed;
    EXPECT_THROW(fly_through_frames(s.region, s.dfb_mm, s.path, FlyDirection::antegrade, 10, slow), InputError)
        << speed;
  }
  for (FlyDirection d : {FlyDirection::antegrade, FlyDirection::retrograde, FlyDirection::both})
    EXPECT_EQ(parse_fly_direction(fly_direction_name(d)), d);
  EXPECT_THROW(parse_fly_direction("sideways"), InputError);
  EXPECT_EQ(path_direction_of(FlyDirection::antegrade), PathDirection::away_from_source);
  EXPECT_EQ(path_direction_of(FlyDirection::retrograde), PathDirection::toward_source);
  Skeleton empty;
  empty.volume = s.scan.geometry;
  EXPECT_THROW(centerline_flight_path(empty, s.region, s.dfb_mm), InputError);
  Skeleton other = s.skeleton;
  other.volume.spacing_mm = {2, 2, 2};
  EXPECT_THROW(centerline_flight_path(other, s.region, s.dfb_mm), InputError);
}

// ---- 3. CLI, PNG frames ------------------------------------------------------------------------

std::string cli_settings() {
  char text[160];
  std::snprintf(text, sizeof text, "--fps %g --speed %g --size %dx%d", kFps, kSpeed, kWidth, kHeight);
  return text;
}

TEST_F(Flythrough, CliPngFramesMatchTheFlight) {
  const fs::path dir = testing::scratch_dir();
  const Scene& s = scene();
  const auto r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " -o " + (dir / "frames").string());
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const std::vector<fs::path> files = frame_files(dir / "frames");
  const std::vector<CameraFrame> flight =
      fly_through_frames(s.region, s.dfb_mm, s.path, FlyDirection::antegrade, kFps, cli_params());

  // Count: the tool's own summary, the library's flight, and physics. The flight covers the
  // path at kSpeed after a speed ramp (time constant 0.3 s) and stops at the end, so it lasts
  // length / speed plus under a second: frames = duration * fps + 1.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex("flight path ([0-9]+) mm, ([0-9]+) frames"))) << r.output;
  const int printed_length = std::stoi(m[1]), printed_frames = std::stoi(m[2]);
  EXPECT_EQ(printed_length, static_cast<int>(s.path.length_mm()));
  EXPECT_EQ(printed_frames, static_cast<int>(files.size()));
  EXPECT_EQ(files.size(), flight.size());
  const double cruise_frames = s.path.length_mm() / kSpeed * kFps;
  EXPECT_GE(static_cast<double>(files.size()), cruise_frames) << "faster than --speed?";
  EXPECT_LE(static_cast<double>(files.size()), cruise_frames + 1.0 * kFps + 1) << "length " << s.path.length_mm();
  std::printf("[ flythrough ] path %.1f mm at %g mm/s, %g fps: %zu frames (cruise alone: %.1f)\n",
              s.path.length_mm(), kSpeed, kFps, files.size(), cruise_frames);

  // Names frame_00000.png ... contiguous; each the requested size and not blank.
  std::vector<Image> frames;
  for (size_t i = 0; i < files.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05zu.png", i);
    ASSERT_EQ(files[i].filename().string(), name);
    frames.push_back(read_png(files[i]));
    const Image& f = frames.back();
    ASSERT_EQ(f.width, kWidth);
    ASSERT_EQ(f.height, kHeight);
    int lit = 0;
    double lo = 255, hi = 0;
    for (int y = 0; y < f.height; ++y)
      for (int x = 0; x < f.width; ++x) {
        const Rgba8 c = f.at(x, y);
        const double lum = 0.299 * c.r + 0.587 * c.g + 0.114 * c.b;
        lit += lum > 20;
        lo = std::min(lo, lum);
        hi = std::max(hi, lum);
      }
    EXPECT_GT(lit, kWidth * kHeight * 8 / 10) << name << " is mostly black";
    EXPECT_GT(hi - lo, 40) << name << " is flat";
  }
  // Consecutive frames differ (the camera moves; it may only come to rest in the last frame).
  for (size_t i = 1; i + 1 < frames.size(); ++i)
    EXPECT_GT(differing_pixels(frames[i - 1], frames[i]), 0) << "frames " << i - 1 << " and " << i << " are identical";

  // The caption. At 64x48 "DFS x.x MM" (66 pixels wide) does not fit: left out, the frames
  // equal those of --no-caption. At 128x96 the same flight with and without --no-caption
  // differs exactly by the caption drawn by draw_text at (4, 4) in white (scale 1 below 512
  // px), the DFS of the library's frame.
  const auto bare = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " --no-caption -q -o " +
                                     (dir / "bare").string());
  ASSERT_EQ(bare.exit_status, 0) << bare.output;
  const std::vector<fs::path> bare_files = frame_files(dir / "bare");
  ASSERT_EQ(bare_files.size(), files.size());
  for (size_t i = 0; i < files.size(); ++i)
    EXPECT_EQ(differing_pixels(read_png(bare_files[i]), frames[i]), 0) << "a caption cut off in frame " << i;
  char roomy[160];
  std::snprintf(roomy, sizeof roomy, "--fps %g --speed %g --size 128x96", kFps, kSpeed);
  for (const char* run : {"captioned", "bare128"}) {
    const auto r128 = testing::run_cli("flythrough " + inputs() + " " + roomy + " -q" +
                                       (std::string(run) == "bare128" ? " --no-caption" : "") + " -o " +
                                       (dir / run).string());
    ASSERT_EQ(r128.exit_status, 0) << r128.output;
  }
  const std::vector<fs::path> captioned = frame_files(dir / "captioned"), bare128 = frame_files(dir / "bare128");
  ASSERT_EQ(captioned.size(), files.size());
  ASSERT_EQ(bare128.size(), files.size());
  for (size_t i = 0; i < files.size(); i += std::max<size_t>(1, files.size() / 6)) {
    Image expected = read_png(bare128[i]);
    const Image with_caption = read_png(captioned[i]);
    EXPECT_GT(differing_pixels(expected, with_caption), 20) << "no caption in frame " << i;
    char caption[64];
    std::snprintf(caption, sizeof caption, "DFS %.1f MM", flight[i].dfs_mm);
    draw_text(expected, 4, 4, caption, {255, 255, 255, 255}, 1);
    EXPECT_EQ(differing_pixels(expected, with_caption), 0) << "frame " << i << " should carry '" << caption << "'";
  }
}

TEST_F(Flythrough, CliBothDirectionsGiveTwiceTheFrames) {
  const fs::path dir = testing::scratch_dir();
  const Scene& s = scene();
  auto r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() +
                            " --direction retrograde --no-overlay -q -o " + (dir / "retro").string());
  ASSERT_EQ(r.exit_status, 0) << r.output;
  r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " --direction both --no-overlay -q -o " +
                       (dir / "both").string());
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const auto retro = frame_files(dir / "retro"), both = frame_files(dir / "both");
  const size_t ante = fly_through_frames(s.region, s.dfb_mm, s.path, FlyDirection::antegrade, kFps, cli_params()).size();
  EXPECT_EQ(both.size(), ante + retro.size());
  EXPECT_NEAR(static_cast<double>(both.size()), 2.0 * retro.size(), 3.0);
  // The second half of `both` is the retrograde flight, frame for frame.
  ASSERT_GE(both.size(), retro.size());
  for (size_t i = 0; i < retro.size(); i += 7)
    EXPECT_EQ(read_png(both[ante + i]).rgba, read_png(retro[i]).rgba) << i;
}

// ---- 4. CLI, MP4 -------------------------------------------------------------------------------

bool on_path(const std::string& tool) {
  return std::system(("command -v " + tool + " > /dev/null 2>&1").c_str()) == 0;
}

TEST_F(Flythrough, CliMp4HasTheFramesAndSize) {
  if (!on_path("ffmpeg")) GTEST_SKIP() << "ffmpeg is not on PATH: the CLI writes PNG frames instead (tested above)";
  const fs::path dir = testing::scratch_dir();
  const Scene& s = scene();
  const fs::path movie = dir / "movie.mp4";
  const auto r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " -q -o " + movie.string());
  ASSERT_EQ(r.exit_status, 0) << r.output;
  ASSERT_TRUE(fs::exists(movie));
  EXPECT_GT(fs::file_size(movie), 1000u);
  EXPECT_FALSE(fs::exists(dir / "movie_frames"));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  if (!on_path("ffprobe")) GTEST_SKIP() << "ffprobe is not on PATH: frame count and size not checked";
  const size_t expected = fly_through_frames(s.region, s.dfb_mm, s.path, FlyDirection::antegrade, kFps, cli_params()).size();
  const std::string probe = "ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                            "stream=width,height,nb_read_frames -of csv=p=0 '" + movie.string() + "'";
  FILE* pipe = popen(probe.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char line[256] = {};
  const bool got = std::fgets(line, sizeof line, pipe) != nullptr;
  pclose(pipe);
  ASSERT_TRUE(got) << probe;
  int w = 0, h = 0, n = 0;
  ASSERT_EQ(std::sscanf(line, "%d,%d,%d", &w, &h, &n), 3) << line;
  EXPECT_EQ(w, kWidth);
  EXPECT_EQ(h, kHeight);
  EXPECT_EQ(n, static_cast<int>(expected));
}

// ---- 5. CLI, bad input and existing outputs ----------------------------------------------------

TEST_F(Flythrough, CliBadInputExitsWithStatus2AndWritesNothing) {
  const fs::path dir = testing::scratch_dir();
  struct Case {
    std::string args, message;
  };
  const std::string good = inputs();
  const std::vector<Case> cases = {
      {(dir / "missing.nrrd").string() + " --mask " + (dir / "missing_mask.nrrd").string(), "missing.nrrd"},
      {good + " --size 0x48", "--size"},
      {good + " --size 64", "--size"},
      {good + " --size 64x48x2", "--size"},
      {good + " --size wide", "--size"},
      {good + " --size 99999x48", "--size"},
      {good + " --fps 0", "--fps"},
      {good + " --fps -5", "--fps"},
      {good + " --fps fast", "--fps"},
      {good + " --fps 1000", "--fps"},
      {good + " --direction sideways", "--direction"},
      {good + " --speed nan", "--speed"},
      {good + " --fov nan", "--fov"},
  };
  int n = 0;
  for (const Case& c : cases) {
    for (const char* ext : {"", ".mp4"}) {
      const fs::path out = dir / ("out" + std::to_string(n++) + ext);
      const auto r = testing::run_cli("flythrough " + c.args + " -o " + out.string());
      EXPECT_EQ(r.exit_status, 2) << c.args << ": " << r.output;
      EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << ": " << r.output;
      EXPECT_FALSE(fs::exists(out)) << c.args;
      EXPECT_FALSE(fs::exists(out.string().substr(0, out.string().size() - std::string(ext).size()) + "_frames"));
    }
  }
  // A name with an extension other than .mp4 would silently become a folder of PNG frames.
  for (const char* name : {"movie.mkv", "movie.MP4", "frame.png"}) {
    const auto r = testing::run_cli("flythrough " + good + " " + cli_settings() + " -o " + (dir / name).string());
    EXPECT_EQ(r.exit_status, 2) << name << ": " << r.output;
    EXPECT_NE(r.output.find("give NAME.mp4"), std::string::npos) << r.output;
  }
  // Nothing at all was written into the folder.
  EXPECT_TRUE(fs::is_empty(dir)) << "left behind: " << frame_files(dir).front();
}

// The commands that navigate one region refuse --all-components (it used to be ignored) and
// say how to choose a component.
TEST_F(Flythrough, CliNavigationCommandsRefuseAllComponents) {
  const fs::path dir = testing::scratch_dir();
  const std::string good = inputs() + " --all-components";
  const std::vector<std::string> commands = {
      "flythrough " + good + " " + cli_settings() + " -o " + (dir / "frames").string(),
      "render " + good + " --at-dfs 20 -o " + (dir / "frame.png").string(),
      "coverage " + good + " -o " + (dir / "coverage.json").string(),
      "navigate " + good + " --auto -o " + (dir / "poses.json").string(),
  };
  for (const std::string& c : commands) {
    const auto r = testing::run_cli(c);
    EXPECT_EQ(r.exit_status, 2) << c << ": " << r.output;
    EXPECT_NE(r.output.find("--all-components does not apply"), std::string::npos) << c << ": " << r.output;
    EXPECT_NE(r.output.find("--label N"), std::string::npos) << c << ": " << r.output;
  }
  EXPECT_TRUE(fs::is_empty(dir)) << "left behind: " << frame_files(dir).front();
}

// --force into a folder of an earlier, longer run: none of its frames stay behind (they would
// be encoded with the new ones as one movie), and the folder's other files are left alone.
TEST_F(Flythrough, CliForceReplacesEveryFrameOfAnEarlierRun) {
  const fs::path dir = testing::scratch_dir(), frames = dir / "frames";
  auto r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " --direction both -q -o " +
                            frames.string());
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const size_t both = frame_files(frames).size();
  std::ofstream(frames / "notes.txt") << "the user's own file";
  // (Named with a trailing slash this time: the same folder.)
  r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " --force -q -o " + frames.string() + "/");
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const std::vector<fs::path> left = frame_files(frames);
  ASSERT_EQ(left.size(), both / 2 + 1) << "antegrade frames and notes.txt";
  EXPECT_EQ(left.back().filename(), "notes.txt");
  char last[32];
  std::snprintf(last, sizeof last, "frame_%05zu.png", both / 2 - 1);
  EXPECT_EQ(left[left.size() - 2].filename(), last);
  EXPECT_EQ(frame_files(dir).size(), 1u) << "no staging folder left: " << frame_files(dir).back();
}

// SIGINT or SIGTERM during the frames: exit status 130, and neither the movie, nor the frames
// folder, nor a temporary file or folder is left.
TEST_F(Flythrough, CliCancelledBySignalLeavesNoPartialOutput) {
  const fs::path dir = testing::scratch_dir();
  // Many large frames: the run lasts far longer than the signal's delay.
  const std::string slow = inputs() + " --size 384x384 --fps 30 --speed 2 --quality every-pixel";
  for (const char* signal_name : {"INT", "TERM"}) {
    for (const char* out : {"frames", "movie.mp4"}) {
      SCOPED_TRACE(std::string(signal_name) + " " + out);
      const auto r = testing::run_cli_signalled("flythrough " + slow + " -o " + (dir / out).string(), signal_name, 1.0);
      EXPECT_EQ(r.exit_status, 130) << r.output;
      EXPECT_NE(r.output.find("cancelled"), std::string::npos) << r.output;
      EXPECT_TRUE(fs::is_empty(dir)) << "left behind: " << frame_files(dir).front();
    }
  }
}

TEST_F(Flythrough, CliOddSizeMp4IsRefusedBeforeAnyWork) {
  if (!on_path("ffmpeg")) GTEST_SKIP() << "ffmpeg is not on PATH (odd sizes are fine for PNG frames)";
  const fs::path dir = testing::scratch_dir();
  const auto r = testing::run_cli("flythrough " + inputs() + " --fps 10 --speed 40 --size 63x48 -q -o " +
                                  (dir / "odd.mp4").string());
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("even"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_empty(dir)) << "left behind: " << frame_files(dir).front();
}

// An encoder that fails early (here a fake `ffmpeg` first on PATH that writes a partial file
// and exits) must give exit status 2 and leave no file, not kill the CLI with SIGPIPE.
TEST_F(Flythrough, CliFailingEncoderLeavesNoPartialMovie) {
  const fs::path dir = testing::scratch_dir();
  const fs::path bin = dir / "bin", out = dir / "out";
  fs::create_directories(bin);
  fs::create_directories(out);
  std::ofstream(bin / "ffmpeg") << "#!/bin/sh\nfor a; do last=\"$a\"; done\necho partial > \"$last\"\n"
                                   "echo 'fake ffmpeg: giving up' >&2\nexit 1\n";
  fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
  const char* old_path = std::getenv("PATH");
  const std::string saved = old_path ? old_path : "/usr/bin:/bin";
  setenv("PATH", (bin.string() + ":" + saved).c_str(), 1);
  const auto r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " -q -o " + (out / "movie.mp4").string());
  setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("ffmpeg failed"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_empty(out)) << "left behind: " << frame_files(out).front();
}

TEST_F(Flythrough, CliDoesNotOverwriteWithoutForce) {
  const fs::path dir = testing::scratch_dir();
  // A folder holding frames.
  const fs::path frames = dir / "frames";
  fs::create_directories(frames);
  std::ofstream(frames / "frame_00000.png") << "not a png";
  auto r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " -q -o " + frames.string());
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  EXPECT_EQ(frame_files(frames).size(), 1u);
  EXPECT_EQ(fs::file_size(frames / "frame_00000.png"), 9u);
  r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " --force -q -o " + frames.string());
  EXPECT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(read_png(frames / "frame_00000.png").width, kWidth);
  // A movie file (checked before any work, with or without ffmpeg).
  const fs::path movie = dir / "movie.mp4";
  std::ofstream(movie) << "old movie";
  r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " -q -o " + movie.string());
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("already exists"), std::string::npos) << r.output;
  std::ifstream in(movie);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "old movie");
  // A file where the frames folder should go.
  std::ofstream(dir / "notafolder") << "x";
  r = testing::run_cli("flythrough " + inputs() + " " + cli_settings() + " -q -o " + (dir / "notafolder").string());
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("not a folder"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace skelnav
