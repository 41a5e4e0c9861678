// Gaussian smoothing of a polyline (see smooth_polyline.hpp).

#include "skelnav/skeleton/smooth_polyline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace skelnav {

std::vector<Vec3> smooth_gaussian(const std::vector<Vec3>& points, double step, double sigma) {
  const int64_t n = static_cast<int64_t>(points.size());
  if (n < 3 || !(sigma > 0) || !(step > 0)) return points;
  const int64_t half = static_cast<int64_t>(std::ceil(3 * sigma / step));
  std::vector<double> weight(static_cast<size_t>(half + 1));
  for (int64_t d = 0; d <= half; ++d) {
    const double x = static_cast<double>(d) * step / sigma;
    weight[static_cast<size_t>(d)] = std::exp(-0.5 * x * x);
  }
  std::vector<Vec3> out(points.size());
  for (int64_t m = 0; m < n; ++m) {
    // Symmetric window: the ends stay where they are and are not pulled inward.
    const int64_t w = std::min({half, m, n - 1 - m});
    Vec3 acc = points[static_cast<size_t>(m)] * weight[0];
    double total = weight[0];
    for (int64_t d = 1; d <= w; ++d) {
      const double wd = weight[static_cast<size_t>(d)];
      acc += (points[static_cast<size_t>(m - d)] + points[static_cast<size_t>(m + d)]) * wd;
      total += 2 * wd;
    }
    out[static_cast<size_t>(m)] = acc / total;
  }
  return out;
}

}  // namespace skelnav
