// Vocabulary::Impl (internal): the active words, the inverted index and the nearest-neighbour
// index behind them, with its incremental / synchronous / background rebuild upkeep
// (vocabulary_index.cpp).
#pragma once

#include <future>
#include <memory>
#include <unordered_map>
#include <vector>

#include "splam_mm/core/vision/vocabulary.h"
#include "vision/word_index.h"

namespace splam_mm {
namespace core {
namespace vision_internal {

constexpr WordId kNoWord = -1;
constexpr size_t kNotIndexed = static_cast<size_t>(-1);

/** An active word; its descriptor lives in the main index or the side index (one copy), or in
 *  `pending` until indexed. */
struct Word {
  size_t index_id = kNotIndexed;
  size_t side_id = kNotIndexed;
  std::vector<std::pair<NodeId, int>> refs;
};

struct NodeEntry {
  std::vector<std::pair<WordId, int>> words;  // distinct, sorted by id
  size_t total = 0;
};

/** The two nearest active words of a query descriptor. */
struct WordMatch {
  WordId word[2] = {kNoWord, kNoWord};
  double distance[2] = {0.0, 0.0};
};

/** A rebuild running on its own thread from a snapshot of the indexed words. */
struct BackgroundBuild {
  std::future<std::unique_ptr<WordIndex>> result;
  std::vector<WordId> ids;  // the word of each row of the new index
  int calls = 0;            // indexWords() calls since it started
};

}  // namespace vision_internal

struct Vocabulary::Impl {
  using Word = vision_internal::Word;
  using WordIndex = vision_internal::WordIndex;

  VocabularyConfig config;
  std::unordered_map<WordId, Word> words;
  std::unordered_map<NodeId, vision_internal::NodeEntry> nodes;
  std::unique_ptr<WordIndex> index;
  std::vector<WordId> index_to_word;
  // With rebuild_wait, new words go to this exact (linear) index while a background build runs,
  // not to the main one: FLANN's k-means tree calls std::rand() when it grows, which would
  // interleave with the build's own draws and break reproducibility (without rebuild_wait the
  // swap depends on timing anyway). Its size is bounded by rebuild_swap_after nodes. Words
  // indexed since the snapshot move to the new index at the swap.
  std::unique_ptr<WordIndex> side;
  std::vector<WordId> side_to_word;
  std::vector<WordDescriptor> pending;  // created since the last indexWords()
  WordId next_id = 1;
  int dim = 0;
  int builds = 0;
  size_t points_at_build = 0;
  std::unique_ptr<vision_internal::BackgroundBuild> building;  // last: joined first on destruction

  bool usable(const std::vector<uint8_t>& d) const {
    return !d.empty() && (dim == 0 || static_cast<int>(d.size()) == dim);
  }
  const uint8_t* descriptorOf(WordId id, const Word& w) const;
  /** The two nearest active words of each of `rows` queries (main and side index merged). */
  std::vector<vision_internal::WordMatch> nearest(const uint8_t* queries, size_t rows) const;
  WordId matchOf(const vision_internal::WordMatch& m) const;
  /** Puts the pending words into the index: incrementally, or by a rebuild once the index has
   *  doubled since the last build (on another thread unless it is the first build or
   *  background_rebuild is off). Returns true when a rebuilt index took over. */
  bool indexWords();
  /** Drops a word that no node references any more from whichever index holds it. */
  void forget(const Word& w);
  void reference(NodeId node, const std::vector<WordId>& ids);
  WordId createWord(const std::vector<uint8_t>& descriptor, WordId id);
  size_t memoryBytes() const;

 private:
  void ensureIndex();
  /** The descriptors of `ids` (active words), one row each. */
  std::vector<uint8_t> rowsOf(const std::vector<WordId>& ids) const;
  void rebuild();
  void appendTo(WordIndex* target, std::vector<WordId>* to_word, bool side_index);
  void startBackgroundBuild();
  bool finishBackgroundBuild();
  std::vector<WordId> indexedSince(const std::unordered_map<WordId, size_t>& row_of) const;
  void catchUp(std::unique_ptr<WordIndex> fresh, const std::vector<WordId>& later);
};

}  // namespace core
}  // namespace splam_mm
