// Memory: the three memories of SPLAM-MM (DESIGN.md §1 steps 1, 2, 4, 7).
//   STM  the S newest nodes, never candidates for loop closure or transfer;
//   WM   the other nodes in RAM: loop-closure candidates and the local map;
//   LTM  the SQLite store (LongTermStore). Every node is written there when it is created and every
//        change at the end of its iteration (write-through, one commit per iteration), so a crash
//        loses at most the iteration in flight; a transfer to LTM only drops the node from RAM.
// Not thread-safe: the engine calls it from its one processing thread.
#pragma once

#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "splam_mm/core/memory/graph.h"
#include "splam_mm/core/memory/long_term_store.h"
#include "splam_mm/core/memory/memory_config.h"
#include "splam_mm/core/memory/node.h"
#include "splam_mm/core/memory/policies.h"

namespace splam_mm {
namespace core {

/** Similarity ratio in [0, 1] of two nodes' appearance (the STM weight rule compares it with Y). */
using SimilarityFunction = std::function<double(const Node& previous, const Node& current)>;

/** Default similarity: shared word ids / the larger word count (0 when either has no words). */
double wordSimilarity(const Node& a, const Node& b);

struct AddNodeResult {
  bool added = false;
  NodeId id = kNoNode;
  std::string reason;  // why the node was discarded
  double similarity = 0.0;
  bool previous_weight_increased = false;
  std::vector<NodeId> moved_to_wm;  // STM overflow
  std::vector<NodeId> reduced;      // removed by graph reduction (merged into their loop links)
};

struct RetrievalResult {
  std::vector<NodeId> retrieved;
  Status status;
};

struct IterationResult {
  std::vector<NodeId> transferred;  // moved from WM to LTM
  Status store_status;              // the commit; on failure nothing was transferred
  size_t requested_transfers = 0;
};

class Memory {
 public:
  /** `store` may be null: a RAM-only memory that never transfers (tests, tools). */
  Memory(const MemoryConfig& config, std::shared_ptr<LongTermStore> store);

  /** Continues the store's map as a new session: ids continue, the WM of the last run comes back
   *  (its nodes with their data), and a new map id starts. Call once before anything else. */
  Status init(double stamp, size_t max_restored_nodes = 100000);

  void setSimilarityFunction(SimilarityFunction f) { similarity_ = std::move(f); }

  /** Step 1-2: gives the node an id and the current map id, links it to the previous node of the
   *  session (odometry transform, `neighbor_information`), applies the weight rule and moves the
   *  oldest STM node to WM when STM exceeds S. Discarded when odometry did not change. */
  AddNodeResult addNode(Node node, const Eigen::Matrix3d& neighbor_information =
                                       Eigen::Matrix3d::Identity());

  /** Adds or replaces (same type) a link between two nodes in RAM. A pair holds one link; a link
   *  of another type than the existing one is refused. Temporary links never reach LTM. */
  Status addLink(const Link& link);
  bool removeLink(NodeId a, NodeId b);
  bool hasLink(NodeId a, NodeId b) const;
  bool setWeight(NodeId id, int32_t weight);
  bool addWeight(NodeId id, int32_t delta);
  /** Labels a node in RAM; a label already used by another node in RAM is refused. */
  Status setLabel(NodeId id, const std::string& label);

  /** Heuristic 2: the upcoming nodes of the planned path with their poses in the robot's frame of
   *  reference. Those within R, up to O x |WM|, are immunized; the immunized ones in LTM are
   *  requested for retrieval. An empty path clears it. */
  void setPlannedPath(const std::vector<PathNode>& upcoming, const Pose2D& robot);
  const std::set<NodeId>& immunized() const { return immunized_; }

  /** Step 4: brings back at most M nodes from LTM: requested path nodes, then LTM neighbors of the
   *  highest loop-closure hypothesis (kNoNode if none), then `nearby` LTM nodes (ltmNodesNear). */
  RetrievalResult retrieve(NodeId highest_hypothesis, const std::vector<NodeId>& nearby = {});
  /** LTM nodes of the current map whose stored map-frame pose is within `radius` (m) of `pose`
   *  (the current map frame), nearest first, at most M (memory/max_retrieved); a store error
   *  gives none and its status. */
  Status ltmNodesNear(const Pose2D& pose, double radius, std::vector<NodeId>* ids) const;

  /** Step 7 and the iteration's commit: if `iteration_time` (s) exceeded T, picks WM nodes by
   *  Heuristic 1 (see transferCount for `fixed_time`, s); commits everything the iteration changed (plus `statistics`, if given) in one
   *  transaction; on success drops the transferred nodes from RAM. */
  IterationResult endIteration(double iteration_time, const IterationStatistics* statistics = nullptr,
                               double fixed_time = 0.0);

