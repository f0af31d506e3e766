#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "splam_mm/core/vision/bayes_filter.h"

using namespace splam_mm::core;

namespace {

/** WM nodes 1..n in a chain of neighbor links. */
void chain(BayesFilter* f, int n) {
  for (int i = 1; i <= n; ++i) {
    f->addHypothesis(i, i > 1 ? std::vector<NodeId>{i - 1} : std::vector<NodeId>{});
  }
}

AdjustedLikelihood peakAt(NodeId id, double value, double new_place) {
  AdjustedLikelihood l;
  l.values[id] = value;
  l.new_place = new_place;
  return l;
}

AdjustedLikelihood flat() { return AdjustedLikelihood(); }  // all 1, new place 2

}  // namespace

TEST(BayesFilter, SpreadIsADiscretizedGaussianOverLinkDepth) {
  BayesFilter f;  // sigma 1.6 links, depth 4, 0.1 to new place
  chain(&f, 9);
  const auto spread = f.spreadOf(5);
  ASSERT_EQ(spread.size(), 9u);  // depths 0..4 on both sides
  std::map<NodeId, double> w(spread.begin(), spread.end());
  double total = 0.0;
  for (const auto& kv : w) total += kv.second;
  EXPECT_NEAR(total, 0.9, 1e-12);
  const double two_var = 2.0 * 1.6 * 1.6;
  EXPECT_NEAR(w[4] / w[5], std::exp(-1.0 / two_var), 1e-12);
  EXPECT_NEAR(w[7] / w[5], std::exp(-4.0 / two_var), 1e-12);
  EXPECT_NEAR(w[1] / w[5], std::exp(-16.0 / two_var), 1e-12);
  EXPECT_DOUBLE_EQ(w[4], w[6]);
  // At the end of the chain only one side exists: still 0.9 in all, 5 nodes.
  EXPECT_EQ(f.spreadOf(1).size(), 5u);
}

TEST(BayesFilter, PredictionFromNewPlaceSpreadsTenPercentEvenly) {
  BayesFilter f;
  chain(&f, 4);
  const Posterior prior = f.predict();
  EXPECT_NEAR(prior.new_place, 0.9, 1e-12);
  for (NodeId i = 1; i <= 4; ++i) EXPECT_NEAR(prior.values.at(i), 0.1 / 4, 1e-12);
}

TEST(BayesFilter, PosteriorMovesToTheRevisitedPlaceOverAFewIterations) {
  BayesFilter f;
  chain(&f, 30);
  Posterior p;
  // Revisiting nodes 10, 11, 12, 13: each new image looks like the next node of the old path.
  const double h = 0.11;
  std::vector<double> best;
  for (NodeId id = 10; id <= 13; ++id) {
    ASSERT_TRUE(f.update(peakAt(id, 10.0, 1.5), &p).ok());
    best.push_back(p.best_value);
    EXPECT_EQ(p.best_id, id);
  }
  // H is reached on the third revisited image (H is low on purpose: verification follows).
  EXPECT_LT(best[0], h);
  EXPECT_GE(best[2], h);
  EXPECT_LT(p.new_place, 0.7);
  for (size_t i = 1; i < best.size(); ++i) EXPECT_GT(best[i], best[i - 1]);
  double total = p.new_place;
  for (const auto& kv : p.values) total += kv.second;
  EXPECT_NEAR(total, 1.0, 1e-9);
}

TEST(BayesFilter, UnseenImagesKeepTheNewPlaceHypothesis) {
  BayesFilter f;
  chain(&f, 30);
  Posterior p;
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(f.update(flat(), &p).ok());
    EXPECT_GT(p.new_place, 0.9);
    EXPECT_LT(p.best_value, 0.11);
  }
}

TEST(BayesFilter, TransferDropsTheHypothesisAndCutsTheSpread) {
  BayesFilter f;
  chain(&f, 7);
  Posterior p;
  ASSERT_TRUE(f.update(peakAt(4, 10.0, 1.0), &p).ok());
  ASSERT_TRUE(f.update(peakAt(4, 10.0, 1.0), &p).ok());
  ASSERT_EQ(p.best_id, 4);
  f.removeHypothesis(4);
  EXPECT_FALSE(f.hasHypothesis(4));
  EXPECT_EQ(f.size(), 6u);
  // Node 3 now only reaches 1 and 2: 4 is gone and 5..7 are beyond it.
  const auto spread = f.spreadOf(3);
  std::set<NodeId> reached;
  for (const auto& e : spread) reached.insert(e.first);
  EXPECT_EQ(reached, (std::set<NodeId>{1, 2, 3}));
  ASSERT_TRUE(f.update(flat(), &p).ok());
  EXPECT_EQ(p.values.count(4), 0u);
  double total = p.new_place;
  for (const auto& kv : p.values) total += kv.second;
  EXPECT_NEAR(total, 1.0, 1e-9);
  // A link added later (e.g. a loop closure 3-5) joins the two sides again.
  f.addLink(3, 5);
  std::set<NodeId> joined;
  for (const auto& e : f.spreadOf(3)) joined.insert(e.first);
  EXPECT_EQ(joined, (std::set<NodeId>{1, 2, 3, 5, 6, 7}));
}

TEST(BayesFilter, LinksToNodesNotYetInWmCountOnceTheyEnter) {
  BayesFilter f;
  f.addHypothesis(1, {2});  // 2 is still in STM
  EXPECT_EQ(f.spreadOf(1).size(), 1u);
  f.addHypothesis(2, {});
  EXPECT_EQ(f.spreadOf(1).size(), 2u);
}

TEST(BayesFilter, EmptyWorkingMemoryStaysOnNewPlace) {
  BayesFilter f;
  Posterior p;
  ASSERT_TRUE(f.update(flat(), &p).ok());
  EXPECT_DOUBLE_EQ(p.new_place, 1.0);
  EXPECT_EQ(p.best_id, kNoNode);
}

TEST(BayesFilter, ConfigValidation) {
  EXPECT_TRUE(BayesFilterConfig().validate().ok());
  BayesFilterConfig c;
  c.loop_to_new_place = 1.0;
  EXPECT_FALSE(c.validate().ok());
  c = BayesFilterConfig();
  c.neighbor_sigma = 0.0;
  EXPECT_FALSE(c.validate().ok());
  c = BayesFilterConfig();
  c.new_place_stay = -0.1;
  EXPECT_FALSE(c.validate().ok());
}
