#include "splam_mm/core/sim/route.h"

#include <algorithm>
#include <cmath>

namespace splam_mm {
namespace core {
namespace sim {

Status RouteConfig::validate() const {
  if (!(reach_radius > 0.0 && linear_speed > 0.0 && angular_speed > 0.0 && heading_gain > 0.0 &&
        turn_in_place_angle > 0.0))
    return Status(StatusCode::kInvalidArgument, "route/*: radius, speeds and gains must be > 0");
  return Status::Ok();
}

RouteFollower::RouteFollower(std::vector<Pose2D> route, const RouteConfig& config)
    : route_(std::move(route)), config_(config), index_(0), done_(route_.empty()) {}

bool RouteFollower::command(const Pose2D& pose, double* linear, double* angular) {
  *linear = *angular = 0.0;
  for (size_t guard = 0; guard <= route_.size() && !done_; ++guard) {
    const Pose2D& goal = route_[index_];
    const Eigen::Vector2d to = goal.translation() - pose.translation();
    const bool last = index_ + 1 == route_.size();
    if (to.norm() > config_.reach_radius) {
      const double err = normalizeAngle(std::atan2(to.y(), to.x()) - pose.theta);
      *angular = std::clamp(config_.heading_gain * err, -config_.angular_speed, config_.angular_speed);
      if (std::abs(err) < config_.turn_in_place_angle) {
        const double slow = last ? std::min(1.0, to.norm() / 0.8) : 1.0;
        *linear = config_.linear_speed * std::max(0.2, slow) * std::cos(err);
      }
      return true;
    }
    if (last && config_.final_heading && !config_.loop) {
      const double err = normalizeAngle(goal.theta - pose.theta);
      if (std::abs(err) > 0.05) {
        *angular = std::clamp(config_.heading_gain * err, -config_.angular_speed, config_.angular_speed);
        return true;
      }
    }
    if (last && !config_.loop) {
      done_ = true;
      break;
    }
    index_ = (index_ + 1) % route_.size();
  }
  return false;
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
