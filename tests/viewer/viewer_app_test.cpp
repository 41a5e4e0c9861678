// skelnav-view for real: the binary under Xvfb with Mesa's software OpenGL (llvmpipe),
// driven by input scripts. Checks that it starts on the colon phantom and on the real chest
// CT, that scripted input moves the camera exactly as the camera model says, and that the
// screenshot shows the scene (not blank, not garbage). Skips when Xvfb is not installed.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "skelnav/io/png_io.hpp"
#include "skelnav/io/skeleton_json.hpp"
#include "testing/test_support.hpp"
#include "viewer/viewer_fixtures.hpp"
#include "slices.hpp"
#include "skelnav/io/image_io.hpp"

extern char** environ;

namespace skelnav::viewer {
namespace {

namespace fs = std::filesystem;

std::string find_xvfb() {
  for (const char* p : {"/usr/bin/Xvfb", "/usr/local/bin/Xvfb"})
    if (fs::exists(p)) return p;
  return "";
}

/// An Xvfb server on a free display number, killed when the object dies.
class Xvfb {
 public:
  Xvfb() {
    const std::string exe = find_xvfb();
    if (exe.empty()) return;
    for (int attempt = 0; attempt < 40 && pid_ <= 0; ++attempt) {
      const int n = 100 + static_cast<int>((getpid() + attempt * 7) % 400);
      if (fs::exists("/tmp/.X" + std::to_string(n) + "-lock") || fs::exists("/tmp/.X11-unix/X" + std::to_string(n)))
        continue;
      const std::string display = ":" + std::to_string(n);
      std::vector<std::string> args{exe, display, "-screen", "0", "1280x800x24", "-nolisten", "tcp", "-noreset"};
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      posix_spawn_file_actions_t actions;
      posix_spawn_file_actions_init(&actions);
      posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
      posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
      pid_t pid = 0;
      const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
      posix_spawn_file_actions_destroy(&actions);
      if (rc != 0) continue;
      // Ready when its socket appears; gone when it lost the race for the number.
      bool ready = false;
      for (int i = 0; i < 200 && !ready; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        int status = 0;
        if (waitpid(pid, &status, WNOHANG) == pid) break;
        ready = fs::exists("/tmp/.X11-unix/X" + std::to_string(n));
      }
      if (!ready) {
        kill(pid, SIGTERM);
        waitpid(pid, nullptr, 0);
        continue;
      }
      pid_ = pid;
      display_ = display;
    }
  }
  ~Xvfb() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      waitpid(pid_, nullptr, 0);
    }
  }
  Xvfb(const Xvfb&) = delete;
  Xvfb& operator=(const Xvfb&) = delete;
  bool running() const { return pid_ > 0; }
  const std::string& display() const { return display_; }

 private:
  pid_t pid_ = -1;
  std::string display_;
};

struct RunResult {
  int exit_status = -1;
  std::string output;
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

RunResult run_viewer(const Xvfb& x, const std::string& args) {
  const std::string command = "DISPLAY=" + x.display() + " LIBGL_ALWAYS_SOFTWARE=1 SDL_VIDEODRIVER=x11 " +
                              quote(SKELNAV_VIEWER) + " " + args + " 2>&1";
  RunResult r;
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) return r;
  std::array<char, 4096> buffer{};
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe.get())) > 0) r.output.append(buffer.data(), n);
  const int status = pclose(pipe.release());
  r.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// The scan and region options of a scene; with_source_side false leaves out --source-side (for a
// run given --skeleton, which refuses it).
std::string scene_args(const SceneOptions& o, bool with_source_side = true) {
  // --start end: the camera model's own start (initial_camera_state), which replay_camera runs.
  std::string a = quote(o.input) + " --start end";
  if (!o.region.mask_path.empty()) a += " --mask " + quote(o.region.mask_path);
  if (!o.region.threshold.empty()) a += " --threshold " + o.region.threshold + " --seed " + o.region.seed_ijk;
  if (!with_source_side) return a;
  a += o.source_side == SourceSide::kLowestSlice ? " --source-side lowest"
       : o.source_side == SourceSide::kHighestSlice ? " --source-side highest" : "";
  return a;
}

nlohmann::json read_json(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return nlohmann::json::parse(s.str());
}

Vec3 vec3(const nlohmann::json& a) { return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}; }

