// LongTermStore: the narrow interface between the memory and its persistence (LTM). The SQLite
// implementation is SqliteStore; tests use an in-RAM fake that can be told to fail.
//
// The memory writes through: every iteration's new nodes, updates and links go to the store in
// one commit, so the store always holds every completed iteration and a transfer to LTM only drops
// the node from RAM. A failed commit leaves the memory's pending changes in place for the next one.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/graph.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

/** Statistics of one iteration, as saved in LTM. */
struct IterationStatistics {
  int64_t iteration = 0;
  NodeId node_id = kNoNode;  // the node created by this iteration, kNoNode if none
  double stamp = 0.0;        // s
  std::map<std::string, double> values;
};

/** One commit: everything an iteration changed. Pointers refer to nodes owned by the caller and
 *  must stay valid during commit(). */
/** The safety-check state of the global-map optimization last stored as map poses (schema 5):
 *  the next session's first optimization trusts the links it checked and leaves out those it
 *  rejected, instead of checking the whole graph again. */
struct GlobalCheckRecord {
  NodeId checked_through = kNoNode;  // the optimized snapshot's newest node: links between nodes up to it were checked
  std::vector<LinkKey> rejected;     // links it left out
};

struct WriteBatch {
  std::vector<const Node*> new_nodes;  // inserted with sensor data, words and nothing else
  std::vector<const Node*> updated_nodes;  // weight and label rewritten
  std::vector<NodeId> removed_nodes;   // deleted with their data and every link touching them
  std::vector<Link> added_links;       // inserted or replaced (any orientation of the pair)
  std::vector<std::pair<NodeId, NodeId>> removed_links;
  std::vector<std::pair<WordId, std::vector<uint8_t>>> new_words;  // vocabulary descriptors
  std::vector<std::pair<MapId, double>> new_maps;                 // map id, creation stamp
  std::vector<IterationStatistics> statistics;
  std::vector<NodeId> wm_entered;  // nodes now in WM (new or retrieved), restored on the next start
  std::vector<NodeId> wm_left;     // nodes transferred to LTM
  /** Last optimized map-frame poses of stored nodes (those leaving WM, or all of RAM at close). */
  std::vector<std::pair<NodeId, Pose2D>> map_poses;
  /** Replaces the stored GlobalCheckRecord when set (written with the map poses it belongs to). */
  bool set_global_check = false;
  GlobalCheckRecord global_check;
  bool empty() const;
};

struct StoreSummary {
  int64_t nodes = 0;
  int64_t links = 0;
  int64_t words = 0;
  NodeId last_node_id = kNoNode;
  MapId last_map_id = 0;  // 0 when no map was ever created
  int64_t last_iteration = 0;
};

class LongTermStore {
 public:
  virtual ~LongTermStore() = default;

  virtual Status commit(const WriteBatch& batch) = 0;
  /** Loads nodes with their links (expressed from each node); ids not stored are skipped. */
  virtual Status loadNodes(const std::vector<NodeId>& ids, bool with_data,
                           std::vector<Node>* nodes) = 0;
  /** Every link touching `id`, expressed from `id` (from == id). */
  virtual Status loadLinks(NodeId id, std::vector<Link>* links) = 0;
  /** The whole stored graph without sensor data. */
  virtual Status loadGraph(GraphSnapshot* graph) = 0;
  virtual Status loadWords(const std::vector<WordId>& ids,
                           std::vector<std::pair<WordId, std::vector<uint8_t>>>* words) = 0;
  virtual Status summary(StoreSummary* summary) = 0;
  /** Parameters the database was made with (written once, at creation). */
  virtual Status saveParameters(const std::map<std::string, std::string>& parameters) = 0;
  virtual Status loadParameters(std::map<std::string, std::string>* parameters) = 0;
  virtual Status loadStatistics(std::vector<IterationStatistics>* statistics) = 0;
  /** The nodes that were in WM (or STM) at the last commit, in id order. */
  virtual Status loadWorkingMemoryIds(std::vector<NodeId>* ids) = 0;
  /** Stored nodes of map `map` whose map-frame pose (stored when they left WM) is within `radius`
   *  (m) of (x, y), nearest first, at most `max_count` (RAM nodes are the caller's to skip). */
  virtual Status loadNodesNear(MapId map, double x, double y, double radius, size_t max_count,
                               std::vector<NodeId>* ids) = 0;
  /** The stored GlobalCheckRecord; *found false when none was stored. */
  virtual Status loadGlobalCheck(GlobalCheckRecord* record, bool* found) = 0;
};

}  // namespace core
}  // namespace splam_mm
