// Memory: graph views (local and global map), node removal and graph reduction (DESIGN.md §5).
#include <algorithm>

#include "splam_mm/core/memory/memory.h"

namespace splam_mm {
namespace core {

GraphNode Memory::graphNode(const Node& n) const {
  GraphNode g;
  g.id = n.id;
  g.map_id = n.map_id;
  g.weight = n.weight;
  g.stamp = n.stamp;
  g.label = n.label;
  g.pose = n.pose;
  g.has_map_pose = n.has_map_pose;
  g.map_pose = n.map_pose;
  return g;
}

namespace {

/** Links among RAM nodes, each once (from the smaller id). */
void appendRamLinks(const std::unordered_map<NodeId, Node>& nodes, std::vector<Link>* links) {
  for (const auto& kv : nodes) {
    for (const auto& lk : kv.second.links) {
      if (kv.first < lk.first && nodes.count(lk.first)) links->push_back(lk.second);
    }
  }
}

NodeId newestRamNode(const std::unordered_map<NodeId, Node>& nodes, NodeId preferred) {
  if (nodes.count(preferred)) return preferred;
  NodeId newest = kNoNode;
  for (const auto& kv : nodes) newest = std::max(newest, kv.first);
  return newest;
}

}  // namespace

GraphSnapshot Memory::localMap() const {
  GraphSnapshot all;
  for (const auto& kv : nodes_) all.nodes.emplace(kv.first, graphNode(kv.second));
  appendRamLinks(nodes_, &all.links);
  return all.componentOf(newestRamNode(nodes_, previous_in_session_));
}

Status Memory::globalMap(GraphSnapshot* graph) const {
  if (!store_) {
    *graph = localMap();
    return Status::Ok();
  }
  GraphSnapshot all;
  Status s = store_->loadGraph(&all);
  if (!s.ok()) return s;
  // RAM is authoritative for its nodes and for links between them; the store for the rest.
  for (NodeId id : pending_removed_nodes_) all.nodes.erase(id);
  for (const auto& kv : nodes_) all.nodes[kv.first] = graphNode(kv.second);
  // In place: the stored links between two RAM nodes are replaced by RAM's own versions.
  auto& links = all.links;
  links.erase(std::remove_if(links.begin(), links.end(),
                             [this](const Link& l) {
                               return (nodes_.count(l.from) && nodes_.count(l.to)) ||
                                      pending_links_removed_.count(key(l.from, l.to));
                             }),
              links.end());
  appendRamLinks(nodes_, &links);
  all.keepComponentOf(newestRamNode(nodes_, previous_in_session_));
  *graph = std::move(all);
  return Status::Ok();
}

void Memory::removeNode(NodeId id) {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) return;
  for (const auto& kv : it->second.links) {
    auto other = nodes_.find(kv.first);
    if (other != nodes_.end()) other->second.links.erase(id);
    pending_links_added_.erase(key(id, kv.first));
    pending_links_removed_.erase(key(id, kv.first));  // the node's deletion removes them all
  }
  nodes_.erase(it);
  wm_.erase(id);
  stm_.erase(std::remove(stm_.begin(), stm_.end(), id), stm_.end());
  pending_new_.erase(id);
  pending_updated_.erase(id);
  pending_wm_entered_.erase(id);
  immunized_.erase(id);
  pending_removed_nodes_.push_back(id);
  --total_nodes_;
}

// Graph reduction (DESIGN.md §5): o's loop closure / visual proximity links m carry its neighbor
// links n (m^-1 * n, as merged neighbor links) and its laser proximity links p (m^-1 * p, still
// proximity links) to the node m points to, then o goes. Merged neighbor links are never merged
// again: o's are dropped with it (they tie o to a node that keeps its own links). Labeled nodes
// (waypoints), nodes with a temporary link (the planner's) and nodes linked to LTM are kept.
bool Memory::reduceNode(NodeId id) {
  const Node& o = nodes_.at(id);
  if (!o.label.empty()) return false;
  std::vector<Link> loops, carried;
  for (const auto& kv : o.links) {
    const Link& l = kv.second;
    if (!inRam(kv.first)) return false;  // merges never touch LTM
    if (isLoopLink(l.type)) loops.push_back(l);
    else if (l.type == LinkType::kNeighbor || l.type == LinkType::kProximity) carried.push_back(l);
    else if (l.type == LinkType::kTemporary) return false;
  }
  if (loops.empty()) return false;
  for (const Link& m : loops) {
    for (const Link& n : carried) {
      if (n.to == m.to || hasLink(m.to, n.to)) continue;
      const LinkType type = n.type == LinkType::kNeighbor ? LinkType::kNeighborMerged : LinkType::kProximity;
      const Link merged = composeLinks(m.inverse(), n, type);
      insertLinkInRam(merged);
      pending_links_added_[key(merged.from, merged.to)] = merged;
      pending_links_removed_.erase(key(merged.from, merged.to));
    }
  }
  addWeight(loops.front().to, o.weight);
  removeNode(id);
  return true;
}

}  // namespace core
}  // namespace splam_mm
