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
 *  outside [range_min, range_max) are skipped, range_max clamped to core::kMaxLaserRange (100 m)
 *  whatever the message declares, and counted in *invalid (if given); a scan whose
 *  angle_min or angle_increment is not finite has no valid beam. */
core::LaserScan2D fromMsg(const sensor_msgs::LaserScan& scan, const core::Pose2D& laser_in_base,
                          size_t* invalid = nullptr);

/** Core grid -> nav_msgs (cells row-major from the origin, the map frame's x along columns). */
void toMsg(const core::OccupancyGrid& grid, nav_msgs::OccupancyGrid* msg);

geometry_msgs::Transform toTransform(const core::Pose2D& pose);
/** Planar part of a transform (yaw of its rotation). */
core::Pose2D fromTransform(const geometry_msgs::Transform& t);

}  // namespace bridge
}  // namespace splam_mm

#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/rigid3.h"
#include "splam_mm/core/vision/image.h"

namespace splam_mm {
namespace bridge {

/** rgb8, bgr8, rgba8, bgra8, mono8 -> ImageU8 (BGR or grey). kInvalidArgument for other
 *  encodings, a width or height over 2^31 - 1, a step shorter than a row or data shorter than
 *  step x height (sizes compared in 64 bits). */
core::Status fromMsg(const sensor_msgs::Image& msg, core::ImageU8* image);
/** 16UC1 / mono16 (mm) or 32FC1 (m) -> DepthImage (m; 0 where unknown). The same size checks. */
core::Status depthFromMsg(const sensor_msgs::Image& msg, core::DepthImage* depth);
/** Intrinsics from K; `camera_in_base` is the optical frame's pose in the base frame. */
core::Status fromMsg(const sensor_msgs::CameraInfo& info, const core::Rigid3& camera_in_base,
                     core::CameraModel* camera);
core::Rigid3 rigidFromTransform(const geometry_msgs::Transform& t);

}  // namespace bridge
}  // namespace splam_mm
