#include <gtest/gtest.h>

#include <chrono>
#include <map>
#include <random>
#include <set>
#include <thread>

#include "splam_mm/core/vision/vocabulary.h"
#include "vision_test_util.h"

using namespace splam_mm::core;
using vision_test::perturb;
using vision_test::randomDescriptor;
using vision_test::wordsFrom;

namespace {

std::vector<std::vector<uint8_t>> randomSet(std::mt19937* rng, int n, int bytes = 128) {
  std::vector<std::vector<uint8_t>> out;
  for (int i = 0; i < n; ++i) out.push_back(randomDescriptor(rng, bytes));
  return out;
}

std::vector<uint8_t> flipBits(std::vector<uint8_t> d, std::mt19937* rng, int bits) {
  std::uniform_int_distribution<int> pick(0, static_cast<int>(d.size()) * 8 - 1);
  for (int i = 0; i < bits; ++i) {
    const int b = pick(*rng);
    d[b / 8] ^= static_cast<uint8_t>(1u << (b % 8));
  }
  return d;
}

}  // namespace

TEST(Vocabulary, FirstNodeCreatesOneWordPerDescriptor) {
  std::mt19937 rng(1);
  Vocabulary voc;
  auto words = wordsFrom(randomSet(&rng, 10));
  std::vector<WordDescriptor> created;
  QuantizeStats stats;
  ASSERT_TRUE(voc.addNewNode(1, &words, &created, &stats).ok());
  EXPECT_EQ(stats.new_words, 10);
  EXPECT_EQ(stats.matched, 0);
  std::set<WordId> ids;
  for (const auto& w : words) ids.insert(w.word_id);
  EXPECT_EQ(ids.size(), 10u);
  EXPECT_EQ(voc.wordCount(), 10u);
  ASSERT_EQ(created.size(), 10u);
  EXPECT_EQ(created[3].first, words[3].word_id);
  EXPECT_EQ(created[3].second, words[3].descriptor);
}

TEST(Vocabulary, NearDescriptorJoinsItsWordAndUnrelatedOneIsNew) {
  std::mt19937 rng(2);
  Vocabulary voc;
  const auto base = randomSet(&rng, 20);
  auto first = wordsFrom(base);
  ASSERT_TRUE(voc.addNewNode(1, &first).ok());
  // Second image: 5 re-observations (small noise) of words 0..4 and 5 unrelated descriptors.
  std::vector<std::vector<uint8_t>> second;
  for (int i = 0; i < 5; ++i) second.push_back(perturb(base[i], &rng));
  for (int i = 0; i < 5; ++i) second.push_back(randomDescriptor(&rng));
  auto words = wordsFrom(second);
  QuantizeStats stats;
  ASSERT_TRUE(voc.addNewNode(2, &words, nullptr, &stats).ok());
  EXPECT_EQ(stats.matched, 5);
  EXPECT_EQ(stats.new_words, 5);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(words[i].word_id, first[i].word_id) << i;
  std::set<WordId> old_ids;
  for (const auto& w : first) old_ids.insert(w.word_id);
  for (int i = 5; i < 10; ++i) EXPECT_EQ(old_ids.count(words[i].word_id), 0u) << i;
  EXPECT_EQ(voc.wordCount(), 25u);
  // The inverted index knows both nodes reference word 0.
  const auto* refs = voc.references(first[0].word_id);
  ASSERT_NE(refs, nullptr);
  EXPECT_EQ(refs->size(), 2u);
}

TEST(Vocabulary, AmbiguousDescriptorFailsTheRatioTestAndBecomesNew) {
  std::mt19937 rng(3);
  Vocabulary voc;
  auto a = randomDescriptor(&rng), b = randomDescriptor(&rng);
  auto first = wordsFrom({a, b});
  ASSERT_TRUE(voc.addNewNode(1, &first).ok());
  // The midpoint is (almost) equidistant from a and b: d1 / d2 ~ 1 > 0.8.
  std::vector<uint8_t> mid(a.size());
  for (size_t i = 0; i < a.size(); ++i) mid[i] = static_cast<uint8_t>((a[i] + b[i]) / 2);
  auto words = wordsFrom({mid});
  QuantizeStats stats;
  ASSERT_TRUE(voc.addNewNode(2, &words, nullptr, &stats).ok());
  EXPECT_EQ(stats.new_words, 1);
  EXPECT_NE(words[0].word_id, first[0].word_id);
  EXPECT_NE(words[0].word_id, first[1].word_id);
}

