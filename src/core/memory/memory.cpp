#include "splam_mm/core/memory/memory.h"

#include <algorithm>
#include <unordered_set>

namespace splam_mm {
namespace core {

double wordSimilarity(const Node& a, const Node& b) {
  if (a.words.empty() || b.words.empty()) return 0.0;
  std::vector<WordId> wa, wb;
  wa.reserve(a.words.size());
  wb.reserve(b.words.size());
  for (const auto& w : a.words) wa.push_back(w.word_id);
  for (const auto& w : b.words) wb.push_back(w.word_id);
  std::sort(wa.begin(), wa.end());
  std::sort(wb.begin(), wb.end());
  std::vector<WordId> common;
  std::set_intersection(wa.begin(), wa.end(), wb.begin(), wb.end(), std::back_inserter(common));
  return static_cast<double>(common.size()) / static_cast<double>(std::max(wa.size(), wb.size()));
}

Memory::Memory(const MemoryConfig& config, std::shared_ptr<LongTermStore> store)
    : config_(config), store_(std::move(store)) {}

Status Memory::init(double stamp, size_t max_restored_nodes) {
  Status s = config_.validate();
  if (!s.ok()) return s;
  if (store_) {
    StoreSummary summary;
    if (!(s = store_->summary(&summary)).ok()) return s;
    last_id_ = summary.last_node_id;
    map_id_ = summary.last_map_id;
    total_nodes_ = static_cast<size_t>(summary.nodes);
    std::vector<NodeId> ids;
    if (!(s = store_->loadWorkingMemoryIds(&ids)).ok()) return s;
    if (ids.size() > max_restored_nodes) ids.erase(ids.begin(), ids.end() - max_restored_nodes);
    std::vector<Node> loaded;
    if (!(s = store_->loadNodes(ids, true, &loaded)).ok()) return s;
    for (Node& n : loaded) {
      wm_.insert(n.id);
      nodes_.emplace(n.id, std::move(n));
    }
  }
  newSession(stamp);
  return Status::Ok();
}

AddNodeResult Memory::addNode(Node node, const Eigen::Matrix3d& neighbor_information) {
  AddNodeResult r;
  if (!node.pose.isFinite()) {
    r.reason = "odometry pose is not finite";
    return r;
  }
  Node* prev = previous_in_session_ != kNoNode && inRam(previous_in_session_)
                   ? &nodes_.at(previous_in_session_) : nullptr;
  if (!isMoving(node.pose)) {
    r.reason = "odometry did not change since the previous node";
    return r;
  }
  const Pose2D delta = prev ? prev->pose.inverse() * node.pose : Pose2D();
  node.id = ++last_id_;
  node.map_id = map_id_;
  node.weight = 0;
  node.has_data = true;
  node.links.clear();
  r.added = true;
  r.id = node.id;
  if (prev) {
    r.similarity = similarity_ ? similarity_(*prev, node) : 0.0;
    if (r.similarity >= config_.similarity_threshold && r.similarity > 0.0) {
      ++prev->weight;
      markUpdated(prev->id);
      r.previous_weight_increased = true;
    }
  }
  const NodeId id = node.id;
  nodes_.emplace(id, std::move(node));
  stm_.push_back(id);
  pending_new_.insert(id);
  pending_wm_entered_.insert(id);
  ++total_nodes_;
  if (prev) {
    const Link link(prev->id, id, LinkType::kNeighbor, delta, neighbor_information);
    insertLinkInRam(link);
    pending_links_added_[key(link.from, link.to)] = link;
  }
  previous_in_session_ = id;
  while (stm_.size() > static_cast<size_t>(config_.stm_size)) moveOldestStmToWm(&r);
  return r;
}

bool Memory::isMoving(const Pose2D& odom) const {
  const Node* prev = node(previous_in_session_);
  if (!prev) return true;
  const Pose2D delta = prev->pose.inverse() * odom;
  return delta.norm() > config_.min_translation + 1e-9 ||
         std::abs(delta.theta) > config_.min_rotation + 1e-9;
}

void Memory::moveOldestStmToWm(AddNodeResult* result) {
  const NodeId id = stm_.front();
  stm_.pop_front();
  wm_.insert(id);
  ++moved_to_wm_this_iteration_;
  if (result) result->moved_to_wm.push_back(id);
  if (config_.graph_reduction && reduceNode(id) && result) result->reduced.push_back(id);
}

void Memory::insertLinkInRam(const Link& link) {
  auto from = nodes_.find(link.from);
  if (from != nodes_.end()) from->second.links[link.to] = link;
  auto to = nodes_.find(link.to);
  if (to != nodes_.end()) to->second.links[link.from] = link.inverse();
}

void Memory::eraseLinkInRam(NodeId a, NodeId b) {
  auto na = nodes_.find(a);
  if (na != nodes_.end()) na->second.links.erase(b);
  auto nb = nodes_.find(b);
  if (nb != nodes_.end()) nb->second.links.erase(a);
}

Status Memory::addLink(const Link& link) {
  std::string why;
  if (!link.isValid(&why)) return Status(StatusCode::kInvalidArgument, "link refused: " + why);
  if (!inRam(link.from) || !inRam(link.to)) {
    return Status(StatusCode::kNotFound, "link refused: node " +
                                             std::to_string(inRam(link.from) ? link.to : link.from) +
                                             " is not in working memory");
  }
  const auto& existing = nodes_.at(link.from).links;
  auto it = existing.find(link.to);
  if (it != existing.end() && it->second.type != link.type &&
      (it->second.type != LinkType::kTemporary || link.type == LinkType::kTemporary)) {
    return Status(StatusCode::kInvalidArgument,
                  "link refused: nodes " + std::to_string(link.from) + " and " +
                      std::to_string(link.to) + " are already joined by a " +
                      linkTypeName(it->second.type) + " link");
  }
  insertLinkInRam(link);
  const LinkKey k = key(link.from, link.to);
  if (link.type != LinkType::kTemporary) {
    pending_links_added_[k] = link;
    pending_links_removed_.erase(k);
  }
  return Status::Ok();
}

bool Memory::removeLink(NodeId a, NodeId b) {
  const Node* na = node(a);
  const Node* nb = node(b);
  const Node* holder = na ? na : nb;
  if (!holder) return false;
  auto it = holder->links.find(holder == na ? b : a);
  if (it == holder->links.end()) return false;
  const bool temporary = it->second.type == LinkType::kTemporary;
  eraseLinkInRam(a, b);
  if (!temporary) {
    pending_links_removed_.insert(key(a, b));
    pending_links_added_.erase(key(a, b));
  }
  return true;
}

bool Memory::hasLink(NodeId a, NodeId b) const {
  const Node* na = node(a);
  if (na) return na->links.count(b) > 0;
  const Node* nb = node(b);
  return nb && nb->links.count(a) > 0;
}

bool Memory::setWeight(NodeId id, int32_t weight) {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) return false;
  it->second.weight = weight;
  markUpdated(id);
  return true;
}

bool Memory::addWeight(NodeId id, int32_t delta) {
  const Node* n = node(id);
  return n && setWeight(id, n->weight + delta);
}

Status Memory::setLabel(NodeId id, const std::string& label) {
  auto it = nodes_.find(id);
  if (it == nodes_.end()) {
    return Status(StatusCode::kNotFound, "node " + std::to_string(id) + " is not in working memory");
  }
  for (const auto& kv : nodes_) {
    if (!label.empty() && kv.first != id && kv.second.label == label) {
      return Status(StatusCode::kInvalidArgument,
                    "label '" + label + "' is already used by node " + std::to_string(kv.first));
    }
  }
  it->second.label = label;
  markUpdated(id);
  return Status::Ok();
}

void Memory::markUpdated(NodeId id) {
  if (!pending_new_.count(id)) pending_updated_.insert(id);
}

void Memory::setPlannedPath(const std::vector<PathNode>& upcoming, const Pose2D& robot) {
  const std::vector<NodeId> ids = selectImmunizedPathNodes(
      upcoming, robot, config_.proximity_radius, config_.path_immunization_ratio, wm_.size());
  immunized_ = std::set<NodeId>(ids.begin(), ids.end());
  requested_.clear();
  for (NodeId id : ids) {
    if (inLtm(id)) requested_.push_back(id);
  }
}

MapId Memory::newSession(double stamp) {
  while (!stm_.empty()) moveOldestStmToWm(nullptr);
  ++map_id_;
  pending_maps_.emplace_back(map_id_, stamp);
  previous_in_session_ = kNoNode;
  return map_id_;
}

void Memory::queueWords(std::vector<std::pair<WordId, std::vector<uint8_t>>> words) {
  for (auto& w : words) pending_words_.push_back(std::move(w));
}

const Node* Memory::node(NodeId id) const {
  auto it = nodes_.find(id);
  return it == nodes_.end() ? nullptr : &it->second;
}

bool Memory::inStm(NodeId id) const { return std::find(stm_.begin(), stm_.end(), id) != stm_.end(); }

bool Memory::inLtm(NodeId id) const {
  return store_ && id > kNoNode && id <= last_id_ && !inRam(id) &&
         std::find(pending_removed_nodes_.begin(), pending_removed_nodes_.end(), id) ==
             pending_removed_nodes_.end();
}

size_t Memory::pendingChanges() const {
  return pending_new_.size() + pending_updated_.size() + pending_removed_nodes_.size() +
         pending_links_added_.size() + pending_links_removed_.size() + pending_words_.size() +
         pending_maps_.size() + pending_statistics_.size() + pending_wm_entered_.size();
}

}  // namespace core
}  // namespace splam_mm
