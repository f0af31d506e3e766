// Simulator <-> ROS: parameter reading with the core Config defaults, and pure conversions of the
// simulator's outputs to messages (no node handle needed for the conversions).
#pragma once

#include <string>

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/node_handle.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>

#include "splam_mm/core/sim/route.h"
#include "splam_mm/core/sim/simulator.h"

namespace splam_mm {
namespace bridge {

/** Reads every SimulatorConfig field from private parameters (e.g. ~laser/range_max,
 *  ~camera/width, ~odometry/linear_bias, ~seed), the struct's own values being the defaults;
 *  then validates. */
core::Status readSimulatorConfig(const ros::NodeHandle& pnh, core::sim::SimulatorConfig* config);
core::Status readRouteConfig(const ros::NodeHandle& pnh, core::sim::RouteConfig* config);

sensor_msgs::LaserScan toScanMsg(const core::sim::LaserScanData& scan, double scan_rate,
                                 const ros::Time& stamp, const std::string& frame);
/** rgb8 colour image. */
sensor_msgs::Image toRgbMsg(const core::sim::RgbdImage& image, const ros::Time& stamp,
                            const std::string& frame);
/** 16UC1 depth in millimetres (0 = no measurement), registered to the colour image. */
sensor_msgs::Image toDepthMsg(const core::sim::RgbdImage& image, const ros::Time& stamp,
                              const std::string& frame);
/** plumb_bob with zero distortion. */
sensor_msgs::CameraInfo toCameraInfo(const core::CameraModel& model, const ros::Time& stamp,
                                     const std::string& frame);
/** nav_msgs/Odometry of a planar pose and velocities (m, rad, m/s, rad/s). */
nav_msgs::Odometry toOdometryMsg(const core::Pose2D& pose, double linear, double angular,
                                 const ros::Time& stamp, const std::string& frame,
                                 const std::string& child_frame);
geometry_msgs::TransformStamped toTransformMsg(const core::Rigid3& transform, const ros::Time& stamp,
                                               const std::string& frame, const std::string& child_frame);

}  // namespace bridge
}  // namespace splam_mm
