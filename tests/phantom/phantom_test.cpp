// Phantoms against their own analytic truth: grid, lumen volume, truth inside the
// lumen at the right distance from the wall, tips, no self-contact, one connected
// region, HU levels, determinism (seed, threads), truth JSON, bad options.
// Small scales only (each phantom builds in well under a second).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <string>
#include <nlohmann/json.hpp>
#include <numbers>

#include "skelnav/core/error.hpp"
#include "skelnav/core/region.hpp"
#include "skelnav/phantom/phantom.hpp"

namespace skelnav {
namespace {

struct Case {
  const char* kind;
  double scale;
};
// Scales where the thinnest tube (tree level 3, rib tips) is still about 2 voxels wide.
constexpr Case kCases[] = {{"colon", 0.3}, {"tree", 0.5}, {"ribcage", 0.35}};

const Phantom& cached(const std::string& kind, double scale, uint32_t seed = 0) {
  static std::map<std::string, Phantom> cache;  // tests only: build each phantom once per run
  const std::string key = kind + "/" + std::to_string(scale) + "/" + std::to_string(seed);
  auto it = cache.find(key);
  if (it == cache.end()) it = cache.emplace(key, make_phantom(kind, seed, scale)).first;
  return it->second;
}

int64_t lumen_count(const Phantom& p) {
  return std::count_if(p.lumen.voxels.begin(), p.lumen.voxels.end(), [](uint8_t v) { return v != 0; });
}

Index3 nearest_voxel(const Geometry& g, const Vec3& mm) {
  const Vec3 ijk = g.mm_to_index(mm);
  return {std::llround(ijk.x), std::llround(ijk.y), std::llround(ijk.z)};
}

// Brute force: distance (mm) from a point to the centre of the nearest non-lumen voxel.
double distance_to_background(const Phantom& p, const Vec3& mm, double search_mm) {
  const Geometry& g = p.lumen.geometry;
  const Vec3 c = g.mm_to_index(mm);
  double best = std::numeric_limits<double>::infinity();
  Index3 lo, hi;
  for (int a = 0; a < 3; ++a) {
    const double r = search_mm / g.spacing_mm[a] + 1;
    lo[a] = std::max<int64_t>(0, static_cast<int64_t>(std::floor(c[a] - r)));
    hi[a] = std::min<int64_t>(g.dims[a] - 1, static_cast<int64_t>(std::ceil(c[a] + r)));
  }
  for (int64_t k = lo[2]; k <= hi[2]; ++k)
    for (int64_t j = lo[1]; j <= hi[1]; ++j)
      for (int64_t i = lo[0]; i <= hi[0]; ++i)
        if (!p.lumen.at(i, j, k))
          best = std::min(best, distance(mm, g.index_to_mm({double(i), double(j), double(k)})));
  return best;
}

TEST(PhantomGrid, PaperScaleDimsAndSpacing) {
  const Geometry colon = phantom_grid("colon", 1.0);
  EXPECT_EQ(colon.dims, (Index3{512, 512, 361}));
  EXPECT_NEAR(colon.spacing_mm.x, 0.7, 1e-12);
  EXPECT_NEAR(colon.spacing_mm.y, 0.7, 1e-12);
  EXPECT_NEAR(colon.spacing_mm.z, 1.0, 1e-12);
  const Geometry rib = phantom_grid("ribcage", 1.0);
  EXPECT_EQ(rib.dims, (Index3{512, 512, 247}));
  EXPECT_NEAR(rib.spacing_mm.z, 1.25, 1e-12);
  EXPECT_EQ(phantom_grid("tree", 1.0).dims, (Index3{256, 256, 256}));
  // A smaller scale keeps the physical extent and the centring.
  const Geometry small = phantom_grid("colon", 0.3);
  EXPECT_EQ(small.dims, (Index3{154, 154, 108}));
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(small.spacing_mm[a] * small.dims[a], colon.spacing_mm[a] * colon.dims[a], 1e-9);
    EXPECT_NEAR(small.origin_mm[a] + 0.5 * (small.dims[a] - 1) * small.spacing_mm[a], 0.0, 1e-9);
  }
}

TEST(PhantomGrid, BadKindOrScaleIsInputError) {
  EXPECT_THROW(phantom_grid("liver", 1.0), InputError);
  EXPECT_THROW(make_phantom("colon", 0, 0.0), InputError);
  EXPECT_THROW(make_phantom("colon", 0, -1.0), InputError);
  EXPECT_THROW(make_phantom("tree", 0, 5.0), InputError);
  EXPECT_THROW(make_phantom("colon", 0, std::nan("")), InputError);
  EXPECT_THROW(make_tree_phantom({.scale = 0.3, .levels = 0}), InputError);
  EXPECT_THROW(make_tree_phantom({.scale = 0.3, .levels = 5}), InputError);
  EXPECT_THROW(make_ribcage_phantom({.scale = 0.3, .ribs = 23}), InputError);
  EXPECT_THROW(make_ribcage_phantom({.scale = 0.3, .ribs = 28}), InputError);
  EXPECT_THROW(make_colon_phantom({.scale = 0.3, .wall_mm = 0}), InputError);
}

class PhantomKinds : public ::testing::TestWithParam<Case> {};

TEST_P(PhantomKinds, GridMaskAndTruthAreConsistent) {
  const Case c = GetParam();
  const Phantom& p = cached(c.kind, c.scale);
  EXPECT_EQ(p.kind, c.kind);
  EXPECT_TRUE(same_grid(p.ct.geometry, phantom_grid(c.kind, c.scale)));
  EXPECT_TRUE(same_grid(p.ct.geometry, p.lumen.geometry));
  ASSERT_EQ(p.ct.voxels.size(), static_cast<size_t>(p.ct.geometry.voxel_count()));
  ASSERT_EQ(p.lumen.voxels.size(), p.ct.voxels.size());
  ASSERT_FALSE(p.truth.curves.empty());
  EXPECT_EQ(p.truth.curves[0].level, 0);
  EXPECT_EQ(p.truth.curves[0].parent, -1);
  EXPECT_EQ(p.truth.source_mm, p.truth.curves[0].points_mm.front());
  EXPECT_EQ(p.truth.end_mm, p.truth.curves[0].points_mm.back());
  const double max_step = 0.5 * p.ct.geometry.min_spacing_mm() + 1e-9;
  for (size_t ci = 0; ci < p.truth.curves.size(); ++ci) {
    const PhantomCurve& curve = p.truth.curves[ci];
    ASSERT_EQ(curve.points_mm.size(), curve.radius_mm.size());
    ASSERT_GE(curve.points_mm.size(), 2u);
    if (ci > 0) {
      EXPECT_GE(curve.level, 1);
      ASSERT_GE(curve.parent, 0);
      ASSERT_LT(curve.parent, static_cast<int>(ci));
      EXPECT_EQ(curve.level, p.truth.curves[static_cast<size_t>(curve.parent)].level + 1);
      // A branch starts on its parent's axis.
      double gap = 1e9;
      for (const Vec3& q : p.truth.curves[static_cast<size_t>(curve.parent)].points_mm)
        gap = std::min(gap, distance(q, curve.points_mm.front()));
      EXPECT_LT(gap, 0.3);
    }
    for (size_t i = 1; i < curve.points_mm.size(); ++i)
      ASSERT_LE(distance(curve.points_mm[i - 1], curve.points_mm[i]), max_step) << c.kind << " curve " << ci;
  }
  // Tips: the free end of every curve, each a lumen voxel.
  ASSERT_EQ(p.truth.tips_mm.size(), p.truth.curves.size());
  for (size_t t = 0; t < p.truth.tips_mm.size(); ++t) {
    EXPECT_EQ(p.truth.tips_mm[t], p.truth.curves[t].points_mm.back());
    const Index3 v = nearest_voxel(p.lumen.geometry, p.truth.tips_mm[t]);
    ASSERT_TRUE(p.lumen.geometry.contains(v));
    EXPECT_TRUE(p.lumen.at(v)) << c.kind << " tip " << t;
  }
}

TEST_P(PhantomKinds, TruthLiesInsideTheLumenAtItsRadius) {
  const Case c = GetParam();
  const Phantom& p = cached(c.kind, c.scale);
  const Geometry& g = p.lumen.geometry;
  const double tol = std::max({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z});
  int64_t checked = 0, matched = 0;
  for (const PhantomCurve& curve : p.truth.curves) {
    std::vector<double> s(curve.points_mm.size(), 0.0);
    for (size_t i = 1; i < s.size(); ++i) s[i] = s[i - 1] + distance(curve.points_mm[i - 1], curve.points_mm[i]);
    for (size_t i = 0; i < curve.points_mm.size(); ++i) {
      const Index3 v = nearest_voxel(g, curve.points_mm[i]);
      ASSERT_TRUE(g.contains(v));
      ASSERT_TRUE(p.lumen.at(v)) << c.kind << " truth point " << i << " is not in the lumen";
      // Sample every ~10 mm, away from the ends and from a branch's root inside its parent.
      if (i % 40 != 20 || s[i] < (curve.parent >= 0 ? 40.0 : 0.0) || s.back() - s[i] < 10) continue;
      // The wall is the union of the rings of radius r(q) around axis points q; from an
      // axis point p the nearest ring is at min_q sqrt(|p - q|^2 + r(q)^2) (straight axis).
      const double r = curve.radius_mm[i];
      double expected = r;
      for (size_t q = 0; q < curve.points_mm.size(); ++q) {
        const double dq = distance(curve.points_mm[q], curve.points_mm[i]);
        if (dq < r + tol) expected = std::min(expected, std::hypot(dq, curve.radius_mm[q]));
      }
      const double d = distance_to_background(p, curve.points_mm[i], r + 2 * tol);
      EXPECT_LE(d, r + tol) << c.kind << " point " << i;
      ++checked;
      matched += std::abs(d - expected) <= tol;
    }
  }
  ASSERT_GT(checked, 10);
  // Where a thinner branch leaves a curve, the bone/lumen extends past the ring.
  EXPECT_GE(static_cast<double>(matched) / static_cast<double>(checked), 0.9) << c.kind;
}

TEST_P(PhantomKinds, TubesStayInsideTheVolumeAndApartFromThemselves) {
  const Case c = GetParam();
  const Phantom& p = cached(c.kind, c.scale);
  const Geometry& g = p.ct.geometry;
  // Inside the volume, a voxel from every face.
  for (const PhantomCurve& curve : p.truth.curves) {
    for (size_t i = 0; i < curve.points_mm.size(); i += 10) {
      const Vec3 ijk = g.mm_to_index(curve.points_mm[i]);
      for (int a = 0; a < 3; ++a) {
        const double r = curve.radius_mm[i] / g.spacing_mm[a];
        EXPECT_GE(ijk[a] - r, 1.0) << c.kind;
        EXPECT_LE(ijk[a] + r, static_cast<double>(g.dims[a] - 2)) << c.kind;
      }
    }
  }
  // No contact between parts of one curve that are far apart along it: their distance
  // exceeds the sum of the radii (plus a wall for the colon) by a margin.
  const double wall = c.kind == std::string("colon") ? 3.0 : c.kind == std::string("tree") ? 2.0 : 0.0;
  for (const PhantomCurve& curve : p.truth.curves) {
    std::vector<double> s(curve.points_mm.size(), 0.0);
    for (size_t i = 1; i < s.size(); ++i) s[i] = s[i - 1] + distance(curve.points_mm[i - 1], curve.points_mm[i]);
    for (size_t a = 0; a < s.size(); a += 16) {
      for (size_t b = a + 16; b < s.size(); b += 16) {
        const double need = curve.radius_mm[a] + curve.radius_mm[b] + 2 * wall;
        if (s[b] - s[a] < 2.0 * need) continue;
        ASSERT_GT(distance(curve.points_mm[a], curve.points_mm[b]), need)
            << c.kind << " touches itself at s=" << s[a] << " and s=" << s[b];
      }
    }
  }
}

TEST_P(PhantomKinds, LumenIsOneConnectedRegionOfTheExpectedVolume) {
  const Case c = GetParam();
  const Phantom& p = cached(c.kind, c.scale);
  const Geometry& g = p.lumen.geometry;
  const int64_t count = lumen_count(p);
  // Analytic volume of the tubes, pi r^2 ds summed (an over-estimate where tubes overlap).
  double volume = 0;
  for (const PhantomCurve& curve : p.truth.curves)
    for (size_t i = 1; i < curve.points_mm.size(); ++i)
      volume += std::numbers::pi * curve.radius_mm[i] * curve.radius_mm[i] *
                distance(curve.points_mm[i - 1], curve.points_mm[i]);
  const double voxels = volume / (g.spacing_mm.x * g.spacing_mm.y * g.spacing_mm.z);
  if (c.kind == std::string("colon")) {
    EXPECT_NEAR(static_cast<double>(count) / voxels, 1.0, 0.08);
  } else {
    EXPECT_GT(static_cast<double>(count), 0.75 * voxels);
    EXPECT_LT(static_cast<double>(count), 1.08 * voxels);
  }
  // One 26-connected component (flood fill from the source).
  std::vector<uint8_t> seen(p.lumen.voxels.size(), 0);
  std::deque<int64_t> queue;
  const Index3 s = nearest_voxel(g, p.truth.source_mm);
  ASSERT_TRUE(p.lumen.at(s));
  queue.push_back(g.linear_index(s));
  seen[static_cast<size_t>(queue.front())] = 1;
  int64_t reached = 0;
  while (!queue.empty()) {
    const Index3 v = g.ijk_of(queue.front());
    queue.pop_front();
    ++reached;
    for (int dk = -1; dk <= 1; ++dk)
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          const Index3 n{v[0] + di, v[1] + dj, v[2] + dk};
          if (!g.contains(n)) continue;
          const int64_t q = g.linear_index(n);
          if (p.lumen.voxels[static_cast<size_t>(q)] && !seen[static_cast<size_t>(q)]) {
            seen[static_cast<size_t>(q)] = 1;
            queue.push_back(q);
          }
        }
  }
  EXPECT_EQ(reached, count) << c.kind;
  // The region the other modules build from it.
  const Region region = Region::from_mask(p.lumen);
  EXPECT_EQ(region.size(), count);
}

