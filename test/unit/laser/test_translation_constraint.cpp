// Icp2D's translation constraint (the weakest translation direction of the point-to-line normal
// matrix) and proximity detection's ambiguity verification of poorly constrained ICP results, on
// synthetic geometry (known answer) and on real ACES scans: scans 31 and 315 are straight corridors
// along the robot's x axis (walls at y ~ +-1 m, plotted), scans 10 and 136 rooms / junctions.
#include <gtest/gtest.h>

#include <cmath>

#include "laser/laser_test_util.h"
#include "splam_mm/core/laser/icp2d.h"
#include "splam_mm/core/laser/proximity_detection.h"

using namespace splam_mm::core;

namespace {

using test::acesScans;
using test::movedBy;

LaserScan2D wallPoints(const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& walls) {
  LaserScan2D s;
  for (const auto& w : walls) {
    const int n = static_cast<int>(std::ceil((w.second - w.first).norm() / 0.05));
    for (int i = 0; i <= n; ++i) s.points.push_back((w.first + (w.second - w.first) * i / n).cast<float>());
  }
  return s;
}

double constraintOf(const LaserScan2D& ref, const LaserScan2D& moving, const Pose2D& guess) {
  IcpResult r;
  EXPECT_TRUE(Icp2D().align(ref, moving, guess, &r).ok());
  EXPECT_TRUE(r.accepted) << r.reason;
  return r.translation_constraint;
}

// The proximity ICP as the CARMEN profile sets it (docs/evaluation.md, "Offline replay"), correlative search off.
ProximityConfig carmenProximity() {
  ProximityConfig c;
  c.close_radius = 4.0;  // the gate of the test pairs (the profile: 2.0)
  c.icp.correspondence_ratio = 0.5;
  c.icp.initial_correspondence_distance = 3.0;
  c.icp.max_translation = 2.5;
  c.correlative.mode = 0;
  return c;
}

// Proximity detection of real scan j (new node 2) against real scan i (old node 1) at the corrected
// poses, the graph's guess for node 2 moved by `offset` in its own frame. Returns the result and the
// link's error against `reference` (pose of node 1 in node 2's frame), or -1 without a link.
double proximityError(size_t i, size_t j, const Pose2D& offset, const ProximityConfig& c, ProximityResult* r) {
  const auto& scans = acesScans();
  const LaserScan2D old_scan = toLaserScan(scans[i]);
  ProximityInput in;
  in.poses[1] = scans[i].pose;
  in.new_id = 2;
  in.new_pose = scans[j].pose * offset;
  in.new_scan = toLaserScan(scans[j]);
  const ScanProvider provider = [&](NodeId id) { return id == 1 ? &old_scan : nullptr; };
  EXPECT_TRUE(detectProximity(in, c, provider, nullptr, r).ok());
  if (r->links.size() != 1) return -1.0;
  // Reference: ICP started at the corrected relative pose (the corrected poses are a few cm off).
  IcpResult ref;
  EXPECT_TRUE(Icp2D().align(old_scan, in.new_scan, scans[i].pose.inverse() * scans[j].pose, &ref).ok());
  return translationDistance(r->links[0].transform, ref.transform.inverse());
}

}  // namespace

TEST(TranslationConstraint, ParallelWallsAreUnconstrainedASquareRoomIsIsotropic) {
  using V = Eigen::Vector2d;
  const LaserScan2D corridor = wallPoints({{V(-6, -1), V(6, -1)}, {V(-6, 1), V(6, 1)}});
  const LaserScan2D square = wallPoints({{V(-3, -3), V(3, -3)}, {V(3, -3), V(3, 3)}, {V(3, 3), V(-3, 3)},
                                         {V(-3, 3), V(-3, -3)}});
  const Pose2D small(0.02, 0.01, 0.005);
  // Every corridor normal is +-y: no information along x (only the wall ends' points give some).
  EXPECT_LT(constraintOf(corridor, movedBy(corridor, small), Pose2D()), 0.01);
  // As many normals along x as along y: eigenvalues equal, half the trace each.
  EXPECT_NEAR(constraintOf(square, movedBy(square, small), Pose2D()), 0.5, 0.02);
}

