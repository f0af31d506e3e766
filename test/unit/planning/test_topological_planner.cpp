#include <gtest/gtest.h>

#include <cmath>

#include "splam_mm/core/planning/topological_planner.h"

using namespace splam_mm::core;

namespace {

// A loop mapped counterclockwise (each neighbor link in the direction the robot drove):
//
//   7 (0,4) <--- 6 (2,4) <--- 5 (4,4)
//   |                          ^
//   v                          |
//   8 (0,2)                    4 (4,2)
//   |  loop closure 8-1        ^
//   v                          |
//   1 (0,0) ---> 2 (2,0) ---> 3 (4,0)
//
// Orientations: the driving direction when the node was created (1,2,3: east; 4,5: north;
// 6,7: west; 8: south).
struct LoopMap {
  GraphSnapshot graph;
  std::map<NodeId, Pose2D> poses;
};

LoopMap loopMap() {
  LoopMap m;
  const double e = 0, n = M_PI / 2, w = M_PI, s = -M_PI / 2;
  const std::map<NodeId, Pose2D> p = {{1, {0, 0, e}}, {2, {2, 0, e}}, {3, {4, 0, e}}, {4, {4, 2, n}},
                                      {5, {4, 4, n}}, {6, {2, 4, w}}, {7, {0, 4, w}}, {8, {0, 2, s}}};
  for (const auto& kv : p) {
    GraphNode node;
    node.id = kv.first;
    node.map_id = 1;
    node.pose = kv.second;
    m.graph.nodes[kv.first] = node;
  }
  for (NodeId i = 1; i < 8; ++i) {
    m.graph.links.emplace_back(i, i + 1, LinkType::kNeighbor, p.at(i).inverse() * p.at(i + 1));
  }
  m.graph.links.emplace_back(8, 1, LinkType::kLoopClosure, p.at(8).inverse() * p.at(1));
  m.poses = p;
  return m;
}

}  // namespace

TEST(TopologicalPlanner, PrefersTheMappedDirectionOverTheShorterPath) {
  const LoopMap m = loopMap();
  TopologicalPath path;
  ASSERT_TRUE(TopologicalPlanner().plan(m.graph, m.poses, 3, {1, ""}, &path).ok());
  // Backwards through 2 (4 m): turn around at 3 (pi) + two reversed neighbor links (2 pi) + 0.04.
  // Around the loop (12 m): three left turns of pi/2 + 0.12 -> cheaper.
  EXPECT_EQ(path.ids, (std::vector<NodeId>{3, 4, 5, 6, 7, 8, 1}));
  EXPECT_NEAR(path.cost, 1.5 * M_PI + 0.12, 1e-6);
  EXPECT_EQ(path.reverse_links, 0u);
  ASSERT_EQ(path.poses.size(), path.ids.size());
  EXPECT_DOUBLE_EQ(path.poses[1].y, 2.0);
}

TEST(TopologicalPlanner, WithoutReversePenaltyFewestTurnsWins) {
  const LoopMap m = loopMap();
  TopologicalPlannerConfig config;
  config.reverse_penalty = 0.0;
  TopologicalPath path;
  ASSERT_TRUE(TopologicalPlanner(config).plan(m.graph, m.poses, 3, {1, ""}, &path).ok());
  // Backwards: pi + 0.04 against 1.5 pi + 0.12 around.
  EXPECT_EQ(path.ids, (std::vector<NodeId>{3, 2, 1}));
  EXPECT_NEAR(path.cost, M_PI + 0.04, 1e-6);
  EXPECT_EQ(path.reverse_links, 2u);
}