TEST_P(PhantomKinds, IntensitiesLookLikeCT) {
  const Case c = GetParam();
  const Phantom& p = cached(c.kind, c.scale);
  std::vector<float> inside, outside;
  for (size_t v = 0; v < p.ct.voxels.size(); ++v) (p.lumen.voxels[v] ? inside : outside).push_back(p.ct.voxels[v]);
  const auto median = [](std::vector<float> x) {
    std::nth_element(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(x.size() / 2), x.end());
    return x[x.size() / 2];
  };
  if (c.kind == std::string("ribcage")) {
    EXPECT_GT(median(inside), 350.f);   // bone
    EXPECT_LT(median(inside), 1000.f);
  } else {
    EXPECT_LT(median(inside), -900.f);  // air lumen
  }
  // The corner of the volume is air outside the body; the body holds fat or lung.
  EXPECT_LT(p.ct.at(0, 0, 0), -900.f);
  const Geometry& g = p.ct.geometry;
  const float centre_row = p.ct.at(g.dims[0] / 2, g.dims[1] / 2, 2);
  EXPECT_GT(centre_row, -1000.f + 60);
}

TEST_P(PhantomKinds, DeterministicForASeedAndAnyThreadCount) {
  const Case c = GetParam();
  const Phantom& a = cached(c.kind, c.scale);
  RunContext serial;
  serial.threads = 1;
  const Phantom b = make_phantom(c.kind, 0, c.scale, serial);
  RunContext two;
  two.threads = 2;
  const Phantom d = make_phantom(c.kind, 0, c.scale, two);
  EXPECT_TRUE(a.ct.voxels == b.ct.voxels);
  EXPECT_TRUE(a.lumen.voxels == b.lumen.voxels);
  EXPECT_TRUE(a.ct.voxels == d.ct.voxels);
  EXPECT_EQ(phantom_truth_json(a), phantom_truth_json(b));
  // Another seed gives another phantom.
  const Phantom& other = cached(c.kind, c.scale, 7);
  EXPECT_FALSE(a.lumen.voxels == other.lumen.voxels);
  EXPECT_NE(a.truth.curves[0].points_mm[a.truth.curves[0].points_mm.size() / 2],
            other.truth.curves[0].points_mm[other.truth.curves[0].points_mm.size() / 2]);
}