TEST(TranslationConstraint, FlagsRealCorridorPairsNotRoomPairs) {
  const auto& scans = acesScans();
  ASSERT_GT(scans.size(), 320u);
  const double threshold = ProximityConfig().verify_max_translation_constraint;
  for (size_t i : {31u, 315u}) {  // measured 0.008, 0.006
    const Pose2D truth = scans[i].pose.inverse() * scans[i + 1].pose;
    EXPECT_LT(constraintOf(toLaserScan(scans[i]), toLaserScan(scans[i + 1]), truth), 0.05) << "corridor " << i;
  }
  for (size_t i : {10u, 136u}) {  // measured 0.49, 0.45
    const Pose2D truth = scans[i].pose.inverse() * scans[i + 1].pose;
    EXPECT_GT(constraintOf(toLaserScan(scans[i]), toLaserScan(scans[i + 1]), truth), threshold) << "room " << i;
  }
}

// Along a corridor a guess 0.8 / 1.2 m off along it leaves plain ICP at a wrong pose that it accepts
// (measured 0.25 / 0.52 m from the reference, after moving 0.5-0.7 m); the verification refuses it.
TEST(ProximityVerification, RefusesTheWrongCorridorLinkThatPlainIcpAccepts) {
  for (double dx : {0.8, 1.2}) {
    ProximityConfig c = carmenProximity();
    c.verify_max_translation_constraint = 0.0;  // verification off: the link before this change
    ProximityResult plain;
    EXPECT_GT(proximityError(31, 33, Pose2D(dx, 0, 0), c, &plain), 0.2) << "offset " << dx;
    EXPECT_EQ(plain.ambiguous, 0);
    c.verify_max_translation_constraint = ProximityConfig().verify_max_translation_constraint;
    ProximityResult r;
    EXPECT_EQ(proximityError(31, 33, Pose2D(dx, 0, 0), c, &r), -1.0) << "offset " << dx;
    EXPECT_EQ(r.ambiguous, 1);
    ASSERT_EQ(r.rejections.size(), 1u);
    EXPECT_NE(r.rejections[0].find("ambiguous"), std::string::npos) << r.rejections[0];
  }
}

// A corridor ICP that stays within the ambiguity radius of the guess is kept without a search: the
// scans cannot move the guess along the corridor, and the across-corridor / rotation part is right.
TEST(ProximityVerification, KeepsACorridorLinkThatStaysAtTheGuess) {
  for (double dx : {0.0, 0.1}) {
    ProximityResult r;
    const double e = proximityError(31, 33, Pose2D(dx, 0, 0), carmenProximity(), &r);
    EXPECT_GE(e, 0.0) << "offset " << dx << ": " << (r.rejections.empty() ? "" : r.rejections[0]);
    EXPECT_LT(e, dx + 0.05) << "offset " << dx;
    EXPECT_EQ(r.ambiguous, 0);
  }
}

// In rooms / junctions the same guesses are corrected exactly and kept, also when the verification
// runs whatever the constraint (threshold 1).
TEST(ProximityVerification, KeepsCorrectRoomLinks) {
  for (auto ij : std::vector<std::pair<size_t, size_t>>{{10, 12}, {136, 138}}) {
    for (double threshold : {ProximityConfig().verify_max_translation_constraint, 1.0}) {
      for (double dx : {0.4, 0.8, 1.2}) {
        ProximityConfig c = carmenProximity();
        c.verify_max_translation_constraint = threshold;
        ProximityResult r;
        const double e = proximityError(ij.first, ij.second, Pose2D(dx, 0, 0), c, &r);
        EXPECT_GE(e, 0.0) << ij.first << " offset " << dx << ": " << (r.rejections.empty() ? "" : r.rejections[0]);
        EXPECT_LT(e, 0.02) << ij.first << " offset " << dx;
        EXPECT_EQ(r.ambiguous, 0);
      }
    }
  }
}

TEST(ProximityVerification, BadVerifyParametersAreRefused) {
  ProximityConfig c;
  c.verify_max_translation_constraint = -0.1;
  EXPECT_FALSE(c.validate().ok());
  c = ProximityConfig();
  c.verify_window_translation = 0.0;
  EXPECT_FALSE(c.validate().ok());
  c = ProximityConfig();
  c.verify_window_rotation = NAN;
  EXPECT_FALSE(c.validate().ok());
}
