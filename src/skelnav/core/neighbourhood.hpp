#pragma once
// The 26 neighbours of a voxel as box linear-index offsets, with their lengths in
// mm, for a grid of given dims and spacing. Valid for every region voxel because
// the region's box is padded (core/region.hpp).

#include <array>
#include <cmath>
#include <cstdint>

#include "skelnav/core/geometry.hpp"

namespace skelnav {

struct Neighbour {
  int64_t offset;   // box linear-index offset
  Index3 step;      // (di, dj, dk), each in {-1, 0, 1}
  double length_mm; // physical distance between the two voxel centres
};

/// The 26 neighbours in a fixed order (k, then j, then i from -1 to 1).
inline std::array<Neighbour, 26> neighbours26(const Geometry& grid) {
  std::array<Neighbour, 26> out{};
  int n = 0;
  for (int dk = -1; dk <= 1; ++dk)
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        if (di == 0 && dj == 0 && dk == 0) continue;
        const double x = di * grid.spacing_mm.x, y = dj * grid.spacing_mm.y, z = dk * grid.spacing_mm.z;
        out[n++] = {di + grid.dims[0] * (dj + grid.dims[1] * dk), {di, dj, dk}, std::sqrt(x * x + y * y + z * z)};
      }
  return out;
}

}  // namespace skelnav
