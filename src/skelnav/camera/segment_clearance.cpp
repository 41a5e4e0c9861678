#include "skelnav/camera/segment_clearance.hpp"

#include <algorithm>
#include <cmath>

#include "skelnav/core/region_field.hpp"

namespace skelnav {

namespace {

constexpr double kSqrt3 = 1.7320508075688772;

double dfb_at(const Region& region, std::span<const float> dfb_mm, const Vec3& p_mm) {
  return sample_region_field_mm(region, dfb_mm, p_mm, 0.0f);
}

}  // namespace

double clear_fraction(const Region& region, std::span<const float> dfb_mm, const Vec3& a_mm, const Vec3& b_mm,
                      double threshold_mm, const ClearanceOptions& options) {
  if (region.empty()) return 0.0;
  const Vec3 d = b_mm - a_mm;
  const double length = norm(d);
  const double f0 = dfb_at(region, dfb_mm, a_mm);
  if (!(f0 >= threshold_mm)) return 0.0;
  if (!(length > 0)) return 1.0;
  const double min_step = std::max(options.min_step_voxels, 1e-4) * region.scan_geometry().min_spacing_mm();
  double s = 0;       // last clear arc length along the segment
  double f = f0;
  while (s < length) {
    const double step = std::max((f - threshold_mm) / kSqrt3, min_step);
    const double s_next = std::min(s + step, length);
    const double f_next = dfb_at(region, dfb_mm, a_mm + d * (s_next / length));
    if (!(f_next >= threshold_mm)) {
      // The crossing lies in (s, s_next]: bisect, keeping the clear end.
      double lo = s, hi = s_next;
      for (int it = 0; it < options.bisection_steps; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (dfb_at(region, dfb_mm, a_mm + d * (mid / length)) >= threshold_mm)
          lo = mid;
        else
          hi = mid;
      }
      return lo / length;
    }
    s = s_next;
    f = f_next;
  }
  return 1.0;
}

bool segment_is_clear(const Region& region, std::span<const float> dfb_mm, const Vec3& a_mm, const Vec3& b_mm,
                      double threshold_mm, const ClearanceOptions& options) {
  return clear_fraction(region, dfb_mm, a_mm, b_mm, threshold_mm, options) >= 1.0;
}

}  // namespace skelnav
