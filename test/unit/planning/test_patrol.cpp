// PatrolSequencer's list replacement and checkWaypoints (the Patrol nodelet's set_waypoints check).
#include <gtest/gtest.h>

#include "splam_mm/core/planning/patrol.h"

using namespace splam_mm::core;

namespace {

PatrolWaypoint byId(NodeId id) {
  PatrolWaypoint w;
  w.id = id;
  return w;
}

PatrolWaypoint byLabel(const std::string& label) {
  PatrolWaypoint w;
  w.label = label;
  return w;
}

// Nodes 3 ("wp1"), 7 (no label) and 12 ("wp2"), as a global map (WM + LTM) would hold them.
GraphSnapshot threeNodes() {
  GraphSnapshot g;
  for (NodeId id : {3, 7, 12}) {
    GraphNode n;
    n.id = id;
    n.label = id == 3 ? "wp1" : id == 12 ? "wp2" : "";
    g.nodes[id] = n;
  }
  return g;
}

}  // namespace

TEST(CheckWaypoints, KnownIdsAndLabelsPass) {
  const GraphSnapshot map = threeNodes();
  EXPECT_TRUE(checkWaypoints({byId(3), byId(7), byLabel("wp2"), byLabel("wp1")}, map).ok());
  EXPECT_TRUE(checkWaypoints({}, map).ok());
}

TEST(CheckWaypoints, UnknownIdIsNamed) {
  const Status s = checkWaypoints({byId(3), byId(99)}, threeNodes());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("waypoint 1"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("99"), std::string::npos) << s.message();
}

TEST(CheckWaypoints, UnknownLabelIsNamed) {
  const Status s = checkWaypoints({byLabel("kitchen"), byLabel("wp1")}, threeNodes());
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kNotFound);
  EXPECT_NE(s.message().find("waypoint 0"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("kitchen"), std::string::npos) << s.message();
}

TEST(CheckWaypoints, EmptyWaypointAndEmptyMapRefused) {
  EXPECT_EQ(checkWaypoints({PatrolWaypoint()}, threeNodes()).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(checkWaypoints({byId(3)}, GraphSnapshot()).code(), StatusCode::kNotFound);
}

TEST(PatrolSequencer, NewListResetsCountersRefusedListKeepsThem) {
  PatrolSequencer p;
  ASSERT_TRUE(p.setWaypoints({byId(3), byLabel("wp2")}).ok());
  ASSERT_TRUE(p.start().ok());
  p.onResult(true);   // 3 reached
  p.onResult(false);  // wp2 failed: one cycle
  p.onResult(false);  // 3 failed
  ASSERT_EQ(p.counters().cycles, 1);
  ASSERT_EQ(p.counters().failures, 2);
  EXPECT_FALSE(p.setWaypoints({}).ok());  // refused: nothing changes
  EXPECT_EQ(p.counters().failures, 2);
  EXPECT_EQ(p.currentIndex(), 1);
  EXPECT_EQ(p.waypoints().size(), 2u);
  ASSERT_TRUE(p.setWaypoints({byLabel("wp1")}).ok());
  EXPECT_EQ(p.counters().cycles, 0);
  EXPECT_EQ(p.counters().successes, 0);
  EXPECT_EQ(p.counters().failures, 0);
  EXPECT_EQ(p.currentIndex(), 0);
  EXPECT_EQ(p.current().label, "wp1");
  EXPECT_TRUE(p.active());  // replacing the list does not stop the patrol by itself
}
