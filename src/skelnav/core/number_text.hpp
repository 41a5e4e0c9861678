#pragma once
// Numbers for messages people read: "260.4", not std::to_string's "260.387756".

#include <cstdio>
#include <string>

#include "skelnav/core/vec3.hpp"

namespace skelnav {

/// Up to `digits` significant digits, no trailing zeros (printf's %g).
inline std::string number_text(double value, int digits = 6) {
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

}  // namespace skelnav
