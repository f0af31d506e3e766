// The planning core's Config structs from ROS private parameters (names of config/planning.yaml;
// defaults: the structs' in-class values), each validated; and the planning nodelets' own
// parameters (frames, periods) with their defaults in the *NodeletParams structs below.
#pragma once

#include <string>
#include <vector>

#include "splam_mm/bridge/param_source.h"
#include "splam_mm/core/planning/ground_segmentation.h"
#include "splam_mm/core/planning/local_costmap.h"
#include "splam_mm/core/planning/metric_controller.h"
#include "splam_mm/core/planning/path_follower.h"
#include "splam_mm/core/planning/topological_planner.h"

namespace splam_mm {
namespace bridge {

core::Status readTopologicalConfig(const ParamSource& source, core::TopologicalPlannerConfig* planner,
                                   core::PathFollowerConfig* follower);
// The costmap, global_planner, local_planner, controller, recovery and local_costmap parameters.
core::Status readMetricConfig(const ParamSource& source, core::MetricControllerConfig* controller,
                              core::LocalCostmapConfig* local);
core::Status readGroundSegmentationConfig(const ParamSource& source, core::GroundSegmentationConfig* config);

struct TopologicalPlannerNodeletParams {
  std::string map_frame = "map";
  std::string base_frame = "base_link";
  double set_goal_timeout = 30.0;  // s: set_goal waits this long for the global map and the plan
  bool use_move_base = true;       // send the targets to the move_base action (MetricPlanner)
  double update_period = 1.0;      // s (ROS time): the path follower steps at least this often
};
void readTopologicalNodeletParams(const ParamSource& source, TopologicalPlannerNodeletParams* params);

struct MetricPlannerNodeletParams {
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_frame = "base_link";
  std::string camera_frame = "camera_rgb_optical_frame";  // the depth image's frame
  double stale_timeout = 1.0;  // s: an older scan or robot pose stops the robot
  double feedback_period = 0.2;  // s (ROS time) between two move_base feedbacks, > 0
};
void readMetricNodeletParams(const ParamSource& source, MetricPlannerNodeletParams* params);

struct ObstacleDetectionNodeletParams {
  std::string base_frame = "base_link";
  double period = 0.0;  // s (ROS time), ~obstacles/period: a depth image closer than this to the last processed one is skipped (0: every image)
};
void readObstacleDetectionNodeletParams(const ParamSource& source, ObstacleDetectionNodeletParams* params);

struct PatrolNodeletParams {
  double retry_delay = 2.0;  // s (ROS time) after a goal the planner refused
  double dwell_time = 1.0;   // s (ROS time) at a reached (or failed) waypoint before the next
  std::vector<std::string> waypoints;  // ids or labels patrolled from start-up
  bool autostart = false;    // patrol the stored waypoints at start-up
};
void readPatrolNodeletParams(const ParamSource& source, PatrolNodeletParams* params);

}  // namespace bridge
}  // namespace splam_mm
