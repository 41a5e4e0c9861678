#include "skelnav/core/region_field.hpp"

#include <cmath>

namespace skelnav {

float sample_region_field_box(const Region& region, std::span<const float> field, const Vec3& box_ijk,
                              float outside_value) {
  const double fx = std::floor(box_ijk.x), fy = std::floor(box_ijk.y), fz = std::floor(box_ijk.z);
  if (!std::isfinite(fx) || !std::isfinite(fy) || !std::isfinite(fz)) return outside_value;
  const auto i = static_cast<int64_t>(fx), j = static_cast<int64_t>(fy), k = static_cast<int64_t>(fz);
  const double tx = box_ijk.x - fx, ty = box_ijk.y - fy, tz = box_ijk.z - fz;
  double acc = 0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const double w = (dx ? tx : 1 - tx) * (dy ? ty : 1 - ty) * (dz ? tz : 1 - tz);
    if (w == 0) continue;
    acc += w * region_field_at_box_ijk(region, field, i + dx, j + dy, k + dz, outside_value);
  }
  return static_cast<float>(acc);
}

Vec3 region_field_gradient_mm(const Region& region, std::span<const float> field, const Vec3& xyz_mm, double h_mm,
                              float outside_value) {
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    Vec3 step;
    step[a] = h_mm;
    const double plus = sample_region_field_mm(region, field, xyz_mm + step, outside_value);
    const double minus = sample_region_field_mm(region, field, xyz_mm - step, outside_value);
    g[a] = (plus - minus) / (2 * h_mm);
  }
  return g;
}

}  // namespace skelnav