TEST(Vocabulary, IndexIsRebuiltOnlyWhenItHasDoubled) {
  std::mt19937 rng(4);
  VocabularyConfig config;
  config.background_rebuild = false;  // the synchronous rebuild; the background one is tested below
  Vocabulary voc(config);
  auto n1 = wordsFrom(randomSet(&rng, 10));
  ASSERT_TRUE(voc.addNewNode(1, &n1).ok());
  EXPECT_EQ(voc.buildCount(), 1);  // the first build: 10 points
  const auto set2 = randomSet(&rng, 5);
  auto n2 = wordsFrom(set2);
  QuantizeStats s2;
  ASSERT_TRUE(voc.addNewNode(2, &n2, nullptr, &s2).ok());
  EXPECT_FALSE(s2.rebuilt);
  EXPECT_EQ(voc.buildCount(), 1);  // 15 < 2 x 10: extended
  EXPECT_EQ(voc.indexedPoints(), 15u);
  // Words added incrementally are found.
  std::vector<std::vector<uint8_t>> again;
  for (const auto& d : set2) again.push_back(perturb(d, &rng));
  auto n3 = wordsFrom(again);
  ASSERT_TRUE(voc.addNewNode(3, &n3).ok());
  for (int i = 0; i < 5; ++i) EXPECT_EQ(n3[i].word_id, n2[i].word_id) << i;
  EXPECT_EQ(voc.buildCount(), 1);
  auto n4 = wordsFrom(randomSet(&rng, 4));
  ASSERT_TRUE(voc.addNewNode(4, &n4).ok());
  EXPECT_EQ(voc.buildCount(), 1);  // 19 < 20
  auto n5 = wordsFrom(randomSet(&rng, 1));
  QuantizeStats s5;
  ASSERT_TRUE(voc.addNewNode(5, &n5, nullptr, &s5).ok());
  EXPECT_TRUE(s5.rebuilt);  // 20 = 2 x 10
  EXPECT_EQ(voc.buildCount(), 2);
  // After the rebuild every word is still found.
  auto n6 = wordsFrom({perturb(n1[0].descriptor, &rng), perturb(n5[0].descriptor, &rng)});
  ASSERT_TRUE(voc.addNewNode(6, &n6).ok());
  EXPECT_EQ(n6[0].word_id, n1[0].word_id);
  EXPECT_EQ(n6[1].word_id, n5[0].word_id);
  // Each word keeps the descriptor that created it, across incremental adds and the rebuild.
  EXPECT_EQ(voc.wordDescriptor(n1[3].word_id), n1[3].descriptor);
  EXPECT_EQ(voc.wordDescriptor(n2[4].word_id), set2[4]);
  EXPECT_EQ(voc.wordDescriptor(n5[0].word_id), n5[0].descriptor);
  EXPECT_TRUE(voc.wordDescriptor(12345).empty());
}

