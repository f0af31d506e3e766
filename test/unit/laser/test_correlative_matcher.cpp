#include <gtest/gtest.h>

#include <cmath>

#include "splam_mm/core/laser/carmen_log.h"
#include "laser/laser_test_util.h"
#include "splam_mm/core/laser/correlative_matcher.h"
#include "splam_mm/core/laser/icp2d.h"
#include "splam_mm/core/laser/proximity_detection.h"

using namespace splam_mm::core;

namespace {

using test::acesScans;
using test::movedBy;

// ICP refinement of the correlative pose, as proximity detection does it.
IcpResult refine(const LaserScan2D& ref, const LaserScan2D& moving, const Pose2D& start) {
  IcpConfig c;
  c.initial_correspondence_distance = ProximityConfig().correlative_icp_initial_distance;
  IcpResult r;
  EXPECT_TRUE(Icp2D(c).align(ref, moving, start, &r).ok());
  return r;
}

// Plain ICP recovered `truth` (accepted and within 5 cm / 1 deg of it).
bool icpRecovers(const LaserScan2D& ref, const LaserScan2D& moving, const Pose2D& guess, const Pose2D& truth) {
  IcpResult r;
  EXPECT_TRUE(Icp2D().align(ref, moving, guess, &r).ok());
  return r.accepted && translationDistance(r.transform, truth) < 0.05 && angleDistance(r.transform, truth) < 0.0175;
}

}  // namespace

// The guess is off by 0.8 m and 15 deg (the drift at a loop's revisit). Plain ICP (the default
// config) from that guess mostly does not find the offset; the correlative search + ICP does, exactly
// (the moving scan is the reference scan moved by a known transform).
TEST(CorrelativeMatcher, RecoversALargeKnownOffsetOfARealScanThatIcpMisses) {
  const auto& scans = acesScans();
  ASSERT_GT(scans.size(), 300u);
  const Pose2D truth(0.8 * std::cos(0.6), 0.8 * std::sin(0.6), 15.0 * M_PI / 180.0);
  int icp_failures = 0;
  for (size_t i : {10u, 120u, 250u, 330u, 400u}) {
    const LaserScan2D ref = toLaserScan(scans[i]);
    const LaserScan2D moving = movedBy(ref, truth);
    icp_failures += icpRecovers(ref, moving, Pose2D(), truth) ? 0 : 1;
    CorrelativeResult c;
    ASSERT_TRUE(CorrelativeMatcher().match(ref, moving, Pose2D(), &c).ok());
    EXPECT_TRUE(c.matched) << "scan " << i << " score " << c.score << " ambiguity " << c.ambiguity;
    EXPECT_LT(translationDistance(c.transform, truth), 0.08) << "scan " << i;
    EXPECT_LT(angleDistance(c.transform, truth), 0.02) << "scan " << i;
    const IcpResult r = refine(ref, moving, c.transform);
    EXPECT_TRUE(r.accepted) << r.reason;
    EXPECT_NEAR(r.transform.x, truth.x, 2e-3) << "scan " << i;
    EXPECT_NEAR(r.transform.y, truth.y, 2e-3) << "scan " << i;
    EXPECT_NEAR(r.transform.theta, truth.theta, 1e-3) << "scan " << i;
  }
  EXPECT_GE(icp_failures, 3);  // of 5 (3 measured: scans 10, 250, 330)
}

// Two different real scans two steps apart, from a guess 0.8 m / 15 deg off the corrected poses'
// relative pose. The reference answer is ICP started at the corrected relative pose (the corrected
// poses themselves are a few cm off). ACES is mostly corridors: along one the search cannot tell
// where it is, and the ambiguity test must refuse those pairs rather than return a wrong pose.
TEST(CorrelativeMatcher, RegistersDifferentRealScansFromAFarGuessOrRefuses) {
  const auto& scans = acesScans();
  const Pose2D offset(-0.55, 0.58, -15.0 * M_PI / 180.0);
  int recovered = 0, wrong = 0, tried = 0;
  for (size_t i = 20; i + 2 < scans.size(); i += 37, ++tried) {
    const LaserScan2D ref = toLaserScan(scans[i]), moving = toLaserScan(scans[i + 2]);
    const Pose2D truth = scans[i].pose.inverse() * scans[i + 2].pose;
    const IcpResult reference = refine(ref, moving, truth);
    ASSERT_TRUE(reference.accepted) << "pair " << i;
    const Pose2D guess = truth * offset;
    CorrelativeResult c;
    ASSERT_TRUE(CorrelativeMatcher().match(ref, moving, guess, &c).ok());
    if (!c.matched) continue;
    const IcpResult r = refine(ref, moving, c.transform);
    if (!r.accepted) continue;
    const double e = translationDistance(r.transform, reference.transform);
    wrong += e > 0.15;
    recovered += e < 0.02 && angleDistance(r.transform, reference.transform) < 0.01;
  }
  EXPECT_EQ(tried, 12);
  EXPECT_EQ(wrong, 0);        // 4 pairs along corridors give a wrong peak 1.1-1.5 m away: refused
  EXPECT_GE(recovered, 5);    // 6 measured. Plain ICP from the same guesses finds 8 of these 12:
                              // proximity detection runs the search only when ICP is not accepted.
}

TEST(CorrelativeMatcher, BadInputIsAnErrorNotACrash) {
  LaserScan2D a, b;
  CorrelativeResult r;
  EXPECT_FALSE(CorrelativeMatcher().match(a, b, Pose2D(), &r).ok());  // empty
  a.points.emplace_back(1.f, 0.f);
  b.points.emplace_back(NAN, 0.f);
  EXPECT_FALSE(CorrelativeMatcher().match(a, b, Pose2D(), &r).ok());
  b.points[0] = Eigen::Vector2f(1.f, 0.f);
  EXPECT_FALSE(CorrelativeMatcher().match(a, b, Pose2D(NAN, 0, 0), &r).ok());
  CorrelativeConfig c;
  c.resolution = 0.0;
  EXPECT_FALSE(CorrelativeMatcher(c).match(a, b, Pose2D(), &r).ok());
  c = CorrelativeConfig();
  c.mode = 3;
  EXPECT_FALSE(c.validate().ok());
}
