#include "skelnav/render/lumen_contents.hpp"

#include <algorithm>
#include <cstdio>
#include <vector>

#include "skelnav/core/error.hpp"

namespace skelnav {

LumenContents lumen_contents(const ScalarVolume& scan, const Region& region, double air_limit_hu, int64_t max_samples) {
  LumenContents out;
  out.air_limit_hu = air_limit_hu;
  if (region.empty()) return out;
  if (region.scan_geometry().dims != scan.geometry.dims)
    throw InputError("the region was made on another grid than the scan it is checked against");
  const int64_t n = region.size();
  const int64_t stride = std::max<int64_t>(1, (n + std::max<int64_t>(1, max_samples) - 1) / std::max<int64_t>(1, max_samples));
  std::vector<float> values;
  values.reserve(static_cast<size_t>(n / stride + 1));
  for (int64_t r = 0; r < n; r += stride) values.push_back(scan.at(region.scan_ijk_of(r)));
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(mid), values.end());
  out.median_hu = values[mid];
  out.sampled = static_cast<int64_t>(values.size());
  out.air = out.median_hu <= air_limit_hu;
  return out;
}

std::string lumen_warning(const LumenContents& c) {
  if (c.air || c.sampled == 0) return "";
  char text[400];
  std::snprintf(text, sizeof text,
                "the region's inside is not air (median %.0f HU, above %.0f HU: an organ mask around stool, fluid or "
                "tissue): the endoscopic view shows no wall, so marks and coverage of the wall mean nothing; the "
                "translucent soft preset shows the inside instead",
                c.median_hu, c.air_limit_hu);
  return text;
}

}  // namespace skelnav