TEST(Vocabulary, TransferRemovesUnsharedWordsAndRetrievalBringsThemBack) {
  std::mt19937 rng(5);
  Vocabulary voc;
  const auto da = randomSet(&rng, 5);
  auto a = wordsFrom(da);
  ASSERT_TRUE(voc.addNewNode(1, &a).ok());
  // Node 2 re-observes words 0 and 1 of node 1, plus 3 of its own.
  std::vector<std::vector<uint8_t>> db{perturb(da[0], &rng), perturb(da[1], &rng)};
  for (int i = 0; i < 3; ++i) db.push_back(randomDescriptor(&rng));
  auto b = wordsFrom(db);
  ASSERT_TRUE(voc.addNewNode(2, &b).ok());
  ASSERT_EQ(b[0].word_id, a[0].word_id);
  ASSERT_EQ(voc.wordCount(), 8u);

  EXPECT_EQ(voc.removeNode(1), 3u);  // words 2, 3, 4 of node 1: nobody else uses them
  EXPECT_EQ(voc.wordCount(), 5u);
  EXPECT_TRUE(voc.hasWord(a[0].word_id));
  EXPECT_FALSE(voc.hasWord(a[3].word_id));
  EXPECT_FALSE(voc.hasNode(1));
  // A re-observation of a transferred word cannot match it any more.
  auto probe = wordsFrom({perturb(da[3], &rng)});
  ASSERT_TRUE(voc.addNewNode(3, &probe).ok());
  EXPECT_NE(probe[0].word_id, a[3].word_id);
  voc.removeNode(3);

  // Retrieval: the store gives back the missing words, the node references them again.
  const auto missing = voc.missingWords(a);
  ASSERT_EQ(missing.size(), 3u);
  std::vector<WordDescriptor> loaded;
  for (int i = 2; i < 5; ++i) loaded.emplace_back(a[i].word_id, da[i]);
  ASSERT_TRUE(voc.restoreWords(loaded).ok());
  ASSERT_TRUE(voc.addExistingNode(1, a).ok());
  EXPECT_EQ(voc.wordCount(), 8u);
  EXPECT_TRUE(voc.missingWords(a).empty());
  EXPECT_EQ(voc.wordDescriptor(a[4].word_id), da[4]);
  auto probe2 = wordsFrom({perturb(da[3], &rng)});
  ASSERT_TRUE(voc.addNewNode(4, &probe2).ok());
  EXPECT_EQ(probe2[0].word_id, a[3].word_id);
}

TEST(Vocabulary, RetrievedNodeWithoutStoredWordsUsesItsOwnDescriptors) {
  std::mt19937 rng(6);
  Vocabulary voc;
  const auto d = randomSet(&rng, 4);
  auto a = wordsFrom(d);
  ASSERT_TRUE(voc.addNewNode(1, &a).ok());
  voc.removeNode(1);
  EXPECT_EQ(voc.wordCount(), 0u);
  int restored = 0;
  ASSERT_TRUE(voc.addExistingNode(1, a, &restored).ok());
  EXPECT_EQ(restored, 4);
  EXPECT_EQ(voc.wordCount(), 4u);
  EXPECT_EQ(voc.nodeWordCount(1), 4u);
}

TEST(Vocabulary, NewWordIdsKeepIncreasingAfterRemovalsAndRestoredIds) {
  std::mt19937 rng(7);
  Vocabulary voc;
  voc.setNextWordId(100);
  auto a = wordsFrom(randomSet(&rng, 3));
  ASSERT_TRUE(voc.addNewNode(1, &a).ok());
  EXPECT_EQ(a[0].word_id, 100);
  voc.removeNode(1);
  ASSERT_TRUE(voc.restoreWords({{500, randomDescriptor(&rng)}}).ok());
  auto b = wordsFrom(randomSet(&rng, 1));
  ASSERT_TRUE(voc.addNewNode(2, &b).ok());
  EXPECT_EQ(b[0].word_id, 501);
}

TEST(Vocabulary, BadDescriptorsAreSkippedNotFatal) {
  std::mt19937 rng(8);
  Vocabulary voc;
  auto a = wordsFrom({randomDescriptor(&rng), randomDescriptor(&rng, 64), {}});
  QuantizeStats stats;
  ASSERT_TRUE(voc.addNewNode(1, &a, nullptr, &stats).ok());
  EXPECT_EQ(stats.new_words, 1);
  EXPECT_EQ(stats.skipped, 2);
  EXPECT_GE(a[0].word_id, 0);
  EXPECT_EQ(a[1].word_id, -1);
  EXPECT_EQ(a[2].word_id, -1);
  EXPECT_FALSE(voc.addNewNode(1, &a).ok());  // node already referenced
  EXPECT_FALSE(voc.restoreWords({{77, randomDescriptor(&rng, 64)}}).ok());
}