/// What a screenshot of the scene must look like, measured over a rectangle of it.
struct PictureStats {
  int distinct_colours = 0;      // after quantising each channel to 4 bits
  double mean_luma = 0, luma_stddev = 0;
  double largest_luma_bin = 0;   // fraction of pixels in the fullest of 16 luma bins
  double wall_fraction = 0;      // pixels that look like mucosa: lit, red over blue
};

PictureStats picture_stats(const PngPixels& img, int x0, int y0, int x1, int y1) {
  PictureStats s;
  std::set<int> colours;
  std::array<int64_t, 16> bins{};
  double sum = 0, sum2 = 0;
  int64_t n = 0, wall = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const uint8_t* p = img.rgba.data() + 4 * (static_cast<size_t>(y) * img.width + x);
      colours.insert((p[0] >> 4) << 8 | (p[1] >> 4) << 4 | (p[2] >> 4));
      const double luma = 0.299 * p[0] + 0.587 * p[1] + 0.114 * p[2];
      sum += luma;
      sum2 += luma * luma;
      ++bins[std::min(15, static_cast<int>(luma / 16))];
      wall += p[0] > 60 && p[0] > p[2] + 20 && p[0] >= p[1];
      ++n;
    }
  s.distinct_colours = static_cast<int>(colours.size());
  s.mean_luma = sum / n;
  s.luma_stddev = std::sqrt(std::max(0.0, sum2 / n - s.mean_luma * s.mean_luma));
  s.largest_luma_bin = static_cast<double>(*std::max_element(bins.begin(), bins.end())) / n;
  s.wall_fraction = static_cast<double>(wall) / n;
  return s;
}

void expect_scene_picture(const fs::path& png, int width, int height) {
  const PngPixels img = read_png_rgba8(png);
  ASSERT_EQ(img.width, width);
  ASSERT_EQ(img.height, height);
  // The whole window: panels, text, slices: many colours, not one flat tone.
  const PictureStats all = picture_stats(img, 0, 0, img.width, img.height);
  EXPECT_GT(all.distinct_colours, 200);
  EXPECT_GT(all.luma_stddev, 20);
  EXPECT_LT(all.largest_luma_bin, 0.8);
  // The endoscopic panel (the upper left, above the slices' row): a lit wall fills most of it.
  const PictureStats view = picture_stats(img, 0, 0, img.width * 6 / 10, img.height * 55 / 100);
  EXPECT_GT(view.wall_fraction, 0.3) << "the endoscopic view shows no wall-like pixels";
  EXPECT_GT(view.distinct_colours, 40);
  EXPECT_GT(view.mean_luma, 25);
  EXPECT_LT(view.mean_luma, 240);
  EXPECT_LT(view.largest_luma_bin, 0.9);
}

class ViewerApp : public ::testing::Test {
 protected:
  void SetUp() override {
    if (find_xvfb().empty()) GTEST_SKIP() << "Xvfb is not installed (Debian package xvfb); skipping the window tests";
    x_ = std::make_unique<Xvfb>();
    if (!x_->running()) GTEST_SKIP() << "could not start Xvfb on a free display";
  }
  std::unique_ptr<Xvfb> x_;
};

constexpr const char* kDriveScript = R"({"format": "skelnav-viewer-script", "version": 1, "fps": 30, "events": [
  {"frame": 0, "type": "mouse_down", "button": "left", "x": 0.3, "y": 0.2},
  {"frame": 30, "type": "mouse_up", "button": "left"},
  {"frame": 31, "type": "mark", "x": 0.0, "y": 0.0, "name": "ahead"}]})";

CameraInput drive_input(int f) {
  CameraInput in;
  in.forward = f < 30;
  in.cursor_x = f < 30 ? 0.3 : 0;
  in.cursor_y = f < 30 ? 0.2 : 0;
  return in;
}