// A layout painted a slab at a time (1 slice, 7 slices, all) gives the whole phantom's voxels,
// the mask alone as well; the truth is the phantom's.
TEST_P(PhantomKinds, SlabsPaintTheWholePhantomsVoxels) {
  const Case c = GetParam();
  const Phantom& whole = cached(c.kind, c.scale);
  const PhantomLayout layout = phantom_layout(c.kind, 0, c.scale);
  EXPECT_EQ(layout.grid.dims, whole.ct.geometry.dims);
  EXPECT_EQ(phantom_truth_json(layout, lumen_count(whole)), phantom_truth_json(whole));
  const Geometry& g = layout.grid;
  const int64_t slice = g.dims[0] * g.dims[1];
  for (const int64_t per_slab : {int64_t{1}, int64_t{7}, g.dims[2]}) {
    std::vector<float> ct(static_cast<size_t>(slice * per_slab));
    std::vector<uint8_t> lumen(ct.size()), lumen_alone(ct.size());
    bool same_ct = true, same_lumen = true;
    for (int64_t k0 = 0; k0 < g.dims[2]; k0 += per_slab) {
      const int64_t slices = std::min(per_slab, g.dims[2] - k0);
      const auto n = static_cast<size_t>(slices * slice), at = static_cast<size_t>(k0 * slice);
      layout.paint(k0, slices, ct.data(), lumen.data(), {});
      layout.paint(k0, slices, nullptr, lumen_alone.data(), {});
      same_ct = same_ct && std::equal(ct.begin(), ct.begin() + n, whole.ct.voxels.begin() + at);
      same_lumen = same_lumen && std::equal(lumen.begin(), lumen.begin() + n, whole.lumen.voxels.begin() + at) &&
                   std::equal(lumen_alone.begin(), lumen_alone.begin() + n, whole.lumen.voxels.begin() + at);
    }
    EXPECT_TRUE(same_ct) << per_slab << " slices a slab";
    EXPECT_TRUE(same_lumen) << per_slab << " slices a slab";
  }
}

