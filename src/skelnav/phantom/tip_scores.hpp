#pragma once
// Skeleton ends against a phantom's truth tips (issue 25; bench/accuracy and tests).
//
// One-to-one matching, nearest pairs first (ties by truth index, then end index): an end
// and a truth tip pair up when they lie within (the tip's radius + 2 x the grid's largest
// spacing) of each other and neither is taken yet. recall = matched / truth tips,
// precision = matched / ends (1 when the denominator is 0). Cost O(ends x tips log).
// Plain vectors of points in mm, so the phantom module needs no skeleton type: the ends
// of a skeleton are its centerline's first point (E) and each branch path's first point
// (its tip).

#include <cstdint>
#include <vector>

#include "skelnav/core/vec3.hpp"
#include "skelnav/phantom/phantom.hpp"

namespace skelnav {

struct TipScores {
  int64_t matched = 0;
  double recall = 1, precision = 1;
  std::vector<int64_t> truth_of_end;      // per end: the truth tip it matched, or -1
  std::vector<int64_t> unmatched_ends;    // indices into ends (false tips), ascending
  std::vector<int64_t> unmatched_truth;   // indices into the truth tips (missed tips), ascending
};

/// Scores ends_mm against truth_tips_mm (radius truth_tip_radius_mm[t] at each; same
/// length, else InputError). largest_spacing_mm: the grid's largest voxel spacing.
TipScores score_tips(const std::vector<Vec3>& ends_mm, const std::vector<Vec3>& truth_tips_mm,
                     const std::vector<double>& truth_tip_radius_mm, double largest_spacing_mm);

/// The radius at each of truth.tips_mm: the last radius of the curve it ends.
std::vector<double> truth_tip_radii_mm(const PhantomTruth& truth);

/// The pocket of truth.pockets_mm within (its radius + 2 x largest spacing) of p, nearest
/// first; -1 when none.
int64_t pocket_near(const PhantomTruth& truth, const Vec3& p_mm, double largest_spacing_mm);

}  // namespace skelnav
