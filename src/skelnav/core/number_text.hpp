#pragma once
// Numbers for messages people read: "260.4", not std::to_string's "260.387756".

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "skelnav/core/vec3.hpp"

namespace skelnav {

/// Up to `digits` significant digits, no trailing zeros (printf's %g); a value within 1e-12 of
/// 0 (the rounding left of an exact 0, as a DFS of 4e-14 mm) reads "0".
inline std::string number_text(double value, int digits = 6) {
  if (std::abs(value) < 1e-12) value = 0;
  char text[64];
  std::snprintf(text, sizeof text, "%.*g", digits, value);
  return text;
}

/// "(x, y, z)" with number_text's digits.
inline std::string vec_text(const Vec3& v, int digits = 6) {
  char text[192];
  std::snprintf(text, sizeof text, "(%.*g, %.*g, %.*g)", digits, v.x, digits, v.y, digits, v.z);
  return text;
}

/// "1 voxel", "2 voxels": a count with its noun, in the plural unless it is 1 (plural: the
/// noun + "s" when not given).
inline std::string count_text(int64_t count, const std::string& noun, const std::string& plural = {}) {
  return std::to_string(count) + " " + (count == 1 ? noun : plural.empty() ? noun + "s" : plural);
}

}  // namespace skelnav
