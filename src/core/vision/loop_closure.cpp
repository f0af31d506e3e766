#include "splam_mm/core/vision/loop_closure.h"

#include <chrono>
#include <cmath>

namespace splam_mm {
namespace core {

Status LoopClosureConfig::validate() const {
  if (!(threshold >= 0.0 && threshold <= 1.0)) {
    return Status(StatusCode::kInvalidArgument, "loop_closure/threshold must be in [0, 1]");
  }
  Status s = vocabulary.validate();
  if (!s.ok()) return s;
  return bayes.validate();
}

LoopClosureDetector::LoopClosureDetector(const LoopClosureConfig& config)
    : config_(config), vocabulary_(config.vocabulary), filter_(config.bayes) {}

Status LoopClosureDetector::addNode(NodeId id, std::vector<VisualWord>* words,
                                    std::vector<WordDescriptor>* new_words, QuantizeStats* stats) {
  if (filter_.hasHypothesis(id)) {
    return Status(StatusCode::kInvalidArgument,
                  "loop closure: node " + std::to_string(id) + " is already in WM");
  }
  return vocabulary_.addNewNode(id, words, new_words, stats);
}

Status LoopClosureDetector::detect(NodeId id, LoopClosureResult* result) {
  if (result == nullptr) return Status(StatusCode::kInvalidArgument, "detect: null result");
  *result = LoopClosureResult();
  if (!vocabulary_.hasNode(id)) {
    return Status(StatusCode::kNotFound,
                  "loop closure: node " + std::to_string(id) + " was not added");
  }
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  };
  auto t = Clock::now();
  AdjustedLikelihood likelihood;
  if (vocabulary_.nodeWordCount(id) == 0) {
    result->warnings.push_back("node " + std::to_string(id) +
                               " has no words: flat likelihood, no loop closure");
  } else {
    const auto raw =
        tfIdfScores(vocabulary_, id, [this](NodeId n) { return filter_.hasHypothesis(n); });
    likelihood = adjustLikelihood(raw);
  }
  for (NodeId n : wordless_) likelihood.values[n] = 0.0;
  result->likelihood_ms = ms(t);
  t = Clock::now();
  Posterior posterior;
  Status s = filter_.update(likelihood, &posterior);
  if (!s.ok()) return s;
  result->posterior_ms = ms(t);
  result->highest_id = posterior.best_id;
  result->highest_posterior = posterior.best_value;
  if (posterior.best_id != kNoNode) {
    result->highest_value = config_.hypothesis_value == HypothesisValue::kLoopSum
                                ? 1.0 - posterior.new_place
                                : posterior.best_value;
  }
  result->new_place = posterior.new_place;
  // The value compared with H is the one the header documents (loop sum by default).
  result->proposed = posterior.best_id != kNoNode && vocabulary_.nodeWordCount(id) > 0 &&
                     result->highest_value >= config_.threshold;
  result->best_likelihood_id = likelihood.best_raw_id;
  result->best_likelihood = likelihood.best_raw;
  result->wm_size = filter_.size();
  result->vocabulary_size = vocabulary_.wordCount();
  return Status::Ok();
}

Status LoopClosureDetector::enterWorkingMemory(NodeId id, const std::vector<NodeId>& linked) {
  if (!vocabulary_.hasNode(id)) {
    return Status(StatusCode::kNotFound,
                  "loop closure: node " + std::to_string(id) + " is not in the vocabulary");
  }
  filter_.addHypothesis(id, linked);
  noteWords(id);
  return Status::Ok();
}

void LoopClosureDetector::noteWords(NodeId id) {
  if (vocabulary_.nodeWordCount(id) == 0)
    wordless_.insert(id);
  else
    wordless_.erase(id);
}

Status LoopClosureDetector::addRetrievedNode(NodeId id, const std::vector<VisualWord>& words,
                                             const std::vector<NodeId>& linked) {
  Status s = vocabulary_.addExistingNode(id, words);
  if (!s.ok()) return s;
  filter_.addHypothesis(id, linked);
  noteWords(id);
  return Status::Ok();
}

void LoopClosureDetector::addLink(NodeId a, NodeId b) { filter_.addLink(a, b); }

void LoopClosureDetector::removeNode(NodeId id) {
  filter_.removeHypothesis(id);
  vocabulary_.removeNode(id);
  wordless_.erase(id);
}

void transferLoopClosureWeight(int32_t* new_node_weight, int32_t* matched_weight) {
  if (new_node_weight == nullptr || matched_weight == nullptr) return;
  *new_node_weight += *matched_weight;
  *matched_weight = 0;
}

}  // namespace core
}  // namespace splam_mm
