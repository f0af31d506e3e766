// BayesFilter: discrete Bayes filter over the loop closure hypotheses (one per WM node) plus the
// "new place" hypothesis (Labbé & Michaud 2013, §III-C).
//
// Transition model (prediction): from "new place", new_place_stay stays there and the rest is
// spread evenly over the WM nodes; from a WM node j, loop_to_new_place goes to "new place" and the
// rest is spread over j and its graph neighbors up to max_neighbor_depth links away (through WM
// nodes only) with weights exp(-d^2 / (2 sigma^2)), d the link depth, normalized over the nodes
// actually reached. posterior = likelihood x prediction, normalized.
//
// The graph is given incrementally: addHypothesis() with the node's links to other nodes (STM or
// WM; a link counts once both ends are hypotheses), addLink()/removeLink() when links change,
// removeHypothesis() on transfer to LTM. The spread of each hypothesis is cached and recomputed
// only for hypotheses within max_neighbor_depth of a change. A new hypothesis starts at 0.
#pragma once

#include <memory>
#include <unordered_map>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/link.h"
#include "splam_mm/core/vision/likelihood.h"

namespace splam_mm {
namespace core {

struct BayesFilterConfig {
  /** `bayes/new_place_stay`: P(new place | new place). */
  double new_place_stay = 0.9;
  /** `bayes/loop_to_new_place`: P(new place | loop hypothesis). */
  double loop_to_new_place = 0.1;
  /** `bayes/neighbor_sigma` (links): spread of the discretized Gaussian over link depth. */
  double neighbor_sigma = 1.6;
  /** `bayes/max_neighbor_depth` (links). */
  int max_neighbor_depth = 4;
  Status validate() const;
};

struct Posterior {
  double new_place = 1.0;
  NodeId best_id = kNoNode;  // highest loop hypothesis, kNoNode when WM is empty
  double best_value = 0.0;
  std::unordered_map<NodeId, double> values;  // every hypothesis
};

class BayesFilter {
 public:
  explicit BayesFilter(const BayesFilterConfig& config = BayesFilterConfig());
  ~BayesFilter();
  BayesFilter(const BayesFilter&) = delete;
  BayesFilter& operator=(const BayesFilter&) = delete;

  /** A node entered WM (from STM or retrieved from LTM). Re-adding updates its links. */
  void addHypothesis(NodeId id, const std::vector<NodeId>& linked);
  /** A node left WM; its probability is dropped (the rest is renormalized on the next update). */
  void removeHypothesis(NodeId id);
  void addLink(NodeId a, NodeId b);
  void removeLink(NodeId a, NodeId b);
  bool hasHypothesis(NodeId id) const;
  size_t size() const;

  /** One step: prediction, then times the likelihood (absent hypotheses: 1), normalized. */
  Status update(const AdjustedLikelihood& likelihood, Posterior* posterior);
  /** Prediction step only (exposed for tests): the prior of the next update. */
  Posterior predict() const;
  /** Current probability of a hypothesis (0 if unknown) and of "new place". */
  double probability(NodeId id) const;
  double newPlaceProbability() const;
  /** Back to "new place" = 1 (hypotheses and links kept). */
  void reset();
  /** Neighbors of `id` reached by the spread and their normalized weights (tests). */
  std::vector<std::pair<NodeId, double>> spreadOf(NodeId id) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace core
}  // namespace splam_mm
