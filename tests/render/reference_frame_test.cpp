// Reference frames: the renderer's look pinned by stored PNGs (tests/render/data/).
//   1. The scene: a curved analytic colon-like tube built here (no phantom generator, no
//      skeletonizer, so only a change of the renderer can change these pixels).
//   2. Comparison with a tolerance, and checks that the references are meaningful.
//   3. The tests: endoluminal, biopsy, endoluminal with the centerline overlay.
//
// WHEN TO REGENERATE: only after an intended change of the renderer's look (transfer function
// presets, shading, sampling, compositing, overlay drawing), once the new frames have been
// looked at and judged right. Run
//     SKELNAV_UPDATE_RENDER_REFERENCE=1 build/bin/tests_render --gtest_filter='ReferenceFrame.*'
// which rewrites tests/render/data/*.png in the source tree (the tests then report "skipped:
// wrote ..."), look at the PNGs, and commit them with the renderer change. A failure without
// an intended change of the look is a regression: do not regenerate to make it pass.
//
// Tolerance (per frame, RGB channels, 128x128): mean absolute difference <= 1.5 levels and at
// most 1% of the pixels (163) with a channel off by more than 32 levels. Small numerical
// changes of the ray caster (sample positions, refinement, float vs double) move edges by a
// fraction of a pixel and shift shading by a level or two: they pass. A changed preset, a
// missing wall, shading off, a shifted camera or a lost overlay line does not.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "skelnav/core/region.hpp"
#include "skelnav/core/volume.hpp"
#include "skelnav/distance/edt_region.hpp"
#include "skelnav/render/image.hpp"
#include "skelnav/render/render_frame.hpp"
#include "skelnav/render/transfer_function.hpp"
#include "skelnav/skeleton/skeleton.hpp"

#ifndef SKELNAV_RENDER_REFERENCE_DIR
#define SKELNAV_RENDER_REFERENCE_DIR ""
#endif