TEST_F(ViewerApp, ColonPhantomScriptMovesTheCameraAsTheModelSaysAndShowsTheScene) {
  const fs::path dir = skelnav::testing::scratch_dir();
  std::ofstream(dir / "drive.json") << kDriveScript;
  const SceneOptions so = testing::colon_scene_options();
  const RunResult r = run_viewer(*x_, scene_args(so) + " --size 960x600 --render-size 320 --threads 2 --script " +
                                          quote((dir / "drive.json").string()) + " --frames 45 --screenshot " +
                                          quote((dir / "shot.png").string()) + " --state-out " +
                                          quote((dir / "state.json").string()) + " --findings-out " +
                                          quote((dir / "findings.json").string()));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_NE(r.output.find("OpenGL"), std::string::npos) << r.output;

  // The camera model, run directly on the same scene and input.
  const Scene scene = load_scene(so);
  const CameraState expected = testing::replay_camera(scene, 45, 1.0 / 30, drive_input);
  const nlohmann::json state = read_json(dir / "state.json");
  EXPECT_EQ(state["frame"], 45);
  EXPECT_EQ(state["mode"], "manual");
  EXPECT_EQ(vec3(state["position_mm"]), expected.position_mm);
  EXPECT_EQ(vec3(state["view"]), expected.view);
  const CameraState start = testing::replay_camera(scene, 0, 1.0 / 30, drive_input);
  EXPECT_GT(distance(start.position_mm, expected.position_mm), 5.0);

  const nlohmann::json findings = read_json(dir / "findings.json");
  ASSERT_EQ(findings["findings"].size(), 1u);
  EXPECT_EQ(findings["findings"][0]["name"], "ahead");
  expect_scene_picture(dir / "shot.png", 960, 600);
}

TEST_F(ViewerApp, DoubleClickFliesAutomaticallyTowardTheSource) {
  const fs::path dir = skelnav::testing::scratch_dir();
  std::ofstream(dir / "auto.json") << R"([{"frame": 0, "type": "double_click"}, {"frame": 0, "type": "mouse_up"},
    {"frame": 2, "type": "preset", "name": "biopsy"}])";
  const SceneOptions so = testing::colon_scene_options();
  const RunResult r = run_viewer(*x_, scene_args(so) + " --size 800x500 --render-size 200 --script " +
                                          quote((dir / "auto.json").string()) + " --frames 60 --state-out " +
                                          quote((dir / "state.json").string()));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const Scene scene = load_scene(so);
  const CameraState expected = testing::replay_camera(scene, 60, 1.0 / 30, [](int f) {
    CameraInput in;
    in.toggle_automatic = f == 0;
    return in;
  });
  const nlohmann::json state = read_json(dir / "state.json");
  EXPECT_EQ(state["mode"], "automatic");
  EXPECT_EQ(state["preset"], "biopsy");
  EXPECT_EQ(vec3(state["position_mm"]), expected.position_mm);
  EXPECT_LT(state["dfs_mm"].get<double>(), camera_dfs_mm(testing::replay_camera(scene, 0, 1, drive_input),
                                                         camera_world(scene)));
}

TEST_F(ViewerApp, RealChestCtAirway) {
  SKELNAV_REQUIRE_SHARED_DATA("lidc-idri-0314-chest-ct/dicom");
  const fs::path dir = skelnav::testing::scratch_dir();
  std::ofstream(dir / "drive.json") << kDriveScript;
  const SceneOptions so = testing::chest_airway_scene_options(skelnav::testing::shared_data("lidc-idri-0314-chest-ct/dicom"));
  const RunResult r = run_viewer(*x_, scene_args(so) + " --size 960x600 --render-size 320 --script " +
                                          quote((dir / "drive.json").string()) + " --frames 45 --screenshot " +
                                          quote((dir / "shot.png").string()) + " --state-out " +
                                          quote((dir / "state.json").string()));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const Scene scene = load_scene(so);
  const CameraState expected = testing::replay_camera(scene, 45, 1.0 / 30, drive_input);
  const nlohmann::json state = read_json(dir / "state.json");
  EXPECT_EQ(vec3(state["position_mm"]), expected.position_mm);
  EXPECT_GT(state["dfb_mm"].get<double>(), 0);
  expect_scene_picture(dir / "shot.png", 960, 600);
}

