// Pure conversions between ROS messages and the core's types (no node handle, no tf lookups).
#pragma once

#include <geometry_msgs/Transform.h>
#include <nav_msgs/OccupancyGrid.h>
#include <sensor_msgs/LaserScan.h>

#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/laser/occupancy_grid.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace bridge {

/** Scan -> base-frame points, given the laser's pose in the base frame. NaN/Inf ranges and ranges
 *  outside [range_min, range_max) are skipped and counted in *invalid (if given). */
core::LaserScan2D fromMsg(const sensor_msgs::LaserScan& scan, const core::Pose2D& laser_in_base,
                          size_t* invalid = nullptr);

/** Core grid -> nav_msgs (cells row-major from the origin, the map frame's x along columns). */
void toMsg(const core::OccupancyGrid& grid, nav_msgs::OccupancyGrid* msg);

geometry_msgs::Transform toTransform(const core::Pose2D& pose);
/** Planar part of a transform (yaw of its rotation). */
core::Pose2D fromTransform(const geometry_msgs::Transform& t);

}  // namespace bridge
}  // namespace splam_mm