namespace skelnav {
namespace {

namespace fs = std::filesystem;

constexpr int kSize = 128;
constexpr double kMeanTolerance = 1.5;        // levels, mean over all RGB channel values
constexpr int kBadLevel = 32;                 // a pixel is "off" when a channel differs by more
constexpr double kBadPixelFraction = 0.01;    // at most this share of pixels may be off

// ---- 1. The scene ----------------------------------------------------------------------------
// Half a torus: the centerline is the circle of radius kBend in the z = 0 plane for angles
// phi in [0, pi] (rounded, closed ends beyond). Lumen radius 10 mm narrowed by haustra-like
// folds every 22 mm (to 7 mm), a 3.5 mm polyp on the floor, a 3 mm wall of 40 HU, fat
// (-100 HU) outside, and a contrast-filled vessel (250 HU, radius 2.5 mm) running under the
// floor (seen through the wall with the biopsy preset). Smooth 1 mm HU ramps at every
// interface; no noise. 105 x 67 x 31 voxels of 1 x 1 x 1.25 mm.

constexpr double kBend = 35.0;
constexpr double kPi = std::numbers::pi;

Vec3 centerline_point(double phi) { return {kBend * std::cos(phi), kBend * std::sin(phi), 0.0}; }

double lumen_radius(double phi) {
  const double s = kBend * phi;
  return 10.0 - 3.0 * std::pow(std::max(0.0, std::cos(2 * kPi * (s - 8.0) / 22.0)), 6);
}

double ramp(double t, double t0, double t1, double v0, double v1) {
  if (t <= t0) return v0;
  if (t >= t1) return v1;
  return v0 + (v1 - v0) * (t - t0) / (t1 - t0);
}

struct Scene {
  ScalarVolume scan;
  Region region;
  std::vector<float> dfb_mm;
  Skeleton skeleton;
};

Scene make_scene() {
  Geometry g;
  g.dims = {105, 67, 31};
  g.spacing_mm = {1.0, 1.0, 1.25};
  g.origin_mm = {-52.0, -14.0, -22.0};
  Scene s;
  s.scan = ScalarVolume(g, -100.0f);
  MaskVolume mask(g, 0);
  const double polyp_phi = 1.15, polyp_radius = 3.5;
  const Vec3 polyp_centre = centerline_point(polyp_phi) + Vec3{0, 0, -(lumen_radius(polyp_phi) - 0.5)};
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const Vec3 p = g.index_to_mm({static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)});
        double phi = std::atan2(p.y, p.x);
        if (phi < -kPi / 2) phi += 2 * kPi;
        phi = std::clamp(phi, 0.0, kPi);
        // Depth into the tissue (mm): negative in the lumen.
        const double t = std::max(distance(p, centerline_point(phi)) - lumen_radius(phi),
                                  polyp_radius - distance(p, polyp_centre));
        double hu = t < 3.0 ? ramp(t, -0.5, 0.5, -1000.0, 40.0) : ramp(t, 3.0, 4.0, 40.0, -100.0);
        const double vessel = std::hypot(std::hypot(p.x, p.y) - kBend, p.z + 15.0);
        if (vessel < 3.0) hu = std::max(hu, ramp(vessel, 2.0, 3.0, 250.0, -100.0));
        s.scan.at(i, j, k) = static_cast<float>(hu);
        mask.at(i, j, k) = t < 0 ? 1 : 0;
      }
  s.region = Region::from_mask(mask);
  s.dfb_mm = distance_from_boundary_mm(s.region);
  // The analytic centerline as a one-path skeleton, from the end E (phi = pi) to the source S.
  s.skeleton.volume = g;
  SkeletonPath path;
  const int n = 220;
  for (int m = 0; m <= n; ++m) {
    const double phi = kPi * (n - m) / n;
    const Vec3 xyz = centerline_point(phi);
    const Vec3 ijk = g.mm_to_index(xyz);
    path.ijk.push_back({std::llround(ijk.x), std::llround(ijk.y), std::llround(ijk.z)});
    path.xyz_mm.push_back(xyz);
    path.radius_mm.push_back(lumen_radius(phi));
    path.dfs_mm.push_back(kBend * phi);
  }
  s.skeleton.paths.push_back(path);
  return s;
}

// On the centerline 12 mm from the source end, looking at the centerline point 18 mm further
// (the tube bends left out of view; folds, the polyp and the far wall are in the frame).
CameraPose reference_pose() {
  const double phi0 = 12.0 / kBend;
  CameraPose pose;
  pose.position_mm = centerline_point(phi0);
  pose.view = normalized(centerline_point(phi0 + 18.0 / kBend) - pose.position_mm);
  pose.up = {0, 0, 1};
  pose.fov_deg = 90;
  return pose;
}

RenderOptions reference_options(TransferPreset preset, bool centerline) {
  RenderOptions o;
  o.width = kSize;
  o.height = kSize;
  o.quality = RenderQuality::full;
  o.transfer = preset_transfer_function(preset);
  o.draw_overlays = centerline;
  o.overlays.centerline = centerline;
  o.overlays.branches = false;
  o.overlays.caption.clear();
  return o;
}

// ---- 2. Comparison and meaningfulness --------------------------------------------------------

struct Difference {
  double mean_abs = 0;      // levels, over all RGB channel values
  int max_abs = 0;
  int bad_pixels = 0;       // pixels with a channel off by more than kBadLevel
};

Difference compare(const Image& a, const Image& b) {
  Difference d;
  int64_t sum = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const Rgba8 p = a.at(x, y), q = b.at(x, y);
      const int dr = std::abs(p.r - q.r), dg = std::abs(p.g - q.g), db = std::abs(p.b - q.b);
      sum += dr + dg + db;
      const int m = std::max({dr, dg, db});
      d.max_abs = std::max(d.max_abs, m);
      d.bad_pixels += m > kBadLevel;
    }
  d.mean_abs = static_cast<double>(sum) / (3.0 * a.width * a.height);
  return d;
}

