// tip_scores.hpp on hand-made points: exact matches, an end too far, two ends near one
// tip (counted once, the nearer wins), ties, sizes that disagree, empty inputs.

#include <gtest/gtest.h>

#include "skelnav/core/error.hpp"
#include "skelnav/phantom/tip_scores.hpp"

namespace skelnav {
namespace {

TEST(TipScores, ExactMatchesGiveRecallAndPrecisionOne) {
  const std::vector<Vec3> tips{{0, 0, 0}, {50, 0, 0}, {0, 50, 0}};
  const TipScores s = score_tips({{0, 50, 0}, {0, 0, 0}, {50, 0, 0}}, tips, {3, 3, 3}, 1.0);
  EXPECT_EQ(s.matched, 3);
  EXPECT_DOUBLE_EQ(s.recall, 1);
  EXPECT_DOUBLE_EQ(s.precision, 1);
  EXPECT_EQ(s.truth_of_end, (std::vector<int64_t>{2, 0, 1}));
  EXPECT_TRUE(s.unmatched_ends.empty());
  EXPECT_TRUE(s.unmatched_truth.empty());
}

TEST(TipScores, AnEndBeyondRadiusPlusTwoSpacingsIsNoMatch) {
  // Tolerance 3 + 2 x 1.5 = 6 mm: 5.9 matches, 6.1 does not.
  const std::vector<Vec3> tips{{0, 0, 0}, {100, 0, 0}};
  const TipScores s = score_tips({{5.9, 0, 0}, {106.1, 0, 0}}, tips, {3, 3}, 1.5);
  EXPECT_EQ(s.matched, 1);
  EXPECT_DOUBLE_EQ(s.recall, 0.5);
  EXPECT_DOUBLE_EQ(s.precision, 0.5);
  EXPECT_EQ(s.unmatched_ends, (std::vector<int64_t>{1}));
  EXPECT_EQ(s.unmatched_truth, (std::vector<int64_t>{1}));
  // Each tip's own radius sets its tolerance.
  EXPECT_EQ(score_tips({{106.1, 0, 0}}, {{100, 0, 0}}, {3.2}, 1.5).matched, 1);
}

TEST(TipScores, TwoEndsNearOneTipCountOnce) {
  const TipScores s = score_tips({{2, 0, 0}, {1, 0, 0}, {40, 0, 0}}, {{0, 0, 0}, {40, 0, 0}}, {4, 4}, 1.0);
  EXPECT_EQ(s.matched, 2);
  EXPECT_DOUBLE_EQ(s.recall, 1);
  EXPECT_DOUBLE_EQ(s.precision, 2.0 / 3);
  EXPECT_EQ(s.truth_of_end, (std::vector<int64_t>{-1, 0, 1}));  // the nearer end takes the tip
  EXPECT_EQ(s.unmatched_ends, (std::vector<int64_t>{0}));
}

TEST(TipScores, NearestPairsFirstAcrossTips) {
  // End 0 lies 1 mm from tip 1 and 3 mm from tip 0; end 1 lies 4 mm from tip 0 only.
  // Nearest first: (end 0, tip 1), then (end 1, tip 0): both tips found.
  const TipScores s = score_tips({{3, 0, 0}, {-4, 0, 0}}, {{0, 0, 0}, {4, 0, 0}}, {5, 5}, 0.5);
  EXPECT_EQ(s.matched, 2);
  EXPECT_EQ(s.truth_of_end, (std::vector<int64_t>{1, 0}));
}

TEST(TipScores, EmptyInputsAndMismatchedRadii) {
  const TipScores none = score_tips({}, {}, {}, 1.0);
  EXPECT_EQ(none.matched, 0);
  EXPECT_DOUBLE_EQ(none.recall, 1);
  EXPECT_DOUBLE_EQ(none.precision, 1);
  const TipScores no_ends = score_tips({}, {{0, 0, 0}}, {1}, 1.0);
  EXPECT_DOUBLE_EQ(no_ends.recall, 0);
  EXPECT_EQ(no_ends.unmatched_truth, (std::vector<int64_t>{0}));
  EXPECT_THROW(score_tips({}, {{0, 0, 0}}, {}, 1.0), InputError);
}

TEST(TipScores, TruthTipRadiiAndPockets) {
  PhantomTruth truth;
  PhantomCurve a, b;
  a.points_mm = {{0, 0, 0}, {10, 0, 0}};
  a.radius_mm = {5, 4};
  b.points_mm = {{5, 0, 0}, {5, 10, 0}};
  b.radius_mm = {3, 2};
  truth.curves = {a, b};
  truth.tips_mm = {{10, 0, 0}, {5, 10, 0}};
  EXPECT_EQ(truth_tip_radii_mm(truth), (std::vector<double>{4, 2}));
  truth.pockets_mm = {{0, 20, 0}, {0, 30, 0}};
  truth.pocket_radius_mm = {2, 6};
  EXPECT_EQ(pocket_near(truth, {0, 23.9, 0}, 1.0), 0);  // 3.9 <= 2 + 2
  EXPECT_EQ(pocket_near(truth, {0, 25.5, 0}, 1.0), 1);  // 4.5 <= 6 + 2, and past pocket 0's 4
  EXPECT_EQ(pocket_near(truth, {20, 0, 0}, 1.0), -1);
}

}  // namespace
}  // namespace skelnav
