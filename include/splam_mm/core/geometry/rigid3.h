// Rigid3: a rigid transform of space (SE(3)) for camera geometry (sensor mounts, visual
// registration). a * b applies b in a's frame. Units: metres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "splam_mm/core/geometry/pose2d.h"

namespace splam_mm {
namespace core {

class Rigid3 {
 public:
  Rigid3() : rotation_(Eigen::Quaterniond::Identity()), translation_(Eigen::Vector3d::Zero()) {}
  Rigid3(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation);
  static Rigid3 identity() { return Rigid3(); }
  /** From roll, pitch, yaw (rad, applied as Rz(yaw) * Ry(pitch) * Rx(roll)) and a translation. */
  static Rigid3 fromRpy(double x, double y, double z, double roll, double pitch, double yaw);
  static Rigid3 fromMatrix(const Eigen::Matrix4d& m);
  /** The planar pose lifted to z = 0. */
  static Rigid3 fromPose2D(const Pose2D& p);

  const Eigen::Quaterniond& rotation() const { return rotation_; }
  const Eigen::Vector3d& translation() const { return translation_; }

  Rigid3 operator*(const Rigid3& other) const;
  Eigen::Vector3d operator*(const Eigen::Vector3d& point) const;
  Rigid3 inverse() const;
  Eigen::Matrix4d matrix() const;
  double yaw() const;
  /** Projection to the plane: x, y and yaw. */
  Pose2D toPose2D() const;
  bool isFinite() const;

 private:
  Eigen::Quaterniond rotation_;  // unit quaternion
  Eigen::Vector3d translation_;
};

}  // namespace core
}  // namespace splam_mm
