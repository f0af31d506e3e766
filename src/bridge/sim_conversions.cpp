#include "splam_mm/bridge/sim_conversions.h"

#include <cstring>

#include "splam_mm/bridge/params.h"

namespace splam_mm {
namespace bridge {

core::Status readSimulatorConfig(const ros::NodeHandle& pnh, core::sim::SimulatorConfig* c) {
  core::sim::RobotConfig& r = c->robot;
  readParam(pnh, "robot/footprint_radius", &r.footprint_radius);
  readParam(pnh, "robot/height", &r.height);
  readParam(pnh, "robot/max_linear_speed", &r.max_linear_speed);
  readParam(pnh, "robot/max_angular_speed", &r.max_angular_speed);
  readParam(pnh, "robot/max_linear_accel", &r.max_linear_accel);
  readParam(pnh, "robot/max_angular_accel", &r.max_angular_accel);
  readParam(pnh, "robot/cmd_timeout", &r.cmd_timeout);
  readParam(pnh, "robot/absurd_factor", &r.absurd_factor);
  core::sim::OdometryNoiseConfig& o = c->odometry;
  readParam(pnh, "odometry/linear_bias", &o.linear_bias);
  readParam(pnh, "odometry/angular_bias", &o.angular_bias);
  readParam(pnh, "odometry/curvature_bias", &o.curvature_bias);
  readParam(pnh, "odometry/var_lin_per_m", &o.var_lin_per_m);
  readParam(pnh, "odometry/var_lin_per_rad", &o.var_lin_per_rad);
  readParam(pnh, "odometry/var_ang_per_rad", &o.var_ang_per_rad);
  readParam(pnh, "odometry/var_ang_per_m", &o.var_ang_per_m);
  core::sim::LaserConfig& l = c->laser;
  readParam(pnh, "laser/fov_deg", &l.fov_deg);
  readParam(pnh, "laser/beams", &l.beams);
  readParam(pnh, "laser/range_min", &l.range_min);
  readParam(pnh, "laser/range_max", &l.range_max);
  readParam(pnh, "laser/rate", &l.rate);
  readParam(pnh, "laser/noise_std", &l.noise_std);
  readParam(pnh, "laser/x", &l.x);
  readParam(pnh, "laser/y", &l.y);
  readParam(pnh, "laser/z", &l.z);
  readParam(pnh, "laser/yaw", &l.yaw);
  core::sim::CameraConfig& k = c->camera;
  readParam(pnh, "camera/width", &k.width);
  readParam(pnh, "camera/height", &k.height);
  readParam(pnh, "camera/hfov_deg", &k.hfov_deg);
  readParam(pnh, "camera/fx", &k.fx);
  readParam(pnh, "camera/fy", &k.fy);
  readParam(pnh, "camera/cx", &k.cx);
  readParam(pnh, "camera/cy", &k.cy);
  readParam(pnh, "camera/x", &k.x);
  readParam(pnh, "camera/y", &k.y);
  readParam(pnh, "camera/z", &k.z);
  readParam(pnh, "camera/yaw", &k.yaw);
  readParam(pnh, "camera/pitch", &k.pitch);
  readParam(pnh, "camera/rate", &k.rate);
  readParam(pnh, "camera/depth_min", &k.depth_min);
  readParam(pnh, "camera/depth_max", &k.depth_max);
  readParam(pnh, "camera/depth_noise_a", &k.depth_noise_a);
  readParam(pnh, "camera/depth_noise_b", &k.depth_noise_b);
  readParam(pnh, "camera/rgb_noise", &k.rgb_noise);
  readParam(pnh, "camera/render_distance", &k.render_distance);
  readParam(pnh, "camera/render_threads", &k.render_threads);
  readParam(pnh, "physics_rate", &c->physics_rate);
  int seed = static_cast<int>(c->seed);
  readParam(pnh, "seed", &seed);
  if (seed < 0) return core::Status(core::StatusCode::kInvalidArgument, "seed: must be >= 0");
  c->seed = static_cast<uint32_t>(seed);
  readParam(pnh, "exposure", &c->exposure);
  readParam(pnh, "exposure_variation", &c->exposure_variation);
  return c->validate();
}

core::Status readRouteConfig(const ros::NodeHandle& pnh, core::sim::RouteConfig* c) {
  readParam(pnh, "route_follower/reach_radius", &c->reach_radius);
  readParam(pnh, "route_follower/linear_speed", &c->linear_speed);
  readParam(pnh, "route_follower/angular_speed", &c->angular_speed);
  readParam(pnh, "route_follower/heading_gain", &c->heading_gain);
  readParam(pnh, "route_follower/turn_in_place_angle", &c->turn_in_place_angle);
  readParam(pnh, "route_follower/loop", &c->loop);
  readParam(pnh, "route_follower/final_heading", &c->final_heading);
  return c->validate();
}

sensor_msgs::LaserScan toScanMsg(const core::sim::LaserScanData& scan, double scan_rate,
                                 const ros::Time& stamp, const std::string& frame) {
  sensor_msgs::LaserScan m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.angle_min = static_cast<float>(scan.angle_min);
  m.angle_increment = static_cast<float>(scan.angle_increment);
  m.angle_max = static_cast<float>(scan.angle_min + scan.angle_increment * (scan.ranges.size() - 1));
  m.time_increment = 0.f;  // every beam at the same instant
  m.scan_time = static_cast<float>(1.0 / scan_rate);
  m.range_min = scan.range_min;
  m.range_max = scan.range_max;
  m.ranges = scan.ranges;
  return m;
}

sensor_msgs::Image toRgbMsg(const core::sim::RgbdImage& image, const ros::Time& stamp,
                            const std::string& frame) {
  sensor_msgs::Image m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.width = image.width;
  m.height = image.height;
  m.encoding = "rgb8";
  m.is_bigendian = 0;
  m.step = 3 * image.width;
  m.data = image.rgb;
  return m;
}

sensor_msgs::Image toDepthMsg(const core::sim::RgbdImage& image, const ros::Time& stamp,
                              const std::string& frame) {
  sensor_msgs::Image m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.width = image.width;
  m.height = image.height;
  m.encoding = "16UC1";
  m.is_bigendian = 0;  // little-endian host
  m.step = 2 * image.width;
  m.data.resize(image.depth_mm.size() * 2);
  std::memcpy(m.data.data(), image.depth_mm.data(), m.data.size());
  return m;
}

sensor_msgs::CameraInfo toCameraInfo(const core::CameraModel& c, const ros::Time& stamp,
                                     const std::string& frame) {
  sensor_msgs::CameraInfo m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.width = c.width;
  m.height = c.height;
  m.distortion_model = "plumb_bob";
  m.D.assign(5, 0.0);
  m.K = {c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0};
  m.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  m.P = {c.fx, 0.0, c.cx, 0.0, 0.0, c.fy, c.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  return m;
}

nav_msgs::Odometry toOdometryMsg(const core::Pose2D& pose, double linear, double angular,
                                 const ros::Time& stamp, const std::string& frame,
                                 const std::string& child_frame) {
  nav_msgs::Odometry m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.child_frame_id = child_frame;
  m.pose.pose.position.x = pose.x;
  m.pose.pose.position.y = pose.y;
  m.pose.pose.orientation.z = std::sin(0.5 * pose.theta);
  m.pose.pose.orientation.w = std::cos(0.5 * pose.theta);
  m.twist.twist.linear.x = linear;
  m.twist.twist.angular.z = angular;
  return m;
}

geometry_msgs::TransformStamped toTransformMsg(const core::Rigid3& t, const ros::Time& stamp,
                                               const std::string& frame, const std::string& child_frame) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.child_frame_id = child_frame;
  m.transform.translation.x = t.translation().x();
  m.transform.translation.y = t.translation().y();
  m.transform.translation.z = t.translation().z();
  m.transform.rotation.x = t.rotation().x();
  m.transform.rotation.y = t.rotation().y();
  m.transform.rotation.z = t.rotation().z();
  m.transform.rotation.w = t.rotation().w();
  return m;
}

}  // namespace bridge
}  // namespace splam_mm