INSTANTIATE_TEST_SUITE_P(All, PhantomKinds, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.kind); });

TEST(ColonPhantom, ShapeMatchesTheSpecification) {
  for (const uint32_t seed : {0u, 1u, 2u}) {
    const Phantom& p = cached("colon", 0.3, seed);
    ASSERT_EQ(p.truth.curves.size(), 1u);
    const PhantomCurve& c = p.truth.curves[0];
    EXPECT_GE(c.length_mm(), 1350.0) << seed;
    EXPECT_LE(c.length_mm(), 2100.0) << seed;
    const auto [rmin, rmax] = std::minmax_element(c.radius_mm.begin(), c.radius_mm.end());
    EXPECT_GT(*rmin, 5.0);
    EXPECT_LT(*rmax, 30.0);
    EXPECT_GT(*rmax - *rmin, 10.0);  // haustral folds and a wide cecum
    // The rectum (source) is in the low slices, below the cecum (end).
    const Vec3 s = p.ct.geometry.mm_to_index(p.truth.source_mm);
    EXPECT_LT(s.z, 0.15 * static_cast<double>(p.ct.geometry.dims[2]));
    EXPECT_EQ(p.truth.tips_mm.size(), 1u);
  }
  // Scale changes the resolution, not the anatomy.
  const Phantom& small = cached("colon", 0.25);
  const Phantom& mid = cached("colon", 0.3);
  EXPECT_NEAR(small.truth.curves[0].length_mm(), mid.truth.curves[0].length_mm(), 2.0);
}

