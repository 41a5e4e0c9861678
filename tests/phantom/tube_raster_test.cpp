// The tube rasteriser (phantom_detail.hpp) against brute force: for every voxel, the
// signed distance to the surface of the tube around the nearest axis point, over all
// segments of the polyline; thread-count independence; the wall factor (noise).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "skelnav/phantom/phantom_detail.hpp"

namespace skelnav {
namespace {

// A bent, helical curve with a radius that varies along it, plus a branch.
std::vector<PhantomCurve> test_curves() {
  PhantomCurve c;
  for (int q = 0; q <= 400; ++q) {
    const double t = q / 400.0;
    c.points_mm.push_back({30 * std::cos(2.5 * t), 30 * std::sin(2.5 * t) - 5, -25 + 50 * t});
    c.radius_mm.push_back(4 + 2 * std::sin(9 * t));
  }
  PhantomCurve b;
  b.parent = 0;
  b.level = 1;
  const Vec3 start = c.points_mm[200];
  for (int q = 0; q <= 100; ++q) b.points_mm.push_back(start + Vec3{-0.2 * q, 0.05 * q, 0.1 * q}), b.radius_mm.push_back(2.5);
  return {c, b};
}

Geometry test_grid() {
  Geometry g;
  g.dims = {48, 44, 40};
  g.spacing_mm = {1.6, 1.7, 1.9};
  g.origin_mm = {-38, -40, -37};
  return g;
}

TEST(TubeRaster, MatchesBruteForceNearestAxisPoint) {
  const auto curves = test_curves();
  const Geometry g = test_grid();
  const double outer = 3.0;
  std::vector<float> sd(static_cast<size_t>(g.voxel_count()), std::numeric_limits<float>::infinity());
  detail::rasterize_tubes(curves, outer, g, sd.data(), {});
  int64_t inside = 0, checked = 0;
  for (int64_t v = 0; v < g.voxel_count(); ++v) {
    const Vec3 p = g.index_to_mm(to_vec3(g.ijk_of(v)));
    double expected = std::numeric_limits<double>::infinity();
    for (const PhantomCurve& c : curves) {
      // Nearest point over every segment of this curve, then its radius.
      double best_d = std::numeric_limits<double>::infinity(), best_r = 0;
      for (size_t i = 1; i < c.points_mm.size(); ++i) {
        const Vec3 a = c.points_mm[i - 1], ab = c.points_mm[i] - a;
        const double t = std::clamp(dot(p - a, ab) / dot(ab, ab), 0.0, 1.0);
        const double d = norm(p - (a + ab * t));
        if (d < best_d) best_d = d, best_r = c.radius_mm[i - 1] * (1 - t) + c.radius_mm[i] * t;
      }
      expected = std::min(expected, best_d - best_r);
    }
    const float got = sd[static_cast<size_t>(v)];
    if (expected <= outer) {
      ++checked;
      // The rasteriser uses every few points as a segment (about one voxel long): the
      // chordal error of this curve is far below 0.05 mm.
      ASSERT_NEAR(got, expected, 0.05) << "voxel " << v;
      inside += expected < 0;
      if (std::abs(expected) > 0.05) {
        ASSERT_EQ(got < 0, expected < 0) << "voxel " << v;
      }
    } else {
      ASSERT_GT(got, outer - 0.05) << "voxel " << v;  // far voxels keep +inf or a larger value
    }
  }
  EXPECT_GT(inside, 1000);
  EXPECT_GT(checked, inside);
}

TEST(TubeRaster, SameForAnyThreadCount) {
  const auto curves = test_curves();
  const Geometry g = test_grid();
  std::vector<float> one(static_cast<size_t>(g.voxel_count()), std::numeric_limits<float>::infinity());
  std::vector<float> two = one;
  RunContext serial;
  serial.threads = 1;
  RunContext par;
  par.threads = 2;
  detail::rasterize_tubes(curves, 2.0, g, one.data(), serial);
  detail::rasterize_tubes(curves, 2.0, g, two.data(), par);
  EXPECT_TRUE(one == two);
}

// A wall factor f scales the radius at the nearest axis point by (1 + f): a constant f
// gives the tubes of radius r (1 + f) (to float rounding), the same for any thread count;
// a pure angular f (WallNoise) stays within its amplitude.
TEST(TubeRaster, WallFactorScalesTheRadiusAtTheNearestAxisPoint) {
  const auto curves = test_curves();
  const Geometry g = test_grid();
  const float inf = std::numeric_limits<float>::infinity();
  for (const double f : {0.0, 0.2, -0.25}) {
    std::vector<float> perturbed(static_cast<size_t>(g.voxel_count()), inf), scaled = perturbed;
    detail::rasterize_tubes(curves, 3.0, g, perturbed.data(), {}, [f](int, double, const Vec3&) { return f; });
    auto wider = curves;
    for (PhantomCurve& c : wider)
      for (double& r : c.radius_mm) r *= 1 + f;
    detail::rasterize_tubes(wider, 3.0 - 6 * f, g, scaled.data(), {});  // reaches every voxel compared (sd < 2)
    int64_t inside = 0;
    for (size_t v = 0; v < perturbed.size(); ++v) {
      if (!(perturbed[v] < 2.0f)) continue;
      ASSERT_NEAR(perturbed[v], scaled[v], 1e-4) << "f " << f << " voxel " << v;
      inside += perturbed[v] < 0;
    }
    EXPECT_GT(inside, 500);
  }
  const detail::WallNoise noise(curves, 0.3, 7);
  const detail::WallFactor factor = [&noise](int c, double s, const Vec3& o) { return noise(c, s, o); };
  std::vector<float> one(static_cast<size_t>(g.voxel_count()), inf), two = one;
  RunContext serial, par;
  serial.threads = 1;
  par.threads = 2;
  detail::rasterize_tubes(curves, 5.0, g, one.data(), serial, factor);
  detail::rasterize_tubes(curves, 5.0, g, two.data(), par, factor);
  EXPECT_TRUE(one == two);
  double lo = 0, hi = 0;
  for (int c = 0; c < 2; ++c)
    for (double s = 0; s < curves[static_cast<size_t>(c)].length_mm(); s += 0.7)
      for (double theta = 0; theta < 6.3; theta += 0.3) {
        const double v = noise.at_angle(c, s, theta);
        lo = std::min(lo, v), hi = std::max(hi, v);
      }
  EXPECT_GE(lo, -0.3);
  EXPECT_LE(hi, 0.3);
  EXPECT_LT(lo, -0.1);  // and it does perturb
  EXPECT_GT(hi, 0.1);
}

TEST(TubeCurves, SplineResampleAndClearance) {
  const PhantomCurve c = detail::spline_curve({{{0, 0, 0}, 3}, {{10, 0, 0}, 4}, {{20, 10, 0}, 5}}, 0.25);
  EXPECT_LT(distance(c.points_mm.front(), Vec3{0, 0, 0}), 1e-9);
  EXPECT_LT(distance(c.points_mm.back(), Vec3{20, 10, 0}), 1e-9);
  for (size_t i = 1; i < c.points_mm.size(); ++i) EXPECT_LE(distance(c.points_mm[i - 1], c.points_mm[i]), 0.2501);
  // A hairpin whose legs are closer than their radii is caught; a wide U is not.
  const auto u_turn = [](double half_width) {
    PhantomCurve u;
    for (int q = 0; q <= 600; ++q) {
      const double s = q / 600.0 * (200 + std::numbers::pi * half_width);
      Vec3 p;
      if (s < 100) p = {-half_width, 100 - s, 0};
      else if (s < 100 + std::numbers::pi * half_width) {
        const double a = (s - 100) / half_width;
        p = {-half_width * std::cos(a), -half_width * std::sin(a), 0};
      } else p = {half_width, s - 100 - std::numbers::pi * half_width, 0};
      u.points_mm.push_back(p);
      u.radius_mm.push_back(5);
    }
    return u;
  };
  EXPECT_GT(detail::clearance_deficit_mm({u_turn(4)}, 1.0, 1.0, 1.0), 0.0);
  EXPECT_LE(detail::clearance_deficit_mm({u_turn(20)}, 1.0, 1.0, 1.0), 0.0);
  EXPECT_LT(detail::min_bend_ratio(u_turn(4), 2.0, 1.0), 1.0);
  EXPECT_GT(detail::min_bend_ratio(u_turn(20), 2.0, 1.0), 1.0);
}

}  // namespace
}  // namespace skelnav
