// Tip matching of skeleton ends against a phantom's truth tips; see tip_scores.hpp.

#include "skelnav/phantom/tip_scores.hpp"

#include <algorithm>
#include <string>

#include "skelnav/core/error.hpp"

namespace skelnav {

TipScores score_tips(const std::vector<Vec3>& ends_mm, const std::vector<Vec3>& truth_tips_mm,
                     const std::vector<double>& truth_tip_radius_mm, double largest_spacing_mm) {
  if (truth_tips_mm.size() != truth_tip_radius_mm.size()) {
    throw InputError("score_tips: " + std::to_string(truth_tips_mm.size()) + " truth tips but " +
                     std::to_string(truth_tip_radius_mm.size()) + " radii");
  }
  struct Pair {
    double d;
    size_t truth, end;
  };
  std::vector<Pair> pairs;
  for (size_t t = 0; t < truth_tips_mm.size(); ++t) {
    const double tolerance = truth_tip_radius_mm[t] + 2 * largest_spacing_mm;
    for (size_t e = 0; e < ends_mm.size(); ++e) {
      const double d = distance(truth_tips_mm[t], ends_mm[e]);
      if (d <= tolerance) pairs.push_back({d, t, e});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.d != b.d ? a.d < b.d : a.truth != b.truth ? a.truth < b.truth : a.end < b.end;
  });
  TipScores out;
  out.truth_of_end.assign(ends_mm.size(), -1);
  std::vector<uint8_t> truth_used(truth_tips_mm.size(), 0);
  for (const Pair& p : pairs) {
    if (truth_used[p.truth] || out.truth_of_end[p.end] >= 0) continue;
    truth_used[p.truth] = 1;
    out.truth_of_end[p.end] = static_cast<int64_t>(p.truth);
    ++out.matched;
  }
  for (size_t e = 0; e < ends_mm.size(); ++e)
    if (out.truth_of_end[e] < 0) out.unmatched_ends.push_back(static_cast<int64_t>(e));
  for (size_t t = 0; t < truth_tips_mm.size(); ++t)
    if (!truth_used[t]) out.unmatched_truth.push_back(static_cast<int64_t>(t));
  const auto m = static_cast<double>(out.matched);
  if (!truth_tips_mm.empty()) out.recall = m / static_cast<double>(truth_tips_mm.size());
  if (!ends_mm.empty()) out.precision = m / static_cast<double>(ends_mm.size());
  return out;
}

std::vector<double> truth_tip_radii_mm(const PhantomTruth& truth) {
  std::vector<double> radii;
  for (size_t t = 0; t < truth.tips_mm.size() && t < truth.curves.size(); ++t)
    radii.push_back(truth.curves[t].radius_mm.empty() ? 0.0 : truth.curves[t].radius_mm.back());
  return radii;
}

int64_t pocket_near(const PhantomTruth& truth, const Vec3& p_mm, double largest_spacing_mm) {
  int64_t best = -1;
  double best_d = 0;
  for (size_t i = 0; i < truth.pockets_mm.size(); ++i) {
    const double d = distance(truth.pockets_mm[i], p_mm);
    if (d <= truth.pocket_radius_mm[i] + 2 * largest_spacing_mm && (best < 0 || d < best_d)) {
      best = static_cast<int64_t>(i);
      best_d = d;
    }
  }
  return best;
}

}  // namespace skelnav
