#pragma once
// Geometry of a voxel grid in physical space, as ITK and DICOM define it (LPS):
//   xyz_mm = origin_mm + direction * (spacing_mm .* ijk)
// `direction` is row-major; its column c is the unit direction of index axis c.
// Linear index of voxel (i, j, k): i + nx * (j + ny * k).

#include <array>
#include <cstdint>

#include "skelnav/core/vec3.hpp"

namespace skelnav {

struct Geometry {
  Index3 dims{0, 0, 0};
  Vec3 spacing_mm{1, 1, 1};
  Vec3 origin_mm{0, 0, 0};
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};

  int64_t voxel_count() const { return dims[0] * dims[1] * dims[2]; }
  int64_t linear_index(int64_t i, int64_t j, int64_t k) const { return i + dims[0] * (j + dims[1] * k); }
  int64_t linear_index(const Index3& ijk) const { return linear_index(ijk[0], ijk[1], ijk[2]); }
  Index3 ijk_of(int64_t linear) const {
    return {linear % dims[0], (linear / dims[0]) % dims[1], linear / (dims[0] * dims[1])};
  }
  bool contains(const Index3& ijk) const {
    return ijk[0] >= 0 && ijk[1] >= 0 && ijk[2] >= 0 && ijk[0] < dims[0] && ijk[1] < dims[1] &&
           ijk[2] < dims[2];
  }
  /// Physical point (mm, LPS) of a continuous index.
  Vec3 index_to_mm(const Vec3& ijk) const;
  /// Continuous index of a physical point (mm, LPS); inverse of index_to_mm.
  Vec3 mm_to_index(const Vec3& xyz_mm) const;
  /// Physical direction (unit not guaranteed) of a displacement given in continuous index units.
  Vec3 index_vector_to_mm(const Vec3& d_ijk) const;
  /// True when the continuous index lies within the grid's voxel centres [0, n-1] on every axis.
  bool contains_continuous(const Vec3& ijk) const;
  /// The smallest voxel spacing (mm).
  double min_spacing_mm() const;
};

bool same_grid(const Geometry& a, const Geometry& b, double tolerance = 1e-4);

}  // namespace skelnav
