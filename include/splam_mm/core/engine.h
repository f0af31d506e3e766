// Engine: the per-iteration pipeline of SPLAM-MM (DESIGN.md §1 steps 1-8), ROS-free.
// One process(frame) call per acquisition. Not thread-safe: one processing thread owns it (the Slam
// nodelet runs it on its own worker thread, never in a subscriber callback).
#pragma once

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "splam_mm/core/common/heap.h"
#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/trajectory.h"
#include "splam_mm/core/laser/icp2d.h"
#include "splam_mm/core/laser/occupancy_grid.h"
#include "splam_mm/core/laser/proximity_detection.h"
#include "splam_mm/core/memory/memory.h"
#include "splam_mm/core/optimization/global_map.h"
#include "splam_mm/core/optimization/graph_optimizer.h"
#include "splam_mm/core/vision/features.h"
#include "splam_mm/core/vision/image.h"
#include "splam_mm/core/vision/loop_closure.h"
#include "splam_mm/core/vision/registration.h"

namespace splam_mm {
namespace core {

/** The global map (WM + LTM) served to the planner and the map outputs. Its initial guess is
 *  assembled from the local map's current poses and the poses stored with the LTM nodes
 *  (assembleGlobalPoses); a full optimization of the global graph runs only up to a size. */
struct GlobalMapConfig {
  /** `global_map/optimize_max_nodes`: global maps of at most this many nodes are re-optimized in
   *  the call (0: never); Engine::globalMap serves larger ones as assembled, the Slam nodelet's
   *  get_map from its background optimization (below). */
  int optimize_max_nodes = 2000;
  /** `global_map/backend`: toro | exact, for that optimization (exact: 5 ms CPU at 1,002 nodes and
   *  0.2 s at 6,002 against toro's 0.19 s and 4.4 s, CPU, splam_bench_planning). */
  OptimizerBackend backend = OptimizerBackend::kExact;
  /** Above optimize_max_nodes the Slam nodelet optimizes the global map on a thread of its own
   *  (snapshot under the engine lock, optimizeGlobalMap outside it) and serves the latest result
   *  combined with the current map (combineGlobalMap). It looks at the end of each iteration.
   *  `global_map/background_new_nodes`: it re-optimizes once the map has this many new nodes since
   *  the last optimization (0: not on growth). `global_map/background_period` (s, wall clock): or
   *  once this long has passed since the last one (0: not on time). Both 0: no background
   *  optimization (above optimize_max_nodes the map is served as assembled). */
  int background_new_nodes = 100;
  double background_period = 60.0;
  /** `global_map/warm_start`: each background optimization after the first starts from the
   *  previous result combined with the new snapshot (combineGlobalMap) instead of the assembled
   *  poses, whose LTM part is stored poses that need not agree with each other: on the long-term
   *  run's session-3 graph, 15.6 s and 294 links rejected against 83.5 s and 5,399 (issue 16).
   *  The exact back end's LM starts from that guess (no chordal initialization), and the links the
   *  previous result's safety check rejected stay out (optimizeGlobalMap's leave_out). */
  bool warm_start = true;
  Status validate() const;
};

struct EngineConfig {
  /** A (`acquisition_period`, s): frames closer than this to the last processed one are dropped. */
  double acquisition_period = 1.0;
  /** `laser/enabled`: ICP refinement of links and proximity detection. */
  bool use_laser = true;
  /** `vision/enabled`: features, appearance loop closure, visual registration. */
  bool use_vision = true;
  /** `loop_closure/icp_refinement`: refine visual loop closures by ICP when both nodes have scans;
   *  a closure whose ICP is not accepted is rejected. */
  bool refine_loop_closures = true;
  /** `odometry/linear_variance` (m^2) and `odometry/angular_variance` (rad^2) of a neighbor link
   *  before ICP refinement. */
  double odometry_linear_variance = 0.01;
  double odometry_angular_variance = 0.005;
  /** Per-frame odometry noise, accumulated over the frames between two nodes and added to the
   *  variances above (0 = constant variances): `odometry/linear_sigma_per_m` (m of sigma per m
   *  travelled, each axis), `odometry/angular_sigma_per_rad` and `odometry/angular_sigma_per_m`
   *  (rad of sigma per rad turned and per m travelled). */
  double odometry_linear_sigma_per_m = 0.0;
  double odometry_angular_sigma_per_rad = 0.0;
  double odometry_angular_sigma_per_m = 0.0;
  /** `odometry/fuse_with_icp`: an accepted ICP neighbor link is fused with the odometry link
   *  (information-weighted) instead of replacing it. */
  bool fuse_odometry_with_icp = true;
  /** `icp/neighbor_map_nodes`: the neighbor link's ICP registers the new scan against the merged
   *  scans of this many previous nodes of the session (the previous one first, then back along the
   *  neighbor links, at their optimized poses): scan to local map. 0 or 1: scan to the previous
   *  node's scan only. 6: ATE <= 0.15 m and RPE <= 0.03 m on aces, csail and freiburg-079, seeds
   *  1-3, where 4 left csail seed 3 at 0.170 m ATE (git history of README.md, "Offline replay"). */
  int neighbor_map_nodes = 6;
  /** `heap_trim_period` (s, wall clock): > 0: the engine's constructor fixes
   *  malloc's thresholds (fixMallocThresholds, process-wide) and, at the end of an iteration, at most
   *  once per this period, malloc's free memory goes back to the kernel (releaseFreeHeap); see
   *  common/heap.h. 0: glibc's defaults, and RSS follows the largest transient peak of every malloc
   *  arena, which grows with the global map (issue 16). */
  double heap_trim_period = 10.0;
  /** `laser/max_points`: the node's scan keeps at most this many points (evenly in beam order)
   *  before any registration; a UTM-30LX's full scan is 1081 beams, a URG-04LX's 683. ICP costs
   *  grow with the points: 200,000 beams took 30 s in one iteration without the cap. */
  int scan_max_points = 1081;
  /** `icp/neighbor_translation_sigma` (m, each axis) and `icp/neighbor_rotation_sigma` (rad): added
   *  in quadrature to the neighbor link ICP's covariance before it is fused with odometry (0: the ICP
   *  information as it is). The ICP information reflects the residuals only; registrations of
   *  consecutive CARMEN scans disagree with the corrected poses by a per-pose noise that no residual
   *  shows (`splam_scan_check`; git history of docs/carmen_replay_history.md). */
  double neighbor_translation_sigma = 0.0;
  double neighbor_rotation_sigma = 0.0;
  MemoryConfig memory;
  IcpConfig icp;
  ProximityConfig proximity;
  /** `proximity/retrieve_from_ltm`: step 4 also brings back (within the M budget, after the path
   *  and the hypothesis' neighbours) the LTM nodes of the current map whose stored map pose lies
   *  within R of the new node's pose guess, and step 5 takes them as candidates even while no
   *  RAM link ties them to the local map: loops that close where the map went to LTM still get
   *  their proximity links, so accuracy does not depend on memory management (issue 18). */
  bool proximity_retrieval = true;
  OptimizerConfig optimizer = warmStartToroConfig();  // toro from the local map's current poses
  LoopClosureConfig loop_closure;
  FeatureConfig features;
  RegistrationConfig registration;
  OccupancyGridConfig grid;
  GlobalMapConfig global_map;
  Status validate() const;
};

/** One acquisition: odometry plus any of a laser scan and an RGB(-D) image. */
struct Frame {
  double stamp = 0.0;  // s
  Pose2D odom;         // base pose in the session's odom frame (m, rad)
  LaserScan2D scan;    // base-frame points; empty when there is no scan
  ImageU8 rgb;         // empty when there is no image
  DepthImage depth;    // registered to rgb; may be empty
  CameraModel camera;  // needed with depth
};

struct EngineStatistics {
  bool processed = false;
  std::string dropped_reason;  // why the frame made no node
  int64_t iteration = 0;
  NodeId node_id = kNoNode;
  std::map<std::string, double> time_ms;  // per module, and "total"
  size_t stm_size = 0, wm_size = 0, ltm_size = 0, local_map_size = 0;
  NodeId loop_closure_id = kNoNode;     // accepted closure (kNoNode if none)
  NodeId highest_hypothesis = kNoNode;
  double highest_value = 0.0;
  int loop_inliers = 0;
  std::string loop_rejection;           // why a proposed closure was refused
  int proximity_links = 0;
  int correlative_links = 0;            // proposed proximity links found by the correlative search
  int ambiguous_proximity = 0;          // accepted proximity ICPs refused by the ambiguity verification
  int rejected_links = 0;               // removed by the optimizer's loop-closure safety check
  int retrieved = 0, transferred = 0;
  bool neighbor_refined = false;        // ICP accepted on the neighbor link
  int scan_points_decimated = 0;        // scan points over laser/max_points, dropped evenly
  Pose2D map_to_odom;
  Status store_status;
  std::vector<std::string> warnings;
};

class Engine {
 public:
  Engine(const EngineConfig& config, std::shared_ptr<LongTermStore> store);
  ~Engine();
  /** Validates the config and opens the memory (continuing the store as a new session). */
  Status init(double stamp);
  EngineStatistics process(const Frame& frame);
  /** New session: new map id; the caller resets odometry. */
  MapId newSession(double stamp);
  Status labelCurrentNode(const std::string& label);
  void setPlannedPath(const std::vector<PathNode>& upcoming, const Pose2D& robot);
  /** The topological planner's temporary link between the current node and a path node (both in
   *  RAM), from their optimized poses; never stored in LTM, ignored by the optimizer. */
  Status addTemporaryLink(NodeId from, NodeId to);
  bool removeTemporaryLink(NodeId a, NodeId b);

