#include "splam_mm/core/geometry/rigid3.h"

#include <cmath>

namespace splam_mm {
namespace core {

Rigid3::Rigid3(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
    : rotation_(rotation.normalized()), translation_(translation) {}

Rigid3 Rigid3::fromRpy(double x, double y, double z, double roll, double pitch, double yaw) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return Rigid3(q, Eigen::Vector3d(x, y, z));
}

Rigid3 Rigid3::fromMatrix(const Eigen::Matrix4d& m) {
  return Rigid3(Eigen::Quaterniond(Eigen::Matrix3d(m.block<3, 3>(0, 0))), m.block<3, 1>(0, 3));
}

Rigid3 Rigid3::fromPose2D(const Pose2D& p) { return fromRpy(p.x, p.y, 0.0, 0.0, 0.0, p.theta); }

Rigid3 Rigid3::operator*(const Rigid3& o) const {
  return Rigid3(rotation_ * o.rotation_, translation_ + rotation_ * o.translation_);
}

Eigen::Vector3d Rigid3::operator*(const Eigen::Vector3d& p) const {
  return rotation_ * p + translation_;
}

Rigid3 Rigid3::inverse() const {
  const Eigen::Quaterniond inv = rotation_.conjugate();
  return Rigid3(inv, -(inv * translation_));
}

Eigen::Matrix4d Rigid3::matrix() const {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = rotation_.toRotationMatrix();
  m.block<3, 1>(0, 3) = translation_;
  return m;
}

double Rigid3::yaw() const {
  const Eigen::Matrix3d r = rotation_.toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

Pose2D Rigid3::toPose2D() const { return Pose2D(translation_.x(), translation_.y(), yaw()); }

bool Rigid3::isFinite() const {
  return translation_.allFinite() && rotation_.coeffs().allFinite();
}

}  // namespace core
}  // namespace splam_mm
