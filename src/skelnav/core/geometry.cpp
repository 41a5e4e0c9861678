#include "skelnav/core/geometry.hpp"

#include <algorithm>
#include <cmath>

namespace skelnav {

Vec3 Geometry::index_vector_to_mm(const Vec3& d_ijk) const {
  const Vec3 s{d_ijk.x * spacing_mm.x, d_ijk.y * spacing_mm.y, d_ijk.z * spacing_mm.z};
  const auto& d = direction;
  return {d[0] * s.x + d[1] * s.y + d[2] * s.z, d[3] * s.x + d[4] * s.y + d[5] * s.z,
          d[6] * s.x + d[7] * s.y + d[8] * s.z};
}

Vec3 Geometry::index_to_mm(const Vec3& ijk) const { return origin_mm + index_vector_to_mm(ijk); }

Vec3 Geometry::mm_to_index(const Vec3& xyz_mm) const {
  // direction is orthonormal in every format we read, so its inverse is its transpose;
  // fall back to a general inverse when it is not.
  const auto& d = direction;
  const Vec3 p = xyz_mm - origin_mm;
  const double det = d[0] * (d[4] * d[8] - d[5] * d[7]) - d[1] * (d[3] * d[8] - d[5] * d[6]) +
                     d[2] * (d[3] * d[7] - d[4] * d[6]);
  std::array<double, 9> inv{};
  inv[0] = (d[4] * d[8] - d[5] * d[7]) / det;
  inv[1] = (d[2] * d[7] - d[1] * d[8]) / det;
  inv[2] = (d[1] * d[5] - d[2] * d[4]) / det;
  inv[3] = (d[5] * d[6] - d[3] * d[8]) / det;
  inv[4] = (d[0] * d[8] - d[2] * d[6]) / det;
  inv[5] = (d[2] * d[3] - d[0] * d[5]) / det;
  inv[6] = (d[3] * d[7] - d[4] * d[6]) / det;
  inv[7] = (d[1] * d[6] - d[0] * d[7]) / det;
  inv[8] = (d[0] * d[4] - d[1] * d[3]) / det;
  const Vec3 s{inv[0] * p.x + inv[1] * p.y + inv[2] * p.z, inv[3] * p.x + inv[4] * p.y + inv[5] * p.z,
               inv[6] * p.x + inv[7] * p.y + inv[8] * p.z};
  return {s.x / spacing_mm.x, s.y / spacing_mm.y, s.z / spacing_mm.z};
}

bool Geometry::contains_continuous(const Vec3& ijk) const {
  for (int a = 0; a < 3; ++a) {
    if (!(ijk[a] >= 0.0 && ijk[a] <= static_cast<double>(dims[a] - 1))) return false;
  }
  return true;
}

double Geometry::min_spacing_mm() const {
  return std::min({spacing_mm.x, spacing_mm.y, spacing_mm.z});
}

bool same_grid(const Geometry& a, const Geometry& b, double tolerance) {
  if (a.dims != b.dims) return false;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(a.spacing_mm[i] - b.spacing_mm[i]) > tolerance) return false;
    if (std::abs(a.origin_mm[i] - b.origin_mm[i]) > tolerance * 100) return false;
  }
  for (int i = 0; i < 9; ++i) {
    if (std::abs(a.direction[i] - b.direction[i]) > tolerance) return false;
  }
  return true;
}

}  // namespace skelnav
