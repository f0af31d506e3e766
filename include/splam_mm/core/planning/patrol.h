// Patrol sequencing (issue 7, DESIGN.md §1 "Patrol"), ROS-free: waypoints (node ids or labels) are
// sent one by one to the topological planner; after REACHED or FAILED the next one follows, and
// after the last the patrol restarts from the first (one more cycle). The Patrol nodelet only
// forwards the goals and the planner's results.
#pragma once

#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/graph.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

struct PatrolWaypoint {
  NodeId id = kNoNode;  // kNoNode: use label
  std::string label;
  std::string toString() const;
};

/** "12" -> id 12; anything else (non-empty) -> a label. kInvalidArgument for an empty string. */
Status parseWaypoint(const std::string& text, PatrolWaypoint* waypoint);

/** Checks that every waypoint names a node of `map` (the global map, WM + LTM: a node in LTM is
 *  valid), with the topological planner's resolveGoal: kNotFound naming the first unknown id or
 *  label (and its index), kInvalidArgument for a waypoint with neither; Ok for an empty list. */
Status checkWaypoints(const std::vector<PatrolWaypoint>& waypoints, const GraphSnapshot& map);

struct PatrolCounters {
  int cycles = 0;      // completed passes over the list
  int successes = 0;
  int failures = 0;
};

class PatrolSequencer {
 public:
  /** kInvalidArgument for an empty list or a waypoint with neither id nor label; the patrol then
   *  keeps its previous waypoints and counters. A new list restarts from the first waypoint with
   *  the counters at zero (they count the passes over this list). */
  Status setWaypoints(const std::vector<PatrolWaypoint>& waypoints);
  const std::vector<PatrolWaypoint>& waypoints() const { return waypoints_; }
  /** Appends one (e.g. a node labeled while teleoperating). */
  Status append(const PatrolWaypoint& waypoint);

  /** Starts (or resumes) from the current waypoint; kInvalidArgument without waypoints. */
  Status start();
  void stop() { active_ = false; }
  bool active() const { return active_; }

  /** The waypoint to send (valid while active). */
  const PatrolWaypoint& current() const { return waypoints_[index_]; }
  int currentIndex() const { return active_ ? static_cast<int>(index_) : -1; }
  /** The planner's result for the current waypoint: counts it and moves to the next (after the last,
   *  the first again and cycles + 1). Ignored when not active. */
  void onResult(bool reached);

  const PatrolCounters& counters() const { return counters_; }

 private:
  std::vector<PatrolWaypoint> waypoints_;
  size_t index_ = 0;
  bool active_ = false;
  PatrolCounters counters_;
};

}  // namespace core
}  // namespace splam_mm
