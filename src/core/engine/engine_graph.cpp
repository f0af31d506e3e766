// Engine: proximity detection (step 5), local optimization (step 6), maps (step 8).
#include <algorithm>
#include <chrono>

#include "engine_vision.h"
#include "map_frame.h"
#include "splam_mm/core/optimization/global_guess.h"
#include "splam_mm/core/optimization/global_map.h"

namespace splam_mm {
namespace core {
void Engine::guessPose(NodeId id) {
  const Node* n = memory_->node(id);
  if (!n || poses_.count(id)) return;
  for (const auto& kv : n->links) {  // through a neighbor whose map pose is known
    auto p = poses_.find(kv.first);
    if (p != poses_.end()) {
      poses_[id] = p->second * kv.second.inverse().transform;
      return;
    }
  }
  if (n->has_map_pose) {  // back from LTM with no posed neighbour: where it was when it left
    poses_[id] = n->map_pose;
    return;
  }
  poses_[id] = map_to_odom_ * n->pose;  // a new map: its odometry frame, through the correction
}

void Engine::addDetachedCandidates(const GraphSnapshot& local, ProximityInput* in) const {
  // WM nodes of the current map that no RAM link ties to the local map (back from LTM, their
  // neighbours still there) within R of the new node; their RAM links among themselves group them.
  const double r2 = config_.proximity.radius * config_.proximity.radius;
  std::set<NodeId> added;
  for (NodeId k : memory_->wm()) {
    if (local.nodes.count(k)) continue;
    const Node* m = memory_->node(k);
    const auto p = poses_.find(k);
    if (!m || m->map_id != memory_->mapId() || p == poses_.end()) continue;
    if ((p->second.translation() - in->new_pose.translation()).squaredNorm() > r2) continue;
    in->poses[k] = p->second;
    added.insert(k);
  }
  for (NodeId k : added) {
    for (const auto& kv : memory_->node(k)->links) {
      if (kv.first > k && added.count(kv.first)) in->links.push_back(kv.second);
    }
  }
}

void Engine::detectProximity(NodeId id, EngineStatistics* st) {
  const Node* n = memory_->node(id);
  if (!config_.use_laser || !n || n->data.scan.empty()) return;
  const auto t = Clock::now();
  const GraphSnapshot local = memory_->localMap();
  ProximityInput in;
  in.new_id = id;
  in.new_pose = poses_.at(id);
  in.new_scan = n->data.scan;
  for (const auto& kv : local.nodes) {
    auto p = poses_.find(kv.first);
    if (p != poses_.end()) in.poses[kv.first] = p->second;
  }
  in.links = local.links;
  if (config_.proximity_retrieval) addDetachedCandidates(local, &in);
  in.stm.insert(memory_->stm().begin(), memory_->stm().end());
  const ScanProvider scans = [this](NodeId k) -> const LaserScan2D* {
    const Node* m = memory_->node(k);
    return m && !m->data.scan.empty() ? &m->data.scan : nullptr;
  };
  VisualRegistration visual;
  if (vision_) {
    visual = [this](NodeId from, NodeId to, Link* link) {  // a link from the new node
      std::string why;
      return verifyVisual(from, to, LinkType::kVisualProximity, link, &why);
    };
  }
  ProximityResult pr;
  Status s = core::detectProximity(in, config_.proximity, scans, visual, &pr);
  if (!s.ok()) st->warnings.push_back("proximity: " + s.message());
  st->correlative_links = pr.correlative_links;
  st->ambiguous_proximity = pr.ambiguous;
  for (const Link& l : pr.links) {
    if (memory_->addLink(l).ok()) {
      ++st->proximity_links;
      if (vision_) vision_->detector.addLink(l.from, l.to);
    }
  }
  st->time_ms["proximity"] = msSince(t);
}

Pose2D Engine::stableFrame(const OptimizationResult& r, NodeId newest) const {
  std::map<NodeId, FrameNode> nodes;
  for (NodeId n : r.optimized) {
    const Node* node = memory_->node(n);
    if (node) nodes[n] = FrameNode{node->map_id, node->has_map_pose, node->map_pose};
  }
  return stableMapFrame(r.poses, nodes, last_optimized_, newest);
}

void Engine::optimizeLocalMap(NodeId id, const Pose2D& odom, EngineStatistics* st) {
  const auto t = Clock::now();
  const GraphSnapshot local = memory_->localMap();
  st->local_map_size = local.nodes.size();
  PoseGraph2D g;
  for (const auto& kv : local.nodes) {
    guessPose(kv.first);
    g.poses[kv.first] = poses_.at(kv.first);
  }
  for (const Link& l : local.links) {
    if (l.type != LinkType::kTemporary) g.links.push_back(l);
  }
  OptimizationResult r;
  Status s = optimizer_.optimize(g, id, &r);
  if (s.ok()) {
    const Pose2D frame = stableFrame(r, id);
    last_optimized_ = r.optimized;
    for (const auto& kv : r.poses) {
      poses_[kv.first] = r.optimized.count(kv.first) ? frame * kv.second : kv.second;
    }
    for (const RejectedLink& rl : r.rejected) {
      if (memory_->removeLink(rl.link.from, rl.link.to)) ++st->rejected_links;
      if (st->loop_closure_id != kNoNode &&
          (rl.link.from == st->loop_closure_id || rl.link.to == st->loop_closure_id)) {
        st->loop_rejection = "removed by the optimizer's safety check";
        st->loop_closure_id = kNoNode;
      }
    }
  } else {
    st->warnings.push_back("optimization: " + s.message());
  }
  map_to_odom_ = poses_.at(id) * odom.inverse();
  st->map_to_odom = map_to_odom_;
  st->time_ms["optimization"] = msSince(t);
}

Status Engine::globalMapSnapshot(GlobalMapSnapshot* snapshot) const {
  *snapshot = GlobalMapSnapshot();
  Status s = memory_->globalMap(&snapshot->graph);
  if (!s.ok() || snapshot->graph.nodes.empty()) return s;
  std::vector<Link>& links = snapshot->graph.links;
  links.erase(std::remove_if(links.begin(), links.end(),
                             [](const Link& l) { return l.type == LinkType::kTemporary; }),
              links.end());
  for (const auto& kv : memory_->localMap().nodes) {  // optimized in today's map frame
    auto p = poses_.find(kv.first);
    if (p != poses_.end()) snapshot->current.emplace(kv.first, p->second);
  }
  snapshot->assembled = assembleGlobalPoses(snapshot->graph, snapshot->current);
  return Status::Ok();
}

Status Engine::storeGlobalMapPoses(const std::map<NodeId, Pose2D>& optimized, size_t* stored,
                                   const GlobalCheckRecord* check) {
  if (stored) *stored = 0;
  if (!memory_) return Status(StatusCode::kInvalidArgument, "the engine is not initialized");
  if (optimized.empty()) return Status::Ok();  // nothing to store: no snapshot either
  GlobalMapSnapshot snap;
  const Status s = globalMapSnapshot(&snap);
  if (!s.ok()) return s;
  return memory_->storeLtmMapPoses(combineGlobalMap(optimized, snap), stored, check);
}

Status Engine::storedGlobalCheck(GlobalCheckRecord* record, bool* found) const {
  *record = GlobalCheckRecord();
  *found = false;
  if (!memory_) return Status(StatusCode::kInvalidArgument, "the engine is not initialized");
  return memory_->loadGlobalCheck(record, found);
}

Status Engine::globalMap(GraphSnapshot* graph, std::map<NodeId, Pose2D>* poses) const {
  GlobalMapSnapshot snap;
  Status s = globalMapSnapshot(&snap);
  poses->clear();
  const GlobalMapConfig& gm = config_.global_map;
  if (s.ok() && snap.graph.nodes.size() <= static_cast<size_t>(gm.optimize_max_nodes)) {
    s = optimizeGlobalMap(snap, config_.optimizer, gm.backend, poses);
  }
  if (poses->empty()) *poses = std::move(snap.assembled);  // above the size, or the optimization failed
  *graph = std::move(snap.graph);
  return s;
}

Status Engine::occupancyGrid(bool global, OccupancyGrid* grid) const {
  std::vector<PlacedScan> placed;
  std::vector<Node> loaded;
  std::map<NodeId, Pose2D> global_poses;
  if (global) {
    GraphSnapshot g;
    Status s = globalMap(&g, &global_poses);
    if (!s.ok()) return s;
    std::vector<NodeId> ltm;
    for (const auto& kv : g.nodes) {
      if (!memory_->inRam(kv.first)) ltm.push_back(kv.first);
    }
    if (!ltm.empty() && !(s = memory_->loadFromLtm(ltm, true, &loaded)).ok()) return s;
  }
  const std::map<NodeId, Pose2D>& poses = global ? global_poses : poses_;
  const GraphSnapshot local = memory_->localMap();
  for (const auto& kv : local.nodes) {
    const Node* n = memory_->node(kv.first);
    auto p = poses.find(kv.first);
    if (n && p != poses.end() && !n->data.scan.empty()) placed.push_back({p->second, &n->data.scan});
  }
  for (const Node& n : loaded) {
    auto p = poses.find(n.id);
    if (p != poses.end() && !n.data.scan.empty()) placed.push_back({p->second, &n.data.scan});
  }
  return buildOccupancyGrid(placed, config_.grid, grid);
}

}  // namespace core
}  // namespace splam_mm