TEST_F(ViewerApp, InteractiveModeRunsFramesAndQuitsCleanlyOnSigterm) {
  const fs::path dir = skelnav::testing::scratch_dir();
  const SceneOptions so = testing::colon_scene_options();
  const std::string command = "DISPLAY=" + x_->display() + " LIBGL_ALWAYS_SOFTWARE=1 SDL_VIDEODRIVER=x11 exec " +
                              quote(SKELNAV_VIEWER) + " " + scene_args(so) + " --size 800x500 --render-size 160 > " +
                              quote((dir / "log.txt").string()) + " 2>&1";
  pid_t pid = 0;
  std::string sh_c = "-c";
  std::vector<char*> argv{const_cast<char*>("/bin/sh"), sh_c.data(), const_cast<char*>(command.c_str()), nullptr};
  ASSERT_EQ(posix_spawn(&pid, "/bin/sh", nullptr, nullptr, argv.data(), environ), 0);
  auto log_text = [&] {
    std::ifstream in(dir / "log.txt");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  // Loaded when the scene summary is printed; then let it run a few frames.
  bool loaded = false;
  for (int i = 0; i < 1200 && !loaded; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    loaded = log_text().find("skeleton:") != std::string::npos;
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) FAIL() << "the viewer exited early:\n" << log_text();
  }
  ASSERT_TRUE(loaded) << log_text();
  std::this_thread::sleep_for(std::chrono::seconds(3));
  kill(pid, SIGTERM);  // SDL turns it into SDL_QUIT: a clean exit
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status)) << log_text();
  EXPECT_EQ(WEXITSTATUS(status), 0) << log_text();
  const std::string text = log_text();
  const auto at = text.rfind("skelnav-view: ");
  ASSERT_NE(at, std::string::npos) << text;
  EXPECT_GT(std::atoi(text.c_str() + at + 14), 1) << text;  // "skelnav-view: N frames; ..."
}

TEST_F(ViewerApp, ReadsASkeletonFileAndRefusesOneOfAnotherGrid) {
  const fs::path dir = skelnav::testing::scratch_dir();
  const SceneOptions so = testing::colon_scene_options();
  Scene scene = load_scene(so);
  write_skeleton_json(scene.skeleton, dir / "colon.skel.json");
  std::ofstream(dir / "still.json") << R"([{"frame": 0, "type": "mouse_move", "x": 0, "y": 0}])";
  RunResult r = run_viewer(*x_, scene_args(so, false) + " --skeleton " + quote((dir / "colon.skel.json").string()) +
                                    " --size 800x500 --render-size 160 --script " + quote((dir / "still.json").string()) +
                                    " --frames 3 --state-out " + quote((dir / "state.json").string()));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const CameraState expected = testing::replay_camera(scene, 3, 1.0 / 30, [](int) { return CameraInput{}; });
  EXPECT_EQ(vec3(read_json(dir / "state.json")["position_mm"]), expected.position_mm);
  scene.skeleton.volume.spacing_mm.x *= 2;
  // (A skeleton of that grid: its points where its voxels are there.)
  for (SkeletonPath& p : scene.skeleton.paths)
    for (size_t i = 0; i < p.ijk.size(); ++i)
      p.xyz_mm[i] = scene.skeleton.volume.index_to_mm({double(p.ijk[i][0]), double(p.ijk[i][1]), double(p.ijk[i][2])});
  write_skeleton_json(scene.skeleton, dir / "other.skel.json");
  r = run_viewer(*x_, scene_args(so, false) + " --skeleton " + quote((dir / "other.skel.json").string()) + " --frames 1");
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("another grid"), std::string::npos) << r.output;
  // What shapes a computed skeleton cannot change a given one: refused, not ignored.
  for (const char* option : {" --source-side highest", " --levels 2"}) {
    r = run_viewer(*x_, scene_args(so, false) + " --skeleton " + quote((dir / "colon.skel.json").string()) + option +
                            " --frames 1");
    EXPECT_EQ(r.exit_status, 2) << option << r.output;
    EXPECT_NE(r.output.find("whose paths are fixed"), std::string::npos) << r.output;
  }
}

