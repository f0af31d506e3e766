#include <gtest/gtest.h>

#include <set>

#include "splam_mm/core/vision/lcd_evaluation.h"

using namespace splam_mm::core;

TEST(LcdEvaluation, PrecisionRecallAndSweepOnHandMadeRecords) {
  // 8 images; images 5, 6, 7, 8 revisit images 1, 2, 3, 4.
  const std::set<std::pair<int, int>> loops{{5, 1}, {6, 2}, {7, 3}, {8, 4}};
  auto gt = [&](int i, int j) { return loops.count({i, j}) > 0; };
  std::vector<LcdRecord> r(8);
  for (int i = 0; i < 8; ++i) r[i].image = i + 1;
  r[4] = {5, 1, 0.50, true, true};    // true positive
  r[5] = {6, 2, 0.30, true, true};    // true positive
  r[6] = {7, 1, 0.20, true, true};    // false positive (wrong image)
  r[7] = {8, 4, 0.10, true, false};   // right but below H: not accepted
  r[2] = {3, 1, 0.05, false, false};  // not verified: never counted
  const LcdMetrics m = evaluateLoopClosures(r, gt, 8);
  EXPECT_EQ(m.positives, 4);
  EXPECT_EQ(m.accepted, 3);
  EXPECT_EQ(m.true_positives, 2);
  EXPECT_EQ(m.false_positives, 1);
  EXPECT_DOUBLE_EQ(m.precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(m.recall, 0.5);
  // Thresholds 0.5, 0.3: 2 TP, no FP; 0.2 brings the false positive.
  EXPECT_DOUBLE_EQ(m.recall_at_100_precision, 0.5);
  EXPECT_DOUBLE_EQ(m.threshold_at_100_precision, 0.30);
}

TEST(LcdEvaluation, NoGroundTruthLoopsAndNothingAccepted) {
  std::vector<LcdRecord> r(3);
  for (int i = 0; i < 3; ++i) r[i].image = i + 1;
  const LcdMetrics m = evaluateLoopClosures(
      r, [](int, int) { return false; }, 3);
  EXPECT_EQ(m.positives, 0);
  EXPECT_EQ(m.accepted, 0);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
  EXPECT_DOUBLE_EQ(m.recall, 0.0);
  EXPECT_DOUBLE_EQ(m.recall_at_100_precision, 0.0);
}

TEST(LcdEvaluation, TiedValuesWithAFalsePositiveCountTogether) {
  auto gt = [](int i, int j) { return i == 3 && j == 1; };
  std::vector<LcdRecord> r{
      {1, 0, 0, false, false}, {2, 1, 0.4, true, true}, {3, 1, 0.4, true, true}};
  const LcdMetrics m = evaluateLoopClosures(r, gt, 3);
  EXPECT_EQ(m.positives, 1);
  EXPECT_DOUBLE_EQ(m.recall_at_100_precision, 0.0);  // 0.4 accepts the false one too
}
