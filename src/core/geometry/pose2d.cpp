#include "splam_mm/core/geometry/pose2d.h"

#include <cmath>

namespace splam_mm {
namespace core {

double normalizeAngle(double angle) {
  if (!std::isfinite(angle)) return angle;
  double a = std::fmod(angle + M_PI, 2.0 * M_PI);
  if (a <= 0.0) a += 2.0 * M_PI;
  return a - M_PI;
}

Pose2D::Pose2D(double x_in, double y_in, double theta_in)
    : x(x_in), y(y_in), theta(normalizeAngle(theta_in)) {}

Pose2D Pose2D::operator*(const Pose2D& o) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return Pose2D(x + c * o.x - s * o.y, y + s * o.x + c * o.y, theta + o.theta);
}

Pose2D Pose2D::inverse() const {
  const double c = std::cos(theta), s = std::sin(theta);
  return Pose2D(-c * x - s * y, s * x - c * y, -theta);
}

Eigen::Vector2d Pose2D::transformPoint(const Eigen::Vector2d& p) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return Eigen::Vector2d(x + c * p.x() - s * p.y(), y + s * p.x() + c * p.y());
}

double Pose2D::norm() const { return std::hypot(x, y); }

bool Pose2D::isFinite() const { return std::isfinite(x) && std::isfinite(y) && std::isfinite(theta); }

bool Pose2D::isIdentity(double eps) const {
  return std::abs(x) <= eps && std::abs(y) <= eps && std::abs(theta) <= eps;
}

Eigen::Matrix3d Pose2D::matrix() const {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3d m;
  m << c, -s, x, s, c, y, 0, 0, 1;
  return m;
}

Eigen::Matrix3d Pose2D::adjoint() const {
  const double c = std::cos(theta), s = std::sin(theta);
  Eigen::Matrix3d a;
  a << c, -s, y, s, c, -x, 0, 0, 1;
  return a;
}

double translationDistance(const Pose2D& a, const Pose2D& b) { return std::hypot(a.x - b.x, a.y - b.y); }

double angleDistance(const Pose2D& a, const Pose2D& b) {
  return std::abs(normalizeAngle(a.theta - b.theta));
}

}  // namespace core
}  // namespace splam_mm
