#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <queue>
#include <random>
#include <vector>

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

namespace {

// Laps of a 12 m x 6 m loop, each lap a lane offset sideways (0.15 m per lap), odd laps driven the
// other way round, a node every 0.4 m with heading noise; proximity links between nodes of
// different lanes within 0.6 m (a random two thirds of them), and a few nodes repeated within
// planner/min_segment_length (short segments). A patrol's graph in miniature: parallel lanes,
// many near-equal paths.
LoopMap laneMap(unsigned seed) {
  LoopMap m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 0.05);
  const int laps = 6, per_lap = 90;  // 36 m of loop
  NodeId id = 0;
  for (int lap = 0; lap < laps; ++lap) {
    const double off = 0.15 * lap;
    for (int k = 0; k < per_lap; ++k) {
      double s = 0.4 * (lap % 2 == 0 ? k : per_lap - 1 - k);
      Pose2D p = s < 12 ? Pose2D(s, off, 0) : s < 18 ? Pose2D(12 - off, s - 12, M_PI / 2)
               : s < 30 ? Pose2D(30 - s, 6 - off, M_PI) : Pose2D(off, 36 - s, -M_PI / 2);
      if (lap % 2 == 1) p.theta = normalizeAngle(p.theta + M_PI);
      p.theta = normalizeAngle(p.theta + n(rng));
      const int copies = u(rng) < 0.05 ? 2 : 1;
      for (int c = 0; c < copies; ++c) {
        GraphNode node;
        node.id = ++id;
        node.map_id = 1;
        m.graph.nodes[id] = node;
        m.poses[id] = Pose2D(p.x + 0.01 * c, p.y, p.theta);
        if (k > 0 || c > 0) {
          m.graph.links.emplace_back(id - 1, id, LinkType::kNeighbor, m.poses[id - 1].inverse() * m.poses[id]);
        }
      }
    }
  }
  for (NodeId a = 1; a <= id; ++a) {
    for (NodeId b = a + 1; b <= id; ++b) {
      const Pose2D& pa = m.poses[a];
      const Pose2D& pb = m.poses[b];
      if (b - a > 3 && std::hypot(pa.x - pb.x, pa.y - pb.y) < 0.6 && u(rng) < 0.67) {
        m.graph.links.emplace_back(b, a, LinkType::kProximity, pb.inverse() * pa);
      }
    }
  }
  return m;
}

double wrappedTurn(double a, double b) { return std::fabs(std::remainder(a - b, 2.0 * M_PI)); }

// The planner's cost model searched without its pruning (no heuristic, no dominance test): Dijkstra
// over directed link traversals, the U-turn back to the previous node excluded. Returns the
// optimal cost to the goal (infinity if unreachable).
double referenceCost(const LoopMap& m, const TopologicalPlannerConfig& c, NodeId start, NodeId goal, double heading0) {
  struct Arc {
    NodeId from, to;
    double heading, base;  // heading NaN: a short segment
  };
  std::vector<Arc> arcs;
  for (const Link& l : m.graph.links) {
    const Pose2D &a = m.poses.at(l.from), &b = m.poses.at(l.to);
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const bool shortseg = len < c.min_segment_length;
    const double h = shortseg ? NAN : std::atan2(b.y - a.y, b.x - a.x);
    arcs.push_back({l.from, l.to, h, c.distance_weight * len});
    arcs.push_back({l.to, l.from, shortseg ? NAN : normalizeAngle(h + M_PI),
                    c.distance_weight * len + (l.type == LinkType::kNeighbor ? c.reverse_penalty : 0.0)});
  }
  std::map<NodeId, std::vector<size_t>> out;
  for (size_t i = 0; i < arcs.size(); ++i) out[arcs[i].from].push_back(i);
  // state: arc index (arrived through it); cost and heading on arrival; previous node
  std::vector<double> cost(arcs.size(), INFINITY), heading(arcs.size(), 0.0);
  std::vector<NodeId> back(arcs.size(), kNoNode);
  using Item = std::pair<double, size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  auto relax = [&](NodeId node, double c0, double h0, NodeId prev) {
    for (size_t i : out[node]) {
      if (arcs[i].to == prev) continue;
      const double h = std::isnan(arcs[i].heading) ? h0 : arcs[i].heading;
      const double cc = c0 + arcs[i].base + wrappedTurn(h, h0);
      if (cc < cost[i]) {
        cost[i] = cc, heading[i] = h, back[i] = node;
        open.push({cc, i});
      }
    }
  };
  relax(start, 0.0, heading0, kNoNode);
  std::vector<char> done(arcs.size(), 0);
  while (!open.empty()) {
    const auto [c0, i] = open.top();
    open.pop();
    if (done[i]) continue;
    done[i] = 1;
    if (arcs[i].to == goal) return c0;
    relax(arcs[i].to, c0, heading[i], arcs[i].from);
  }
  return INFINITY;
}

}  // namespace

// The planner's pruning (A* heuristic, dominance of settled states, float queue keys) keeps the
// optimum: on lane graphs, its path's cost equals an unpruned search's over 40 random queries
// (random start headings).
TEST(TopologicalPlanner, PrunedSearchFindsTheOptimumOnLaneGraphs) {
  TopologicalPlannerConfig config;
  size_t queries = 0;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const LoopMap m = laneMap(seed);
    std::mt19937 rng(100 + seed);
    std::uniform_int_distribution<NodeId> pick(1, m.graph.nodes.rbegin()->first);
    std::uniform_real_distribution<double> angle(-M_PI, M_PI);
    for (int q = 0; q < 10; ++q, ++queries) {
      const NodeId s = pick(rng), t = pick(rng);
      const double h0 = angle(rng);
      TopologicalPath path;
      ASSERT_TRUE(TopologicalPlanner(config).plan(m.graph, m.poses, s, {t, ""}, &path, h0).ok());
      const double want = referenceCost(m, config, s, t, h0);
      ASSERT_TRUE(std::isfinite(want));
      EXPECT_NEAR(path.cost, want, 1e-6 * std::max(1.0, want)) << "seed " << seed << " " << s << " -> " << t;
      ASSERT_EQ(path.ids.front(), s);
      ASSERT_EQ(path.ids.back(), t);
    }
  }
  EXPECT_EQ(queries, 40u);
}
