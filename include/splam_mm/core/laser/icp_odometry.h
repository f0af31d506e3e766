// IcpOdometry: odometry from scan-to-scan ICP for robots and bags without wheel odometry, with a
// constant-velocity guess. Poses in the odom frame of the first scan (m, rad).
#pragma once

#include "splam_mm/core/laser/icp2d.h"

namespace splam_mm {
namespace core {

class IcpOdometry {
 public:
  explicit IcpOdometry(const IcpConfig& config = IcpConfig());
  /** The pose of the base at this scan. When ICP is not accepted, the constant-velocity guess is
   *  kept and `*lost` (if given) is set. */
  Pose2D update(const LaserScan2D& scan, double stamp, bool* lost = nullptr);
  const Pose2D& pose() const { return pose_; }
  int failures() const { return failures_; }

 private:
  Icp2D icp_;
  bool started_ = false;
  LaserScan2D reference_;
  Pose2D pose_, velocity_;  // velocity: last motion per second
  double last_stamp_ = 0.0;
  int failures_ = 0;
};

}  // namespace core
}  // namespace splam_mm
