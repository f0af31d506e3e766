#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>

#include "splam_mm/core/vision/loop_closure.h"
#include "vision_test_util.h"

using namespace splam_mm::core;
using vision_test::perturb;
using vision_test::randomDescriptor;

namespace {

/** A synthetic world: each place has its own 60 descriptors, and a pool of 150 common ones
 *  (floor, walls...) is seen everywhere. An image of a place shows 40 of its own descriptors with
 *  noise, 15 of the common pool and 5 clutter descriptors seen nowhere else. Common words give
 *  every node a small score, the distribution the adjusted likelihood needs. */
struct World {
  std::mt19937 rng{7};
  std::vector<std::vector<std::vector<uint8_t>>> places;
  std::vector<std::vector<uint8_t>> common;
  explicit World(int n) {
    for (int i = 0; i < 150; ++i) common.push_back(randomDescriptor(&rng));
    for (int p = 0; p < n; ++p) {
      places.emplace_back();
      for (int i = 0; i < 60; ++i) places.back().push_back(randomDescriptor(&rng));
    }
  }
  void pick(const std::vector<std::vector<uint8_t>>& from, int count, std::vector<VisualWord>* w) {
    std::vector<int> order(from.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
    std::shuffle(order.begin(), order.end(), rng);
    for (int i = 0; i < count; ++i) {
      w->emplace_back();
      w->back().descriptor = perturb(from[order[i]], &rng);
    }
  }
  std::vector<VisualWord> image(int place) {
    std::vector<VisualWord> w;
    pick(places[place], 40, &w);
    pick(common, 15, &w);
    for (int i = 0; i < 5; ++i) {
      w.emplace_back();
      w.back().descriptor = randomDescriptor(&rng);
    }
    return w;
  }
};

/** Runs images of `places` as nodes 1, 2, ... with an STM of `stm` nodes; returns per node the
 *  detection result. */
struct Sequence {
  LoopClosureDetector detector;
  std::vector<LoopClosureResult> results;
  std::map<NodeId, std::vector<VisualWord>> words;
  void step(NodeId id, std::vector<VisualWord> w, int stm) {
    ASSERT_TRUE(detector.addNode(id, &w).ok());
    words[id] = w;
    LoopClosureResult r;
    ASSERT_TRUE(detector.detect(id, &r).ok());
    results.push_back(r);
    const NodeId leaving = id - stm;  // oldest STM node enters WM after detection
    if (leaving >= 1) {
      ASSERT_TRUE(detector.enterWorkingMemory(leaving, {leaving - 1}).ok());
    }
  }
};

}  // namespace

TEST(LoopClosureDetector, RevisitIsProposedAndNewPlacesAreNot) {
  World world(40);
  Sequence run;
  const int stm = 5;
  for (int p = 0; p < 40; ++p) run.step(p + 1, world.image(p), stm);
  for (const auto& r : run.results) EXPECT_FALSE(r.proposed);  // all new places
  // Revisit places 10..17 (nodes 11..18).
  int proposed_right = 0, proposed_wrong = 0;
  for (int k = 0; k < 8; ++k) {
    const int place = 10 + k;
    run.step(41 + k, world.image(place), stm);
    const auto& r = run.results.back();
    if (r.proposed) (r.highest_id == place + 1 ? proposed_right : proposed_wrong)++;
    if (k >= 2) {
      EXPECT_NEAR(static_cast<double>(r.highest_id), place + 1, 1.0) << k;
    }
  }
  EXPECT_EQ(proposed_wrong, 0);
  EXPECT_GE(proposed_right, 5);
  EXPECT_GT(run.results.back().highest_value, 0.11);
}

TEST(LoopClosureDetector, StmNodesAreNeverCandidates) {
  World world(3);
  Sequence run;
  // The same place three times in a row, all still in STM: nothing to close with.
  for (int i = 0; i < 3; ++i) run.step(i + 1, world.image(0), 10);
  for (const auto& r : run.results) {
    EXPECT_FALSE(r.proposed);
    EXPECT_EQ(r.highest_id, kNoNode);
    EXPECT_EQ(r.wm_size, 0u);
  }
}

TEST(LoopClosureDetector, TransferredPlaceIsForgottenAndRetrievalRestoresIt) {
  World world(30);
  Sequence run;
  for (int p = 0; p < 30; ++p) run.step(p + 1, world.image(p), 2);
  const size_t words_before = run.detector.vocabulary().wordCount();
  // Nodes 5..12 (places 4..11) go to LTM.
  for (NodeId id = 5; id <= 12; ++id) run.detector.removeNode(id);
  EXPECT_LT(run.detector.vocabulary().wordCount(), words_before);
  EXPECT_FALSE(run.detector.filter().hasHypothesis(7));
  for (int k = 0; k < 3; ++k) {
    run.step(31 + k, world.image(4 + k), 2);  // places 4..6: their nodes are in LTM
    const auto& r = run.results.back();
    EXPECT_FALSE(r.proposed);
    EXPECT_TRUE(r.highest_id < 5 || r.highest_id > 12) << r.highest_id;
  }
  // Retrieval of 5..12 (the store would give back the words; here each node's own descriptors).
  for (NodeId id = 5; id <= 12; ++id) {
    ASSERT_TRUE(run.detector.addRetrievedNode(id, run.words[id], {id - 1, id + 1}).ok());
  }
  int proposed = 0;
  for (int k = 0; k < 4; ++k) {
    run.step(34 + k, world.image(8 + k), 2);  // places 8..11 = nodes 9..12
    const auto& r = run.results.back();
    if (r.proposed) {
      ++proposed;
      EXPECT_NEAR(static_cast<double>(r.highest_id), 9 + k, 1.0);
    }
  }
  EXPECT_GE(proposed, 2);
}

TEST(LoopClosureDetector, NodeWithoutWordsCannotProposeAClosure) {
  World world(20);
  Sequence run;
  for (int p = 0; p < 20; ++p) run.step(p + 1, world.image(p), 1);
  for (int k = 0; k < 5; ++k) run.step(21 + k, world.image(3 + k), 1);  // revisit nodes 4..8
  ASSERT_TRUE(run.results.back().proposed);
  run.step(26, {}, 1);
  EXPECT_FALSE(run.results.back().proposed);
  EXPECT_FALSE(run.results.back().warnings.empty());
  // Once in WM, the word-less node is never the highest hypothesis (likelihood 0), even when the
  // following images are unlike anything.
  for (int k = 0; k < 4; ++k) {
    std::vector<VisualWord> unseen(50);
    for (auto& w : unseen) w.descriptor = randomDescriptor(&world.rng);
    run.step(27 + k, unseen, 1);
    EXPECT_NE(run.results.back().highest_id, 26);
    EXPECT_DOUBLE_EQ(run.detector.filter().probability(26), 0.0);
  }
}

TEST(LoopClosureDetector, WeightRuleOnAcceptedClosure) {
  int32_t new_weight = 1, matched = 4;
  transferLoopClosureWeight(&new_weight, &matched);
  EXPECT_EQ(new_weight, 5);
  EXPECT_EQ(matched, 0);
  EXPECT_TRUE(LoopClosureConfig().validate().ok());
  LoopClosureConfig bad;
  bad.threshold = 1.5;
  EXPECT_FALSE(bad.validate().ok());
  EXPECT_DOUBLE_EQ(LoopClosureConfig().threshold, 0.11);
}
