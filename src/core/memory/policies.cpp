#include "splam_mm/core/memory/policies.h"

#include <algorithm>
#include <cmath>
#include <deque>

namespace splam_mm {
namespace core {

size_t transferCount(size_t wm_size, double iteration_time, double time_limit, size_t retrieved,
                     double fixed_time) {
  if (time_limit <= 0.0 || !(iteration_time > time_limit) || wm_size == 0) return 0;
  const double variable = iteration_time - std::max(0.0, fixed_time);
  const double over = iteration_time - time_limit;
  if (!(variable > over)) return std::min(wm_size, retrieved + 1);
  const double share = over / variable;
  const size_t proportional = static_cast<size_t>(std::ceil(share * static_cast<double>(wm_size)));
  return std::min(wm_size, std::max<size_t>(1, proportional + retrieved));
}

size_t referenceTransferCount(size_t wm_size, double iteration_time, double time_limit, size_t entered) {
  if (time_limit <= 0.0 || !(iteration_time > time_limit) || wm_size == 0) return 0;
  return std::min(wm_size, entered + 1);
}

std::vector<NodeId> selectNodesToTransfer(std::vector<TransferCandidate> candidates,
                                          const std::set<NodeId>& protected_ids, size_t count) {
  std::sort(candidates.begin(), candidates.end(),
            [](const TransferCandidate& a, const TransferCandidate& b) {
              return a.weight != b.weight ? a.weight < b.weight : a.id < b.id;
            });
  std::vector<NodeId> out;
  for (const auto& c : candidates) {
    if (out.size() >= count) break;
    if (!protected_ids.count(c.id)) out.push_back(c.id);
  }
  return out;
}

std::vector<NodeId> selectImmunizedPathNodes(const std::vector<PathNode>& upcoming,
                                             const Pose2D& robot, double radius, double ratio,
                                             size_t wm_size) {
  const size_t max_count = static_cast<size_t>(std::floor(ratio * static_cast<double>(wm_size)));
  std::vector<NodeId> out;
  for (const auto& n : upcoming) {
    if (out.size() >= max_count) break;
    if (translationDistance(n.pose, robot) <= radius) out.push_back(n.id);
  }
  return out;
}

std::vector<NodeId> selectNodesToRetrieve(
    const std::vector<NodeId>& requested, NodeId hypothesis, size_t max_count,
    const std::function<bool(NodeId)>& in_ltm,
    const std::function<std::vector<NodeId>(NodeId)>& neighbors, const std::vector<NodeId>& nearby) {
  std::vector<NodeId> out;
  std::set<NodeId> chosen;
  auto take = [&](NodeId id) {
    if (out.size() < max_count && in_ltm(id) && chosen.insert(id).second) out.push_back(id);
  };
  for (NodeId id : requested) take(id);
  if (hypothesis != kNoNode && !in_ltm(hypothesis)) {
    std::set<NodeId> seen{hypothesis};
    std::deque<NodeId> queue{hypothesis};
    while (!queue.empty() && out.size() < max_count) {
      const NodeId id = queue.front();
      queue.pop_front();
      for (NodeId other : neighbors(id)) {
        if (!seen.insert(other).second) continue;
        if (in_ltm(other)) {
          take(other);  // LTM nodes are leaves: their links are unknown until retrieved
        } else {
          queue.push_back(other);
        }
      }
    }
  }
  for (NodeId id : nearby) take(id);
  return out;
}

}  // namespace core
}  // namespace splam_mm
