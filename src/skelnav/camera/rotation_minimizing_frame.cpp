#include "skelnav/camera/rotation_minimizing_frame.hpp"

#include <cmath>

namespace skelnav {

namespace {

/// Reflection of v across the plane through the origin orthogonal to u (u != 0).
Vec3 reflect(const Vec3& u, const Vec3& v) { return v - u * (2.0 * dot(u, v) / dot(u, u)); }

/// v made orthogonal to unit t and unit; a fallback axis when v is (nearly) along t.
Vec3 orthonormal_to(const Vec3& t, const Vec3& v) {
  Vec3 r = v - t * dot(t, v);
  if (norm(r) < 1e-9) {
    const Vec3 axis = std::fabs(t.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    r = axis - t * dot(t, axis);
  }
  return normalized(r);
}

}  // namespace

Vec3 double_reflection_step(const Vec3& x0, const Vec3& t0, const Vec3& r0, const Vec3& x1, const Vec3& t1) {
  const Vec3 v1 = x1 - x0;
  Vec3 r_l = r0, t_l = t0;
  if (dot(v1, v1) > 1e-24) {
    r_l = reflect(v1, r0);
    t_l = reflect(v1, t0);
  }
  const Vec3 v2 = t1 - t_l;
  Vec3 r1 = dot(v2, v2) > 1e-24 ? reflect(v2, r_l) : r_l;
  return orthonormal_to(normalized(t1), r1);
}

Vec3 minimal_rotation(const Vec3& t0, const Vec3& t1, const Vec3& v) {
  const Vec3 sum = t0 + t1;
  const Vec3 once = reflect(t0, v);
  if (dot(sum, sum) < 1e-20) return once;   // opposite tangents: no unique minimal rotation
  return reflect(sum, once);
}

std::vector<Vec3> rotation_minimizing_frame(const std::vector<Vec3>& points_mm, const Vec3& r0) {
  const size_t n = points_mm.size();
  if (n == 0) return {};
  if (n == 1) return {normalized(r0)};
  std::vector<Vec3> tangents(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3& a = points_mm[i == 0 ? 0 : i - 1];
    const Vec3& b = points_mm[i + 1 == n ? n - 1 : i + 1];
    Vec3 t = normalized(b - a);
    if (norm(t) == 0) t = i > 0 ? tangents[i - 1] : Vec3{1, 0, 0};
    tangents[i] = t;
  }
  std::vector<Vec3> frame(n);
  frame[0] = orthonormal_to(tangents[0], r0);
  for (size_t i = 0; i + 1 < n; ++i)
    frame[i + 1] = double_reflection_step(points_mm[i], tangents[i], frame[i], points_mm[i + 1], tangents[i + 1]);
  return frame;
}

}  // namespace skelnav
