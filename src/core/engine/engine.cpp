#include "splam_mm/core/engine.h"

#include <chrono>
#include <cmath>

#include "engine_vision.h"
#include "splam_mm/core/laser/scan_filter.h"

namespace splam_mm {
namespace core {
Status GlobalMapConfig::validate() const {
  if (optimize_max_nodes < 0) {
    return Status(StatusCode::kInvalidArgument, "parameter global_map/optimize_max_nodes must be >= 0");
  }
  if (background_new_nodes < 0) {
    return Status(StatusCode::kInvalidArgument, "parameter global_map/background_new_nodes must be >= 0");
  }
  if (!(std::isfinite(background_period) && background_period >= 0.0)) {
    return Status(StatusCode::kInvalidArgument, "parameter global_map/background_period must be finite and >= 0 s");
  }
  return Status::Ok();
}

Status EngineConfig::validate() const {
  if (!(std::isfinite(acquisition_period) && acquisition_period >= 0.0)) {
    return Status(StatusCode::kInvalidArgument, "parameter acquisition_period must be >= 0 (s)");
  }
  if (!(odometry_linear_variance > 0.0 && odometry_angular_variance > 0.0)) {
    return Status(StatusCode::kInvalidArgument, "odometry variances must be > 0");
  }
  for (double v : {odometry_linear_sigma_per_m, odometry_angular_sigma_per_rad, odometry_angular_sigma_per_m}) {
    if (!(std::isfinite(v) && v >= 0.0)) {
      return Status(StatusCode::kInvalidArgument, "odometry/*_sigma_per_* must be finite and >= 0");
    }
  }
  if (!(std::isfinite(neighbor_translation_sigma) && neighbor_translation_sigma >= 0.0 &&
        std::isfinite(neighbor_rotation_sigma) && neighbor_rotation_sigma >= 0.0)) {
    return Status(StatusCode::kInvalidArgument, "icp/neighbor_*_sigma must be finite and >= 0");
  }
  if (scan_max_points < 10) {
    return Status(StatusCode::kInvalidArgument, "parameter laser/max_points must be >= 10");
  }
  if (!(std::isfinite(heap_trim_period) && heap_trim_period >= 0.0)) {
    return Status(StatusCode::kInvalidArgument, "parameter heap_trim_period must be finite and >= 0");
  }
  if (neighbor_map_nodes < 0) {
    return Status(StatusCode::kInvalidArgument, "parameter icp/neighbor_map_nodes must be >= 0");
  }
  for (const Status& s : {memory.validate(), icp.validate(), proximity.validate(), optimizer.validate(),
                          loop_closure.validate(), features.validate(), registration.validate(),
                          grid.validate(), global_map.validate()}) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

Engine::Engine(const EngineConfig& config, std::shared_ptr<LongTermStore> store)
    : config_(config),
      store_(std::move(store)),
      icp_(config.icp),
      optimizer_(config.optimizer),
      heap_trimmer_(config.heap_trim_period) {
  // The vocabulary's index must match the detector's descriptors (L2 trees or Hamming).
  config_.loop_closure.vocabulary.kind = descriptorKindOf(config_.features.detector);
  if (config_.heap_trim_period > 0.0) fixMallocThresholds();
}

Engine::~Engine() {
  if (memory_) memory_->saveMapPoses();  // best effort: a failure only loses the WM's map poses
}

Status Engine::init(double stamp) {
  Status s = config_.validate();
  if (!s.ok()) return s;
  memory_.reset(new Memory(config_.memory, store_));
  memory_->setSimilarityFunction(
      [](const Node& a, const Node& b) { return similarityRatio(a.words, b.words); });
  if (!(s = memory_->init(stamp)).ok()) return s;
  if (config_.use_vision) {
    vision_.reset(new Vision(config_));
    StoreSummary summary;
    if (store_ && store_->summary(&summary).ok()) {  // word ids are contiguous: continue after them
      vision_->detector.vocabulary().setNextWordId(static_cast<WordId>(summary.words + 1));
    }
  }
  // The working memory of the last run came back: its words and hypotheses too. Each node is
  // placed where the last run's optimizer left it (its stored map pose), so that get_map, the grid
  // and splam_export of a reopened database stay in the run's map frame; guessPose (through a
  // link, else the odometry pose) only places nodes stored without one.
  std::vector<NodeId> restored(memory_->wm().begin(), memory_->wm().end());
  for (NodeId id : restored) {
    const Node* n = memory_->node(id);
    if (n && n->has_map_pose) poses_[id] = n->map_pose;
  }
  for (NodeId id : restored) restoreToWm(id);
  return Status::Ok();
}

MapId Engine::newSession(double stamp) {
  const std::deque<NodeId> stm = memory_->stm();
  memory_->saveMapPoses();  // the ending session's WM: a failure is retried with each transfer
  const MapId id = memory_->newSession(stamp);
  if (vision_) {
    for (NodeId n : stm) {
      if (memory_->inRam(n)) vision_->detector.enterWorkingMemory(n, linkedIds(*memory_->node(n)));
    }
  }
  last_stamp_ = -1e300;
  have_frame_odom_ = false;  // the caller resets odometry
  odom_cov_.setZero();
  return id;
}

void Engine::accumulateOdometry(const Pose2D& odom) {
  if (!have_frame_odom_) {
    have_frame_odom_ = true;
    last_frame_odom_ = odom;
    return;
  }
  const Pose2D step = last_frame_odom_.inverse() * odom;
  last_frame_odom_ = odom;
  const double d = step.norm();
  const double st = config_.odometry_linear_sigma_per_m * d;
  const double sr = config_.odometry_angular_sigma_per_rad * std::abs(step.theta) +
                    config_.odometry_angular_sigma_per_m * d;
  const Eigen::Matrix3d ad_inv = step.adjoint().inverse();  // moves the covariance to the new frame
  odom_cov_ = ad_inv * odom_cov_ * ad_inv.transpose();
  odom_cov_.diagonal() += Eigen::Vector3d(st * st, st * st, sr * sr);
}

Eigen::Matrix3d Engine::neighborInformation() const {
  Eigen::Matrix3d cov = odom_cov_;
  cov.diagonal() += Eigen::Vector3d(config_.odometry_linear_variance, config_.odometry_linear_variance,
                                    config_.odometry_angular_variance);
  Eigen::Matrix3d info = cov.inverse();
  return 0.5 * (info + info.transpose());
}

Eigen::Matrix3d Engine::neighborIcpInformation(const Eigen::Matrix3d& icp_information) const {
  const double st = config_.neighbor_translation_sigma, sr = config_.neighbor_rotation_sigma;
  if (st <= 0.0 && sr <= 0.0) return icp_information;
  Eigen::Matrix3d cov = icp_information.inverse();
  cov.diagonal() += Eigen::Vector3d(st * st, st * st, sr * sr);
  const Eigen::Matrix3d info = cov.inverse();
  return info.allFinite() ? Eigen::Matrix3d(0.5 * (info + info.transpose())) : icp_information;
}

Status Engine::labelCurrentNode(const std::string& label) {
  const NodeId id = memory_->previousInSession();
  if (id == kNoNode) return Status(StatusCode::kNotFound, "no node yet in this session");
  return memory_->setLabel(id, label);
}

void Engine::setPlannedPath(const std::vector<PathNode>& upcoming, const Pose2D& robot) {
  memory_->setPlannedPath(upcoming, robot);
}

Status Engine::addTemporaryLink(NodeId from, NodeId to) {
  auto a = poses_.find(from), b = poses_.find(to);
  if (a == poses_.end() || b == poses_.end()) {
    return Status(StatusCode::kNotFound, "temporary link: nodes " + std::to_string(from) + " and " +
                                             std::to_string(to) + " must both be in working memory");
  }
  return memory_->addLink(Link(from, to, LinkType::kTemporary, a->second.inverse() * b->second));
}

bool Engine::removeTemporaryLink(NodeId a, NodeId b) {
  const Node* n = memory_->node(a);
  if (!n || !n->links.count(b) || n->links.at(b).type != LinkType::kTemporary) return false;
  return memory_->removeLink(a, b);
}

bool Engine::prepareNode(const Frame& f, Node* node, EngineStatistics* st) {
  node->pose = f.odom;
  node->stamp = f.stamp;
  const ScanFilterCounts c = filterScan(f.scan, config_.scan_max_points, &node->data.scan);
  if (c.non_finite) st->warnings.push_back(std::to_string(c.non_finite) + " non-finite scan points dropped");
  if (c.out_of_range) {
    st->warnings.push_back(std::to_string(c.out_of_range) + " scan points beyond the range limit of " +
                           std::to_string(node->data.scan.max_range) + " m dropped");
  }
  st->scan_points_decimated = static_cast<int>(c.decimated);
  if (!vision_ || f.rgb.empty()) return true;
  node->data.camera = f.camera;
  const bool depth_ok = !f.depth.empty() && f.camera.isValid() && f.depth.width == f.rgb.width &&
                        f.depth.height == f.rgb.height;
  if (!f.depth.empty() && !depth_ok) {
    st->warnings.push_back("depth ignored: size differs from the image or camera_info is missing");
  }
  FeatureResult fr;
  const auto t = Clock::now();
  Status s = vision_->features.extract(f.rgb, depth_ok ? &f.depth : nullptr,
                                       depth_ok ? &f.camera : nullptr, &fr);
  st->time_ms["features"] = msSince(t);
  if (!s.ok()) st->warnings.push_back("features: " + s.message());
  for (const auto& w : fr.warnings) st->warnings.push_back("features: " + w);
  node->words = std::move(fr.words);
  const auto te = Clock::now();
  if (!encodeJpeg(f.rgb, &node->data.rgb_jpeg)) st->warnings.push_back("image could not be encoded");
  if (depth_ok && !encodeDepthPngMm(f.depth, &node->data.depth_png).ok()) {
    st->warnings.push_back("depth could not be encoded");
  }
  st->time_ms["encoding"] = msSince(te);
  return true;
}

void Engine::onNodeAdded(const AddNodeResult& added, EngineStatistics* st) {
  (void)st;
  if (!vision_) return;
  for (NodeId id : added.moved_to_wm) {
    if (!memory_->inRam(id)) continue;  // merged away by graph reduction
    vision_->detector.enterWorkingMemory(id, linkedIds(*memory_->node(id)));
  }
  for (NodeId id : added.reduced) vision_->detector.removeNode(id);
}

std::vector<NodeId> Engine::neighborMapNodes(NodeId previous) const {
  std::vector<NodeId> ids;
  NodeId cur = previous;
  while (cur != kNoNode && static_cast<int>(ids.size()) < config_.neighbor_map_nodes) {
    const Node* n = memory_->node(cur);
    if (!n || n->data.scan.empty() || !poses_.count(cur)) break;
    ids.push_back(cur);
    NodeId older = kNoNode;  // the newest older neighbor
    for (const auto& kv : n->links) {
      const bool earlier = isNeighborLink(kv.second.type) && kv.first < cur;
      if (earlier && (older == kNoNode || kv.first > older)) older = kv.first;
    }
    cur = older;
  }
  return ids;
}

void Engine::refineNeighborLink(NodeId id, EngineStatistics* st) {
  const Node* n = memory_->node(id);
  if (!config_.use_laser || !n || n->data.scan.empty()) return;
  for (const auto& kv : n->links) {
    if (kv.second.type != LinkType::kNeighbor || kv.first > id) continue;
    const Node* prev = memory_->node(kv.first);
    if (!prev || prev->data.scan.empty()) return;
    const Link guess = kv.second.inverse();  // prev -> new
    IcpResult r;
    const auto t = Clock::now();
    const std::vector<NodeId> map_nodes = neighborMapNodes(prev->id);
    Status s;
    if (map_nodes.size() > 1) {
      const ScanProvider scans = [this](NodeId i) {
        const Node* m = memory_->node(i);
        return m ? &m->data.scan : nullptr;
      };
      s = alignToLocalMap(icp_, map_nodes, prev->id, poses_, scans, n->data.scan, guess.transform, &r);
    } else {
      s = icp_.align(prev->data.scan, n->data.scan, guess.transform, &r);
    }
    st->time_ms["icp_neighbor"] = msSince(t);
    if (s.ok() && r.accepted) {
      Link refined(prev->id, id, LinkType::kNeighbor, r.transform, neighborIcpInformation(r.information));
      if (config_.fuse_odometry_with_icp) refined = fuseLinks(refined, guess);
      st->neighbor_refined = memory_->addLink(refined).ok();
    }
    return;
  }
}

EngineStatistics Engine::process(const Frame& f) {
  EngineStatistics st;
  const auto t0 = Clock::now();
  if (!memory_) {
    st.dropped_reason = "engine not initialized";
    return st;
  }
  if (!f.odom.isFinite() || !std::isfinite(f.stamp)) {
    st.dropped_reason = "odometry or stamp not finite";
    return st;
  }
  accumulateOdometry(f.odom);  // every frame: the odometry noise grows with each step
  if (f.stamp < last_stamp_) {
    st.warnings.push_back("time went backwards: frame processed, rate limit restarted");
  } else if (f.stamp - last_stamp_ < config_.acquisition_period - 1e-9) {
    st.dropped_reason = "faster than the acquisition period";
    return st;
  }
  if (!memory_->isMoving(f.odom)) {
    st.dropped_reason = "odometry did not change since the previous node";
    return st;
  }
  last_stamp_ = f.stamp;
  Node node;
  prepareNode(f, &node, &st);
  const NodeId id = memory_->nextNodeId();
  if (vision_) {
    const auto tq = Clock::now();
    std::vector<WordDescriptor> new_words;
    vision_->detector.addNode(id, &node.words, &new_words);
    memory_->queueWords(std::move(new_words));
    st.time_ms["quantization"] = msSince(tq);
  }
  const auto ta = Clock::now();
  const AddNodeResult added = memory_->addNode(std::move(node), neighborInformation());
  st.time_ms["add_node"] = msSince(ta);
  if (!added.added) {
    if (vision_) vision_->detector.removeNode(id);
    st.dropped_reason = added.reason;
    return st;
  }
  odom_cov_.setZero();
  st.processed = true;
  st.iteration = ++iteration_;
  st.node_id = id;
  onNodeAdded(added, &st);
  refineNeighborLink(id, &st);
  guessPose(id);
  detectLoopClosure(id, &st);
  retrieve(id, &st);
  detectProximity(id, &st);
  optimizeLocalMap(id, f.odom, &st);
  st.stm_size = memory_->stm().size();
  st.wm_size = memory_->wm().size();
  st.ltm_size = memory_->ltmSize();
  st.time_ms["total"] = msSince(t0);
  const IterationStatistics stored = toStored(st, f.stamp);
  const auto tm = Clock::now();
  // Feature extraction, image encoding and the neighbor ICP cost the same whatever the WM size.
  const double fixed_ms = st.time_ms["features"] + st.time_ms["encoding"] + st.time_ms["icp_neighbor"];
  memory_->setMapPoses(poses_);  // stored with the nodes that leave WM now
  const IterationResult ir = memory_->endIteration(st.time_ms["total"] / 1000.0, &stored, fixed_ms / 1000.0);
  st.time_ms["memory"] = msSince(tm);
  st.store_status = ir.store_status;
  st.transferred = static_cast<int>(ir.transferred.size());
  onTransferred(ir.transferred);
  const auto th = Clock::now();
  if (heap_trimmer_.maybeRelease()) st.time_ms["heap_trim"] = msSince(th);
  st.time_ms["total"] = msSince(t0);
  st.wm_size = memory_->wm().size();
  st.ltm_size = memory_->ltmSize();
  return st;
}

IterationStatistics Engine::toStored(const EngineStatistics& st, double stamp) const {
  IterationStatistics s;
  s.iteration = st.iteration;
  s.node_id = st.node_id;
  s.stamp = stamp;
  for (const auto& kv : st.time_ms) s.values["time_ms/" + kv.first] = kv.second;
  s.values["stm_size"] = static_cast<double>(st.stm_size);
  s.values["wm_size"] = static_cast<double>(st.wm_size);
  s.values["ltm_size"] = static_cast<double>(st.ltm_size);
  s.values["local_map_size"] = static_cast<double>(st.local_map_size);
  s.values["loop_closure_id"] = static_cast<double>(st.loop_closure_id);
  s.values["highest_hypothesis"] = static_cast<double>(st.highest_hypothesis);
  s.values["highest_value"] = st.highest_value;
  s.values["loop_inliers"] = st.loop_inliers;
  s.values["proximity_links"] = st.proximity_links;
  s.values["ambiguous_proximity"] = st.ambiguous_proximity;
  s.values["rejected_links"] = st.rejected_links;
  s.values["retrieved"] = st.retrieved;
  s.values["map_to_odom/x"] = st.map_to_odom.x;
  s.values["map_to_odom/y"] = st.map_to_odom.y;
  s.values["map_to_odom/theta"] = st.map_to_odom.theta;
  return s;
}

}  // namespace core
}  // namespace splam_mm