TEST(Vocabulary, BinaryDescriptorsUseHamming) {
  for (BinaryIndexType type :
       {BinaryIndexType::kLinear, BinaryIndexType::kLsh, BinaryIndexType::kHierarchical}) {
    std::mt19937 rng(9);
    VocabularyConfig config;
    config.kind = DescriptorKind::kBinary;
    config.binary_index = type;
    Vocabulary voc(config);
    const auto base = randomSet(&rng, 30, 32);
    auto first = wordsFrom(base);
    ASSERT_TRUE(voc.addNewNode(1, &first).ok());
    std::vector<std::vector<uint8_t>> second;
    for (int i = 0; i < 10; ++i) second.push_back(flipBits(base[i], &rng, 6));
    second.push_back(randomDescriptor(&rng, 32));
    auto words = wordsFrom(second);
    QuantizeStats stats;
    ASSERT_TRUE(voc.addNewNode(2, &words, nullptr, &stats).ok());
    // LSH and the clustering tree are approximate: most, not necessarily all, re-observations are found.
    int same = 0;
    for (int i = 0; i < 10; ++i) same += words[i].word_id == first[i].word_id;
    if (type == BinaryIndexType::kLinear)
      EXPECT_EQ(same, 10);
    else
      EXPECT_GE(same, 7);
    EXPECT_GT(words[10].word_id, first.back().word_id);
  }
}

TEST(Vocabulary, BinaryIndexNamesRoundTripAndUnknownNamesAreRefused) {
  for (BinaryIndexType type :
       {BinaryIndexType::kLinear, BinaryIndexType::kLsh, BinaryIndexType::kHierarchical}) {
    BinaryIndexType parsed = BinaryIndexType::kLinear;
    ASSERT_TRUE(parseBinaryIndexType(binaryIndexTypeName(type), &parsed).ok());
    EXPECT_EQ(parsed, type);
  }
  BinaryIndexType parsed = BinaryIndexType::kLsh;
  EXPECT_TRUE(parseBinaryIndexType("Hierarchical", &parsed).ok());
  EXPECT_EQ(parsed, BinaryIndexType::kHierarchical);
  EXPECT_FALSE(parseBinaryIndexType("kmeans", &parsed).ok());
  EXPECT_FALSE(parseBinaryIndexType("", &parsed).ok());
}

TEST(Vocabulary, HierarchicalBinaryIndexIsDeterministicForASeedAndFindsExactRepeats) {
  // Many nodes so that the index is rebuilt (and re-clustered) several times; two vocabularies
  // fed the same words give the same word ids, and an exact repeat of an indexed descriptor is
  // always found (distance 0 is below any NNDR threshold).
  std::vector<std::vector<std::vector<uint8_t>>> nodes;
  std::mt19937 rng(21);
  for (int n = 0; n < 40; ++n) nodes.push_back(randomSet(&rng, 50, 32));
  std::vector<std::vector<WordId>> ids[2];
  for (int run = 0; run < 2; ++run) {
    VocabularyConfig config;
    config.kind = DescriptorKind::kBinary;
    config.binary_index = BinaryIndexType::kHierarchical;
    config.rebuild_wait = true;
    Vocabulary voc(config);
    for (size_t n = 0; n < nodes.size(); ++n) {
      auto words = wordsFrom(nodes[n]);
      ASSERT_TRUE(voc.addNewNode(static_cast<NodeId>(n + 1), &words).ok());
      std::vector<WordId> w;
      for (const auto& v : words) w.push_back(v.word_id);
      ids[run].push_back(w);
    }
    auto repeat = wordsFrom(nodes[3]);
    ASSERT_TRUE(voc.addNewNode(100, &repeat).ok());
    for (size_t i = 0; i < repeat.size(); ++i) EXPECT_EQ(repeat[i].word_id, ids[run][3][i]) << i;
  }
  EXPECT_EQ(ids[0], ids[1]);
}

