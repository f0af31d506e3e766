#include "splam_mm/core/vision/likelihood.h"

#include <cmath>

namespace splam_mm {
namespace core {

std::unordered_map<NodeId, double> tfIdfScores(const Vocabulary& vocabulary, NodeId query,
                                               const std::function<bool(NodeId)>& is_candidate) {
  std::unordered_map<NodeId, double> scores;
  const auto* words = vocabulary.nodeWords(query);
  if (words == nullptr || words->empty()) return scores;
  const double n_nodes = static_cast<double>(vocabulary.nodeCount());
  std::unordered_map<NodeId, double> inv_size;  // 1 / n_j, cached
  for (const auto& wc : *words) {
    const auto* refs = vocabulary.references(wc.first);
    if (refs == nullptr || refs->empty()) continue;
    const double idf = std::log10(n_nodes / static_cast<double>(refs->size()));
    if (!(idf > 0.0)) continue;
    for (const auto& ref : *refs) {
      if (ref.first == query || (is_candidate && !is_candidate(ref.first))) continue;
      auto it = inv_size.find(ref.first);
      if (it == inv_size.end()) {
        const size_t n = vocabulary.nodeWordCount(ref.first);
        it = inv_size.emplace(ref.first, n ? 1.0 / static_cast<double>(n) : 0.0).first;
      }
      scores[ref.first] += ref.second * it->second * idf;
    }
  }
  return scores;
}

double AdjustedLikelihood::valueOf(NodeId id) const {
  auto it = values.find(id);
  return it == values.end() ? 1.0 : it->second;
}

AdjustedLikelihood adjustLikelihood(const std::unordered_map<NodeId, double>& raw) {
  AdjustedLikelihood out;
  double sum = 0.0, sum2 = 0.0;
  size_t n = 0;
  for (const auto& kv : raw) {
    if (!(kv.second > 0.0)) continue;
    sum += kv.second;
    ++n;
    if (kv.second > out.best_raw || (kv.second == out.best_raw && kv.first < out.best_raw_id)) {
      out.best_raw = kv.second;
      out.best_raw_id = kv.first;
    }
  }
  if (n == 0) return out;  // nothing in common with anything: flat, new place 2
  out.mean = sum / static_cast<double>(n);
  for (const auto& kv : raw) {
    if (kv.second > 0.0) sum2 += (kv.second - out.mean) * (kv.second - out.mean);
  }
  out.stddev = std::sqrt(sum2 / static_cast<double>(n));
  constexpr double kEpsilon = 1e-9;
  for (const auto& kv : raw) {
    if (kv.second > 0.0 && kv.second >= out.mean + out.stddev && out.stddev > kEpsilon) {
      out.values[kv.first] = (kv.second - out.stddev) / out.mean;
    }
  }
  out.new_place = out.stddev > kEpsilon ? out.mean / out.stddev + 1.0 : 2.0;
  return out;
}

}  // namespace core
}  // namespace splam_mm
