#include "splam_mm/core/planning/patrol.h"

#include <cctype>

#include "splam_mm/core/planning/topological_planner.h"

namespace splam_mm {
namespace core {

std::string PatrolWaypoint::toString() const { return id != kNoNode ? std::to_string(id) : label; }

Status parseWaypoint(const std::string& text, PatrolWaypoint* waypoint) {
  if (text.empty()) return Status(StatusCode::kInvalidArgument, "empty waypoint");
  bool digits = text.size() <= 18;
  for (char c : text) digits = digits && std::isdigit(static_cast<unsigned char>(c));
  *waypoint = PatrolWaypoint();
  if (digits && std::stoll(text) > 0) {
    waypoint->id = std::stoll(text);
  } else {
    waypoint->label = text;
  }
  return Status::Ok();
}

Status checkWaypoints(const std::vector<PatrolWaypoint>& waypoints, const GraphSnapshot& map) {
  for (size_t i = 0; i < waypoints.size(); ++i) {
    TopologicalGoal goal;
    goal.id = waypoints[i].id;
    goal.label = waypoints[i].label;
    NodeId id = kNoNode;
    const Status s = resolveGoal(map, goal, &id);
    if (!s.ok()) {
      return Status(s.code(), "waypoint " + std::to_string(i) + " (" + waypoints[i].toString() + "): " + s.message() +
                                  " (global map of " + std::to_string(map.nodes.size()) + " nodes)");
    }
  }
  return Status::Ok();
}

Status PatrolSequencer::setWaypoints(const std::vector<PatrolWaypoint>& waypoints) {
  if (waypoints.empty()) return Status(StatusCode::kInvalidArgument, "the waypoint list is empty");
  for (size_t i = 0; i < waypoints.size(); ++i) {
    if (waypoints[i].id == kNoNode && waypoints[i].label.empty()) {
      return Status(StatusCode::kInvalidArgument, "waypoint " + std::to_string(i) + " has neither an id nor a label");
    }
  }
  waypoints_ = waypoints;
  index_ = 0;
  counters_ = PatrolCounters();
  return Status::Ok();
}

Status PatrolSequencer::append(const PatrolWaypoint& waypoint) {
  if (waypoint.id == kNoNode && waypoint.label.empty()) {
    return Status(StatusCode::kInvalidArgument, "a waypoint needs an id or a label");
  }
  waypoints_.push_back(waypoint);
  return Status::Ok();
}

Status PatrolSequencer::start() {
  if (waypoints_.empty()) return Status(StatusCode::kInvalidArgument, "no waypoints to patrol");
  if (index_ >= waypoints_.size()) index_ = 0;
  active_ = true;
  return Status::Ok();
}

void PatrolSequencer::onResult(bool reached) {
  if (!active_ || waypoints_.empty()) return;
  if (reached) {
    ++counters_.successes;
  } else {
    ++counters_.failures;
  }
  if (++index_ >= waypoints_.size()) {
    index_ = 0;
    ++counters_.cycles;
  }
}

}  // namespace core
}  // namespace splam_mm