TEST(Vocabulary, BackgroundRebuildTakesOverAtTheGivenCallAndKeepsEveryWord) {
  std::mt19937 rng(10);
  VocabularyConfig config;
  config.rebuild_swap_after = 3;
  config.rebuild_wait = true;
  Vocabulary voc(config);
  const auto d1 = randomSet(&rng, 10), d2 = randomSet(&rng, 10);
  auto n1 = wordsFrom(d1), n2 = wordsFrom(d2);
  ASSERT_TRUE(voc.addNewNode(1, &n1).ok());
  EXPECT_EQ(voc.buildCount(), 1);  // the first build is synchronous
  QuantizeStats s;
  ASSERT_TRUE(voc.addNewNode(2, &n2, nullptr, &s).ok());  // 20 = 2 x 10: a build starts
  EXPECT_FALSE(s.rebuilt);
  EXPECT_EQ(voc.buildCount(), 1);
  // Call 1 after the start: the old index still answers, words added since the start included.
  auto n3 = wordsFrom({perturb(d1[0], &rng), perturb(d2[0], &rng), randomDescriptor(&rng),
                       randomDescriptor(&rng)});
  ASSERT_TRUE(voc.addNewNode(3, &n3, nullptr, &s).ok());
  EXPECT_FALSE(s.rebuilt);
  EXPECT_EQ(n3[0].word_id, n1[0].word_id);
  EXPECT_EQ(n3[1].word_id, n2[0].word_id);
  EXPECT_EQ(voc.removeNode(1), 9u);  // in the snapshot, gone before the swap (word 0 is shared)
  auto n4 = wordsFrom({perturb(d1[5], &rng)});
  ASSERT_TRUE(voc.addNewNode(4, &n4, nullptr, &s).ok());  // call 2
  EXPECT_FALSE(s.rebuilt);
  EXPECT_NE(n4[0].word_id, n1[5].word_id);
  auto n5 = wordsFrom({randomDescriptor(&rng)});
  ASSERT_TRUE(voc.addNewNode(5, &n5, nullptr, &s).ok());  // call 3: the swap
  EXPECT_TRUE(s.rebuilt);
  EXPECT_EQ(voc.buildCount(), 2);
  // The new index knows the snapshot's surviving words and those created since, not the removed.
  auto n6 = wordsFrom({perturb(n3[2].descriptor, &rng), perturb(d2[3], &rng),
                       perturb(n4[0].descriptor, &rng), perturb(n5[0].descriptor, &rng),
                       perturb(d1[7], &rng)});
  ASSERT_TRUE(voc.addNewNode(6, &n6).ok());
  EXPECT_EQ(n6[0].word_id, n3[2].word_id);
  EXPECT_EQ(n6[1].word_id, n2[3].word_id);
  EXPECT_EQ(n6[2].word_id, n4[0].word_id);
  EXPECT_EQ(n6[3].word_id, n5[0].word_id);
  EXPECT_NE(n6[4].word_id, n1[7].word_id);
  EXPECT_EQ(voc.wordDescriptor(n2[9].word_id), d2[9]);
  EXPECT_EQ(voc.wordDescriptor(n3[3].word_id), n3[3].descriptor);
  EXPECT_TRUE(voc.wordDescriptor(n1[7].word_id).empty());
}