TEST_F(ViewerApp, BadInputExitsWithStatus2AndWritesNothing) {
  const fs::path dir = skelnav::testing::scratch_dir();
  RunResult r = run_viewer(*x_, quote((dir / "missing.nrrd").string()) + " --auto-lumen --frames 1 --screenshot " +
                                    quote((dir / "shot.png").string()));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("error"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "shot.png"));
  std::ofstream(dir / "exists.png") << "x";
  r = run_viewer(*x_, scene_args(testing::colon_scene_options()) + " --frames 1 --screenshot " +
                          quote((dir / "exists.png").string()));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;
  // The screenshot is a PNG whatever the name, so another name is refused.
  r = run_viewer(*x_, scene_args(testing::colon_scene_options()) + " --frames 1 --screenshot " +
                          quote((dir / "shot.jpg").string()));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("ending in .png"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "shot.jpg"));
  // --fps against a script with its own "fps", and the "file" preset without --transfer.
  std::ofstream(dir / "fps25.json") << R"({"format": "skelnav-viewer-script", "version": 1, "fps": 25, "events": []})";
  r = run_viewer(*x_, scene_args(testing::colon_scene_options()) + " --fps 10 --frames 1 --script " +
                          quote((dir / "fps25.json").string()));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("contradicts the script"), std::string::npos) << r.output;
  std::ofstream(dir / "file.json") << R"([{"frame": 0, "type": "preset", "name": "file"}])";
  r = run_viewer(*x_, scene_args(testing::colon_scene_options()) + " --frames 1 --script " +
                          quote((dir / "file.json").string()));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("no --transfer file"), std::string::npos) << r.output;
  // Events past --frames are refused, not dropped.
  std::ofstream(dir / "late.json") << R"([{"frame": 40, "type": "mark", "x": 0, "y": 0}])";
  r = run_viewer(*x_, scene_args(testing::colon_scene_options()) + " --frames 10 --script " +
                          quote((dir / "late.json").string()) + " --findings-out " + quote((dir / "f.json").string()));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("past the 10 frames of --frames"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "f.json"));
  std::ofstream(dir / "bad.json") << R"([{"type": "fly"}])";
  r = run_viewer(*x_, scene_args(testing::colon_scene_options()) + " --script " + quote((dir / "bad.json").string()));
  EXPECT_EQ(r.exit_status, 2) << r.output;
  EXPECT_NE(r.output.find("unknown event type"), std::string::npos) << r.output;
}


// --- the reading workflow through the binary (issue 26) ---------------------------------------

/// Pixels of a colour (each channel within 40) in a rectangle of a screenshot.
int64_t count_colour(const PngPixels& img, int r, int g, int b, int x0, int y0, int x1, int y1) {
  int64_t n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const uint8_t* p = img.rgba.data() + 4 * (static_cast<size_t>(y) * img.width + x);
      n += std::abs(p[0] - r) < 40 && std::abs(p[1] - g) < 40 && std::abs(p[2] - b) < 40;
    }
  return n;
}

TEST_F(ViewerApp, OpensAScanWithoutARegionShowingItsSlicesWithoutError) {
  const fs::path dir = skelnav::testing::scratch_dir();
  const RunResult r = run_viewer(*x_, quote(testing::colon_phantom_files().ct.string()) +
                                          " --size 960x600 --frames 2 --screenshot " + quote((dir / "shot.png").string()) +
                                          " --state-out " + quote((dir / "state.json").string()));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  EXPECT_EQ(r.output.find("error"), std::string::npos) << r.output;
  const nlohmann::json state = read_json(dir / "state.json");
  EXPECT_EQ(state["stage"], "no region");
  EXPECT_EQ(state["slice_index"].size(), 3u);
  const PngPixels img = read_png_rgba8(dir / "shot.png");
  const PictureStats all = picture_stats(img, 0, 0, img.width, img.height);
  EXPECT_GT(all.luma_stddev, 20);  // slices, not a flat window
  // The cross-hair (yellow) and the orientation labels (cyan) show on the slices.
  EXPECT_GT(count_colour(img, 255, 220, 0, 0, 0, img.width, img.height), 300);
  EXPECT_GT(count_colour(img, 120, 230, 255, 0, 0, img.width, img.height), 20);
}

