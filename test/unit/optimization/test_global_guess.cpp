// assembleGlobalPoses: LTM nodes are placed by their stored map poses where both ends of an edge
// have one (same map id), by link measurements elsewhere. Expected poses are worked out by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "splam_mm/core/optimization/global_guess.h"

namespace splam_mm {
namespace core {
namespace {

GraphNode node(NodeId id, MapId map, bool has_map_pose, const Pose2D& map_pose = Pose2D()) {
  GraphNode n;
  n.id = id;
  n.map_id = map;
  n.has_map_pose = has_map_pose;
  n.map_pose = map_pose;
  return n;
}

void expectPose(const Pose2D& p, double x, double y, double theta) {
  EXPECT_NEAR(p.x, x, 1e-6);
  EXPECT_NEAR(p.y, y, 1e-6);
  EXPECT_NEAR(p.theta, theta, 1e-9);
}

// Nodes 1..4 in LTM stored on a straight line 1 m apart (the local map had corrected them); their
// neighbor links say 1 m and a 0.1 rad turn each (drifting odometry). Node 5 is the known one.
GraphSnapshot straightCorridor() {
  GraphSnapshot g;
  for (NodeId i = 1; i <= 4; ++i) g.nodes[i] = node(i, 1, true, Pose2D(i - 1.0, 0.0, 0.0));
  g.nodes[5] = node(5, 1, false);
  for (NodeId i = 1; i <= 4; ++i) g.links.emplace_back(i, i + 1, LinkType::kNeighbor, Pose2D(1.0, 0.0, 0.1));
  return g;
}

TEST(GlobalGuess, LtmNodesFollowTheirStoredPosesNotTheChainedLinks) {
  const GraphSnapshot g = straightCorridor();
  GlobalGuessStats st;
  const auto p = assembleGlobalPoses(g, {{5, Pose2D(10.0, 0.0, 0.0)}}, &st);
  ASSERT_EQ(p.size(), 5u);
  // 4 from the known 5 by the link 4->5 inverted: (-cos 0.1, sin 0.1, -0.1) from (10, 0, 0).
  expectPose(p.at(4), 10.0 - std::cos(0.1), std::sin(0.1), -0.1);
  // 3, 2, 1 continue straight back along 4's heading, 1 m per node, as stored.
  const double c = std::cos(-0.1), s = std::sin(-0.1);
  for (NodeId i = 3; i >= 1; --i) {
    const double d = 4.0 - i;
    expectPose(p.at(i), p.at(4).x - d * c, p.at(4).y - d * s, -0.1);
  }
  EXPECT_EQ(st.known, 1u);
  EXPECT_EQ(st.from_links, 1u);
  EXPECT_EQ(st.from_map_poses, 3u);
  EXPECT_EQ(st.unreached, 0u);
}

TEST(GlobalGuess, OtherMapsAndNodesWithoutStoredPosesUseLinks) {
  GraphSnapshot g = straightCorridor();
  g.nodes[2].map_id = 2;         // 2 stored in another session's frame: 3->2 and 2->1 by links
  g.nodes[1].has_map_pose = false;
  const auto p = assembleGlobalPoses(g, {{5, Pose2D(0.0, 0.0, 0.0)}});
  // Each link step undone from 5: pose_{i} = pose_{i+1} * (1, 0, 0.1)^-1, except 4->3 (stored).
  Pose2D step_back = Pose2D(1.0, 0.0, 0.1).inverse();
  const Pose2D p4 = step_back;
  expectPose(p.at(4), p4.x, p4.y, p4.theta);
  const Pose2D p3 = p4 * Pose2D(-1.0, 0.0, 0.0);
  expectPose(p.at(3), p3.x, p3.y, p3.theta);
  const Pose2D p2 = p3 * step_back, p1 = p2 * step_back;
  expectPose(p.at(2), p2.x, p2.y, p2.theta);
  expectPose(p.at(1), p1.x, p1.y, p1.theta);
  EXPECT_NEAR(p.at(1).theta, -0.3, 1e-9);  // three link turns, one stored (straight) step
}

TEST(GlobalGuess, KnownNodesKeepTheirPosesAndUnconnectedOnesGetNone) {
  GraphSnapshot g = straightCorridor();
  g.nodes[9] = node(9, 3, true, Pose2D(50, 50, 0));  // no link: another, disconnected map
  GlobalGuessStats st;
  const auto p = assembleGlobalPoses(g, {{5, Pose2D(1, 2, 0.5)}, {4, Pose2D(7, 7, 7 - 2 * M_PI)}, {42, Pose2D()}},
                                     &st);
  expectPose(p.at(5), 1, 2, 0.5);
  expectPose(p.at(4), 7, 7, 7 - 2 * M_PI);
  EXPECT_EQ(p.count(9), 0u);
  EXPECT_EQ(p.count(42), 0u);  // known but not in the graph
  EXPECT_EQ(st.known, 2u);
  EXPECT_EQ(st.unreached, 1u);
}

TEST(GlobalGuess, WithoutKnownNodesTheNewestSeedsAtItsStoredPose) {
  GraphSnapshot g = straightCorridor();
  g.nodes[5].has_map_pose = true;
  g.nodes[5].map_pose = Pose2D(4.0, 0.0, 0.0);
  const auto p = assembleGlobalPoses(g, {});
  ASSERT_EQ(p.size(), 5u);
  expectPose(p.at(5), 4.0, 0.0, 0.0);
  // 5 is not "known" (it is the seed), so 5->4 also uses the stored poses: the stored line.
  for (NodeId i = 1; i <= 4; ++i) expectPose(p.at(i), i - 1.0, 0.0, 0.0);
  EXPECT_TRUE(assembleGlobalPoses(GraphSnapshot(), {}).empty());
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