double luminance(Rgba8 c) { return 0.299 * c.r + 0.587 * c.g + 0.114 * c.b; }

bool is_centerline_pixel(Rgba8 c) { return c == OverlayOptions{}.centerline_colour; }

// A reference worth comparing against: not blank, wall seen nearly everywhere, shading
// varying over the frame (near and far wall, folds), many distinct colours; the overlay
// reference shows the line, the others none of it.
void expect_meaningful(const Image& img, bool centerline, const std::string& what) {
  ASSERT_EQ(img.width, kSize) << what;
  ASSERT_EQ(img.height, kSize) << what;
  std::vector<double> lum;
  std::set<uint32_t> colours;
  int wall = 0, line = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgba8 c = img.at(x, y);
      lum.push_back(luminance(c));
      colours.insert(static_cast<uint32_t>(c.r) << 16 | static_cast<uint32_t>(c.g) << 8 | c.b);
      wall += c.r > 25 && c.r >= c.b;  // the presets' wall is pink-orange to red: red dominates
      line += is_centerline_pixel(c);
    }
  std::sort(lum.begin(), lum.end());
  const double p5 = lum[lum.size() / 20], p95 = lum[lum.size() * 19 / 20];
  const int n = img.width * img.height;
  std::printf("[ reference ] %s: wall %d of %d pixels, luminance 5%%..95%% %.0f..%.0f, %zu colours, %d line pixels\n",
              what.c_str(), wall, n, p5, p95, colours.size(), line);
  EXPECT_GT(wall, n * 9 / 10) << what << ": wall in only " << wall << " of " << n << " pixels";
  EXPECT_GT(p95 - p5, 40.0) << what << ": luminance 5%..95% spans only " << p5 << ".." << p95;
  EXPECT_GT(colours.size(), 500u) << what << ": only " << colours.size() << " distinct colours";
  if (centerline) {
    EXPECT_GT(line, 40) << what << ": the centerline overlay is missing";
  } else {
    EXPECT_LT(line, 3) << what << ": overlay colour in a frame without overlays";
  }
}

fs::path reference_dir() {
  const fs::path configured = SKELNAV_RENDER_REFERENCE_DIR;
  return configured.empty() ? fs::path(__FILE__).parent_path() / "data" : configured;
}

bool update_requested() {
  const char* v = std::getenv("SKELNAV_UPDATE_RENDER_REFERENCE");
  return v && std::string(v) == "1";
}

// The scene is built once for the suite (GoogleTest's shared resource idiom).
class ReferenceFrame : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { scene_ = std::make_unique<Scene>(make_scene()); }
  static void TearDownTestSuite() { scene_.reset(); }
  static const Scene& scene() { return *scene_; }
  void check_reference(const std::string& name, TransferPreset preset, bool centerline);

 private:
  static std::unique_ptr<Scene> scene_;
};

std::unique_ptr<Scene> ReferenceFrame::scene_;

