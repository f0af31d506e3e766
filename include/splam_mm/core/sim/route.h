// RouteFollower: drives through a list of poses (a scripted route for hands-off mapping runs).
// It steers on the pose it is given (the simulator's ground truth: the route is defined in the
// world frame), turning in place when the next waypoint is far off the heading.
#pragma once

#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"

namespace splam_mm {
namespace core {
namespace sim {

struct RouteConfig {
  double reach_radius = 0.3;        // m, a waypoint is passed within this distance
  double linear_speed = 0.5;        // m/s cruise
  double angular_speed = 1.0;       // rad/s at most
  double heading_gain = 2.0;        // rad/s per rad of heading error
  double turn_in_place_angle = 0.6; // rad: larger heading errors turn without moving forward
  bool loop = false;                // start again from the first waypoint at the end
  bool final_heading = true;        // turn to the last pose's theta at the end
  Status validate() const;
};

class RouteFollower {
 public:
  RouteFollower() = default;
  RouteFollower(std::vector<Pose2D> route, const RouteConfig& config);
  /** Command for the current pose (m/s, rad/s); false (and zero command) once the route is done. */
  bool command(const Pose2D& pose, double* linear, double* angular);
  bool done() const { return done_; }
  size_t index() const { return index_; }
  size_t size() const { return route_.size(); }

 private:
  std::vector<Pose2D> route_;
  RouteConfig config_;
  size_t index_ = 0;
  bool done_ = true;
};

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
