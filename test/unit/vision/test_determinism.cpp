// Determinism for a given `vocabulary/seed` (the default float index, k-means): the same input
// gives the same word assignments and the same posteriors, across index rebuilds.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "splam_mm/core/vision/loop_closure.h"
#include "splam_mm/core/vision/vocabulary.h"
#include "vision_test_util.h"

using namespace splam_mm::core;
using vision_test::perturb;
using vision_test::randomDescriptor;
using vision_test::wordsFrom;

namespace {

/** Seeded image stream: `places` places of 60 descriptors each and a pool of 150 common ones seen
 *  everywhere; image k shows 40 descriptors of place (k mod places) with strong noise (so that
 *  some quantizations are near the ratio test and depend on the approximate search), 15 of the
 *  common pool (the score distribution the adjusted likelihood needs) and 10 seen nowhere else. */
std::vector<std::vector<std::vector<uint8_t>>> imageStream(int places, int images, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<std::vector<uint8_t>> common;
  for (int i = 0; i < 150; ++i) common.push_back(randomDescriptor(&rng));
  std::vector<std::vector<std::vector<uint8_t>>> place(places);
  for (auto& p : place)
    for (int i = 0; i < 60; ++i) p.push_back(randomDescriptor(&rng));
  std::vector<std::vector<std::vector<uint8_t>>> out(images);
  for (int k = 0; k < images; ++k) {
    std::vector<int> order(60);
    for (int i = 0; i < 60; ++i) order[i] = i;
    std::shuffle(order.begin(), order.end(), rng);
    for (int i = 0; i < 40; ++i) out[k].push_back(perturb(place[k % places][order[i]], &rng, 60));
    std::uniform_int_distribution<int> pick(0, 149);
    for (int i = 0; i < 15; ++i) out[k].push_back(perturb(common[pick(rng)], &rng));
    for (int i = 0; i < 10; ++i) out[k].push_back(randomDescriptor(&rng));
  }
  return out;
}

struct VocabularyRun {
  std::vector<std::vector<WordId>> ids;  // per node, per descriptor
  int builds = 0;
  size_t words = 0;
};

VocabularyRun quantizeAll(const std::vector<std::vector<std::vector<uint8_t>>>& images,
                          const VocabularyConfig& config) {
  Vocabulary voc(config);
  VocabularyRun run;
  for (size_t k = 0; k < images.size(); ++k) {
    auto words = wordsFrom(images[k]);
    EXPECT_TRUE(voc.addNewNode(static_cast<NodeId>(k + 1), &words).ok());
    run.ids.emplace_back();
    for (const auto& w : words) run.ids.back().push_back(w.word_id);
    if (k % 7 == 6) voc.removeNode(static_cast<NodeId>(k - 5));  // some words leave
  }
  run.builds = voc.buildCount();
  run.words = voc.wordCount();
  return run;
}

struct DetectorStep {
  NodeId highest_id = kNoNode;
  double highest_value = 0.0, new_place = 0.0;
  std::vector<double> probabilities;  // of nodes 1..k
};

std::vector<DetectorStep> detectAll(const std::vector<std::vector<std::vector<uint8_t>>>& images,
                                    const LoopClosureConfig& config, int* builds) {
  LoopClosureDetector detector(config);
  std::vector<DetectorStep> steps;
  const int stm = 5;
  for (size_t k = 0; k < images.size(); ++k) {
    const NodeId id = static_cast<NodeId>(k + 1);
    auto words = wordsFrom(images[k]);
    EXPECT_TRUE(detector.addNode(id, &words).ok());
    LoopClosureResult r;
    EXPECT_TRUE(detector.detect(id, &r).ok());
    DetectorStep s;
    s.highest_id = r.highest_id;
    s.highest_value = r.highest_value;
    s.new_place = detector.filter().newPlaceProbability();
    for (NodeId n = 1; n <= id; ++n) s.probabilities.push_back(detector.filter().probability(n));
    steps.push_back(s);
    if (id - stm >= 1) {
      EXPECT_TRUE(detector.enterWorkingMemory(id - stm, {id - stm - 1}).ok());
    }
  }
  *builds = detector.vocabulary().buildCount();
  return steps;
}

}  // namespace

TEST(Determinism, DefaultFloatIndexIsTheSeededKMeansTree) {
  EXPECT_EQ(VocabularyConfig().float_index, FloatIndexType::kKMeans);
  FloatIndexType t = FloatIndexType::kKMeans;
  ASSERT_TRUE(parseFloatIndexType("KDTrees", &t).ok());
  EXPECT_EQ(t, FloatIndexType::kKdTrees);
  ASSERT_TRUE(parseFloatIndexType("kmeans", &t).ok());
  EXPECT_EQ(t, FloatIndexType::kKMeans);
  EXPECT_FALSE(parseFloatIndexType("lsh", &t).ok());
  VocabularyConfig bad;
  bad.kmeans_branching = 1;
  EXPECT_FALSE(bad.validate().ok());
}

TEST(Determinism, SameSeededDescriptorsGiveTheSameWordsAcrossRebuilds) {
  // 30 places seen 4 times: 6,000 descriptors, the index doubles (and is rebuilt) several times.
  const auto images = imageStream(30, 120, 11);
  VocabularyConfig config;
  config.seed = 5;
  config.rebuild_wait = true;  // background rebuilds take over at a fixed call
  const VocabularyRun a = quantizeAll(images, config);
  const VocabularyRun b = quantizeAll(images, config);
  EXPECT_GE(a.builds, 5);
  EXPECT_EQ(a.builds, b.builds);
  EXPECT_EQ(a.words, b.words);
  ASSERT_EQ(a.ids.size(), b.ids.size());
  for (size_t k = 0; k < a.ids.size(); ++k) EXPECT_EQ(a.ids[k], b.ids[k]) << "node " << k + 1;
  // Revisits do join the words of the first visit (the strong noise still passes the ratio test
  // for most descriptors), so the assignments compared above are not all trivially new words.
  size_t old_words = 0;
  for (size_t k = 30; k < a.ids.size(); ++k)
    for (int i = 0; i < 40; ++i) old_words += a.ids[k][i] <= 30 * 65;
  EXPECT_GT(old_words, 90u * 40u / 3u);
}

TEST(Determinism, TwoRunsOfTheDetectorGiveIdenticalPosteriors) {
  // 40 places, then a second pass over all of them: revisits, rebuilds, transfers into WM.
  const auto images = imageStream(40, 80, 23);
  LoopClosureConfig config;
  config.vocabulary.seed = 3;
  config.vocabulary.rebuild_wait = true;
  int builds_a = 0, builds_b = 0;
  const auto a = detectAll(images, config, &builds_a);
  const auto b = detectAll(images, config, &builds_b);
  EXPECT_GE(builds_a, 5);
  EXPECT_EQ(builds_a, builds_b);
  ASSERT_EQ(a.size(), b.size());
  int revisits_on_place = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].highest_id, b[k].highest_id) << k;
    EXPECT_EQ(a[k].highest_value, b[k].highest_value) << k;
    EXPECT_EQ(a[k].new_place, b[k].new_place) << k;
    EXPECT_EQ(a[k].probabilities, b[k].probabilities) << k;
    if (k >= 42) revisits_on_place += std::abs(a[k].highest_id - static_cast<NodeId>(k - 40 + 1)) <= 1;
  }
  // The posteriors compared are those of a working detector: the second pass finds its places.
  EXPECT_GE(revisits_on_place, 30);
}