TEST(TopologicalPlanner, StartHeadingCountsAsTheFirstTurn) {
  const LoopMap m = loopMap();
  TopologicalPlannerConfig config;
  config.reverse_penalty = 1.5;
  TopologicalPath path;
  // Around the loop: the first turn is pi/2 facing east or west, so 1.5 pi + 0.12 either way.
  // Backwards: facing east pi + 2 * 1.5 + 0.04 (worse); facing west 0 + 3 + 0.04 (better).
  ASSERT_TRUE(TopologicalPlanner(config).plan(m.graph, m.poses, 3, {1, ""}, &path, 0.0).ok());
  EXPECT_EQ(path.ids, (std::vector<NodeId>{3, 4, 5, 6, 7, 8, 1}));
  EXPECT_NEAR(path.cost, 1.5 * M_PI + 0.12, 1e-6);
  ASSERT_TRUE(TopologicalPlanner(config).plan(m.graph, m.poses, 3, {1, ""}, &path, M_PI).ok());
  EXPECT_EQ(path.ids, (std::vector<NodeId>{3, 2, 1}));
  EXPECT_NEAR(path.cost, 3.04, 1e-6);
}

TEST(TopologicalPlanner, GoalByLabel) {
  LoopMap m = loopMap();
  m.graph.nodes[5].label = "kitchen";
  TopologicalPath path;
  ASSERT_TRUE(TopologicalPlanner().plan(m.graph, m.poses, 3, {kNoNode, "kitchen"}, &path).ok());
  EXPECT_EQ(path.ids, (std::vector<NodeId>{3, 4, 5}));
  EXPECT_NEAR(path.cost, M_PI / 2 + 0.04, 1e-6);
  NodeId id = kNoNode;
  m.graph.nodes[7].label = "kitchen";  // two nodes with one label: the most recent
  ASSERT_TRUE(resolveGoal(m.graph, {kNoNode, "kitchen"}, &id).ok());
  EXPECT_EQ(id, 7);
}

TEST(TopologicalPlanner, StartIsGoal) {
  const LoopMap m = loopMap();
  TopologicalPath path;
  ASSERT_TRUE(TopologicalPlanner().plan(m.graph, m.poses, 4, {4, ""}, &path).ok());
  EXPECT_EQ(path.ids, (std::vector<NodeId>{4}));
  EXPECT_EQ(path.cost, 0.0);
}

TEST(TopologicalPlanner, FailuresGiveAStatus) {
  LoopMap m = loopMap();
  TopologicalPlanner planner;
  TopologicalPath path;
  EXPECT_EQ(planner.plan(m.graph, m.poses, 3, {42, ""}, &path).code(), StatusCode::kNotFound);
  EXPECT_EQ(planner.plan(m.graph, m.poses, 3, {kNoNode, "nowhere"}, &path).code(), StatusCode::kNotFound);
  EXPECT_EQ(planner.plan(m.graph, m.poses, 3, {kNoNode, ""}, &path).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(planner.plan(m.graph, m.poses, 42, {1, ""}, &path).code(), StatusCode::kNotFound);
  EXPECT_EQ(planner.plan(GraphSnapshot(), {}, 3, {1, ""}, &path).code(), StatusCode::kInvalidArgument);
  // A second session not yet joined to the first.
  GraphNode other;
  other.id = 100;
  other.map_id = 2;
  m.graph.nodes[100] = other;
  m.poses[100] = Pose2D(10, 10, 0);
  const Status st = planner.plan(m.graph, m.poses, 3, {100, ""}, &path);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(st.message().find("not connected"), std::string::npos) << st.message();
  EXPECT_TRUE(path.ids.empty());
  // A goal without a finite optimized pose.
  m.poses[5] = Pose2D(std::nan(""), 0, 0);
  EXPECT_EQ(planner.plan(m.graph, m.poses, 3, {5, ""}, &path).code(), StatusCode::kInvalidArgument);
  TopologicalPlannerConfig bad;
  bad.reverse_penalty = -1;
  EXPECT_FALSE(bad.validate().ok());
  EXPECT_EQ(TopologicalPlanner(bad).plan(m.graph, m.poses, 3, {1, ""}, &path).code(),
            StatusCode::kInvalidArgument);
}
