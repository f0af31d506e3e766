// Memory: retrieval from LTM, transfer to LTM and the per-iteration commit.
#include <algorithm>

#include "splam_mm/core/memory/memory.h"

namespace splam_mm {
namespace core {

Status Memory::ltmNodesNear(const Pose2D& pose, double radius, std::vector<NodeId>* ids) const {
  ids->clear();
  if (!store_ || config_.max_retrieved <= 0) return Status::Ok();
  // RAM nodes that were in LTM once keep their stored map pose: ask for more, keep those in LTM.
  const size_t want = static_cast<size_t>(config_.max_retrieved);
  std::vector<NodeId> found;
  const Status s = store_->loadNodesNear(map_id_, pose.x, pose.y, radius, 4 * want + 16, &found);
  if (!s.ok()) return s;
  for (NodeId id : found) {
    if (ids->size() < want && inLtm(id)) ids->push_back(id);
  }
  return Status::Ok();
}

RetrievalResult Memory::retrieve(NodeId highest_hypothesis, const std::vector<NodeId>& nearby) {
  RetrievalResult r;
  if (!store_ || config_.max_retrieved <= 0) return r;
  const auto in_ltm = [this](NodeId id) { return inLtm(id); };
  const auto neighbors = [this](NodeId id) {
    std::vector<NodeId> out;
    const Node* n = node(id);
    if (n) {
      for (const auto& kv : n->links) out.push_back(kv.first);
    }
    return out;
  };
  const std::vector<NodeId> ids = selectNodesToRetrieve(
      requested_, highest_hypothesis, static_cast<size_t>(config_.max_retrieved), in_ltm, neighbors, nearby);
  if (ids.empty()) return r;
  std::vector<Node> loaded;
  r.status = store_->loadNodes(ids, true, &loaded);
  if (!r.status.ok()) return r;
  for (Node& n : loaded) {
    // Links removed since the last commit are still in the store until the next one.
    for (auto it = n.links.begin(); it != n.links.end();) {
      const bool removed = pending_links_removed_.count(key(n.id, it->first)) > 0 ||
                           std::find(pending_removed_nodes_.begin(), pending_removed_nodes_.end(),
                                     it->first) != pending_removed_nodes_.end();
      it = removed ? n.links.erase(it) : std::next(it);
    }
    const NodeId id = n.id;
    for (const auto& kv : n.links) {
      auto other = nodes_.find(kv.first);
      if (other != nodes_.end() && !other->second.links.count(id)) {
        other->second.links[id] = kv.second.inverse();
      }
    }
    nodes_[id] = std::move(n);
    wm_.insert(id);
    pending_wm_entered_.insert(id);
    retrieved_this_iteration_.insert(id);
    r.retrieved.push_back(id);
  }
  requested_.erase(std::remove_if(requested_.begin(), requested_.end(),
                                  [this](NodeId id) { return inRam(id); }),
                   requested_.end());
  return r;
}

std::set<NodeId> Memory::transferProtected() const {
  std::set<NodeId> out = immunized_;
  out.insert(retrieved_this_iteration_.begin(), retrieved_this_iteration_.end());
  for (NodeId id : stm_) {
    for (const auto& kv : nodes_.at(id).links) out.insert(kv.first);
  }
  for (NodeId id : wm_) {
    for (const auto& kv : nodes_.at(id).links) {
      if (kv.second.type == LinkType::kTemporary) {
        out.insert(id);
        break;
      }
    }
  }
  return out;
}

IterationResult Memory::endIteration(double iteration_time, const IterationStatistics* statistics,
                                     double fixed_time) {
  IterationResult r;
  if (statistics) pending_statistics_.push_back(*statistics);
  std::vector<NodeId> transfer;
  if (store_) {
    r.requested_transfers =
        config_.transfer_rule == TransferRule::kReference
            ? referenceTransferCount(wm_.size(), iteration_time, config_.time_limit,
                                     retrieved_this_iteration_.size() + moved_to_wm_this_iteration_)
            : transferCount(wm_.size(), iteration_time, config_.time_limit, retrieved_this_iteration_.size(),
                            fixed_time);
    if (r.requested_transfers > 0) {
      std::vector<TransferCandidate> candidates;
      candidates.reserve(wm_.size());
      for (NodeId id : wm_) candidates.push_back({id, nodes_.at(id).weight});
      transfer = selectNodesToTransfer(std::move(candidates), transferProtected(), r.requested_transfers);
    }
    r.store_status = store_->commit(pendingBatch(transfer));
  }
  retrieved_this_iteration_.clear();
  moved_to_wm_this_iteration_ = 0;
  if (!r.store_status.ok()) return r;  // nothing transferred; the changes stay pending
  clearPending();
  for (NodeId id : transfer) {
    nodes_.erase(id);  // RAM neighbors keep their links to it: it is in LTM now
    wm_.erase(id);
  }
  r.transferred = std::move(transfer);
  return r;
}

WriteBatch Memory::pendingBatch(const std::vector<NodeId>& transferred) const {
  WriteBatch b;
  for (NodeId id : pending_new_) {
    const Node* n = node(id);
    if (n) b.new_nodes.push_back(n);
  }
  for (NodeId id : pending_updated_) {
    const Node* n = node(id);
    if (n) b.updated_nodes.push_back(n);
  }
  b.removed_nodes = pending_removed_nodes_;
  for (const auto& kv : pending_links_added_) b.added_links.push_back(kv.second);
  b.removed_links.assign(pending_links_removed_.begin(), pending_links_removed_.end());
  b.new_words = pending_words_;
  b.new_maps = pending_maps_;
  b.statistics = pending_statistics_;
  for (NodeId id : pending_wm_entered_) {
    if (inRam(id)) b.wm_entered.push_back(id);
  }
  b.wm_left = transferred;
  for (NodeId id : transferred) {
    const Node* n = node(id);
    if (n && n->has_map_pose) b.map_poses.emplace_back(id, n->map_pose);
  }
  return b;
}

void Memory::setMapPoses(const std::map<NodeId, Pose2D>& poses) {
  for (const auto& kv : poses) {
    auto it = nodes_.find(kv.first);
    if (it == nodes_.end()) continue;
    it->second.has_map_pose = true;
    it->second.map_pose = kv.second;
  }
}

Status Memory::saveMapPoses() {
  if (!store_) return Status::Ok();
  WriteBatch b;
  for (const auto& kv : nodes_) {
    if (kv.second.has_map_pose) b.map_poses.emplace_back(kv.first, kv.second.map_pose);
  }
  return store_->commit(b);
}

Status Memory::storeLtmMapPoses(const std::map<NodeId, Pose2D>& poses, size_t* stored,
                                const GlobalCheckRecord* check) {
  if (stored) *stored = 0;
  if (!store_) return Status::Ok();
  WriteBatch b;
  for (const auto& kv : poses) {
    if (inLtm(kv.first)) b.map_poses.emplace_back(kv.first, kv.second);
  }
  if (check) {
    b.set_global_check = true;
    b.global_check = *check;
  }
  if (b.empty()) return Status::Ok();
  const Status s = store_->commit(b);
  if (s.ok() && stored) *stored = b.map_poses.size();
  return s;
}

Status Memory::loadGlobalCheck(GlobalCheckRecord* record, bool* found) {
  *record = GlobalCheckRecord();
  *found = false;
  return store_ ? store_->loadGlobalCheck(record, found) : Status::Ok();
}

void Memory::clearPending() {
  pending_new_.clear();
  pending_updated_.clear();
  pending_wm_entered_.clear();
  pending_removed_nodes_.clear();
  pending_links_added_.clear();
  pending_links_removed_.clear();
  pending_words_.clear();
  pending_maps_.clear();
  pending_statistics_.clear();
}

Status Memory::loadFromLtm(const std::vector<NodeId>& ids, bool with_data, std::vector<Node>* out) const {
  if (!store_) return Status(StatusCode::kNotFound, "this memory has no long-term store");
  return store_->loadNodes(ids, with_data, out);
}

}  // namespace core
}  // namespace splam_mm