TEST(TreePhantom, LevelsGiveTwoToTheLevelsTips) {
  for (const int levels : {1, 2, 3}) {
    const Phantom p = make_tree_phantom({.seed = 3, .scale = 0.4, .levels = levels});
    EXPECT_EQ(p.truth.tips_mm.size(), size_t{1} << levels) << levels;
    int deepest = 0;
    for (const PhantomCurve& c : p.truth.curves) deepest = std::max(deepest, c.level);
    EXPECT_GE(deepest, 1);
    EXPECT_LE(deepest, levels);
    // Radii shrink away from the trunk.
    EXPECT_GT(p.truth.curves[0].radius_mm.front(), p.truth.curves[0].radius_mm.back());
  }
}

TEST(RibcagePhantom, SpineWithRibsAsBranches) {
  const Phantom& p = cached("ribcage", 0.35);
  ASSERT_EQ(p.truth.curves.size(), 25u);  // spine + 24 ribs
  for (size_t c = 1; c < p.truth.curves.size(); ++c) {
    EXPECT_EQ(p.truth.curves[c].parent, 0);
    EXPECT_EQ(p.truth.curves[c].level, 1);
    EXPECT_GT(p.truth.curves[c].length_mm(), 60.0);
  }
  // Spine from bottom (source) to top.
  EXPECT_LT(p.truth.source_mm.z, p.truth.end_mm.z);
  const Phantom p26 = make_ribcage_phantom({.seed = 1, .scale = 0.3, .ribs = 26});
  EXPECT_EQ(p26.truth.curves.size(), 27u);
}

