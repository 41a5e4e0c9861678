#pragma once
// Gaussian smoothing of a polyline's points, shared by the flight path and the path length.

#include <vector>

#include "skelnav/core/vec3.hpp"

namespace skelnav {

/// Each point replaced by the Gaussian-weighted mean of its neighbours along the polyline, for
/// points `step` apart (in whatever unit sigma is given: mm for equally spaced samples, 1 for
/// "points"). The window is cut to 3 sigma and shrunk symmetrically near the ends, so the two
/// end points stay where they are and are not pulled inward. Cost: O(points * sigma / step).
/// Fewer than 3 points, or sigma <= 0: returned unchanged.
std::vector<Vec3> smooth_gaussian(const std::vector<Vec3>& points, double step, double sigma);

}  // namespace skelnav