// With an exact index the moment of a rebuild cannot change any quantization: a background and
// a synchronous vocabulary fed the same adds, transfers and retrievals assign the same words.
TEST(Vocabulary, BackgroundAndSynchronousRebuildsQuantizeAlikeWithAnExactIndex) {
  VocabularyConfig config;
  config.kind = DescriptorKind::kBinary;
  config.binary_index = BinaryIndexType::kLinear;
  config.background_rebuild = false;
  Vocabulary sync(config);
  config.background_rebuild = true;
  config.rebuild_swap_after = 2;  // and whenever the build is done: the timing must not matter
  Vocabulary background(config);
  std::mt19937 rng(11);
  std::map<WordId, std::vector<uint8_t>> seen;  // every word ever created, with its descriptor
  std::map<NodeId, std::vector<VisualWord>> in_ram, transferred;
  // One node: the same words in both vocabularies, a transfer every 3rd, a retrieval every 7th.
  const auto step = [&](NodeId node) {
    std::vector<std::vector<uint8_t>> d;
    for (int i = 0; i < 8; ++i) d.push_back(randomDescriptor(&rng, 32));
    for (int i = 0; i < 6 && !seen.empty(); ++i) {
      auto it = seen.begin();
      std::advance(it, std::uniform_int_distribution<size_t>(0, seen.size() - 1)(rng));
      d.push_back(flipBits(it->second, &rng, 8));
    }
    auto a = wordsFrom(d), b = wordsFrom(d);
    ASSERT_TRUE(sync.addNewNode(node, &a).ok());
    ASSERT_TRUE(background.addNewNode(node, &b).ok());
    for (size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i].word_id, b[i].word_id) << node << " " << i;
    for (const auto& w : a) seen.emplace(w.word_id, w.descriptor);
    in_ram[node] = a;
    if (node % 3 == 0) {  // transfer the oldest node in RAM
      const NodeId old = in_ram.begin()->first;
      EXPECT_EQ(sync.removeNode(old), background.removeNode(old));
      transferred[old] = in_ram[old];
      in_ram.erase(old);
    }
    if (node % 7 == 0 && !transferred.empty()) {  // retrieve the newest transferred node
      const NodeId back = transferred.rbegin()->first;
      std::vector<WordDescriptor> words;
      for (WordId id : sync.missingWords(transferred[back])) words.emplace_back(id, seen[id]);
      ASSERT_EQ(sync.missingWords(transferred[back]), background.missingWords(transferred[back]));
      ASSERT_TRUE(sync.restoreWords(words).ok());
      ASSERT_TRUE(background.restoreWords(words).ok());
      ASSERT_TRUE(sync.addExistingNode(back, transferred[back]).ok());
      ASSERT_TRUE(background.addExistingNode(back, transferred[back]).ok());
      in_ram[back] = transferred[back];
      transferred.erase(back);
    }
    ASSERT_EQ(sync.wordCount(), background.wordCount()) << node;
  };
  for (NodeId node = 1; node <= 120; ++node) {
    step(node);
    if (::testing::Test::HasFailure()) return;
  }
  // Swaps happen when a background build is done: on a busy machine keep adding nodes (slowly)
  // until several have taken over, so the comparison above covered them.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  for (NodeId node = 121; background.buildCount() < 3 && std::chrono::steady_clock::now() < give_up; ++node) {
    step(node);
    if (::testing::Test::HasFailure()) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_GE(background.buildCount(), 3);  // several background rebuilds took over
}

TEST(Vocabulary, SimilarityRatioCountsCommonWordsOverTheLargerBag) {
  auto bag = [](std::vector<WordId> ids) {
    std::vector<VisualWord> w(ids.size());
    for (size_t i = 0; i < ids.size(); ++i) w[i].word_id = ids[i];
    return w;
  };
  // {1,1,2,3} and {1,2,2,4,5}: common 1 (once) and 2 (once) = 2; larger bag 5.
  EXPECT_DOUBLE_EQ(similarityRatio(bag({1, 1, 2, 3}), bag({1, 2, 2, 4, 5})), 0.4);
  EXPECT_DOUBLE_EQ(similarityRatio(bag({1, 2}), bag({1, 2})), 1.0);
  EXPECT_DOUBLE_EQ(similarityRatio(bag({1, 2}), bag({3, 4})), 0.0);
  EXPECT_DOUBLE_EQ(similarityRatio(bag({}), bag({3, 4})), 0.0);
  EXPECT_DOUBLE_EQ(similarityRatio(bag({-1, -1, 7}), bag({7})), 1.0);  // unquantized ignored
}
