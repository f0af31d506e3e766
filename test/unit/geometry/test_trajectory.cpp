#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "splam_mm/core/geometry/trajectory.h"

namespace splam_mm {
namespace core {
namespace {

TEST(Trajectory, AlignmentRecoversARigidTransform) {
  std::vector<Pose2D> truth, est;
  const Pose2D t(3.0, -1.0, 0.7);
  for (int i = 0; i < 20; ++i) {
    truth.emplace_back(0.3 * i, std::sin(0.4 * i), 0.1 * i);
    est.push_back(t.inverse() * truth.back());
  }
  const Pose2D a = alignRigid2D(est, truth);
  EXPECT_NEAR(a.x, 3.0, 1e-9);
  EXPECT_NEAR(a.y, -1.0, 1e-9);
  EXPECT_NEAR(a.theta, 0.7, 1e-9);
  EXPECT_NEAR(absoluteTrajectoryError(est, truth), 0.0, 1e-9);
}

TEST(Trajectory, AteOfSymmetricLateralErrors) {
  // Offsets of +-0.1 m that no rigid motion can remove: ATE is exactly 0.1 m.
  const std::vector<Pose2D> truth = {Pose2D(-1, 0, 0), Pose2D(-1, 0, 0), Pose2D(1, 0, 0), Pose2D(1, 0, 0)};
  const std::vector<Pose2D> est = {Pose2D(-1, 0.1, 0), Pose2D(-1, -0.1, 0), Pose2D(1, 0.1, 0),
                                   Pose2D(1, -0.1, 0)};
  EXPECT_NEAR(absoluteTrajectoryError(est, truth), 0.1, 1e-12);
}

TEST(Trajectory, RelativeErrorOfAScaledStraightLine) {
  // Ground truth every 0.5 m; the estimate stretches every motion by 10%: each 1 m pair is 0.1 m off.
  std::vector<Pose2D> truth, est;
  for (int i = 0; i <= 20; ++i) {
    truth.emplace_back(0.5 * i, 0, 0);
    est.emplace_back(0.55 * i, 0, 0);
  }
  const RelativeError e = relativePoseError(est, truth, 1.0);
  EXPECT_EQ(e.pairs, 19u);  // i = 0..18, each with j = i + 2
  EXPECT_NEAR(e.trans_mean, 0.1, 1e-9);
  EXPECT_NEAR(e.trans_std, 0.0, 1e-6);
  EXPECT_NEAR(e.rot_mean, 0.0, 1e-9);
}

TEST(OdometryNoise, SystematicErrorsAccumulateAsDocumented) {
  OdometryNoiseModel m;
  m.translation_sigma_ratio = m.rotation_sigma_ratio = m.rotation_sigma_per_meter = 0.0;
  OdometryNoise noise(m, 7);
  Pose2D last;
  for (int i = 0; i <= 100; ++i) last = noise.apply(Pose2D(0.1 * i, 0, 0));
  EXPECT_NEAR(last.theta, 3.0 * M_PI / 180.0, 1e-9);  // 0.3 deg per metre over 10 m
  // Path length 10.1 m (+1%) bent by the drift: the chord is a little shorter.
  double length = 0.0;
  OdometryNoise again(m, 7);
  Pose2D prev = again.apply(Pose2D());
  for (int i = 1; i <= 100; ++i) {
    const Pose2D p = again.apply(Pose2D(0.1 * i, 0, 0));
    length += translationDistance(prev, p);
    prev = p;
  }
  EXPECT_NEAR(length, 10.1, 1e-9);
  EXPECT_LT(last.norm(), 10.1);
}

TEST(OdometryNoise, RandomErrorsHaveTheModelledSpreadAndAreSeeded) {
  OdometryNoiseModel m;
  m.distance_scale_error = 0.0;
  m.heading_drift_per_meter = 0.0;
  OdometryNoise noise(m, 42);
  noise.apply(Pose2D());
  // 1 m straight steps: each noisy step's forward motion has sigma 5 cm; heading sigma 0.01 rad.
  double s = 0, s2 = 0, r2 = 0;
  Pose2D prev;
  const int n = 20000;
  for (int i = 1; i <= n; ++i) {
    const Pose2D p = noise.apply(Pose2D(i, 0, 0));
    const Pose2D step = prev.inverse() * p;
    prev = p;
    s += step.x;
    s2 += step.x * step.x;
    r2 += step.theta * step.theta;
  }
  const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
  EXPECT_NEAR(mean, 1.0, 0.002);
  EXPECT_NEAR(sd, 0.05, 0.002);
  EXPECT_NEAR(std::sqrt(r2 / n), 0.01, 0.0005);
  OdometryNoise a(m, 5), b(m, 5);
  for (int i = 0; i < 10; ++i) {
    const Pose2D pa = a.apply(Pose2D(i, 0, 0)), pb = b.apply(Pose2D(i, 0, 0));
    EXPECT_EQ(pa.x, pb.x);
    EXPECT_EQ(pa.theta, pb.theta);
  }
}

TEST(Trajectory, TumLines) {
  std::ostringstream out;
  writeTum(out, {{12.5, Pose2D(1, 2, M_PI / 2)}});
  EXPECT_EQ(out.str(), "12.500000 1.000000 2.000000 0 0 0 0.707106781 0.707106781\n");
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
