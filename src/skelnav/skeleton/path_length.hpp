#pragma once
// The length of a skeleton path as a user means it: of the curve the voxel path follows, not
// of its staircase.

#include "skelnav/skeleton/skeleton.hpp"

namespace skelnav {

/// Points of the Gaussian that smooths a voxel path before its length is taken (sigma, in
/// path points). A 26-connected path along an oblique line alternates face, edge and corner
/// steps (a pattern a few points long), and sums up to 8% (isotropic) to over 25% (slices
/// 2.5x thicker) more than the line; two points of smoothing take that out, and shorten a
/// bend of radius R by about (2 voxels / R)^2 / 2 (0.5% for R = 20 voxels).
constexpr double kLengthSmoothingPoints = 2.0;

/// Length (mm) of `path` after Gaussian smoothing of its points (kLengthSmoothingPoints; the
/// two ends held: a path that ends on the wall is measured to the wall). The paper's DFS and
/// SkeletonPath::length_mm() are measured along the voxel steps and stay longer.
/// Cost: O(points). A path of 0 or 1 point: 0; of 2 points: their distance.
double smoothed_length_mm(const SkeletonPath& path);

}  // namespace skelnav