  const Memory& memory() const { return *memory_; }
  const EngineConfig& config() const { return config_; }
  Pose2D mapToOdom() const { return map_to_odom_; }
  /** Optimized map-frame poses of the RAM nodes. */
  const std::map<NodeId, Pose2D>& poses() const { return poses_; }
  /** The global map (WM + LTM) with map-frame poses: optimized (optimizeGlobalMap) up to
   *  global_map/optimize_max_nodes nodes, as assembled above. */
  Status globalMap(GraphSnapshot* graph, std::map<NodeId, Pose2D>* poses) const;
  /** The global map's graph, the local map's current poses and the assembled guess, without any
   *  optimization: what a caller takes under its lock to optimize elsewhere (optimizeGlobalMap,
   *  combineGlobalMap). At 24,002 nodes: 61-124 ms wall, 70-75% of it the store's
   *  loadGraph (splam_bench_planning --background, at load 6-7 on 2 cores). */
  Status globalMapSnapshot(GlobalMapSnapshot* snapshot) const;
  /** Stores a global-map optimization's result (`optimized`: node -> pose in its snapshot's map
   *  frame) as the LTM nodes' map poses, re-anchored on today's local map (combineGlobalMap), so
   *  that the global map's next guess, in this run or the next session, starts from it rather
   *  than from poses stored one by one as nodes left WM (issue 16: after 7 sessions, 14% of the
   *  first map's consecutive stored poses were over 1 m apart). A snapshot and one commit.
   *  `stored`: how many nodes. `check` (optional): the result's safety-check state, stored in the
   *  same commit (storedGlobalCheck gives it back in the next session). */
  Status storeGlobalMapPoses(const std::map<NodeId, Pose2D>& optimized, size_t* stored = nullptr,
                             const GlobalCheckRecord* check = nullptr);
  /** The GlobalCheckRecord stored with the last stored global-map result; *found false if none. */
  Status storedGlobalCheck(GlobalCheckRecord* record, bool* found) const;
  /** The occupancy grid of the local map (or of the global map, slower). */
  Status occupancyGrid(bool global, OccupancyGrid* grid) const;

