// The map frame of the local optimization (src/core/engine/map_frame.h, issue 16): a correction
// moves the robot, not the map, and a session's first loop closure to an older map brings the
// session into that map's frame.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include "engine/map_frame.h"

namespace splam_mm {
namespace core {
namespace {

void expectNear(const Pose2D& a, const Pose2D& b, const char* what) {
  EXPECT_NEAR(a.x, b.x, 1e-9) << what;
  EXPECT_NEAR(a.y, b.y, 1e-9) << what;
  EXPECT_NEAR(normalizeAngle(a.theta - b.theta), 0.0, 1e-9) << what;
}

// A loop closure corrects the robot's drift: the optimizer, holding the newest node (4) fixed,
// returns every older node shifted by the correction's inverse. Expressed in the stable frame
// the old nodes stay where they were and the newest node moves by the correction.
TEST(MapFrame, ACorrectionMovesTheNewestNodeNotTheMap) {
  const Pose2D drift(0.8, -0.3, 0.1);  // what the loop closure found the robot's estimate off by
  std::map<NodeId, FrameNode> nodes;
  std::map<NodeId, Pose2D> result;
  for (NodeId id = 1; id <= 3; ++id) {
    const Pose2D before(1.0 * id, 0.2 * id, 0.05 * id);
    nodes[id] = FrameNode{0, true, before};
    result[id] = drift * before;  // the newest node fixed: the past moves by the drift
  }
  const Pose2D newest_before(4.0, 0.8, 0.2);
  nodes[4] = FrameNode{0, true, newest_before};
  result[4] = newest_before;
  const Pose2D f = stableMapFrame(result, nodes, {1, 2, 3}, 4);
  for (NodeId id = 1; id <= 3; ++id) expectNear(f * result[id], nodes[id].map_pose, "an old node keeps its pose");
  expectNear(f * result[4], drift.inverse() * newest_before, "the newest node takes the correction");
}

// Session 2 (map 1) closes its first loop to session 1 (map 0): node 7 of map 0 comes back from
// LTM with its stored pose, the optimizer places it relative to session 2's nodes. The result goes
// into map 0's frame: node 7 at its stored pose, session 2's nodes with it, rigidly.
TEST(MapFrame, AFirstClosureToAnOlderMapBringsTheSessionIntoItsFrame) {
  const Pose2D stored7(10.0, 5.0, 1.0);
  std::map<NodeId, FrameNode> nodes;
  std::map<NodeId, Pose2D> result;
  nodes[7] = FrameNode{0, true, stored7};
  result[7] = Pose2D(0.5, 0.5, 0.3);  // in session 2's frame
  for (NodeId id = 100; id <= 102; ++id) {
    nodes[id] = FrameNode{1, true, Pose2D(0.1 * id, 0.0, 0.0)};
    result[id] = Pose2D(0.01 * id, 0.3, 0.1);
  }
  const Pose2D f = stableMapFrame(result, nodes, {100, 101}, 102);
  expectNear(f * result[7], stored7, "the older map's node at its stored pose");
  const Pose2D rel = result[7].inverse() * result[101];
  expectNear((f * result[7]).inverse() * (f * result[101]), rel, "session 2 moves rigidly with it");
}

// Within a map, the node that anchors the frame is the oldest one of the last optimization, not
// an older one just back from LTM (which takes the optimized pose instead).
TEST(MapFrame, TheOldestNodeOfTheLastOptimizationAnchorsItsMap) {
  std::map<NodeId, FrameNode> nodes;
  std::map<NodeId, Pose2D> result;
  nodes[2] = FrameNode{0, true, Pose2D(3.0, 3.0, 0.0)};  // back from LTM
  nodes[5] = FrameNode{0, true, Pose2D(1.0, 0.0, 0.5)};  // optimized last time
  nodes[6] = FrameNode{0, true, Pose2D(2.0, 0.0, 0.5)};
  result[2] = Pose2D(2.9, 3.1, 0.0);
  result[5] = Pose2D(1.2, 0.1, 0.4);
  result[6] = Pose2D(2.1, 0.2, 0.4);
  const Pose2D f = stableMapFrame(result, nodes, {5}, 6);
  expectNear(f * result[5], nodes[5].map_pose, "node 5 anchors");
}

TEST(MapFrame, IdentityWithoutAnAnchor) {
  std::map<NodeId, FrameNode> nodes;
  std::map<NodeId, Pose2D> result;
  nodes[1] = FrameNode{0, false, Pose2D()};  // never stored with a map pose
  nodes[2] = FrameNode{0, true, Pose2D(5.0, 5.0, 1.0)};  // the newest never anchors
  result[1] = Pose2D(1.0, 1.0, 0.0);
  result[2] = Pose2D(2.0, 1.0, 0.0);
  expectNear(stableMapFrame(result, nodes, {1}, 2), Pose2D(), "identity");
  expectNear(stableMapFrame({}, {}, {}, 2), Pose2D(), "empty result");
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
