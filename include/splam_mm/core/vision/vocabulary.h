// Vocabulary: the incremental visual vocabulary of the nodes in RAM (STM + WM) and its inverted
// index (word -> nodes referencing it, with counts).
//
// Quantization of a new node: each descriptor looks for its two nearest active words (FLANN
// hierarchical k-means tree by default, or randomized KD-trees, for float descriptors; brute-force
// Hamming or LSH for binary ones). It joins
// the nearest one if d1 < nndr_ratio * d2; otherwise it becomes a new word (so do all descriptors
// while fewer than two words are active). Descriptors of one node are quantized against the
// vocabulary as it was before the node, so two features of one image never create one word.
// New words are added to the index incrementally; the index is rebuilt from the active words only
// when the number of points in it has doubled since the last build. That rebuild runs on a
// background thread (background_rebuild) and takes over once it is done and at least
// rebuild_swap_after calls later, so a large vocabulary does not stall an iteration for the
// whole build.
//
// Determinism: the default float index (kKMeans) and exact binary search (kLinear) give the same
// word assignments for the same `seed` and the same input: FLANN's k-means picks its initial
// centers with std::rand(), which is seeded (flann::seed_random) right before every build; builds
// are single-threaded (a background build is the only user of rand() while it runs: words
// created meanwhile go to an exact side index). With background rebuilds, the moment the new
// index takes over depends on timing unless rebuild_wait is set. (std::rand() is process-global: another thread calling it during a build
// would break this.) kKdTrees is NOT deterministic: Debian's FLANN 1.9.2 shuffles the points with
// std::random_device while building its randomized KD-trees, so approximate neighbors (hence a
// few ambiguous quantizations, and the posteriors) can differ from run to run; so can LSH, whose
// tables are shuffled the same way. k-means centers come from k-means++ (FLANN_CENTERS_RANDOM
// would draw them with std::random_device too).
//
// Memory management: removeNode() (transfer to LTM) drops the node's references; a word that no
// RAM node references any more leaves the active vocabulary (it stays in LTM, where
// WriteBatch::new_words put it). Retrieval: missingWords() tells which words to loadWords() from
// the store, restoreWords() puts them back, addExistingNode() references them again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/node.h"
#include "splam_mm/core/vision/features.h"

namespace splam_mm {
namespace core {

using WordDescriptor = std::pair<WordId, std::vector<uint8_t>>;

enum class BinaryIndexType { kLinear = 0, kLsh, kHierarchical };
/** Float-descriptor index: hierarchical k-means tree (deterministic for a seed, the default) or
 *  FLANN's randomized KD-trees (not deterministic, see above). */
enum class FloatIndexType { kKMeans = 0, kKdTrees };

const char* floatIndexTypeName(FloatIndexType type);
const char* binaryIndexTypeName(BinaryIndexType type);
/** "linear", "lsh" or "hierarchical" (case-insensitive). */
Status parseBinaryIndexType(const std::string& name, BinaryIndexType* type);
/** "kmeans" or "kdtrees" (case-insensitive). */
Status parseFloatIndexType(const std::string& name, FloatIndexType* type);

struct VocabularyConfig {
  /** `vocabulary/nndr_ratio`: nearest-neighbor distance ratio (on distances, not squares). */
  double nndr_ratio = 0.8;
  /** Descriptor family; must match the FeatureExtractor's: set it from
   *  FeatureExtractor::descriptorKind() (the Engine and splam_lcd do; the default detector, ORB,
   *  is binary). */
  DescriptorKind kind = DescriptorKind::kFloat;
  /** `vocabulary/binary_index`: binary descriptors: exact brute-force Hamming, FLANN LSH or FLANN's
   *  hierarchical clustering tree (default: approximate, search_checks leaves; deterministic for
   *  a seed). The exact search of ORB's words costs a sixth more than the tree for the same recall
   *  (docs/evaluation.md) and pushes iterations past T. */
  BinaryIndexType binary_index = BinaryIndexType::kHierarchical;
  /** `vocabulary/float_index`: kmeans (default, deterministic) or kdtrees. */
  FloatIndexType float_index = FloatIndexType::kKMeans;
  /** `vocabulary/kd_trees`: number of randomized KD-trees (kKdTrees). */
  int kd_trees = 4;
  /** `vocabulary/kmeans_branching`, `vocabulary/kmeans_iterations`: k-means tree (kKMeans). */
  int kmeans_branching = 32;
  int kmeans_iterations = 1;
  /** `vocabulary/search_checks`: leaves checked per search (both float indexes, LSH). */
  int search_checks = 32;
  /** `vocabulary/seed`: seed of FLANN's rand()-based choices, re-applied before every build. */
  uint32_t seed = 1;
  /** `vocabulary/background_rebuild`: rebuild the index on its own thread (the first build is
   *  always synchronous); the current index keeps quantizing meanwhile. Memory: two indexes
   *  while a build runs. */
  bool background_rebuild = true;
  /** `vocabulary/rebuild_swap_after`: the background index replaces the current one at the
   *  first node addition/retrieval, from this many after the build started, at which it is done. */
  int rebuild_swap_after = 10;
  /** `vocabulary/rebuild_wait`: swap exactly at the rebuild_swap_after-th call, waiting for the
   *  build if needed, so word assignments do not depend on timing (reproducible runs); off, a
   *  rebuild never stalls an iteration. */
  bool rebuild_wait = false;
  Status validate() const;
};

struct QuantizeStats {
  int matched = 0;    // descriptors that joined an existing word
  int new_words = 0;  // descriptors that became a new word
  int skipped = 0;    // features without a usable descriptor (wrong length): word_id stays -1
  bool rebuilt = false;
};

class Vocabulary {
 public:
  explicit Vocabulary(const VocabularyConfig& config = VocabularyConfig());
  ~Vocabulary();
  Vocabulary(const Vocabulary&) = delete;
  Vocabulary& operator=(const Vocabulary&) = delete;

