// splam_scan_check's measurements (src/tools/scan_consistency.h): the corrections real scans ask of a
// reference trajectory, and the fixed-weight fusion oracle.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "../../../src/tools/scan_consistency.h"
#include "laser_test_util.h"

namespace splam_mm {
namespace tools {
namespace {

using core::Pose2D;

struct Segment {
  std::vector<core::LaserScan2D> scans;
  std::vector<Pose2D> poses;
};

// 13 consecutive real ACES scans (a room: the middle scan constrains both directions) with their
// corrected poses.
Segment acesSegment() {
  Segment s;
  const auto& log = core::test::acesScans();
  for (size_t i = 100; i < 113 && i < log.size(); ++i) {
    s.scans.push_back(core::toLaserScan(log[i]));
    s.poses.push_back(log[i].pose);
  }
  return s;
}

TEST(ScanConsistency, AMovedReferencePoseIsRegisteredBackWhereItsNeighboursPutTheScan) {
  const Segment s = acesSegment();
  ASSERT_EQ(s.scans.size(), 13u);
  ScanConsistencyConfig cfg;
  const auto base = scanConsistency(s.scans, s.poses, cfg);
  std::vector<Pose2D> moved = s.poses;
  const Pose2D offset(0.10, -0.05, 0.02);
  moved[6] = moved[6] * offset;
  const auto pert = scanConsistency(s.scans, moved, cfg);
  ASSERT_EQ(base.size(), 1u);
  ASSERT_EQ(pert.size(), 1u);
  ASSERT_TRUE(base[0].corrections[6].accepted);
  ASSERT_TRUE(pert[0].corrections[6].accepted);
  // The registered pose depends on the neighbours only, not on the scan's own reference pose.
  const Pose2D a = s.poses[6] * base[0].corrections[6].correction;
  const Pose2D b = moved[6] * pert[0].corrections[6].correction;
  EXPECT_NEAR(a.x, b.x, 0.01);
  EXPECT_NEAR(a.y, b.y, 0.01);
  EXPECT_NEAR(a.theta, b.theta, 0.005);
  // So the correction undoes the offset (up to what the scans ask of the unmoved pose, a few cm).
  const Pose2D undo = offset * pert[0].corrections[6].correction;
  EXPECT_LT(std::hypot(undo.x, undo.y), 0.05);
  EXPECT_GT(std::hypot(pert[0].corrections[6].correction.x, pert[0].corrections[6].correction.y), 0.06);
  // With one pass at full step, the moved poses are the registered ones.
  EXPECT_NEAR(pert[0].poses[6].x, b.x, 1e-9);
  EXPECT_NEAR(pert[0].poses[6].y, b.y, 1e-9);
}

TEST(ScanConsistency, DampedPassesShrinkTheCorrections) {
  const Segment s = acesSegment();
  ScanConsistencyConfig cfg;
  cfg.passes = 4;
  cfg.damping = 0.5;
  const auto passes = scanConsistency(s.scans, s.poses, cfg);
  ASSERT_EQ(passes.size(), 4u);
  auto sumSq = [](const ScanConsistencyPass& p) {
    double q = 0.0;
    for (const auto& c : p.corrections) {
      EXPECT_TRUE(c.accepted);
      q += c.correction.x * c.correction.x + c.correction.y * c.correction.y;
    }
    return q;
  };
  EXPECT_LT(sumSq(passes[3]), 0.5 * sumSq(passes[0]));
}

TEST(ScanConsistency, BadInputGivesNoPass) {
  const Segment s = acesSegment();
  ScanConsistencyConfig cfg;
  std::vector<Pose2D> short_poses(s.poses.begin(), s.poses.end() - 1);
  EXPECT_TRUE(scanConsistency(s.scans, short_poses, cfg).empty());
  cfg.neighbors = 0;
  EXPECT_TRUE(scanConsistency(s.scans, s.poses, cfg).empty());
  cfg.neighbors = 2;
  cfg.damping = 0.0;
  EXPECT_TRUE(scanConsistency(s.scans, s.poses, cfg).empty());
}

// Each source is exact on some axes: the oracle takes every axis from the exact one, RPE 0.
TEST(FusionOracle, TakesEachAxisFromTheSourceThatIsExactOnIt) {
  std::vector<Pose2D> truth{Pose2D()}, icp, odom;
  for (int k = 0; k < 60; ++k) {
    const Pose2D step(0.5, 0.02 * std::sin(0.3 * k), 0.05 * std::cos(0.2 * k));
    truth.push_back(truth.back() * step);
    const double n1 = 0.03 * std::sin(1.7 * k + 0.4), n2 = 0.02 * std::cos(2.3 * k);
    icp.emplace_back(step.x, step.y + n1, step.theta + n2);  // x exact
    odom.emplace_back(step.x + n1 - n2, step.y, step.theta);  // y and theta exact
  }
  const FusionOracle f = fusionOracle(icp, odom, truth);
  EXPECT_DOUBLE_EQ(f.w_x, 1.0);
  EXPECT_DOUBLE_EQ(f.w_y, 0.0);
  EXPECT_DOUBLE_EQ(f.w_theta, 0.0);
  EXPECT_LT(f.rpe.trans_mean, 1e-9);
  EXPECT_GT(f.rpe.pairs, 50u);
  // Either source alone is off.
  EXPECT_GT(core::relativePoseError([&] {
              std::vector<Pose2D> c{truth[0]};
              for (const Pose2D& s : icp) c.push_back(c.back() * s);
              return c;
            }(), truth).trans_mean, 0.01);
}

TEST(FusionOracle, MismatchedSizesGiveNoResult) {
  const std::vector<Pose2D> three(3), two(2);
  EXPECT_LT(fusionOracle(two, two, two).rpe.trans_mean, 0.0);
  EXPECT_LT(fusionOracle(two, three, three).rpe.trans_mean, 0.0);
}

}  // namespace
}  // namespace tools
}  // namespace splam_mm
