#include "splam_mm/core/vision/bayes_filter.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <unordered_set>

namespace splam_mm {
namespace core {

Status BayesFilterConfig::validate() const {
  if (!(new_place_stay >= 0.0 && new_place_stay <= 1.0)) {
    return Status(StatusCode::kInvalidArgument, "bayes/new_place_stay must be in [0, 1]");
  }
  if (!(loop_to_new_place >= 0.0 && loop_to_new_place < 1.0)) {
    return Status(StatusCode::kInvalidArgument, "bayes/loop_to_new_place must be in [0, 1)");
  }
  if (!(neighbor_sigma > 0.0) || !std::isfinite(neighbor_sigma)) {
    return Status(StatusCode::kInvalidArgument, "bayes/neighbor_sigma must be > 0");
  }
  if (max_neighbor_depth < 0) {
    return Status(StatusCode::kInvalidArgument, "bayes/max_neighbor_depth must be >= 0");
  }
  return Status::Ok();
}

using Spread = std::vector<std::pair<NodeId, double>>;

struct BayesFilter::Impl {
  BayesFilterConfig config;
  std::vector<double> gauss;  // by depth
  std::unordered_map<NodeId, double> prob;
  double new_place = 1.0;
  std::unordered_map<NodeId, std::vector<NodeId>> adj;
  mutable std::unordered_map<NodeId, Spread> cache;

