#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "splam_mm/core/vision/likelihood.h"
#include "vision_test_util.h"

using namespace splam_mm::core;

namespace {

/** A vocabulary whose nodes have exactly the given word ids (distinct random descriptors). */
void addBag(Vocabulary* voc, NodeId node, const std::vector<WordId>& ids, std::mt19937* rng) {
  std::vector<VisualWord> words(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    words[i].word_id = ids[i];
    words[i].descriptor = vision_test::randomDescriptor(rng);
  }
  ASSERT_TRUE(voc->addExistingNode(node, words).ok());
}

}  // namespace

TEST(TfIdf, ScoresOfHandBuiltBags) {
  std::mt19937 rng(1);
  Vocabulary voc;
  addBag(&voc, 1, {1, 2, 3, 4}, &rng);
  addBag(&voc, 2, {1, 5, 6, 7}, &rng);
  addBag(&voc, 3, {8, 9, 10, 11}, &rng);
  addBag(&voc, 10, {1, 2, 3, 12}, &rng);  // the query
  // N = 4 nodes; word 1 in 3 nodes, words 2 and 3 in 2, word 12 only in the query.
  // node 1: (1/4) log10(4/3) + (1/4) log10(4/2) + (1/4) log10(4/2)
  // node 2: (1/4) log10(4/3); node 3: nothing in common.
  const double s1 = 0.25 * std::log10(4.0 / 3.0) + 0.5 * std::log10(2.0);
  const double s2 = 0.25 * std::log10(4.0 / 3.0);
  const auto scores = tfIdfScores(voc, 10, nullptr);
  ASSERT_EQ(scores.size(), 2u);
  EXPECT_NEAR(scores.at(1), s1, 1e-12);
  EXPECT_NEAR(scores.at(2), s2, 1e-12);
  EXPECT_EQ(scores.count(3), 0u);
  EXPECT_EQ(scores.count(10), 0u);  // never against itself
  // Only candidates are scored (STM nodes are not).
  const auto only1 = tfIdfScores(voc, 10, [](NodeId id) { return id == 1; });
  ASSERT_EQ(only1.size(), 1u);
  EXPECT_NEAR(only1.at(1), s1, 1e-12);
}

TEST(TfIdf, RepeatedWordsCountWithTheirFrequencyInTheCandidate) {
  std::mt19937 rng(2);
  Vocabulary voc;
  addBag(&voc, 1, {1, 1, 1, 2}, &rng);  // word 1 three times out of 4
  addBag(&voc, 2, {3, 4}, &rng);
  addBag(&voc, 5, {1}, &rng);  // query
  // N = 3, word 1 in 2 nodes: (3/4) log10(3/2).
  const auto scores = tfIdfScores(voc, 5, nullptr);
  ASSERT_EQ(scores.size(), 1u);
  EXPECT_NEAR(scores.at(1), 0.75 * std::log10(1.5), 1e-12);
}

TEST(TfIdf, WordInEveryNodeCarriesNoInformation) {
  std::mt19937 rng(3);
  Vocabulary voc;
  addBag(&voc, 1, {1, 2}, &rng);
  addBag(&voc, 2, {1, 3}, &rng);
  addBag(&voc, 3, {1}, &rng);
  EXPECT_TRUE(tfIdfScores(voc, 3, nullptr).empty());  // log10(3/3) = 0
}

TEST(AdjustedLikelihood, OnlyScoresStandingOutOfTheDistributionCount) {
  // Scores 1, 1, 1, 5 (and a zero that is ignored): mean 2, std dev sqrt(3).
  const std::unordered_map<NodeId, double> raw{{1, 1.0}, {2, 1.0}, {3, 1.0}, {4, 5.0}, {5, 0.0}};
  const AdjustedLikelihood l = adjustLikelihood(raw);
  const double sigma = std::sqrt(3.0);
  EXPECT_NEAR(l.mean, 2.0, 1e-12);
  EXPECT_NEAR(l.stddev, sigma, 1e-12);
  EXPECT_NEAR(l.valueOf(4), (5.0 - sigma) / 2.0, 1e-12);
  EXPECT_DOUBLE_EQ(l.valueOf(1), 1.0);
  EXPECT_DOUBLE_EQ(l.valueOf(5), 1.0);
  EXPECT_DOUBLE_EQ(l.valueOf(99), 1.0);
  EXPECT_NEAR(l.new_place, 2.0 / sigma + 1.0, 1e-12);
  EXPECT_EQ(l.best_raw_id, 4);
}

TEST(AdjustedLikelihood, NothingInCommonIsFlatWithNewPlaceTwo) {
  const AdjustedLikelihood l = adjustLikelihood({});
  EXPECT_TRUE(l.values.empty());
  EXPECT_DOUBLE_EQ(l.new_place, 2.0);
  const AdjustedLikelihood same = adjustLikelihood({{1, 0.3}, {2, 0.3}});
  EXPECT_TRUE(same.values.empty());  // sigma = 0: nothing stands out
  EXPECT_DOUBLE_EQ(same.new_place, 2.0);
}
