// Length of a skeleton path without its staircase (see path_length.hpp).

#include "skelnav/skeleton/path_length.hpp"

#include "skelnav/skeleton/smooth_polyline.hpp"

namespace skelnav {

double smoothed_length_mm(const SkeletonPath& path) {
  const std::vector<Vec3> smooth = smooth_gaussian(path.xyz_mm, 1.0, kLengthSmoothingPoints);
  double total = 0;
  for (size_t i = 1; i < smooth.size(); ++i) total += distance(smooth[i - 1], smooth[i]);
  return total;
}

}  // namespace skelnav
