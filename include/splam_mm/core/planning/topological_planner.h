// Topological path planner (TPP) core (DESIGN.md §1 "Planning on top", issue 7): Dijkstra over the
// global graph with an angular cost.
//
// The search runs over directed link traversals (state = "arrived at node b through link a->b",
// heading h_ab = direction of the segment a->b in the optimized poses), so the cost of a path is:
//   sum of |heading changes| between consecutive segments        (fewest orientation changes, rad)
// + |first heading - start heading|                               (turn needed to leave the start)
// + reverse_penalty for each neighbor link traversed against the direction it was mapped
//   (a kNeighbor link i->j traversed j->i = driving the corridor backwards, camera facing away)
// + distance_weight * length                                      (tie break between straight paths)
// Segments shorter than min_segment_length have no heading of their own: they keep the incoming one.
// The search is A* with distance_weight * straight-line distance as heuristic (consistent).
// Plain data in, path out; nothing is modified. Deterministic.
#pragma once

#include <limits>
#include <map>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/graph.h"

namespace splam_mm {
namespace core {

struct TopologicalPlannerConfig {
  /** `planner/reverse_penalty` (rad): extra cost of a neighbor link traversed backwards. */
  double reverse_penalty = 3.14159;
  /** `planner/distance_weight` (rad per m): small cost per metre, so that among paths with the same
   *  turns the shorter wins. */
  double distance_weight = 0.01;
  /** `planner/min_segment_length` (m): shorter segments keep the incoming heading. */
  double min_segment_length = 0.05;
  Status validate() const;
};

/** A goal: a node id, or (when id is kNoNode) a node label. */
struct TopologicalGoal {
  NodeId id = kNoNode;
  std::string label;
};

struct TopologicalPath {
  std::vector<NodeId> ids;      // start node first, goal node last
  std::vector<Pose2D> poses;    // the optimized poses given to plan() (map frame)
  double cost = 0.0;            // angular cost (rad) + distance term
  size_t reverse_links = 0;     // neighbor links traversed against their mapped direction
  size_t expanded_states = 0;   // search statistics: link traversals expanded
};

/** Resolves a goal to a node id of `graph`: kNotFound for an unknown id or label; an empty label with
 *  no id is kInvalidArgument. With several nodes of one label, the most recent (largest id). */
Status resolveGoal(const GraphSnapshot& graph, const TopologicalGoal& goal, NodeId* id);

class TopologicalPlanner {
 public:
  explicit TopologicalPlanner(const TopologicalPlannerConfig& config = {});

  /** Plans from `start` (the robot's current node) to `goal` over `graph` with the optimized
   *  `poses` (nodes without a finite pose are skipped). `start_heading` (rad, map frame) is the
   *  robot's orientation; NaN means the start node's orientation.
   *  Errors: invalid config or empty map (kInvalidArgument), unknown start/goal id or label, goal
   *  in a map not connected to the start (kNotFound). */
  Status plan(const GraphSnapshot& graph, const std::map<NodeId, Pose2D>& poses, NodeId start,
              const TopologicalGoal& goal, TopologicalPath* path,
              double start_heading = std::numeric_limits<double>::quiet_NaN()) const;

  const TopologicalPlannerConfig& config() const { return config_; }

 private:
  TopologicalPlannerConfig config_;
};

}  // namespace core
}  // namespace splam_mm