// Renders, checks the fresh frame is meaningful, then either rewrites the reference (update
// mode) or compares with it.
void ReferenceFrame::check_reference(const std::string& name, TransferPreset preset, bool centerline) {
  const Scene& s = scene();
  const RenderScene rs{s.scan, s.region, s.dfb_mm, &s.skeleton};
  const FrameBuffers fb = render_frame_buffers(rs, reference_pose(), reference_options(preset, centerline));
  // Depth: every ray hits the (closed) tube; near walls ~10 mm away, the far wall several times farther.
  float near = std::numeric_limits<float>::infinity(), far = 0;
  int hits = 0;
  for (float d : fb.depth_mm)
    if (std::isfinite(d)) {
      ++hits;
      near = std::min(near, d);
      far = std::max(far, d);
    }
  if (preset == TransferPreset::endoluminal) {
    EXPECT_EQ(hits, kSize * kSize) << "rays missing the closed tube";
    EXPECT_GT(far, 3 * near) << "no lumen depth variation: depth " << near << " .. " << far << " mm";
  }
  expect_meaningful(fb.image, centerline, name + " (rendered now)");

  const fs::path file = reference_dir() / (name + ".png");
  if (update_requested()) {
    ASSERT_FALSE(::testing::Test::HasFailure()) << "not writing a reference that fails the checks above";
    fs::create_directories(file.parent_path());
    write_png(fb.image, file);
    std::printf("[ reference ] wrote %s\n", file.c_str());
    GTEST_SKIP() << "SKELNAV_UPDATE_RENDER_REFERENCE=1: wrote " << file.string() << " (look at it, then commit it)";
  }
  ASSERT_TRUE(fs::exists(file)) << "reference frame " << file << " is missing; create it with\n"
                                << "  SKELNAV_UPDATE_RENDER_REFERENCE=1 tests_render --gtest_filter='ReferenceFrame.*'\n"
                                << "then look at the PNG and commit it (tests/render/data/)";
  const Image ref = read_png(file);
  expect_meaningful(ref, centerline, name + " (stored reference)");
  ASSERT_EQ(ref.width, fb.image.width);
  ASSERT_EQ(ref.height, fb.image.height);
  const Difference d = compare(fb.image, ref);
  const int max_bad = static_cast<int>(kBadPixelFraction * kSize * kSize);
  std::printf("[ reference ] %s: mean |diff| %.3f levels, max %d, %d pixels off by > %d (limits %.1f, %d)\n",
              name.c_str(), d.mean_abs, d.max_abs, d.bad_pixels, kBadLevel, kMeanTolerance, max_bad);
  EXPECT_LE(d.mean_abs, kMeanTolerance) << name << ": mean absolute channel difference " << d.mean_abs
                                        << " levels (max " << d.max_abs << ")";
  EXPECT_LE(d.bad_pixels, max_bad) << name << ": " << d.bad_pixels << " pixels with a channel off by > " << kBadLevel
                                   << " levels (max difference " << d.max_abs << ")";
  if (::testing::Test::HasFailure()) {
    const fs::path actual = fs::temp_directory_path() / ("skelnav-" + name + "-actual.png");
    write_png(fb.image, actual);
    std::printf("[ reference ] the frame rendered now is in %s\n", actual.c_str());
  }
}

// ---- 3. The tests ----------------------------------------------------------------------------

TEST_F(ReferenceFrame, Endoluminal) { check_reference("tube_endoluminal_128", TransferPreset::endoluminal, false); }

TEST_F(ReferenceFrame, Biopsy) { check_reference("tube_biopsy_128", TransferPreset::biopsy, false); }

TEST_F(ReferenceFrame, EndoluminalWithCenterline) {
  check_reference("tube_endoluminal_centerline_128", TransferPreset::endoluminal, true);
}

// The overlay only adds line pixels: every pixel that differs from the frame without it is
// exactly the centerline colour (and they are many).
TEST_F(ReferenceFrame, CenterlineOverlayOnlyAddsLinePixels) {
  const Scene& s = scene();
  const RenderScene rs{s.scan, s.region, s.dfb_mm, &s.skeleton};
  const Image plain = render_frame(rs, reference_pose(), reference_options(TransferPreset::endoluminal, false));
  const Image lined = render_frame(rs, reference_pose(), reference_options(TransferPreset::endoluminal, true));
  int changed = 0, wrong = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x)
      if (!(plain.at(x, y) == lined.at(x, y))) {
        ++changed;
        wrong += !is_centerline_pixel(lined.at(x, y));
      }
  EXPECT_GT(changed, 40);
  EXPECT_EQ(wrong, 0);
}

}  // namespace
}  // namespace skelnav
