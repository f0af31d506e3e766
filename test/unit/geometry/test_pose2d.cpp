#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/geometry/rigid3.h"

using splam_mm::core::Pose2D;
using splam_mm::core::Rigid3;
using splam_mm::core::normalizeAngle;

TEST(Pose2D, ComposeMatchesHandComputedValues) {
  // Robot at (1, 2) facing +y moves 3 m forward and 1 m to its left: ends at (0, 5) facing -x.
  const Pose2D a(1.0, 2.0, M_PI / 2);
  const Pose2D b(3.0, 1.0, M_PI / 2);
  const Pose2D c = a * b;
  EXPECT_NEAR(c.x, 0.0, 1e-12);
  EXPECT_NEAR(c.y, 5.0, 1e-12);
  EXPECT_NEAR(std::abs(c.theta), M_PI, 1e-12);
}

TEST(Pose2D, InverseOfHandComputedPose) {
  // The inverse of "at (2, 0) facing +y" sees the origin at (0, 2) facing -pi/2.
  const Pose2D inv = Pose2D(2.0, 0.0, M_PI / 2).inverse();
  EXPECT_NEAR(inv.x, 0.0, 1e-12);
  EXPECT_NEAR(inv.y, 2.0, 1e-12);
  EXPECT_NEAR(inv.theta, -M_PI / 2, 1e-12);
}

TEST(Pose2D, ComposeWithInverseIsIdentityAndMatchesMatrices) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int i = 0; i < 100; ++i) {
    const Pose2D a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
    EXPECT_TRUE((a * a.inverse()).isIdentity(1e-9));
    const Eigen::Matrix3d m = a.matrix() * b.matrix();
    const Pose2D c = a * b;
    EXPECT_NEAR(c.x, m(0, 2), 1e-9);
    EXPECT_NEAR(c.y, m(1, 2), 1e-9);
    EXPECT_NEAR(c.theta, std::atan2(m(1, 0), m(0, 0)), 1e-9);
  }
}

TEST(Pose2D, NormalizeAngle) {
  EXPECT_NEAR(normalizeAngle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(normalizeAngle(-3 * M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(normalizeAngle(M_PI), M_PI, 1e-12);
  EXPECT_NEAR(normalizeAngle(-M_PI), M_PI, 1e-12);
  EXPECT_NEAR(normalizeAngle(7.0), 7.0 - 2 * M_PI, 1e-12);
}

TEST(Pose2D, AdjointMovesPerturbationThroughInverse) {
  // inverse(T * exp(d)) = inverse(T) * exp(-Ad(T) d), checked with a small finite perturbation.
  const Pose2D t(1.5, -0.7, 0.9);
  const Eigen::Vector3d d(1e-6, -2e-6, 3e-6);
  const Pose2D lhs = (t * Pose2D(d.x(), d.y(), d.z())).inverse();
  const Eigen::Vector3d ad = -(t.adjoint() * d);
  const Pose2D rhs = t.inverse() * Pose2D(ad.x(), ad.y(), ad.z());
  EXPECT_NEAR(lhs.x, rhs.x, 1e-10);
  EXPECT_NEAR(lhs.y, rhs.y, 1e-10);
  EXPECT_NEAR(lhs.theta, rhs.theta, 1e-10);
}

TEST(Rigid3, ComposeInverseAndPointTransform) {
  // Camera 0.2 m up, rotated +90 deg about z: the point 1 m ahead of it (x) is at (0, 1, 0.2).
  const Rigid3 t = Rigid3::fromRpy(0, 0, 0.2, 0, 0, M_PI / 2);
  const Eigen::Vector3d p = t * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR(p.x(), 0.0, 1e-12);
  EXPECT_NEAR(p.y(), 1.0, 1e-12);
  EXPECT_NEAR(p.z(), 0.2, 1e-12);
  const Rigid3 u = Rigid3::fromRpy(0.3, -1.0, 0.5, 0.1, -0.2, 0.3);
  EXPECT_TRUE(((t * u) * u.inverse()).matrix().isApprox(t.matrix(), 1e-12));
  EXPECT_TRUE((t.matrix() * u.matrix()).isApprox((t * u).matrix(), 1e-12));
  EXPECT_NEAR(u.yaw(), 0.3, 1e-12);
}

TEST(Rigid3, PlanarRoundTrip) {
  const Pose2D p(1.0, -2.0, 2.5);
  const Pose2D q = Rigid3::fromPose2D(p).toPose2D();
  EXPECT_NEAR(q.x, p.x, 1e-12);
  EXPECT_NEAR(q.y, p.y, 1e-12);
  EXPECT_NEAR(q.theta, p.theta, 1e-12);
}