TEST_F(ViewerApp, ASeedByScriptPutsTheCameraInsideTheRegionWithASkeleton) {
  const fs::path dir = skelnav::testing::scratch_dir();
  const Index3 q = testing::colon_seed();
  std::ofstream(dir / "seed.json") << "[{\"frame\": 0, \"type\": \"seed\", \"ijk\": [" << q[0] << ", " << q[1] << ", "
                                   << q[2] << "]}, {\"frame\": 1, \"type\": \"mark\", \"x\": 0.5, \"y\": 0}]";
  const RunResult r = run_viewer(*x_, quote(testing::colon_phantom_files().ct.string()) +
                                          " --size 960x600 --render-size 320 --script " + quote((dir / "seed.json").string()) +
                                          " --frames 3 --screenshot " + quote((dir / "shot.png").string()) +
                                          " --state-out " + quote((dir / "state.json").string()));
  ASSERT_EQ(r.exit_status, 0) << r.output;
  const nlohmann::json state = read_json(dir / "state.json");
  EXPECT_EQ(state["stage"], "flying");
  EXPECT_GT(state["skeleton_paths"].get<int>(), 0);
  EXPECT_GT(state["region_voxels"].get<int64_t>(), 10000);
  EXPECT_GT(state["dfb_mm"].get<double>(), 1.0);           // inside the region
  EXPECT_EQ(state["direction"], "away from source");       // the camera starts at the source
  EXPECT_LT(state["dfs_mm"].get<double>(), 5.0);
  EXPECT_EQ(state["findings"], 1);                         // a wall under the cursor: marked
  expect_scene_picture(dir / "shot.png", 960, 600);
}

TEST_F(ViewerApp, ASliceClickOnTheTracheaOfTheChestCtGivesTheSameRegionAsTheSeed) {
  SKELNAV_REQUIRE_SHARED_DATA("lidc-idri-0314-chest-ct/dicom");
  const fs::path dir = skelnav::testing::scratch_dir();
  const fs::path dicom = skelnav::testing::shared_data("lidc-idri-0314-chest-ct/dicom");
  const Index3 seed{240, 236, 260};  // docs/segmentation.md: the trachea
  const Geometry g = read_scan_geometry(dicom).geometry;
  // The axial slice through the seed (scrolled from the middle one), clicked at the seed's pixel.
  const SliceAxes a = slice_axes(g, SlicePlane::kAxial);
  const int64_t middle = std::llround((g.dims[a.fixed] - 1) / 2.0);
  const double col = a.flip_columns ? g.dims[a.column_axis] - 1 - seed[a.column_axis] : seed[a.column_axis];
  const double row = a.flip_rows ? g.dims[a.row_axis] - 1 - seed[a.row_axis] : seed[a.row_axis];
  const double x = (col + 0.5) / g.dims[a.column_axis] * 2 - 1, y = 1 - (row + 0.5) / g.dims[a.row_axis] * 2;
  std::ofstream(dir / "click.json") << "[{\"frame\": 0, \"type\": \"slice_scroll\", \"plane\": \"axial\", \"steps\": "
                                    << seed[a.fixed] - middle << "}, {\"frame\": 1, \"type\": \"slice_click\", "
                                    << "\"plane\": \"axial\", \"x\": " << x << ", \"y\": " << y << "}]";
  std::ofstream(dir / "seed.json") << "[{\"frame\": 0, \"type\": \"seed\", \"ijk\": [240, 236, 260]}]";
  nlohmann::json states[2];
  const char* scripts[2] = {"click.json", "seed.json"};
  for (int i = 0; i < 2; ++i) {
    const fs::path state = dir / ("state" + std::to_string(i) + ".json");
    const RunResult r = run_viewer(*x_, quote(dicom.string()) + " --size 800x500 --render-size 160 --script " +
                                            quote((dir / scripts[i]).string()) + " --frames 2 --state-out " +
                                            quote(state.string()));
    ASSERT_EQ(r.exit_status, 0) << r.output;
    states[i] = read_json(state);
    ASSERT_EQ(states[i]["stage"], "flying") << states[i].dump(2);
  }
  EXPECT_EQ(states[0]["region_voxels"], states[1]["region_voxels"]);
  EXPECT_EQ(states[0]["region"], states[1]["region"]);
  EXPECT_NE(states[0]["region"].get<std::string>().find("airway window"), std::string::npos) << states[0]["region"];
  EXPECT_GT(states[0]["skeleton_paths"].get<int>(), 3);     // a tree of bronchi
  // At the source, the top of the trachea (cut by the scan's top slice), looking down into it.
  EXPECT_GT(states[0]["dfb_mm"].get<double>(), 0.5);
  EXPECT_LT(states[0]["dfs_mm"].get<double>(), 5.0);
  EXPECT_LT(states[0]["view"][2].get<double>(), -0.7);      // LPS: -z is inferior
  EXPECT_EQ(states[0]["direction"], "away from source");
}

}  // namespace
}  // namespace skelnav::viewer
