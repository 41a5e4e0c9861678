// airway_from_seed: the leak test on made-up curves; a phantom airway tube of noisy air
// (-960 +-40 HU, so a -950 window stripes it) in noisy lung parenchyma (-850 +-40 HU); the
// work counter; the errors; the chest CT's trachea seed (docs/segmentation.md).

#include "skelnav/segment/airway_region.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <iostream>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/io/image_io.hpp"
#include "skelnav/segment/fill_holes.hpp"
#include "testing/test_support.hpp"

namespace skelnav {
namespace {

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

// Integer noise in [-amplitude, amplitude] from the voxel index (splitmix64): the same
// volume on every platform.
float noise(int64_t index, int amplitude) {
  uint64_t z = static_cast<uint64_t>(index) * 0x9E3779B97F4A7C15ull + 0x1234567ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return static_cast<float>(static_cast<int64_t>(z % static_cast<uint64_t>(2 * amplitude + 1)) - amplitude);
}

// A straight airway tube along z (radius 6 voxels, centred at (20, 20)) through lung
// parenchyma; both noisy. No wall: the tube's air touches the parenchyma directly, the
// hardest case for a leak.
struct TubePhantom {
  ScalarVolume scan;
  double radius_vox = 6;
  bool in_tube(int64_t i, int64_t j) const {
    const double di = static_cast<double>(i) - 20, dj = static_cast<double>(j) - 20;
    return di * di + dj * dj <= radius_vox * radius_vox;
  }
};

TubePhantom tube_phantom(const Index3& dims = {40, 40, 32}) {
  Geometry g;
  g.dims = dims;
  g.spacing_mm = {0.8, 0.8, 1.0};
  TubePhantom p;
  p.scan = ScalarVolume(g, 0.0f);
  for (int64_t k = 0; k < dims[2]; ++k)
    for (int64_t j = 0; j < dims[1]; ++j)
      for (int64_t i = 0; i < dims[0]; ++i) {
        const int64_t l = g.linear_index(i, j, k);
        p.scan.voxels[static_cast<size_t>(l)] = (p.in_tube(i, j) ? -960.0f : -850.0f) + noise(l, 40);
      }
  return p;
}

// Region voxels inside and outside the tube, and the tube's voxels missing from the region.
struct TubeCount {
  int64_t tube = 0, missing = 0, outside = 0;
};
TubeCount count(const TubePhantom& p, const Region& region) {
  TubeCount c;
  const Geometry& g = p.scan.geometry;
  for (int64_t k = 0; k < g.dims[2]; ++k)
    for (int64_t j = 0; j < g.dims[1]; ++j)
      for (int64_t i = 0; i < g.dims[0]; ++i) {
        const bool in = region.region_index_scan_ijk({i, j, k}) >= 0;
        c.tube += p.in_tube(i, j);
        c.missing += !in && p.in_tube(i, j);
        c.outside += in && !p.in_tube(i, j);
      }
  return c;
}

TEST(AirwayFromSeed, NoisyTubeInParenchymaIsFoundWholeWithoutLeaking) {
  const TubePhantom p = tube_phantom();
  const ScalarVolume copy = p.scan;
  const AirwayResult r = airway_from_seed(p.scan, {.seed_ijk = {20, 20, 16}});
  EXPECT_EQ(p.scan.voxels, copy.voxels);  // input untouched
  ASSERT_EQ(r.segmentation.regions.size(), 1u);
  const TubeCount c = count(p, r.segmentation.regions[0]);
  EXPECT_EQ(c.missing, 0) << r.description;  // the whole tube, no hole
  EXPECT_EQ(c.outside, 0) << r.description;  // nothing of the parenchyma
  EXPECT_TRUE(r.leak.found);
  // The air reaches -920 HU, the parenchyma starts at -890: the window ends in between.
  EXPECT_GE(r.upper_hu, -920);
  EXPECT_LT(r.upper_hu, -888);
  EXPECT_EQ(r.lower_hu, -1024);
  EXPECT_NE(r.description.find("airway window -1024:"), std::string::npos) << r.description;
  EXPECT_NE(r.description.find("a leak"), std::string::npos) << r.description;
  // The curve is sampled every 4 HU, ascending, and never shrinks.
  for (size_t k = 1; k < r.curve.size(); ++k) {
    EXPECT_FLOAT_EQ(r.curve[k].upper_hu - r.curve[k - 1].upper_hu, 4.0f);
    EXPECT_GE(r.curve[k].voxels, r.curve[k - 1].voxels);
  }
  // The hand-picked window this replaces stripes the same tube: -950 HU misses much of its air.
  const Segmentation striped = region_from_seed(p.scan, {.lo = -1024, .hi = -950, .seed_ijk = {20, 20, 16}, .connectivity = 6});
  EXPECT_GT(count(p, striped.regions[0]).missing, c.tube / 4);
}

TEST(AirwayFromSeed, TheSameForASeedOnANoiseVoxelAndTwentySixConnectivity) {
  const TubePhantom p = tube_phantom();
  const AirwayResult a = airway_from_seed(p.scan, {.seed_ijk = {20, 20, 16}});
  // Another seed in the tube: the flood starts at its neighbourhood's darkest voxel.
  const AirwayResult b = airway_from_seed(p.scan, {.seed_ijk = {23, 18, 5}});
  EXPECT_EQ(a.upper_hu, b.upper_hu);
  EXPECT_EQ(a.segmentation.regions[0].box_indices(), b.segmentation.regions[0].box_indices());
  const AirwayResult c = airway_from_seed(p.scan, {.seed_ijk = {20, 20, 16}, .connectivity = 26});
  const TubeCount n = count(p, c.segmentation.regions[0]);
  EXPECT_EQ(n.missing, 0) << c.description;
  EXPECT_EQ(n.outside, 0) << c.description;
}

TEST(AirwayFromSeed, CostFollowsTheAirwayNotTheLungs) {
  // The same tube in 8x more parenchyma: the leak is cut short, so the work stays put.
  const TubePhantom small = tube_phantom({40, 40, 32});
  const TubePhantom large = tube_phantom({80, 80, 64});
  const AirwayResult a = airway_from_seed(small.scan, {.seed_ijk = {20, 20, 16}});
  const AirwayResult b = airway_from_seed(large.scan, {.seed_ijk = {20, 20, 16}});
  ASSERT_TRUE(b.leak.found);
  EXPECT_EQ(count(large, b.segmentation.regions[0]).outside, 0);
  // At most leak_factor x the region popped, each looking at its 6 neighbours (+ the seed).
  const double bound = 6.0 * (b.curve.back().voxels + 1) + 1;
  EXPECT_LE(static_cast<double>(b.segmentation.voxels_tested), bound);
  EXPECT_LT(static_cast<double>(b.segmentation.voxels_tested), 0.2 * static_cast<double>(large.scan.voxels.size()));
  EXPECT_TRUE(b.curve.back().lower_bound);  // stopped within the leaking step
  EXPECT_EQ(a.upper_hu, b.upper_hu);
}

// --- the leak test on made-up curves

std::vector<AirwayStep> curve_of(float first_hu, const std::vector<int64_t>& voxels) {
  std::vector<AirwayStep> c;
  for (size_t k = 0; k < voxels.size(); ++k) c.push_back({first_hu + 4.0f * static_cast<float>(k), voxels[k], false});
  return c;
}

TEST(FindAirwayLeak, AJumpAfterSettlingIsALeak) {
  // Filling (x30, x2) is not a leak; settled at step 3 (5%), a 10x jump at step 6.
  const auto c = curve_of(-1000, {10, 300, 600, 630, 650, 665, 6650, 9000});
  const AirwayLeak l = find_airway_leak(c, -1000, {});
  EXPECT_TRUE(l.found);
  EXPECT_EQ(l.settled_step, 3);
  EXPECT_EQ(l.leak_step, 6);
  EXPECT_EQ(l.chosen_step, 5);
}

TEST(FindAirwayLeak, TheScaleDoesNotMatter) {
  const std::vector<int64_t> v{10, 300, 600, 630, 650, 665, 6650, 9000};
  std::vector<int64_t> big;
  for (int64_t x : v) big.push_back(x * 1000);
  EXPECT_EQ(find_airway_leak(curve_of(-1000, big), -1000, {}).chosen_step, 5);
}

TEST(FindAirwayLeak, NoSettlingBelowTheFillLevel) {
  // A seed stuck on a few voxels (steps 1, 2 grow 0%) before the lumen fills: with the fill
  // level at -988 HU that early flat part does not count as settled, so the x50 is filling.
  const auto c = curve_of(-1000, {2, 2, 2, 100, 104, 108, 500});
  const AirwayLeak l = find_airway_leak(c, -988, {});
  EXPECT_EQ(l.settled_step, 4);
  EXPECT_TRUE(l.found);
  EXPECT_EQ(l.chosen_step, 5);
  // Without the fill level, the flat start would settle it and take the filling as the leak.
  EXPECT_EQ(find_airway_leak(c, -1000, {}).chosen_step, 2);
}

TEST(FindAirwayLeak, ASlowOnsetBelongsToTheLeak) {
  // Flat (0-1%), then 5%, 20%, 60%: 2x over three steps is a leak, and the window ends
  // before the 5% step.
  const auto c = curve_of(-960, {1000, 1005, 1010, 1012, 1062, 1275, 2040, 5000});
  const AirwayLeak l = find_airway_leak(c, -960, {});
  EXPECT_TRUE(l.found);
  EXPECT_EQ(l.leak_step, 6);
  EXPECT_EQ(l.base_step, 2);
  EXPECT_EQ(l.chosen_step, 3);
  // Spread over more than leak_window_steps, the same growth is not a leak.
  EXPECT_FALSE(find_airway_leak(c, -960, {.leak_factor = 3, .leak_window_steps = 1}).found);
}

TEST(FindAirwayLeak, NoLeakTakesTheLastStep) {
  const AirwayLeak l = find_airway_leak(curve_of(-1000, {100, 110, 115, 118}), -1000, {});
  EXPECT_FALSE(l.found);
  EXPECT_EQ(l.chosen_step, 3);
  EXPECT_EQ(find_airway_leak({}, -1000, {}).chosen_step, -1);
}

TEST(AirwayFromSeed, ErrorsSayWhatToDo) {
  const TubePhantom p = tube_phantom();
  std::string msg = message_of([&] { airway_from_seed(p.scan, {.seed_ijk = {40, 3, 3}}); });
  EXPECT_NE(msg.find("outside the volume"), std::string::npos) << msg;
  ScalarVolume tissue = p.scan;
  tissue.at(3, 3, 3) = 40;
  msg = message_of([&] { airway_from_seed(tissue, {.seed_ijk = {3, 3, 3}}); });
  EXPECT_NE(msg.find("40 HU"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not in air"), std::string::npos) << msg;
  msg = message_of([&] { airway_from_seed(p.scan, {.seed_ijk = {20, 20, 16}, .step_hu = 0}); });
  EXPECT_NE(msg.find("step"), std::string::npos) << msg;
  msg = message_of([&] { airway_from_seed(p.scan, {.seed_ijk = {20, 20, 16}, .connectivity = 18}); });
  EXPECT_NE(msg.find("connectivity"), std::string::npos) << msg;
}

TEST(AirwayFromSeed, NoLeakUpToTheCapIsSaid) {
  // An air tube in soft tissue: nothing to leak into; the window stops at the cap.
  TubePhantom p = tube_phantom();
  for (size_t l = 0; l < p.scan.voxels.size(); ++l)
    if (p.scan.voxels[l] > -900) p.scan.voxels[l] = 40;
  const AirwayResult r = airway_from_seed(p.scan, {.seed_ijk = {20, 20, 16}});
  EXPECT_FALSE(r.leak.found);
  EXPECT_EQ(r.upper_hu, -920);  // the tube's brightest air: nothing more joins up to -500 HU
  EXPECT_EQ(count(p, r.segmentation.regions[0]).missing, 0);
  EXPECT_EQ(count(p, r.segmentation.regions[0]).outside, 0);
  EXPECT_NE(r.description.find("no leak: nothing joins the region between -920 and -500 HU"), std::string::npos)
      << r.description;
}

// ------------------------------------------------------------ real data

// The 4-connected components of the region in axial slice k (pixel counts, largest first),
// and how many background pixels the largest encloses.
struct SliceShape {
  std::vector<int64_t> areas;
  int64_t holes = 0;
  double inscribed_mm = 0;  // the largest in-slice distance to a non-region pixel (brute force)
};

SliceShape slice_shape(const MaskVolume& m, int64_t k) {
  const Geometry& g = m.geometry;
  const int64_t nx = g.dims[0], ny = g.dims[1];
  std::vector<int32_t> label(static_cast<size_t>(nx * ny), 0);
  auto in = [&](int64_t i, int64_t j) { return i >= 0 && j >= 0 && i < nx && j < ny && m.at(i, j, k) != 0; };
  std::vector<std::vector<int64_t>> comps;
  for (int64_t j = 0; j < ny; ++j)
    for (int64_t i = 0; i < nx; ++i) {
      if (!in(i, j) || label[static_cast<size_t>(i + nx * j)]) continue;
      comps.emplace_back();
      std::vector<int64_t> stack{i + nx * j};
      label[static_cast<size_t>(i + nx * j)] = static_cast<int32_t>(comps.size());
      while (!stack.empty()) {
        const int64_t p = stack.back();
        stack.pop_back();
        comps.back().push_back(p);
        const int64_t pi = p % nx, pj = p / nx;
        const int64_t next[4][2] = {{pi - 1, pj}, {pi + 1, pj}, {pi, pj - 1}, {pi, pj + 1}};
        for (const auto& q : next)
          if (in(q[0], q[1]) && !label[static_cast<size_t>(q[0] + nx * q[1])]) {
            label[static_cast<size_t>(q[0] + nx * q[1])] = static_cast<int32_t>(comps.size());
            stack.push_back(q[0] + nx * q[1]);
          }
      }
    }
  SliceShape s;
  if (comps.empty()) return s;
  std::sort(comps.begin(), comps.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  for (const auto& c : comps) s.areas.push_back(static_cast<int64_t>(c.size()));
  // Holes of the largest: pixels of its bounding box that are neither it nor reached from the box's rim.
  const auto& c = comps.front();
  const int32_t id = label[static_cast<size_t>(c.front())];
  int64_t i0 = nx, i1 = 0, j0 = ny, j1 = 0;
  for (int64_t p : c) i0 = std::min(i0, p % nx), i1 = std::max(i1, p % nx), j0 = std::min(j0, p / nx), j1 = std::max(j1, p / nx);
  --i0, --j0, ++i1, ++j1;
  const int64_t bw = i1 - i0 + 1, bh = j1 - j0 + 1;
  auto mine = [&](int64_t i, int64_t j) {
    return i >= 0 && j >= 0 && i < nx && j < ny && label[static_cast<size_t>(i + nx * j)] == id;
  };
  std::vector<uint8_t> outside(static_cast<size_t>(bw * bh), 0);
  std::vector<int64_t> stack{0};
  outside[0] = 1;
  int64_t reached = 1;
  while (!stack.empty()) {
    const int64_t p = stack.back();
    stack.pop_back();
    const int64_t a = p % bw, b = p / bw;
    const int64_t next[4][2] = {{a - 1, b}, {a + 1, b}, {a, b - 1}, {a, b + 1}};
    for (const auto& q : next) {
      if (q[0] < 0 || q[1] < 0 || q[0] >= bw || q[1] >= bh) continue;
      const int64_t n = q[0] + bw * q[1];
      if (outside[static_cast<size_t>(n)] || mine(i0 + q[0], j0 + q[1])) continue;
      outside[static_cast<size_t>(n)] = 1;
      ++reached;
      stack.push_back(n);
    }
  }
  s.holes = bw * bh - reached - static_cast<int64_t>(c.size());
  // In-slice inscribed radius: the largest distance from a pixel to a pixel not in the component.
  std::vector<std::array<int64_t, 2>> rim;
  for (int64_t p : c) {
    const int64_t pi = p % nx, pj = p / nx;
    const int64_t next[4][2] = {{pi - 1, pj}, {pi + 1, pj}, {pi, pj - 1}, {pi, pj + 1}};
    for (const auto& q : next)
      if (!mine(q[0], q[1])) rim.push_back({q[0], q[1]});
  }
  double best = 0;
  for (int64_t p : c) {
    double d2 = 1e30;
    for (const auto& q : rim) {
      const double di = static_cast<double>(p % nx - q[0]), dj = static_cast<double>(p / nx - q[1]);
      d2 = std::min(d2, di * di + dj * dj);
    }
    best = std::max(best, d2);
  }
  s.inscribed_mm = std::sqrt(best) * g.spacing_mm.x;
  return s;
}

TEST(ChestCt, AirwayModeFindsALeakFreeSmoothTree) {
  SKELNAV_REQUIRE_SHARED_DATA("lidc-idri-0314-chest-ct/dicom");
  const ScalarVolume ct = read_scan(testing::shared_data("lidc-idri-0314-chest-ct/dicom"));
  const AirwayResult r = airway_from_seed(ct, {.seed_ijk = {240, 236, 260}});
  std::cout << r.description << "\n";
  // docs/segmentation.md: -1024:-896 HU, 51,117 voxels; 10x at -892 HU (a leak into the lungs).
  EXPECT_TRUE(r.leak.found);
  EXPECT_GE(r.upper_hu, -930);
  EXPECT_LE(r.upper_hu, -880);
  const ComponentReport& c = r.segmentation.selected[0];
  // Airway-sized (tens of ml; the lungs hold liters), reaching from the top slice into both lungs.
  EXPECT_GT(c.volume_ml, 20);
  EXPECT_LT(c.volume_ml, 100);
  EXPECT_EQ(c.max_ijk[2], 274);
  EXPECT_LT(c.min_ijk[2], 120);
  EXPECT_LT(c.min_ijk[0], 170);
  EXPECT_GT(c.max_ijk[0], 310);
  // The flood stopped at the leak: it popped at most twice the airway.
  EXPECT_LT(r.curve.back().voxels, 3 * r.window_voxels);
  // The trachea (from 10 slices below the top, where the scan cuts the neck, down to 20 above
  // the carina at k = 185): on every axial slice one filled disc of 7-11 mm equivalent radius.
  const MaskVolume mask = r.segmentation.regions[0].to_scan_mask();
  const double pixel_mm2 = ct.geometry.spacing_mm.x * ct.geometry.spacing_mm.y;
  for (int64_t k = 205; k <= 264; ++k) {
    const SliceShape s = slice_shape(mask, k);
    ASSERT_FALSE(s.areas.empty()) << k;
    const double r_eq = std::sqrt(static_cast<double>(s.areas[0]) * pixel_mm2 / M_PI);
    EXPECT_EQ(s.holes, 0) << "slice " << k;
    EXPECT_GT(r_eq, 7.0) << "slice " << k;
    EXPECT_LT(r_eq, 11.0) << "slice " << k;
    EXPECT_GT(s.inscribed_mm, 5.5) << "slice " << k;
    for (size_t n = 1; n < s.areas.size(); ++n) EXPECT_LT(s.areas[n], s.areas[0] / 3) << "slice " << k;
  }
  // The hand-picked window it replaces: holes in the trachea's slices.
  const Segmentation striped =
      region_from_seed(ct, {.lo = -1024, .hi = -950, .seed_ijk = {240, 236, 260}, .connectivity = 26});
  // (with its enclosed holes filled, as the CLI's threshold mode does)
  const MaskVolume striped_mask = fill_region_holes(striped.regions[0]).region.to_scan_mask();
  int64_t striped_holes = 0;
  for (int64_t k = 205; k <= 264; ++k) striped_holes += slice_shape(striped_mask, k).holes;
  EXPECT_GT(striped_holes, 50);
  // For docs/segmentation.md: the trachea's slices k = 224-268 with holes, each way.
  int striped_slices = 0, striped_pixels = 0, airway_slices = 0;
  for (int64_t k = 224; k <= 268; ++k) {
    const int64_t h = slice_shape(striped_mask, k).holes;
    striped_slices += h > 0;
    striped_pixels += static_cast<int>(h);
    airway_slices += slice_shape(mask, k).holes > 0;
  }
  std::cout << "trachea slices 224-268 with holes: --airway " << airway_slices << ", -1024:-950 " << striped_slices
            << " (" << striped_pixels << " pixels)\n";
}

}  // namespace
}  // namespace skelnav
