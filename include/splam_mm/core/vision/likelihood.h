// Likelihood of a new node against the WM nodes (Labbé & Michaud 2013/2018, after Angeli et al.):
//
//   raw TF-IDF  s_j = sum over distinct words w of the new node of (n_wj / n_j) * log10(N / n_w)
//     n_wj: occurrences of w in node j, n_j: words of node j, N: nodes in the vocabulary (RAM),
//     n_w: nodes referencing w. Only candidates (WM nodes) get a score; the new node is excluded.
//   adjusted    L_j = (s_j - sigma) / mu   if s_j >= mu + sigma, otherwise 1
//     mu, sigma: mean and standard deviation of the non-zero candidate scores;
//   new place   L_new = mu / sigma + 1   (2 when sigma is 0 or no score is non-zero).
#pragma once

#include <functional>
#include <unordered_map>

#include "splam_mm/core/memory/link.h"
#include "splam_mm/core/vision/vocabulary.h"

namespace splam_mm {
namespace core {

/** Raw TF-IDF scores of the candidates sharing at least one word with `query` (absent = 0).
 *  `is_candidate(id)` says whether a node may be scored (WM, not STM); null means every node. */
std::unordered_map<NodeId, double> tfIdfScores(const Vocabulary& vocabulary, NodeId query,
                                               const std::function<bool(NodeId)>& is_candidate);

struct AdjustedLikelihood {
  /** Likelihood of the candidates that stand out; every other candidate has 1. */
  std::unordered_map<NodeId, double> values;
  double new_place = 2.0;
  double mean = 0.0, stddev = 0.0;  // of the non-zero raw scores
  NodeId best_raw_id = kNoNode;     // highest raw score (kNoNode if none)
  double best_raw = 0.0;
  double valueOf(NodeId id) const;  // 1 when absent
};

AdjustedLikelihood adjustLikelihood(const std::unordered_map<NodeId, double>& raw);

}  // namespace core
}  // namespace splam_mm
