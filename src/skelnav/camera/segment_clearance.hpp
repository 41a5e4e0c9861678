#pragma once
// Marching straight segments through the trilinear DFB field of a region: is a move
// (or a sight line) inside the navigable region, and how far can it go?
//
// The DFB on the voxel grid is 1-Lipschitz (a distance), so its trilinear interpolant
// changes by at most sqrt(3) mm per mm of motion. The march is sphere tracing: from a
// sample of DFB f the next sample is (f - threshold) / sqrt(3) further on (never less
// than min_step_voxels * smallest spacing), so between samples the DFB stays above
// threshold - sqrt(3) * min step. At the first sample below the threshold, the crossing
// is refined by bisection on the segment.
//
// Cost: O(segment length / step) trilinear lookups (8 voxel reads each); the step is
// large in the open and small near the wall. Thread safe (reads only).
// Degenerate: a zero-length segment is clear iff its start is at or above threshold.

#include <span>

#include "skelnav/core/region.hpp"
#include "skelnav/core/vec3.hpp"

namespace skelnav {

struct ClearanceOptions {
  double min_step_voxels = 0.05;   // smallest march step, in smallest-spacing units
  int bisection_steps = 12;        // refinement of the first crossing
};

/// Largest t in [0, 1] such that the march from a toward b stays at DFB >= threshold_mm
/// up to a + t (b - a) (within the march tolerance). 0 when a itself is below threshold.
double clear_fraction(const Region& region, std::span<const float> dfb_mm, const Vec3& a_mm, const Vec3& b_mm,
                      double threshold_mm, const ClearanceOptions& options = {});

/// True when the whole segment a -> b stays at DFB >= threshold_mm (a sight line / a move).
bool segment_is_clear(const Region& region, std::span<const float> dfb_mm, const Vec3& a_mm, const Vec3& b_mm,
                      double threshold_mm, const ClearanceOptions& options = {});

}  // namespace skelnav