 private:
  struct Vision;  // features, vocabulary, Bayes filter (engine_vision.cpp)
  bool prepareNode(const Frame& frame, Node* node, EngineStatistics* st);
  void onNodeAdded(const AddNodeResult& added, EngineStatistics* st);
  void refineNeighborLink(NodeId id, EngineStatistics* st);
  /** The previous node and up to neighbor_map_nodes - 1 nodes before it along neighbor links, each
   *  in RAM with a scan and an optimized pose. */
  std::vector<NodeId> neighborMapNodes(NodeId previous) const;
  void detectLoopClosure(NodeId id, EngineStatistics* st);
  bool verifyVisual(NodeId from, NodeId to, LinkType type, Link* link, std::string* why) const;
  void retrieve(NodeId id, EngineStatistics* st);
  /** A node back in WM from LTM (or from the last run): pose guess, words and hypothesis. */
  void restoreToWm(NodeId id);
  void detectProximity(NodeId id, EngineStatistics* st);
  /** proximity_retrieval: the WM nodes near the new node that no RAM link ties to the local map. */
  void addDetachedCandidates(const GraphSnapshot& local, ProximityInput* in) const;
  void optimizeLocalMap(NodeId id, const Pose2D& odom, EngineStatistics* st);
  /** The transform that expresses the optimized local map in the stable map frame (see .cpp). */
  Pose2D stableFrame(const OptimizationResult& r, NodeId newest) const;
  void onTransferred(const std::vector<NodeId>& ids);
  void guessPose(NodeId id);
  /** Accumulates the odometry covariance since the last node (every frame, even dropped ones). */
  void accumulateOdometry(const Pose2D& odom);
  Eigen::Matrix3d neighborInformation() const;
  /** The neighbor link ICP's information with icp/neighbor_*_sigma added to its covariance. */
  Eigen::Matrix3d neighborIcpInformation(const Eigen::Matrix3d& icp_information) const;
  IterationStatistics toStored(const EngineStatistics& st, double stamp) const;

  EngineConfig config_;
  std::shared_ptr<LongTermStore> store_;
  std::unique_ptr<Memory> memory_;
  std::unique_ptr<Vision> vision_;
  Icp2D icp_;
  GraphOptimizer optimizer_;
  std::map<NodeId, Pose2D> poses_;  // optimized, map frame (RAM nodes)
  std::set<NodeId> last_optimized_;  // the local map of the last optimization (stableFrame)
  Pose2D map_to_odom_;
  double last_stamp_ = -1e300;
  bool have_frame_odom_ = false;
  Pose2D last_frame_odom_;
  Eigen::Matrix3d odom_cov_ = Eigen::Matrix3d::Zero();  // since the last node, right perturbation
  int64_t iteration_ = 0;
  HeapTrimmer heap_trimmer_;
};

}  // namespace core
}  // namespace splam_mm
