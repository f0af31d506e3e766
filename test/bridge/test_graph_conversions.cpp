#include <gtest/gtest.h>

#include <cmath>

#include "splam_mm/bridge/graph_conversions.h"

namespace splam_mm {
namespace bridge {
namespace {

core::GraphSnapshot twoNodes() {
  core::GraphSnapshot g;
  core::GraphNode a, b;
  a.id = 1; a.map_id = 1; a.weight = 3; a.label = "dock"; a.pose = core::Pose2D(1, 2, 0.5);
  b.id = 2; b.map_id = 2; b.pose = core::Pose2D(-1, 0, -0.25);
  g.nodes = {{1, a}, {2, b}};
  Eigen::Matrix3d info;
  info << 10, 1, 2, 1, 20, 3, 2, 3, 30;
  g.links.emplace_back(1, 2, core::LinkType::kLoopClosure, core::Pose2D(0.5, -0.5, 0.1), info);
  return g;
}

TEST(GraphConversions, ToMsgCarriesEveryFieldWithUnitsAsDocumented) {
  const MapGraph msg = toMsg(twoNodes(), {{1, core::Pose2D(10, 20, 1.0)}},
                             {{1, MemoryPlace::kWm}}, 2, "map");
  EXPECT_EQ(msg.header.frame_id, "map");
  EXPECT_EQ(msg.root_id, 2);
  ASSERT_EQ(msg.nodes.size(), 2u);
  EXPECT_EQ(msg.nodes[0].label, "dock");
  EXPECT_EQ(msg.nodes[0].weight, 3);
  EXPECT_EQ(msg.nodes[0].memory, GraphNode::WM);
  EXPECT_EQ(msg.nodes[1].memory, GraphNode::LTM);        // not listed: LTM
  EXPECT_DOUBLE_EQ(msg.nodes[0].pose.x, 10.0);           // optimized pose
  EXPECT_DOUBLE_EQ(msg.nodes[0].odom_pose.x, 1.0);       // odometry pose
  EXPECT_DOUBLE_EQ(msg.nodes[1].pose.theta, -0.25);      // no optimized pose: odometry
  ASSERT_EQ(msg.links.size(), 1u);
  EXPECT_EQ(msg.links[0].type, GraphLink::LOOP_CLOSURE);
  EXPECT_DOUBLE_EQ(msg.links[0].information[1], 1.0);    // row-major
  EXPECT_DOUBLE_EQ(msg.links[0].information[5], 3.0);
  EXPECT_DOUBLE_EQ(msg.links[0].transform.y, -0.5);
}

TEST(GraphConversions, RoundTripAndBadLinksDropped) {
  MapGraph msg = toMsg(twoNodes(), {}, {}, 2, "map");
  GraphLink bad = msg.links[0];
  bad.transform.x = std::nan("");
  msg.links.push_back(bad);
  GraphLink bad_type = msg.links[0];
  bad_type.type = 42;
  msg.links.push_back(bad_type);
  size_t dropped = 0;
  const core::GraphSnapshot g = fromMsg(msg, &dropped);
  EXPECT_EQ(dropped, 2u);
  ASSERT_EQ(g.links.size(), 1u);
  EXPECT_EQ(g.links[0].type, core::LinkType::kLoopClosure);
  EXPECT_DOUBLE_EQ(g.links[0].information(2, 1), 3.0);
  EXPECT_EQ(g.nodes.at(1).label, "dock");
  EXPECT_DOUBLE_EQ(g.nodes.at(1).pose.theta, 0.5);
}

}  // namespace
}  // namespace bridge
}  // namespace splam_mm

namespace splam_mm {
namespace bridge {
namespace {

TEST(GraphConversions, MarkersColourNodesByMemoryAndLinksByType) {
  core::GraphSnapshot g = twoNodes();
  const visualization_msgs::MarkerArray m =
      toMarkers(g, {{1, core::Pose2D(1, 2, 0)}, {2, core::Pose2D(3, 4, 0)}}, {{1, MemoryPlace::kStm}}, "map");
  ASSERT_EQ(m.markers.size(), 2u);
  const auto& nodes = m.markers[0];
  const auto& links = m.markers[1];
  EXPECT_EQ(nodes.header.frame_id, "map");
  ASSERT_EQ(nodes.points.size(), 2u);
  EXPECT_DOUBLE_EQ(nodes.points[1].x, 3.0);
  EXPECT_GT(nodes.colors[0].r, nodes.colors[0].b);           // STM: orange
  EXPECT_FLOAT_EQ(nodes.colors[1].r, nodes.colors[1].g);     // LTM (not listed): grey
  ASSERT_EQ(links.points.size(), 2u);                        // one line: two points
  EXPECT_GT(links.colors[0].r, 0.8f);                        // loop closure: red
  const visualization_msgs::MarkerArray partial = toMarkers(g, {{1, core::Pose2D()}}, {}, "map");
  EXPECT_EQ(partial.markers[0].points.size(), 1u);
  EXPECT_TRUE(partial.markers[1].points.empty());            // a link needs both poses
}

}  // namespace
}  // namespace bridge
}  // namespace splam_mm
