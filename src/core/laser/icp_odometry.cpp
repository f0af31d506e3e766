#include "splam_mm/core/laser/icp_odometry.h"

namespace splam_mm {
namespace core {

IcpOdometry::IcpOdometry(const IcpConfig& config) : icp_(config) {}

Pose2D IcpOdometry::update(const LaserScan2D& scan, double stamp, bool* lost) {
  if (lost) *lost = false;
  if (!started_) {
    started_ = true;
    reference_ = scan;
    last_stamp_ = stamp;
    return pose_;
  }
  const double dt = std::max(1e-3, stamp - last_stamp_);
  const Pose2D guess(velocity_.x * dt, velocity_.y * dt, velocity_.theta * dt);
  IcpResult r;
  Pose2D step = guess;
  if (icp_.align(reference_, scan, guess, &r).ok() && r.accepted) {
    step = r.transform;
  } else {
    ++failures_;
    if (lost) *lost = true;
  }
  velocity_ = Pose2D(step.x / dt, step.y / dt, step.theta / dt);
  pose_ = pose_ * step;
  reference_ = scan;
  last_stamp_ = stamp;
  return pose_;
}

}  // namespace core
}  // namespace splam_mm
