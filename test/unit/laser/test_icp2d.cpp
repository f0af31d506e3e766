#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <Eigen/Eigenvalues>

#include "splam_mm/core/laser/carmen_log.h"
#include "laser/laser_test_util.h"
#include "splam_mm/core/laser/icp2d.h"

using namespace splam_mm::core;

namespace {

using test::acesScans;
using test::movedBy;

}  // namespace

TEST(Icp2D, RecoversAKnownOffsetOfARealScan) {
  const auto& scans = acesScans();
  ASSERT_GT(scans.size(), 300u);
  const Pose2D truth(0.15, -0.10, 0.08);
  for (size_t i : {10u, 120u, 250u}) {
    const LaserScan2D ref = toLaserScan(scans[i]);
    ASSERT_GT(ref.points.size(), 100u);
    IcpResult r;
    ASSERT_TRUE(Icp2D().align(ref, movedBy(ref, truth), Pose2D(), &r).ok());
    EXPECT_TRUE(r.accepted) << r.reason;
    EXPECT_NEAR(r.transform.x, truth.x, 2e-3) << "scan " << i;
    EXPECT_NEAR(r.transform.y, truth.y, 2e-3) << "scan " << i;
    EXPECT_NEAR(r.transform.theta, truth.theta, 1e-3) << "scan " << i;
    EXPECT_GT(r.correspondence_ratio, 0.9);
  }
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

TEST(Icp2D, RegistersConsecutiveRealScansAgainstTheCorrectedPoses) {
  // The corrected poses (GMapping output) are accurate to a few cm. ICP started 12 cm / 3 deg away
  // from them must come back near them; along corridors (unobservable direction) it keeps the
  // guess, so the bound is on the median and on most pairs, not on every pair.
  const auto& scans = acesScans();
  const Pose2D perturbation(0.10, -0.07, 0.05);
  std::vector<double> terr, rerr;
  int accepted = 0;
  for (size_t i = 0; i + 1 < scans.size(); ++i) {
    const Pose2D truth = scans[i].pose.inverse() * scans[i + 1].pose;
    IcpResult r;
    ASSERT_TRUE(Icp2D().align(toLaserScan(scans[i]), toLaserScan(scans[i + 1]), truth * perturbation, &r).ok());
    accepted += r.accepted ? 1 : 0;
    terr.push_back(translationDistance(r.transform, truth));
    rerr.push_back(angleDistance(r.transform, truth));
  }
  const size_t n = terr.size();
  EXPECT_GE(accepted, static_cast<int>(0.95 * n));
  EXPECT_LT(median(terr), 0.04);  // the guess is 0.122 m off
  EXPECT_LT(median(rerr), 0.01);  // the guess is 0.05 rad off
  const size_t good = std::count_if(terr.begin(), terr.end(), [](double e) { return e < 0.08; });
  EXPECT_GE(good, static_cast<size_t>(0.85 * n));
}

TEST(Icp2D, LowRatioBetweenUnrelatedPlaces) {
  // Scans taken > 15 m apart, registered from the identity: mostly rejected and a low median ratio,
  // while the same places (consecutive scans) match well. Some corridors of ACES look alike, so a
  // few unrelated pairs do pass: that is why loop closures need visual evidence first.
  const auto& scans = acesScans();
  std::vector<double> unrelated, same;
  int rejected = 0;
  for (size_t i = 0; i < scans.size(); i += 3) {
    const size_t j = (i + 211) % scans.size();
    if (translationDistance(scans[i].pose, scans[j].pose) < 15.0) continue;
    IcpResult r;
    ASSERT_TRUE(Icp2D().align(toLaserScan(scans[i]), toLaserScan(scans[j]), Pose2D(), &r).ok());
    unrelated.push_back(r.correspondence_ratio);
    rejected += r.accepted ? 0 : 1;
    if (i + 1 < scans.size()) {
      const Pose2D truth = scans[i].pose.inverse() * scans[i + 1].pose;
      ASSERT_TRUE(Icp2D().align(toLaserScan(scans[i]), toLaserScan(scans[i + 1]), truth, &r).ok());
      same.push_back(r.correspondence_ratio);
    }
  }
  ASSERT_GT(unrelated.size(), 50u);
  EXPECT_LT(median(unrelated), 0.25);
  EXPECT_GT(rejected, static_cast<int>(2 * unrelated.size() / 3));
  EXPECT_GT(median(same), 0.6);
}

TEST(Icp2D, InformationIsSmallAlongACorridor) {
  // Two parallel walls along x (y = +-1), 0.05 m spacing: x is unobservable, y and theta are not.
  LaserScan2D corridor;
  for (int i = 0; i < 120; ++i) {
    const float x = -3.f + 0.05f * i;
    corridor.points.emplace_back(x, 1.f);
    corridor.points.emplace_back(x, -1.f);
  }
  IcpResult r;
  ASSERT_TRUE(Icp2D().align(corridor, movedBy(corridor, Pose2D(0.0, 0.03, 0.01)), Pose2D(), &r).ok());
  EXPECT_NEAR(r.transform.y, 0.03, 1e-3);
  EXPECT_NEAR(r.transform.theta, 0.01, 1e-3);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(r.information);
  EXPECT_GT(es.eigenvalues().minCoeff(), 0.0);
  EXPECT_LT(r.information(0, 0), 1e-3 * r.information(1, 1));
}

TEST(Icp2D, PointsAreTakenInTheBaseFrameWhateverTheLaserPose) {
  // Scan points are stored in the base frame: the laser mounting must not move them again.
  const LaserScan2D ref = toLaserScan(acesScans()[60]);
  const Pose2D truth(0.2, 0.05, -0.06);
  LaserScan2D mov = movedBy(ref, truth);
  mov.laser_pose = Pose2D(0.3, 0.0, 0.5);
  LaserScan2D ref_mounted = ref;
  ref_mounted.laser_pose = Pose2D(-0.2, 0.1, 0.0);
  IcpResult r;
  ASSERT_TRUE(Icp2D().align(ref_mounted, mov, Pose2D(), &r).ok());
  EXPECT_NEAR(r.transform.x, truth.x, 2e-3);
  EXPECT_NEAR(r.transform.y, truth.y, 2e-3);
  EXPECT_NEAR(r.transform.theta, truth.theta, 1e-3);
}

TEST(Icp2D, BadInputIsAnError) {
  const LaserScan2D ref = toLaserScan(acesScans()[5]);
  IcpResult r;
  LaserScan2D nan_scan = ref;
  nan_scan.points[3].x() = std::nanf("");
  EXPECT_EQ(Icp2D().align(ref, nan_scan, Pose2D(), &r).code(), StatusCode::kInvalidArgument);
  LaserScan2D tiny;
  tiny.points.assign(ref.points.begin(), ref.points.begin() + 5);
  EXPECT_EQ(Icp2D().align(ref, tiny, Pose2D(), &r).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(Icp2D().align(ref, ref, Pose2D(std::nan(""), 0, 0), &r).code(), StatusCode::kInvalidArgument);
  IcpConfig bad;
  bad.correspondence_ratio = 1.5;
  EXPECT_FALSE(bad.validate().ok());
  EXPECT_EQ(Icp2D(bad).align(ref, ref, Pose2D(), &r).code(), StatusCode::kInvalidArgument);
  EXPECT_TRUE(IcpConfig().validate().ok());
}

TEST(Icp2D, NonConvergenceIsARejection) {
  const LaserScan2D ref = toLaserScan(acesScans()[200]);
  IcpConfig one;
  one.max_iterations = 1;  // cannot reach the final correspondence distance
  IcpResult r;
  ASSERT_TRUE(Icp2D(one).align(ref, movedBy(ref, Pose2D(0.2, 0, 0)), Pose2D(), &r).ok());
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.accepted);
  EXPECT_TRUE(r.transform.isIdentity());  // the guess is returned
}
