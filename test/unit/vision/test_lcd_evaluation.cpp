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

TEST(LcdEvaluation, StageLossesPutEachPositiveImageInOneStage) {
  // Images 4..9 revisit image 1 (and 9 also image 2); 10 is no revisit.
  auto gt = [](int i, int j) { return i >= 4 && i <= 9 && (j == 1 || (i == 9 && j == 2)); };
  std::vector<LcdRecord> r{
      {1, 0, 0, false, false},        {2, 0, 0, false, false},
      {3, 0, 0, false, false},        {4, 1, 0.5, true, true, false},  // matches all in LTM
      {5, 0, 0, false, false},        {6, 3, 0.6, false, false},       // wrong hypothesis >= H
      {7, 1, 0.05, true, false},      {8, 1, 0.5, false, false},       // below H; refused
      {9, 2, 0.4, true, true},        {10, 2, 0.3, true, true}};       // TP; FP on a non-loop
  const LcdStageLosses l = countStageLosses(r, gt, 0.11);
  EXPECT_EQ(l.positives, 6);
  EXPECT_EQ(l.not_in_wm, 1);
  EXPECT_EQ(l.no_hypothesis, 1);
  EXPECT_EQ(l.wrong_hypothesis, 1);
  EXPECT_EQ(l.below_threshold, 1);
  EXPECT_EQ(l.rejected, 1);
  EXPECT_EQ(l.accepted, 1);
  EXPECT_EQ(l.false_reaching_h, 2);  // images 6 and 10
  EXPECT_EQ(l.false_accepted, 1);    // image 10
}
