#pragma once
// Rotation-minimising frames by double reflection (Wang, Juttler, Zheng, Liu, "Computation
// of rotation minimizing frames", ACM TOG 2008): a reference vector carried along a
// sequence of points and unit tangents with the least twist, so a camera's up never
// flips or spins around the view. Cost: O(1) per step. Pure functions.

#include <vector>

#include "skelnav/core/vec3.hpp"

namespace skelnav {

/// One double-reflection step: reference r0 (unit, orthogonal to t0) at point x0 with
/// tangent t0, carried to x1 with tangent t1. Returns a unit vector orthogonal to t1.
/// Coincident points: the first reflection is skipped (pure tangent rotation).
Vec3 double_reflection_step(const Vec3& x0, const Vec3& t0, const Vec3& r0, const Vec3& x1, const Vec3& t1);

/// The minimal rotation (about t0 x t1) taking unit t0 to unit t1, applied to v: the
/// composition of the reflections across the planes orthogonal to t0 and to t0 + t1.
/// Opposite tangents (t1 = -t0): v is reflected across the plane orthogonal to t0.
Vec3 minimal_rotation(const Vec3& t0, const Vec3& t1, const Vec3& v);

/// Reference vectors along a whole polyline (tangents by central differences), starting
/// from r0 (made orthogonal to the first tangent). One vector per point; fewer than two
/// points: {r0 orthonormalised} or {}.
std::vector<Vec3> rotation_minimizing_frame(const std::vector<Vec3>& points_mm, const Vec3& r0);

}  // namespace skelnav
