#include "splam_mm/core/memory/graph.h"

#include <deque>
#include <set>

namespace splam_mm {
namespace core {

std::map<NodeId, std::vector<size_t>> GraphSnapshot::adjacency() const {
  std::map<NodeId, std::vector<size_t>> adj;
  for (size_t i = 0; i < links.size(); ++i) {
    adj[links[i].from].push_back(i);
    adj[links[i].to].push_back(i);
  }
  return adj;
}

GraphSnapshot GraphSnapshot::componentOf(NodeId root) const {
  GraphSnapshot out;
  if (!nodes.count(root)) return out;
  const auto adj = adjacency();
  std::set<NodeId> seen{root};
  std::deque<NodeId> queue{root};
  std::set<size_t> link_ids;
  while (!queue.empty()) {
    const NodeId id = queue.front();
    queue.pop_front();
    out.nodes[id] = nodes.at(id);
    auto it = adj.find(id);
    if (it == adj.end()) continue;
    for (size_t li : it->second) {
      const Link& l = links[li];
      const NodeId other = l.from == id ? l.to : l.from;
      if (!nodes.count(other)) continue;  // dangling link: its other end is not in this graph
      link_ids.insert(li);
      if (seen.insert(other).second) queue.push_back(other);
    }
  }
  for (size_t li : link_ids) out.links.push_back(links[li]);
  return out;
}

}  // namespace core
}  // namespace splam_mm
