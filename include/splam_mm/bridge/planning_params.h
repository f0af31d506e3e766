// The planning core's Config structs from ROS private parameters (names of config/planning.yaml;
// defaults: the structs' in-class values), each validated.
#pragma once

#include <ros/node_handle.h>

#include "splam_mm/core/planning/ground_segmentation.h"
#include "splam_mm/core/planning/local_costmap.h"
#include "splam_mm/core/planning/metric_controller.h"
#include "splam_mm/core/planning/path_follower.h"
#include "splam_mm/core/planning/topological_planner.h"

namespace splam_mm {
namespace bridge {

core::Status readTopologicalConfig(const ros::NodeHandle& nh, core::TopologicalPlannerConfig* planner,
                                   core::PathFollowerConfig* follower);
// The costmap, global_planner, local_planner, controller, recovery and local_costmap parameters.
core::Status readMetricConfig(const ros::NodeHandle& nh, core::MetricControllerConfig* controller,
                              core::LocalCostmapConfig* local);
core::Status readGroundSegmentationConfig(const ros::NodeHandle& nh, core::GroundSegmentationConfig* config);

}  // namespace bridge
}  // namespace splam_mm