  const VocabularyConfig& config() const;

  /** Quantizes a new node: sets word_id of each feature (creating words as needed) and references
   *  them from `node`. `new_words` (optional) receives the created words with their descriptors,
   *  for WriteBatch::new_words. Fails if `node` is already referenced. */
  Status addNewNode(NodeId node, std::vector<VisualWord>* words,
                    std::vector<WordDescriptor>* new_words = nullptr,
                    QuantizeStats* stats = nullptr);
  /** Word ids used by `words` that are not active (to load from LTM before addExistingNode). */
  std::vector<WordId> missingWords(const std::vector<VisualWord>& words) const;
  /** Makes words active again (descriptors from LongTermStore::loadWords). Active ids are ignored;
   *  descriptors of the wrong length are an error. */
  Status restoreWords(const std::vector<WordDescriptor>& words);
  /** References an already-quantized node (retrieved from LTM, or WM restored at start-up). A
   *  word still missing is restored from the node's own descriptor of it (counted in
   *  `restored_from_node`); features with word_id < 0 are ignored. */
  Status addExistingNode(NodeId node, const std::vector<VisualWord>& words,
                         int* restored_from_node = nullptr);
  /** Drops the node's references; returns how many words left the active vocabulary. */
  size_t removeNode(NodeId node);

  bool hasNode(NodeId node) const;
  bool hasWord(WordId word) const;
  size_t wordCount() const;  // active words
  size_t nodeCount() const;  // nodes referenced
  /** Words of the node counted with multiplicity (n_d of TF-IDF); 0 if unknown. */
  size_t nodeWordCount(NodeId node) const;
  /** The node's distinct words and their counts. */
  const std::vector<std::pair<WordId, int>>* nodeWords(NodeId node) const;
  /** Inverted index: the nodes referencing `word` with the count in each; null if not active. */
  const std::vector<std::pair<NodeId, int>>* references(WordId word) const;
  /** The word's own descriptor (the first descriptor that created it); empty if not active.
   *  Kept once, in the index. */
  std::vector<uint8_t> wordDescriptor(WordId word) const;

  /** Next id given to a new word; set it past the store's words when reopening a database. */
  WordId nextWordId() const;
  void setNextWordId(WordId next);
  /** Descriptor length in bytes, 0 until the first word fixes it. */
  int descriptorBytes() const;
  /** Index builds so far (the first build counts) and points in the index (removed included). */
  int buildCount() const;
  size_t indexedPoints() const;
  /** Approximate heap bytes (descriptors, index, references). */
  size_t memoryBytes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/** Similarity ratio of two nodes' bags of words (STM weight rule, threshold Y): the number of
 *  word ids in common counted with multiplicity (sum over words of min(count_a, count_b)) divided
 *  by the larger bag size; 0 when either bag is empty. Features with word_id < 0 are ignored. */
double similarityRatio(const std::vector<VisualWord>& a, const std::vector<VisualWord>& b);

}  // namespace core
}  // namespace splam_mm