TEST(PhantomTruthJson, HoldsCurvesInMmAndIjk) {
  const Phantom& p = cached("tree", 0.5);
  const nlohmann::json j = nlohmann::json::parse(phantom_truth_json(p));
  EXPECT_EQ(j["format"], "skelnav-phantom-truth");
  EXPECT_EQ(j["version"], 1);
  EXPECT_EQ(j["kind"], "tree");
  EXPECT_EQ(j["volume"]["dims"][0], p.ct.geometry.dims[0]);
  EXPECT_EQ(j["curves"].size(), p.truth.curves.size());
  EXPECT_EQ(j["tips_mm"].size(), p.truth.tips_mm.size());
  EXPECT_EQ(j["lumen_voxels"], lumen_count(p));
  EXPECT_TRUE(j["curves"][0]["parent"].is_null());
  for (size_t c = 0; c < p.truth.curves.size(); ++c) {
    const auto& jc = j["curves"][c];
    ASSERT_EQ(jc["xyz_mm"].size(), p.truth.curves[c].points_mm.size());
    ASSERT_EQ(jc["ijk"].size(), p.truth.curves[c].points_mm.size());
    ASSERT_EQ(jc["radius_mm"].size(), p.truth.curves[c].points_mm.size());
    const size_t i = p.truth.curves[c].points_mm.size() / 2;
    const Vec3 ijk = p.ct.geometry.mm_to_index(p.truth.curves[c].points_mm[i]);
    EXPECT_NEAR(jc["ijk"][i][0].get<double>(), ijk.x, 1e-3);
    EXPECT_NEAR(jc["ijk"][i][2].get<double>(), ijk.z, 1e-3);
    EXPECT_NEAR(jc["xyz_mm"][i][1].get<double>(), p.truth.curves[c].points_mm[i].y, 1e-3);
  }
}

}  // namespace
}  // namespace skelnav
