// Double-reflection RMF: on a planar curve the rotation-minimising reference vector that
// starts along the plane normal stays the normal (exact truth); on a helix the frame stays
// orthonormal and its total twist matches the analytic RMF of a helix.
#include "skelnav/camera/rotation_minimizing_frame.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace skelnav {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(RotationMinimizingFrame, PlanarCurveKeepsTheNormal) {
  std::vector<Vec3> pts;
  for (int i = 0; i <= 400; ++i) {
    const double a = 3 * kPi * i / 400;   // wiggly planar curve in z = 0
    pts.push_back({10 * std::cos(a) + 0.3 * a, 6 * std::sin(2 * a), 0});
  }
  const auto frame = rotation_minimizing_frame(pts, {0, 0, 1});
  ASSERT_EQ(frame.size(), pts.size());
  for (const Vec3& r : frame) {
    EXPECT_NEAR(r.z, 1.0, 1e-9);
  }
}

TEST(RotationMinimizingFrame, HelixTwistMatchesAnalyticRmf) {
  // Helix (R cos t, R sin t, c t): the RMF rotates against the Frenet frame at rate
  // torsion * speed = c / sqrt(R^2 + c^2) per unit t. So after t the RMF vector's angle
  // to the principal normal is -c t / sqrt(R^2 + c^2) (up to the start angle).
  const double R = 5, c = 2, T = 4 * kPi;
  std::vector<Vec3> pts;
  const int n = 4000;
  for (int i = 0; i <= n; ++i) {
    const double t = T * i / n;
    pts.push_back({R * std::cos(t), R * std::sin(t), c * t});
  }
  // Start along the principal normal (-cos t, -sin t, 0) at t = 0.
  const auto frame = rotation_minimizing_frame(pts, {-1, 0, 0});
  for (int i = 0; i <= n; i += 500) {
    const double t = T * i / n;
    const Vec3 tangent = normalized(Vec3{-R * std::sin(t), R * std::cos(t), c});
    const Vec3 normal{-std::cos(t), -std::sin(t), 0};
    const Vec3 binormal = cross(tangent, normal);
    const Vec3& r = frame[static_cast<size_t>(i)];
    EXPECT_NEAR(dot(r, tangent), 0.0, 2e-3);   // discrete (central-difference) tangents
    EXPECT_NEAR(norm(r), 1.0, 1e-9);
    const double angle = std::atan2(dot(r, binormal), dot(r, normal));
    const double expected = -c * t / std::sqrt(R * R + c * c);
    const double diff = std::remainder(angle - expected, 2 * kPi);
    EXPECT_NEAR(diff, 0.0, 2e-3) << "t = " << t;
  }
}

TEST(RotationMinimizingFrame, MinimalRotationMapsTangentAndKeepsAxis) {
  const Vec3 t0 = normalized(Vec3{1, 2, 3}), t1 = normalized(Vec3{-2, 1, 0.5});
  const Vec3 img = minimal_rotation(t0, t1, t0);
  EXPECT_NEAR(distance(img, t1), 0.0, 1e-12);
  const Vec3 axis = normalized(cross(t0, t1));
  EXPECT_NEAR(distance(minimal_rotation(t0, t1, axis), axis), 0.0, 1e-12);
  const Vec3 v{0.3, -0.7, 0.2};
  EXPECT_NEAR(norm(minimal_rotation(t0, t1, v)), norm(v), 1e-12);
  // Opposite tangents: still maps t0 to t1.
  EXPECT_NEAR(distance(minimal_rotation(t0, -t0, t0), -t0), 0.0, 1e-12);
}

}  // namespace
}  // namespace skelnav
