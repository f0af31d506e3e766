#include "splam_mm/bridge/msg_conversions.h"

#include <cmath>

namespace splam_mm {
namespace bridge {

core::LaserScan2D fromMsg(const sensor_msgs::LaserScan& scan, const core::Pose2D& laser_in_base,
                          size_t* invalid) {
  core::LaserScan2D out;
  out.laser_pose = laser_in_base;
  out.max_range = scan.range_max;
  size_t bad = 0;
  out.points.reserve(scan.ranges.size());
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r) || r < scan.range_min || r >= scan.range_max) {
      ++bad;
      continue;
    }
    const double a = scan.angle_min + static_cast<double>(i) * scan.angle_increment;
    const Eigen::Vector2d p = laser_in_base.transformPoint(Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
    if (p.allFinite()) out.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  if (invalid) *invalid = bad;
  return out;
}

void toMsg(const core::OccupancyGrid& grid, nav_msgs::OccupancyGrid* msg) {
  msg->info.resolution = static_cast<float>(grid.resolution);
  msg->info.width = static_cast<uint32_t>(grid.width);
  msg->info.height = static_cast<uint32_t>(grid.height);
  msg->info.origin.position.x = grid.origin_x;
  msg->info.origin.position.y = grid.origin_y;
  msg->info.origin.orientation.w = 1.0;
  msg->data.assign(grid.cells.begin(), grid.cells.end());
}

geometry_msgs::Transform toTransform(const core::Pose2D& p) {
  geometry_msgs::Transform t;
  t.translation.x = p.x;
  t.translation.y = p.y;
  t.rotation.z = std::sin(p.theta / 2);
  t.rotation.w = std::cos(p.theta / 2);
  return t;
}

core::Pose2D fromTransform(const geometry_msgs::Transform& t) {
  const auto& q = t.rotation;
  const double yaw = std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
  return core::Pose2D(t.translation.x, t.translation.y, yaw);
}

}  // namespace bridge
}  // namespace splam_mm
