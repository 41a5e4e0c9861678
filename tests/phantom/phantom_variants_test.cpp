// The phantoms' hard-wall variants (issue 25): wall noise, bulges and side pockets on the
// tree, pockets and bulges on the colon. Defaults unchanged (byte for byte), each variant
// changes the mask as its contract says, determinism, bad options; the truth JSON lists
// the pockets.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>

#include "skelnav/core/error.hpp"
#include "skelnav/phantom/phantom.hpp"
#include "skelnav/phantom/phantom_detail.hpp"

namespace skelnav {
namespace {

uint64_t fnv(const void* data, size_t n) {
  const auto* b = static_cast<const unsigned char*>(data);
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}
uint64_t mask_hash(const Phantom& p) { return fnv(p.lumen.voxels.data(), p.lumen.voxels.size()); }
uint64_t ct_hash(const Phantom& p) { return fnv(p.ct.voxels.data(), p.ct.voxels.size() * sizeof(float)); }

int64_t count(const MaskVolume& m) { return std::count_if(m.voxels.begin(), m.voxels.end(), [](uint8_t v) { return v; }); }

// Number of 6-connected components of the mask.
int components(const MaskVolume& m) {
  const Index3 d = m.geometry.dims;
  std::vector<uint8_t> seen(m.voxels.size(), 0);
  int n = 0;
  for (int64_t v0 = 0; v0 < static_cast<int64_t>(m.voxels.size()); ++v0) {
    if (!m.voxels[static_cast<size_t>(v0)] || seen[static_cast<size_t>(v0)]) continue;
    ++n;
    std::deque<int64_t> queue{v0};
    seen[static_cast<size_t>(v0)] = 1;
    while (!queue.empty()) {
      const int64_t v = queue.front();
      queue.pop_front();
      const Index3 p = m.geometry.ijk_of(v);
      for (int a = 0; a < 3; ++a)
        for (int s = -1; s <= 1; s += 2) {
          Index3 q = p;
          q[a] += s;
          if (q[a] < 0 || q[a] >= d[a]) continue;
          const int64_t w = q[0] + d[0] * (q[1] + d[1] * q[2]);
          if (m.voxels[static_cast<size_t>(w)] && !seen[static_cast<size_t>(w)]) {
            seen[static_cast<size_t>(w)] = 1;
            queue.push_back(w);
          }
        }
    }
  }
  return n;
}

// Hashes of the masks and CT of today's default phantoms (measured before the variants
// existed, at commit 4156741): the variants' code must leave them byte-identical.
TEST(PhantomVariants, DefaultsGiveTheSamePhantomsAsBefore) {
  const Phantom tree = make_tree_phantom({.seed = 0, .scale = 0.5});
  EXPECT_EQ(mask_hash(tree), 0x177a673077e5a830ull);
  EXPECT_EQ(ct_hash(tree), 0x418a47d75f946520ull);
  const Phantom tree4 = make_tree_phantom({.seed = 1, .scale = 0.5, .levels = 4});
  EXPECT_EQ(mask_hash(tree4), 0x0a9ce260b5654b69ull);
  EXPECT_EQ(ct_hash(tree4), 0x147bfe837e58620eull);
  const Phantom colon = make_colon_phantom({.seed = 0, .scale = 0.3});
  EXPECT_EQ(mask_hash(colon), 0x267c2d5118e6c9c8ull);
  EXPECT_EQ(ct_hash(colon), 0x857c4f33f589d93eull);
  const Phantom folded = make_colon_phantom({.seed = 1, .scale = 0.3, .fold_depth = 0.6});
  EXPECT_EQ(mask_hash(folded), 0x54ee0cfd575b7b6bull);
  EXPECT_TRUE(tree.truth.pockets_mm.empty());
  EXPECT_TRUE(colon.truth.pockets_mm.empty());
  // The variants' own parameters do nothing while their counts / amplitudes are 0.
  const Phantom same = make_tree_phantom({.seed = 0, .scale = 0.5, .bulge_amplitude = 0.5, .pocket_depth = 1});
  EXPECT_EQ(mask_hash(same), mask_hash(tree));
}

TEST(PhantomVariants, TreePocketsAddBlindBallsAtTheWallAndNoTips) {
  const TreePhantomOptions plain_options{.seed = 0, .scale = 0.5, .levels = 3};
  TreePhantomOptions pocket_options = plain_options;
  pocket_options.side_pockets = 3;
  pocket_options.pocket_depth = 1.0;
  const Phantom plain = make_tree_phantom(plain_options);
  const Phantom pockets = make_tree_phantom(pocket_options);
  const Geometry& g = plain.lumen.geometry;
  ASSERT_FALSE(pockets.truth.pockets_mm.empty());
  ASSERT_EQ(pockets.truth.pockets_mm.size(), pockets.truth.pocket_radius_mm.size());
  // The same tree (pockets do not change the layout), the same tips.
  ASSERT_EQ(pockets.truth.tips_mm, plain.truth.tips_mm);
  const double spacing = std::max({g.spacing_mm.x, g.spacing_mm.y, g.spacing_mm.z});
  std::vector<int64_t> added_near(pockets.truth.pockets_mm.size(), 0);
  for (int64_t v = 0; v < g.voxel_count(); ++v) {
    const bool a = plain.lumen.voxels[static_cast<size_t>(v)], b = pockets.lumen.voxels[static_cast<size_t>(v)];
    ASSERT_TRUE(!a || b) << "a pocket removed lumen voxel " << v;
    if (a || !b) continue;
    // Every added voxel lies in a pocket's ball.
    const Vec3 p = g.index_to_mm(to_vec3(g.ijk_of(v)));
    bool in_ball = false;
    for (size_t q = 0; q < pockets.truth.pockets_mm.size(); ++q) {
      if (distance(p, pockets.truth.pockets_mm[q]) <= pockets.truth.pocket_radius_mm[q] + 1e-6) {
        in_ball = true;
        ++added_near[q];
      }
    }
    ASSERT_TRUE(in_ball) << "voxel " << v << " added away from every pocket";
  }
  // Each pocket reaches beyond the plain tube: some of its voxels are new (the ball's
  // centre lies at or outside the wall).
  for (size_t q = 0; q < added_near.size(); ++q) {
    if (pockets.truth.pocket_radius_mm[q] >= spacing) {
      EXPECT_GT(added_near[q], 0) << "pocket " << q;
    }
  }
  EXPECT_GT(count(pockets.lumen), count(plain.lumen));
  EXPECT_EQ(components(pockets.lumen), 1);
}

TEST(PhantomVariants, WallNoiseKeepsTheWallWithinOnePlusMinusTheAmplitude) {
  constexpr double kAmplitude = 0.3;
  const Phantom noisy = make_tree_phantom({.seed = 1, .scale = 0.5, .levels = 3, .wall_noise = kAmplitude});
  const Phantom plain = make_tree_phantom({.seed = 1, .scale = 0.5, .levels = 3});
  const Geometry& g = noisy.lumen.geometry;
  // The same truth curves (the noise is not part of the truth radius).
  ASSERT_EQ(noisy.truth.tips_mm, plain.truth.tips_mm);
  // Tubes of radius r (1 -+ amplitude) around the same axes bound the noisy lumen.
  const auto tubes = [&](double factor) {
    std::vector<PhantomCurve> curves = noisy.truth.curves;
    for (PhantomCurve& c : curves)
      for (double& r : c.radius_mm) r *= factor;
    std::vector<float> sd(static_cast<size_t>(g.voxel_count()), std::numeric_limits<float>::infinity());
    detail::rasterize_tubes(curves, 0.0, g, sd.data(), {});
    return sd;
  };
  const std::vector<float> inner = tubes(1 - kAmplitude), outer = tubes(1 + kAmplitude);
  int64_t differs = 0;
  for (int64_t v = 0; v < g.voxel_count(); ++v) {
    const bool in = noisy.lumen.voxels[static_cast<size_t>(v)];
    if (inner[static_cast<size_t>(v)] < 0) {
      ASSERT_TRUE(in) << "voxel " << v << " inside (1 - a) r is not lumen";
    }
    if (outer[static_cast<size_t>(v)] >= 0) {
      ASSERT_FALSE(in) << "voxel " << v << " outside (1 + a) r is lumen";
    }
    differs += in != (plain.lumen.voxels[static_cast<size_t>(v)] != 0);
  }
  EXPECT_GT(differs, count(plain.lumen) / 20) << "the noise hardly changes the wall";
  EXPECT_EQ(components(noisy.lumen), 1);
}

TEST(PhantomVariants, BulgesWidenTheTruthRadiusAwayFromTheTips) {
  const Phantom plain = make_tree_phantom({.seed = 0, .scale = 0.5, .levels = 2});
  const Phantom bulged = make_tree_phantom({.seed = 0, .scale = 0.5, .levels = 2, .bulges = 2, .bulge_amplitude = 0.5});
  ASSERT_EQ(bulged.truth.curves.size(), plain.truth.curves.size());
  double widest = 1;
  for (size_t c = 0; c < plain.truth.curves.size(); ++c) {
    const PhantomCurve &a = plain.truth.curves[c], &b = bulged.truth.curves[c];
    ASSERT_EQ(a.points_mm, b.points_mm) << "seed 0 lays out the same tree with bulges";
    for (size_t i = 0; i < a.radius_mm.size(); ++i) {
      const double ratio = b.radius_mm[i] / a.radius_mm[i];
      EXPECT_GE(ratio, 1 - 1e-12);
      EXPECT_LE(ratio, 1 + 2 * 0.5 + 1e-12);  // two bulges may overlap
      widest = std::max(widest, ratio);
    }
    EXPECT_DOUBLE_EQ(b.radius_mm.back(), a.radius_mm.back()) << "tip radius of curve " << c;
    EXPECT_DOUBLE_EQ(b.radius_mm.front(), a.radius_mm.front());
  }
  EXPECT_GT(widest, 1.25);
  EXPECT_GT(count(bulged.lumen), count(plain.lumen));
}

TEST(PhantomVariants, ColonPocketsAndBulges) {
  const Phantom plain = make_colon_phantom({.seed = 0, .scale = 0.3, .fold_depth = 0.6});
  const Phantom pockets = make_colon_phantom({.seed = 0, .scale = 0.3, .fold_depth = 0.6, .pockets = 10, .pocket_depth = 1});
  EXPECT_GE(pockets.truth.pockets_mm.size(), 5u);
  EXPECT_EQ(pockets.truth.tips_mm, plain.truth.tips_mm);
  int64_t added = 0;
  for (size_t v = 0; v < plain.lumen.voxels.size(); ++v) {
    ASSERT_TRUE(!plain.lumen.voxels[v] || pockets.lumen.voxels[v]);
    added += pockets.lumen.voxels[v] && !plain.lumen.voxels[v];
  }
  EXPECT_GT(added, 0);
  EXPECT_EQ(components(pockets.lumen), 1);
  const Phantom bulged = make_colon_phantom({.seed = 0, .scale = 0.3, .fold_depth = 0.6, .bulges = 8});
  EXPECT_GT(count(bulged.lumen), count(plain.lumen));
  EXPECT_EQ(components(bulged.lumen), 1);
}

// At scale 1 (1 mm voxels): at 2 mm the thinnest level-4 tubes with noise can break into pieces.
TEST(PhantomVariants, EveryLevelAndSeedWithAllVariantsTogether) {
  for (int levels = 2; levels <= 4; ++levels) {
    for (uint32_t seed = 0; seed < 3; ++seed) {
      const TreePhantomOptions o{.seed = seed, .scale = 1.0, .levels = levels, .wall_noise = 0.15, .bulges = 2,
                                 .side_pockets = 2, .pocket_depth = 1};
      const Phantom p = make_tree_phantom(o);
      EXPECT_EQ(p.truth.tips_mm.size(), size_t{1} << levels);
      EXPECT_FALSE(p.truth.pockets_mm.empty());
      EXPECT_EQ(components(p.lumen), 1) << "levels " << levels << " seed " << seed;
    }
  }
}

TEST(PhantomVariants, DeterministicForAnyThreadCount) {
  const TreePhantomOptions o{.seed = 2, .scale = 0.5, .levels = 3, .wall_noise = 0.2, .bulges = 2, .side_pockets = 3};
  RunContext one, two;
  one.threads = 1;
  two.threads = 2;
  const Phantom a = make_tree_phantom(o, one), b = make_tree_phantom(o, two), c = make_tree_phantom(o, two);
  EXPECT_EQ(mask_hash(a), mask_hash(b));
  EXPECT_EQ(ct_hash(a), ct_hash(b));
  EXPECT_EQ(ct_hash(b), ct_hash(c));
  EXPECT_EQ(a.truth.pockets_mm, b.truth.pockets_mm);
  const ColonPhantomOptions co{.seed = 1, .scale = 0.3, .pockets = 6, .bulges = 4};
  EXPECT_EQ(ct_hash(make_colon_phantom(co, one)), ct_hash(make_colon_phantom(co, two)));
}

// Wall noise, bulges and pockets painted 7 slices at a time, as a command writes them.
TEST(PhantomVariants, SlabsPaintTheWholePhantomsVoxels) {
  const TreePhantomOptions o{.seed = 2, .scale = 0.5, .levels = 3, .wall_noise = 0.2, .bulges = 2, .side_pockets = 3};
  const Phantom whole = make_tree_phantom(o);
  const PhantomLayout layout = tree_phantom_layout(o);
  const int64_t slice = layout.grid.dims[0] * layout.grid.dims[1], per_slab = 7;
  std::vector<float> ct(static_cast<size_t>(slice * per_slab));
  std::vector<uint8_t> lumen(ct.size());
  for (int64_t k0 = 0; k0 < layout.grid.dims[2]; k0 += per_slab) {
    const int64_t slices = std::min(per_slab, layout.grid.dims[2] - k0);
    const auto n = static_cast<size_t>(slices * slice), at = static_cast<size_t>(k0 * slice);
    layout.paint(k0, slices, ct.data(), lumen.data(), {});
    ASSERT_TRUE(std::equal(ct.begin(), ct.begin() + n, whole.ct.voxels.begin() + at)) << "slab at " << k0;
    ASSERT_TRUE(std::equal(lumen.begin(), lumen.begin() + n, whole.lumen.voxels.begin() + at)) << "slab at " << k0;
  }
  EXPECT_EQ(layout.truth.pockets_mm, whole.truth.pockets_mm);
}

TEST(PhantomVariants, BadValuesAreInputErrors) {
  const auto tree = [](TreePhantomOptions o) {
    o.scale = 0.3;
    return make_tree_phantom(o);
  };
  EXPECT_THROW(tree({.wall_noise = -0.1}), InputError);
  EXPECT_THROW(tree({.wall_noise = 0.31}), InputError);
  EXPECT_THROW(tree({.wall_noise = std::nan("")}), InputError);
  EXPECT_THROW(tree({.bulges = -1}), InputError);
  EXPECT_THROW(tree({.bulges = 21}), InputError);
  EXPECT_THROW(tree({.bulge_amplitude = 0}), InputError);
  EXPECT_THROW(tree({.bulge_amplitude = 0.7}), InputError);
  EXPECT_THROW(tree({.side_pockets = -1}), InputError);
  EXPECT_THROW(tree({.side_pockets = 21}), InputError);
  EXPECT_THROW(tree({.pocket_depth = 0}), InputError);
  EXPECT_THROW(tree({.pocket_depth = 1.1}), InputError);
  const auto colon = [](ColonPhantomOptions o) {
    o.scale = 0.3;
    return make_colon_phantom(o);
  };
  EXPECT_THROW(colon({.pockets = -1}), InputError);
  EXPECT_THROW(colon({.pockets = 61}), InputError);
  EXPECT_THROW(colon({.pocket_depth = 1.5}), InputError);
  EXPECT_THROW(colon({.bulges = 61}), InputError);
  EXPECT_THROW(colon({.bulge_amplitude = 0}), InputError);
}

TEST(PhantomVariants, TruthJsonListsThePockets) {
  const Phantom p = make_tree_phantom({.seed = 0, .scale = 0.5, .levels = 2, .side_pockets = 2});
  const auto j = nlohmann::json::parse(phantom_truth_json(p));
  ASSERT_TRUE(j.contains("pockets_mm"));
  ASSERT_EQ(j["pockets_mm"].size(), p.truth.pockets_mm.size());
  ASSERT_EQ(j["pockets_ijk"].size(), p.truth.pockets_mm.size());
  ASSERT_EQ(j["pocket_radius_mm"].size(), p.truth.pockets_mm.size());
  ASSERT_FALSE(p.truth.pockets_mm.empty());
  EXPECT_NEAR(j["pockets_mm"][0][0].get<double>(), p.truth.pockets_mm[0].x, 1e-4);
  EXPECT_NEAR(j["pocket_radius_mm"][0].get<double>(), p.truth.pocket_radius_mm[0], 1e-4);
  const Phantom plain = make_tree_phantom({.seed = 0, .scale = 0.5, .levels = 2});
  EXPECT_TRUE(nlohmann::json::parse(phantom_truth_json(plain))["pockets_mm"].empty());
}

}  // namespace
}  // namespace skelnav
