// LoopClosureDetector: the appearance-based loop closure detector the engine calls each iteration
// (DESIGN.md §1 steps 1-3). It owns the Vocabulary (nodes in RAM: STM + WM) and the BayesFilter
// (hypotheses: WM nodes only, so STM nodes are never candidates). The memory stays the owner of
// the nodes and tells the detector where each node is:
//
//   new node (STM)       addNode(id, &node.words, &batch.new_words)   quantizes, sets word ids
//   each iteration       detect(id, &result)                          TF-IDF -> adjusted -> Bayes
//   STM -> WM            enterWorkingMemory(id, linked ids)
//   LTM -> WM            addRetrievedNode(id, words, linked ids)      (restoreWords() first with
//                        store.loadWords(vocabulary().missingWords(words)))
//   new link a-b         addLink(a, b)  (loop closure, merged neighbor, proximity ...)
//   WM -> LTM / deleted  removeNode(id)
//
// result.proposed when the highest loop hypothesis >= H (`loop_closure/threshold`); the engine then
// verifies it with registerWords3d() (then 2D ICP), adds the link and calls
// transferLoopClosureWeight(). result.highest_id, proposed or not, is the hypothesis whose LTM
// neighbors the memory retrieves.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/node.h"
#include "splam_mm/core/vision/bayes_filter.h"
#include "splam_mm/core/vision/likelihood.h"
#include "splam_mm/core/vision/vocabulary.h"

namespace splam_mm {
namespace core {

/** What is compared with H. RTAB-Map's choice (kLoopSum): the sum of the loop hypotheses'
 *  posteriors, 1 - P(new place), attributed to the highest hypothesis; with the default transition
 *  model, unseen images keep it near 0.1, just under H = 0.11. kHighest: the highest posterior. */
enum class HypothesisValue { kLoopSum = 0, kHighest };

struct LoopClosureConfig {
  /** H (`loop_closure/threshold`). */
  double threshold = 0.11;
  /** `loop_closure/hypothesis_value`: "sum" (default) or "highest". */
  HypothesisValue hypothesis_value = HypothesisValue::kLoopSum;
  VocabularyConfig vocabulary;
  BayesFilterConfig bayes;
  Status validate() const;
};

struct LoopClosureResult {
  NodeId highest_id = kNoNode;          // highest loop hypothesis (WM node), accepted or not
  double highest_value = 0.0;           // the value compared with H (see HypothesisValue)
  double highest_posterior = 0.0;       // posterior of highest_id alone
  double new_place = 1.0;               // posterior of "new place"
  bool proposed = false;                // highest_value >= threshold
  NodeId best_likelihood_id = kNoNode;  // highest raw TF-IDF score, for statistics
  double best_likelihood = 0.0;
  size_t wm_size = 0;          // hypotheses
  size_t vocabulary_size = 0;  // active words
  double likelihood_ms = 0.0;  // wall time of the TF-IDF likelihood and its adjustment
  double posterior_ms = 0.0;   // wall time of the Bayes filter update
  std::vector<std::string> warnings;
};

class LoopClosureDetector {
 public:
  explicit LoopClosureDetector(const LoopClosureConfig& config = LoopClosureConfig());

  const LoopClosureConfig& config() const { return config_; }
  Status addNode(NodeId id, std::vector<VisualWord>* words,
                 std::vector<WordDescriptor>* new_words = nullptr, QuantizeStats* stats = nullptr);
  /** Likelihood of `id` (added with addNode) against the WM nodes and Bayes update. A node
   *  without words updates the filter with a flat likelihood and cannot propose a closure; WM
   *  nodes without words stay hypotheses (the spread goes through them) with likelihood 0. */
  Status detect(NodeId id, LoopClosureResult* result);
  Status enterWorkingMemory(NodeId id, const std::vector<NodeId>& linked);
  Status addRetrievedNode(NodeId id, const std::vector<VisualWord>& words,
                          const std::vector<NodeId>& linked);
  void addLink(NodeId a, NodeId b);
  void removeNode(NodeId id);

  Vocabulary& vocabulary() { return vocabulary_; }
  const Vocabulary& vocabulary() const { return vocabulary_; }
  BayesFilter& filter() { return filter_; }
  const BayesFilter& filter() const { return filter_; }

 private:
  void noteWords(NodeId id);

  LoopClosureConfig config_;
  Vocabulary vocabulary_;
  std::set<NodeId> wordless_;  // WM nodes without words: likelihood 0, never the loop
  BayesFilter filter_;
};

/** Weight rule on an accepted loop closure: the new node's weight += the matched node's weight,
 *  which is reset to 0 (the memory applies it to its nodes and marks both updated). */
void transferLoopClosureWeight(int32_t* new_node_weight, int32_t* matched_weight);

}  // namespace core
}  // namespace splam_mm
