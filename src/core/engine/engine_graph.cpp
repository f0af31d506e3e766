// Engine: proximity detection (step 5), local optimization (step 6), maps (step 8).
#include <algorithm>
#include <chrono>

#include "engine_vision.h"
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

// The optimizer holds the newest node fixed (DESIGN.md), so each correction moves the past. The
// map frame must not move with it: map poses are stored with nodes as they leave WM at different
// times and are read back (retrieval, proximity from LTM, the global map's guess) as poses of one
// frame. A frame that followed each correction put session 1's nodes, retrieved and stored again
// in later sessions (whose local maps start in the new session's frame), metres from their
// neighbours in the long-term run. So the result is expressed in the frame of the oldest map in
// the local map: its oldest node (by id) keeps its map pose, the one it was stored with in LTM
// when it was just retrieved, the last optimized one otherwise. A loop closure to a place already
// in LTM moves the recent nodes and the robot (map_to_odom) onto the stored map, not the stored
// map onto them; a session's first loop closure to an older map brings the session into that
// map's frame.
Pose2D Engine::stableFrame(const OptimizationResult& r, NodeId newest) const {
  MapId oldest_map = -1;
  for (NodeId n : r.optimized) {
    const Node* node = memory_->node(n);
    if (n != newest && node && node->has_map_pose && (oldest_map < 0 || node->map_id < oldest_map))
      oldest_map = node->map_id;
  }
  for (NodeId n : r.optimized) {  // ascending ids: the oldest first
    const Node* node = memory_->node(n);
    auto after = r.poses.find(n);
    if (n == newest || !node || !node->has_map_pose || node->map_id != oldest_map || after == r.poses.end())
      continue;
    return node->map_pose * after->second.inverse();
  }
  return Pose2D();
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