  /** Hypotheses within max depth of `from` through hypotheses, with their depth (from first). */
  std::vector<std::pair<NodeId, int>> reach(NodeId from) const {
    std::vector<std::pair<NodeId, int>> out{{from, 0}};
    std::unordered_set<NodeId> seen{from};
    for (size_t head = 0; head < out.size(); ++head) {
      const auto [id, depth] = out[head];
      if (depth >= config.max_neighbor_depth) continue;
      auto it = adj.find(id);
      if (it == adj.end()) continue;
      for (NodeId n : it->second) {
        if (prob.count(n) && seen.insert(n).second) out.emplace_back(n, depth + 1);
      }
    }
    return out;
  }
  const Spread& spreadOf(NodeId j) const {
    auto it = cache.find(j);
    if (it != cache.end()) return it->second;
    Spread s;
    double total = 0.0;
    for (const auto& nd : reach(j)) {
      s.emplace_back(nd.first, gauss[nd.second]);
      total += gauss[nd.second];
    }
    const double mass = 1.0 - config.loop_to_new_place;
    for (auto& e : s) e.second *= mass / total;
    return cache.emplace(j, std::move(s)).first->second;
  }
  void invalidateAround(NodeId x) {
    for (const auto& nd : reach(x)) cache.erase(nd.first);
    cache.erase(x);
  }
  void link(NodeId a, NodeId b) {
    auto& la = adj[a];
    if (std::find(la.begin(), la.end(), b) == la.end()) la.push_back(b);
    auto& lb = adj[b];
    if (std::find(lb.begin(), lb.end(), a) == lb.end()) lb.push_back(a);
  }
  void unlink(NodeId a, NodeId b) {
    auto drop = [this](NodeId x, NodeId y) {
      auto it = adj.find(x);
      if (it == adj.end()) return;
      it->second.erase(std::remove(it->second.begin(), it->second.end(), y), it->second.end());
      if (it->second.empty()) adj.erase(it);
    };
    drop(a, b);
    drop(b, a);
  }
};

BayesFilter::BayesFilter(const BayesFilterConfig& config) : impl_(new Impl) {
  impl_->config = config.validate().ok() ? config : BayesFilterConfig();
  const auto& c = impl_->config;
  for (int d = 0; d <= c.max_neighbor_depth; ++d) {
    impl_->gauss.push_back(std::exp(-(d * d) / (2.0 * c.neighbor_sigma * c.neighbor_sigma)));
  }
}

BayesFilter::~BayesFilter() = default;

void BayesFilter::addHypothesis(NodeId id, const std::vector<NodeId>& linked) {
  Impl& m = *impl_;
  if (m.prob.count(id)) m.invalidateAround(id);
  m.prob.emplace(id, 0.0);
  for (NodeId n : linked) {
    if (n != id) m.link(id, n);
  }
  m.invalidateAround(id);
}

void BayesFilter::removeHypothesis(NodeId id) {
  Impl& m = *impl_;
  if (!m.prob.count(id)) return;
  m.invalidateAround(id);
  m.prob.erase(id);
  auto it = m.adj.find(id);
  if (it != m.adj.end()) {
    const std::vector<NodeId> others = it->second;
    for (NodeId n : others) m.unlink(id, n);
  }
}

void BayesFilter::addLink(NodeId a, NodeId b) {
  if (a == b) return;
  impl_->link(a, b);
  impl_->invalidateAround(a);
  impl_->invalidateAround(b);
}

void BayesFilter::removeLink(NodeId a, NodeId b) {
  impl_->invalidateAround(a);
  impl_->invalidateAround(b);
  impl_->unlink(a, b);
}

bool BayesFilter::hasHypothesis(NodeId id) const { return impl_->prob.count(id) > 0; }
size_t BayesFilter::size() const { return impl_->prob.size(); }

Posterior BayesFilter::predict() const {
  const Impl& m = *impl_;
  Posterior prior;
  prior.values.reserve(m.prob.size());
  const double n = static_cast<double>(m.prob.size());
  const double uniform = n > 0 ? (1.0 - m.config.new_place_stay) * m.new_place / n : 0.0;
  double loops = 0.0;
  for (const auto& kv : m.prob) prior.values[kv.first] = uniform;
  for (const auto& kv : m.prob) {
    if (!(kv.second > 0.0)) continue;
    loops += kv.second;
    for (const auto& e : m.spreadOf(kv.first)) prior.values[e.first] += e.second * kv.second;
  }
  // With no hypothesis, "new place" keeps all of its mass.
  prior.new_place = (n > 0 ? m.config.new_place_stay * m.new_place : m.new_place) +
                    m.config.loop_to_new_place * loops;
  return prior;
}

Status BayesFilter::update(const AdjustedLikelihood& likelihood, Posterior* posterior) {
  if (posterior == nullptr) return Status(StatusCode::kInvalidArgument, "update: null posterior");
  Impl& m = *impl_;
  Posterior p = predict();
  double total = p.new_place * likelihood.new_place;
  p.new_place = total;
  for (auto& kv : p.values) {
    kv.second *= likelihood.valueOf(kv.first);
    total += kv.second;
  }
  if (!(total > 0.0) || !std::isfinite(total)) {
    return Status(StatusCode::kInvalidArgument,
                  "bayes filter: likelihood gives a zero or "
                  "non-finite posterior");
  }
  p.new_place /= total;
  for (auto& kv : p.values) {
    kv.second /= total;
    if (kv.second > p.best_value || (kv.second == p.best_value && kv.first < p.best_id)) {
      p.best_value = kv.second;
      p.best_id = kv.first;
    }
  }
  m.new_place = p.new_place;
  for (const auto& kv : p.values) m.prob[kv.first] = kv.second;
  *posterior = std::move(p);
  return Status::Ok();
}

double BayesFilter::probability(NodeId id) const {
  auto it = impl_->prob.find(id);
  return it == impl_->prob.end() ? 0.0 : it->second;
}

double BayesFilter::newPlaceProbability() const { return impl_->new_place; }

void BayesFilter::reset() {
  for (auto& kv : impl_->prob) kv.second = 0.0;
  impl_->new_place = 1.0;
}

std::vector<std::pair<NodeId, double>> BayesFilter::spreadOf(NodeId id) const {
  if (!impl_->prob.count(id)) return {};
  return impl_->spreadOf(id);
}

}  // namespace core
}  // namespace splam_mm
