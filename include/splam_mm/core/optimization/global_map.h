// The global map's optimization, in parts a background thread can run (issue 16). Optimizing a
// patrol's global graph takes seconds (24,002 nodes: ~9 s, splam_bench_planning), far over an
// iteration's T, so a caller takes a snapshot under its lock (Engine::globalMapSnapshot: 61-124 ms
// wall at 24,002 nodes, mostly the store's loadGraph), releases the lock, optimizes the snapshot with
// optimizeGlobalMap (no Engine state), and later serves combineGlobalMap(cached result, newer snapshot).
#pragma once

#include <map>
#include <set>
#include <utility>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/memory/graph.h"
#include "splam_mm/core/optimization/graph_optimizer.h"

namespace splam_mm {
namespace core {

/** The global map (WM + LTM) at one instant, all poses in the map frame of that instant. */
struct GlobalMapSnapshot {
  GraphSnapshot graph;                 // every node and link, temporary links removed
  std::map<NodeId, Pose2D> current;    // the local map's optimized poses
  std::map<NodeId, Pose2D> assembled;  // assembleGlobalPoses(graph, current): the served guess
};

/** Optimizes the snapshot's graph with `optimizer` (its backend replaced by `backend`; toro_init
 *  kGiven), the newest node held fixed, from its assembled poses, or with `previous` (an earlier
 *  optimization's result, in its snapshot's map frame: global_map/warm_start) from
 *  combineGlobalMap(*previous, snapshot): the assembled LTM poses are stored poses that need not
 *  agree with each other, and a robust stage started from them down-weights and then rejects true
 *  loop links. Pure: touches nothing but its output. An empty graph gives no poses. */
/** With `previous`, the exact back end's LM starts from the warm guess itself (no chordal
 *  initialization). `leave_out` (optional): links an earlier result's safety check rejected
 *  (that result's `rejected`), left out of the graph, so that the check of a warm-started run
 *  meets only the links added since (at 15,557 nodes and 97,154 links, one exact solve is ~17 s
 *  CPU, and each of the check's re-solves costs as much again). `rejected` (optional): the links
 *  left out of this result, those of leave_out still in the graph and those its check rejected. */
Status optimizeGlobalMap(const GlobalMapSnapshot& snapshot, const OptimizerConfig& optimizer,
                         OptimizerBackend backend, std::map<NodeId, Pose2D>* poses,
                         const std::map<NodeId, Pose2D>* previous = nullptr,
                         const std::set<LinkKey>* leave_out = nullptr, std::set<LinkKey>* rejected = nullptr);

/** What a warm-started run takes from an earlier result (global_map/warm_start). */
struct GlobalWarmStart {
  /** The earlier result's poses, in its snapshot's map frame (null: a cold start). */
  const std::map<NodeId, Pose2D>* poses = nullptr;
  /** Links it left out (its `rejected`): left out again. */
  const std::set<LinkKey>* leave_out = nullptr;
  /** Links its safety check kept (its `kept`, sorted): trusted, exempt from this run's check. */
  const std::vector<LinkKey>* kept = nullptr;
  /** A result stored in the database (no kept list): every link whose two ends are both at most
   *  this id is trusted too. kNoNode: none. */
  NodeId checked_through = kNoNode;
  /** LM starts from `poses` themselves (no chordal initialization) only when they are an optimum of
   *  the whole graph: an earlier result whose optimized component was all of its snapshot. Else
   *  (a session's first run from the stored poses, a result from before the sessions joined) the
   *  chordal start: LM from stored or partly assembled poses ended in a local minimum, the served
   *  map 0.83 m off after lt18's session 2. */
  bool poses_are_optimum = false;
};

/** One run's result: the next warm start's input. */
struct GlobalMapResult {
  std::map<NodeId, Pose2D> poses;  // the snapshot's map frame
  std::set<LinkKey> rejected;      // left out: leave_out links still in the graph, and this check's
  std::vector<LinkKey> kept;       // sorted: the optimized component's links that passed (or were trusted)
  NodeId newest = kNoNode;         // the snapshot's newest node (the root)
  bool whole_graph = false;        // the optimized component was every node of the snapshot
  size_t checked_links = 0;        // links the safety check weighed (not trusted)
  int runs = 0;                    // solves: 1 + the check's re-solves
};

/** optimizeGlobalMap above, warm-started from `warm` (its fields optional): the safety check
 *  weighs only the links the earlier result did not keep, the links added since. A patrol's
 *  global graph fails an absolute chi2 test at its own optimum (lt16's final 28,193-node map:
 *  4,730 of 173,088 links above optimizer/max_link_chi2 = 50, 803 of them odometry), so a check of
 *  every link re-solves up to max_rejection_rounds times and drops true loops; the local maps
 *  checked those links as they were made. */
Status optimizeGlobalMap(const GlobalMapSnapshot& snapshot, const OptimizerConfig& optimizer,
                         OptimizerBackend backend, const GlobalWarmStart& warm, GlobalMapResult* result);

/** The rigid transform T minimizing, over the pairs (a_i, b_i),
 *    sum |R(T) a_i.xy + T.xy - b_i.xy|^2 + heading_weight * sum 2 (1 - cos(T.theta + a_i.theta - b_i.theta))
 *  (closed form: the 2D Procrustes angle with the heading terms added; heading_weight in m^2 per
 *  rad^2, so one pair fixes T). False (T untouched) with no pair. */
bool fitRigid2D(const std::vector<std::pair<Pose2D, Pose2D>>& pairs, double heading_weight, Pose2D* t);

struct CombineStats {
  size_t from_cache = 0;         // nodes placed by the cached optimization, re-anchored
  size_t from_snapshot = 0;      // nodes newer than the cache (or not in it): assembled poses
  size_t anchors = 0;            // node pairs the anchoring transform was fitted on
  bool on_local_map = false;     // fitted on the local map's nodes (else on the newest assembled ones)
  Pose2D anchor;                 // cache frame -> snapshot frame
};

/** The global map served from an optimization of an older snapshot (`cached`: node -> optimized
 *  pose, in that snapshot's map frame) and a newer snapshot. The cache's frame is mapped into the
 *  snapshot's by the least-squares rigid transform (fitRigid2D, heading weight 1 m^2) from the
 *  cached poses of the snapshot's local-map nodes to their current poses: the local map is the
 *  frame the robot localizes in, and a fit over all of its nodes averages the corrections the local
 *  optimizer made since (anchoring at one node would carry that node's heading change, times the
 *  map's extent, to its far side). With no local-map node in the cache, the fit is on the assembled
 *  poses of the newest cached nodes, as many as the local map has (those nearest to the local map
 *  in time, placed from it through the fewest stored relative poses). Nodes of the snapshot in the
 *  cache take their re-anchored cached poses; the others (newer than the cache) keep their assembled
 *  poses, which are in the snapshot's frame already; cached nodes no longer in the graph are
 *  dropped. An empty cache, or one sharing no node with the snapshot, gives the assembled poses. */
std::map<NodeId, Pose2D> combineGlobalMap(const std::map<NodeId, Pose2D>& cached, const GlobalMapSnapshot& snapshot,
                                          CombineStats* stats = nullptr);

}  // namespace core
}  // namespace splam_mm