  /** The local map's optimized poses (map frame, m, rad), kept on the RAM nodes and stored with a
   *  node when it leaves WM, so that the global map can start from them (see GraphNode::map_pose). */
  void setMapPoses(const std::map<NodeId, Pose2D>& poses);
  /** Stores the map poses of every RAM node now (one commit), e.g. when a session ends, so that
   *  they survive into the next run. No-op without a store. */
  Status saveMapPoses();
  /** Stores `poses` (map frame) as the map poses of the LTM nodes among them, in one commit (RAM
   *  nodes keep theirs: setMapPoses, saveMapPoses): e.g. a global-map optimization's result, so
   *  that the global map's next guess (assembleGlobalPoses) starts from it. `stored`: how many. */
  Status storeLtmMapPoses(const std::map<NodeId, Pose2D>& poses, size_t* stored = nullptr,
                          const GlobalCheckRecord* check = nullptr);
  /** The GlobalCheckRecord stored with the last global-map result (none without a store). */
  Status loadGlobalCheck(GlobalCheckRecord* record, bool* found);

  /** New session: the STM nodes move to WM, the next node starts a new map with no link to the
   *  previous one. */
  MapId newSession(double stamp);

  /** Vocabulary words to persist with the next commit (the appearance module owns the words). */
  void queueWords(std::vector<std::pair<WordId, std::vector<uint8_t>>> words);

  /** False when `odom` is within min_translation / min_rotation of the previous node of the
   *  session: addNode() would discard it (check before extracting features). */
  bool isMoving(const Pose2D& odom) const;
  /** The id addNode() will give to the next node. */
  NodeId nextNodeId() const { return last_id_ + 1; }
  /** The newest node of the current session (kNoNode before its first node). */
  NodeId previousInSession() const { return previous_in_session_; }

  // ---- queries ----
  const Node* node(NodeId id) const;  // RAM (STM + WM) only
  bool inStm(NodeId id) const;
  bool inWm(NodeId id) const { return wm_.count(id) > 0; }
  bool inRam(NodeId id) const { return nodes_.count(id) > 0; }
  /** True when the node exists but is not in RAM. */
  bool inLtm(NodeId id) const;
  const std::deque<NodeId>& stm() const { return stm_; }
  const std::set<NodeId>& wm() const { return wm_; }
  const std::unordered_map<NodeId, Node>& nodes() const { return nodes_; }
  size_t ltmSize() const { return total_nodes_ - nodes_.size(); }
  size_t totalNodes() const { return total_nodes_; }
  NodeId lastNodeId() const { return last_id_; }
  MapId mapId() const { return map_id_; }
  const MemoryConfig& config() const { return config_; }
  /** Changes not yet committed (non-zero after a failed commit). */
  size_t pendingChanges() const;

  /** Local map: the component of the newest node over RAM nodes. */
  GraphSnapshot localMap() const;
  /** Global map: the component of the newest node over RAM and LTM (read from the store). */
  Status globalMap(GraphSnapshot* graph) const;
  /** Reads nodes from LTM without moving them to WM (e.g. their scans for a map). */
  Status loadFromLtm(const std::vector<NodeId>& ids, bool with_data, std::vector<Node>* out) const;

 private:
  using LinkKey = std::pair<NodeId, NodeId>;  // (smaller id, larger id)
  static LinkKey key(NodeId a, NodeId b) { return a < b ? LinkKey(a, b) : LinkKey(b, a); }
  void insertLinkInRam(const Link& link);
  void eraseLinkInRam(NodeId a, NodeId b);
  void markUpdated(NodeId id);
  void moveOldestStmToWm(AddNodeResult* result);
  bool reduceNode(NodeId id);  // graph reduction (memory_graph.cpp)
  void removeNode(NodeId id);
  std::set<NodeId> transferProtected() const;
  WriteBatch pendingBatch(const std::vector<NodeId>& transferred) const;
  void clearPending();
  GraphNode graphNode(const Node& n) const;

  MemoryConfig config_;
  std::shared_ptr<LongTermStore> store_;
  SimilarityFunction similarity_ = wordSimilarity;

  std::unordered_map<NodeId, Node> nodes_;  // STM + WM
  std::deque<NodeId> stm_;                  // oldest first
  std::set<NodeId> wm_;
  NodeId last_id_ = kNoNode;
  NodeId previous_in_session_ = kNoNode;
  MapId map_id_ = 0;
  size_t total_nodes_ = 0;  // RAM + LTM

  std::set<NodeId> immunized_;
  std::vector<NodeId> requested_;  // path nodes in LTM to retrieve
  std::set<NodeId> retrieved_this_iteration_;
  size_t moved_to_wm_this_iteration_ = 0;  // STM -> WM since the last endIteration()

  // Pending changes for the next commit.
  std::set<NodeId> pending_new_, pending_updated_, pending_wm_entered_;
  std::vector<NodeId> pending_removed_nodes_;
  std::map<LinkKey, Link> pending_links_added_;
  std::set<LinkKey> pending_links_removed_;
  std::vector<std::pair<WordId, std::vector<uint8_t>>> pending_words_;
  std::vector<std::pair<MapId, double>> pending_maps_;
  std::vector<IterationStatistics> pending_statistics_;
};

}  // namespace core
}  // namespace splam_mm
