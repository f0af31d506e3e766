// splam_replay --rpe-pairs (src/tools/replay_rpe_pairs.h): the pairs and their along / lateral split.
#include <gtest/gtest.h>

#include <cmath>

#include "../../../src/tools/replay_rpe_pairs.h"
#include "splam_mm/core/geometry/trajectory.h"

namespace splam_mm {
namespace tools {
namespace {

using core::Pose2D;

// Poses every 0.5 m along x: each pair is (i, i + 2), 1 m of travel.
std::vector<Pose2D> line(int n) {
  std::vector<Pose2D> v;
  for (int i = 0; i < n; ++i) v.emplace_back(0.5 * i, 0.0, 0.0);
  return v;
}

TEST(RpePairs, OnePoseMovedAlongTheTrackGivesTwoPairsOfOppositeSign) {
  const std::vector<Pose2D> gt = line(10);
  std::vector<Pose2D> est = gt;
  est[4].x += 0.1;
  const std::vector<RpePair> pairs = rpePairs(est, gt);
  ASSERT_EQ(pairs.size(), 8u);  // i = 0..7, j = i + 2
  double sum = 0.0;
  for (const RpePair& p : pairs) {
    EXPECT_EQ(p.j, p.i + 2);
    EXPECT_NEAR(p.length, 1.0, 1e-12);
    sum += p.err;
    if (p.i == 2) EXPECT_NEAR(p.along, 0.1, 1e-12);
    if (p.i == 4) EXPECT_NEAR(p.along, -0.1, 1e-12);
    EXPECT_NEAR(p.lateral, 0.0, 1e-12);
  }
  EXPECT_NEAR(sum, 0.2, 1e-12);  // only the pairs ending or starting at pose 4
  // the same mean as the library's RPE
  EXPECT_NEAR(sum / pairs.size(), core::relativePoseError(est, gt).trans_mean, 1e-12);
}

TEST(RpePairs, AHeadingErrorShowsAsLateralError) {
  const std::vector<Pose2D> gt = line(10);
  std::vector<Pose2D> est = gt;
  est[4].theta = 0.01;
  for (const RpePair& p : rpePairs(est, gt)) {
    if (p.i == 4) {  // pose 6 seen from a frame turned by 0.01 rad: (cos, -sin) * 1 m
      EXPECT_NEAR(p.lateral, -std::sin(0.01), 1e-12);
      EXPECT_NEAR(p.along, std::cos(0.01) - 1.0, 1e-12);
      EXPECT_NEAR(p.rot_deg, 0.01 * 180.0 / M_PI, 1e-9);
    } else if (p.i == 2) {
      EXPECT_NEAR(p.err, 0.0, 1e-12);
      EXPECT_NEAR(p.rot_deg, 0.01 * 180.0 / M_PI, 1e-9);
    } else {
      EXPECT_NEAR(p.err, 0.0, 1e-12);
    }
  }
}

}  // namespace
}  // namespace tools
}  // namespace splam_mm
