// Pose2D: a rigid transform of the plane (SE(2)), the pose type of the graph.
// Convention: a.compose(b) = a * b applies b in a's frame; a.inverse() * a = identity.
// A link's transform T_ij is the pose of node j expressed in node i's frame: X_j = X_i * T_ij.
// Units: metres and radians; theta is kept in (-pi, pi].
#pragma once

#include <Eigen/Core>

namespace splam_mm {
namespace core {

double normalizeAngle(double angle);

struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  Pose2D() = default;
  Pose2D(double x_in, double y_in, double theta_in);

  static Pose2D identity() { return Pose2D(); }

  Pose2D operator*(const Pose2D& other) const;  // composition
  Pose2D inverse() const;
  Eigen::Vector2d transformPoint(const Eigen::Vector2d& p) const;

  Eigen::Vector2d translation() const { return Eigen::Vector2d(x, y); }
  double norm() const;  // translation length (m)
  bool isFinite() const;
  bool isIdentity(double eps = 1e-12) const;
  /** 3x3 homogeneous matrix. */
  Eigen::Matrix3d matrix() const;
  /** SE(2) adjoint: inverse(T * exp(d)) = inverse(T) * exp(-adjoint(T) * d), d = (x, y, theta). */
  Eigen::Matrix3d adjoint() const;
};

/** Translation distance (m) and absolute angle difference (rad) between two poses. */
double translationDistance(const Pose2D& a, const Pose2D& b);
double angleDistance(const Pose2D& a, const Pose2D& b);

}  // namespace core
}  // namespace splam_mm
