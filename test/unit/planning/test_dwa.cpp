#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "splam_mm/core/planning/dwa.h"
#include "splam_mm/core/planning/grid_planner.h"

using namespace splam_mm::core;

namespace {

// An 8 m x 6 m room (walls on the border) with a 0.6 m box at (4, 3), 0.05 m cells.
constexpr double kBoxMinX = 3.7, kBoxMaxX = 4.3, kBoxMinY = 2.7, kBoxMaxY = 3.3;

OccupancyGrid room() {
  OccupancyGrid g;
  g.resolution = 0.05;
  g.width = 160;
  g.height = 120;
  g.cells.assign(static_cast<size_t>(g.width) * g.height, OccupancyGrid::kFree);
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const double x = (c + 0.5) * g.resolution, y = (r + 0.5) * g.resolution;
      const bool wall = c == 0 || r == 0 || c == g.width - 1 || r == g.height - 1;
      const bool box = x >= kBoxMinX && x <= kBoxMaxX && y >= kBoxMinY && y <= kBoxMaxY;
      if (wall || box) g.cells[static_cast<size_t>(r) * g.width + c] = OccupancyGrid::kOccupied;
    }
  }
  return g;
}

double distanceToBox(const Pose2D& p) {
  const double dx = std::max({kBoxMinX - p.x, 0.0, p.x - kBoxMaxX});
  const double dy = std::max({kBoxMinY - p.y, 0.0, p.y - kBoxMaxY});
  return std::hypot(dx, dy);
}

}  // namespace

TEST(Dwa, AvoidsAStaticObstacleAndReachesTheGoal) {
  // The robot is 0.3 m in radius; the costmap pads it to 0.35 m for the cell discretization.
  CostmapConfig cc;
  cc.robot_radius = 0.35;
  cc.footprint_padding = 0.0;  // the inscribed radius is robot_radius here
  cc.inflation_radius = 0.8;
  Costmap m;
  ASSERT_TRUE(buildCostmap(room(), cc, &m).ok());
  GridPlannerConfig gp;
  gp.costmap = cc;
  const Pose2D start(1.0, 3.0, 0.0), goal(7.0, 3.0, 0.0);
  GridPath path;
  ASSERT_TRUE(planGridPath(m, start, goal, gp, &path).ok());
  DwaConfig dc;
  dc.costmap = cc;
  Pose2D robot = start;
  double v = 0.0, w = 0.0, closest = 1e9;
  bool arrived = false;
  int steps = 0;
  for (; steps < 600 && !arrived; ++steps) {  // 60 s of simulated time at 10 Hz
    const Pose2D target = selectLookahead(path.poses, robot, 1.0);
    DwaCommand cmd;
    ASSERT_TRUE(computeDwaCommand(m, robot, v, w, target, dc, &cmd).ok()) << steps;
    EXPECT_LE(cmd.v, dc.max_v + 1e-12);
    EXPECT_LE(std::fabs(cmd.v - v), dc.acc_v * dc.control_period + 1e-9);
    EXPECT_LE(std::fabs(cmd.w - w), dc.acc_w * dc.control_period + 1e-9);
    arrived = cmd.arrived && translationDistance(target, goal) < 1e-9;  // the path ends at the goal
    v = cmd.v;
    w = cmd.w;
    robot = integrateUnicycle(robot, v, w, dc.control_period);
    closest = std::min(closest, distanceToBox(robot));
  }
  EXPECT_TRUE(arrived) << "stopped at " << robot.x << ", " << robot.y << " after " << steps << " steps";
  EXPECT_LE(translationDistance(robot, goal), dc.goal_tolerance + 0.05);
  EXPECT_GE(closest, 0.3);  // the footprint never touched the box
}

TEST(Dwa, RespectsTheDynamicWindow) {
  Costmap m;
  CostmapConfig cc;
  OccupancyGrid g = room();
  ASSERT_TRUE(buildCostmap(g, cc, &m).ok());
  DwaConfig dc;
  dc.costmap = cc;
  DwaCommand cmd;
  // From rest, facing the goal: accelerate by at most acc_v * period.
  ASSERT_TRUE(computeDwaCommand(m, Pose2D(1, 1.5, 0), 0.0, 0.0, Pose2D(3, 1.5, 0), dc, &cmd).ok());
  EXPECT_NEAR(cmd.v, 0.05, 1e-12);
  EXPECT_NEAR(cmd.w, 0.0, 1e-12);
  // A goal behind: turn (at most acc_w * period).
  ASSERT_TRUE(computeDwaCommand(m, Pose2D(3, 1.5, 0), 0.0, 0.0, Pose2D(1, 1.5, 0), dc, &cmd).ok());
  EXPECT_NEAR(std::fabs(cmd.w), 0.15, 1e-12);
  ASSERT_TRUE(computeDwaCommand(m, Pose2D(3, 1.5, 0), 0.0, 0.0, Pose2D(3.05, 1.5, 0), dc, &cmd).ok());
  EXPECT_TRUE(cmd.arrived);
  EXPECT_EQ(cmd.v, 0.0);
}

TEST(Dwa, FailureGivesZeroVelocity) {
  OccupancyGrid g = room();
  for (auto& c : g.cells) c = OccupancyGrid::kOccupied;
  Costmap m;
  ASSERT_TRUE(buildCostmap(g, CostmapConfig(), &m).ok());
  DwaConfig dc;
  DwaCommand cmd;
  Status st = computeDwaCommand(m, Pose2D(1, 1, 0), 0.3, 0.2, Pose2D(3, 1, 0), dc, &cmd);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_EQ(cmd.v, 0.0);
  EXPECT_EQ(cmd.w, 0.0);
  st = computeDwaCommand(m, Pose2D(std::nan(""), 1, 0), 0.3, 0.2, Pose2D(3, 1, 0), dc, &cmd);
  EXPECT_EQ(st.code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(cmd.v, 0.0);
  EXPECT_EQ(cmd.w, 0.0);
  dc.max_v = -1;
  EXPECT_FALSE(dc.validate().ok());
  EXPECT_EQ(computeDwaCommand(m, Pose2D(1, 1, 0), 0, 0, Pose2D(3, 1, 0), dc, &cmd).code(), StatusCode::kInvalidArgument);
}

TEST(Dwa, LookaheadAndUnicycle) {
  const std::vector<Pose2D> path = {{0, 0, 0}, {0.5, 0, 0}, {1.0, 0, 0}, {1.5, 0, 0}, {2.0, 0, 0}};
  EXPECT_DOUBLE_EQ(selectLookahead(path, Pose2D(0.45, 0.1, 0), 1.0).x, 1.5);
  EXPECT_DOUBLE_EQ(selectLookahead(path, Pose2D(1.9, 0, 0), 1.0).x, 2.0);
  const Pose2D p = integrateUnicycle(Pose2D(0, 0, 0), M_PI / 2, M_PI / 2, 1.0);  // quarter circle, r = 1
  EXPECT_NEAR(p.x, 1.0, 1e-12);
  EXPECT_NEAR(p.y, 1.0, 1e-12);
  EXPECT_NEAR(p.theta, M_PI / 2, 1e-12);
}

TEST(Dwa, GetsOutWhenGrazingAWall) {
  // After a collision the robot stands 0.2 m from the bottom wall (its cell kInscribed): before,
  // every roll-out started blocked and no command was admissible. Closed loop on the global path.
  CostmapConfig cc;
  cc.robot_radius = 0.3;
  cc.footprint_padding = 0.0;  // the inscribed radius is robot_radius here
  cc.inflation_radius = 0.6;
  Costmap m;
  ASSERT_TRUE(buildCostmap(room(), cc, &m).ok());
  const Pose2D start(1.0, 0.25, 0.3), goal(3.0, 1.5, 0.0);
  ASSERT_EQ(m.costAt(start.x, start.y), Costmap::kInscribed);
  GridPlannerConfig gp;
  gp.costmap = cc;
  GridPath path;
  ASSERT_TRUE(planGridPath(m, start, goal, gp, &path).ok());
  DwaConfig dc;
  dc.costmap = cc;
  Pose2D robot = start;
  double v = 0.0, w = 0.0;
  int blocked_steps = 0, steps = 0;
  for (; steps < 100 && !isTraversable(m.costAt(robot.x, robot.y), cc); ++steps) {
    DwaCommand cmd;
    ASSERT_TRUE(computeDwaCommand(m, robot, v, w, selectLookahead(path.poses, robot, 1.0), dc, &cmd).ok()) << steps;
    v = cmd.v;
    w = cmd.w;
    robot = integrateUnicycle(robot, v, w, dc.control_period);
    EXPECT_NE(m.costAt(robot.x, robot.y), Costmap::kLethal);
    EXPECT_GT(robot.y, 0.05);  // never into the wall
    ++blocked_steps;
  }
  EXPECT_TRUE(isTraversable(m.costAt(robot.x, robot.y), cc)) << robot.x << ", " << robot.y;
  EXPECT_LT(blocked_steps, 100);
  // Once out, the usual rule holds again: a roll-out back into the inscribed band is refused.
  DwaCommand cmd;
  ASSERT_TRUE(computeDwaCommand(m, robot, v, w, Pose2D(robot.x + 1.0, 0.2, 0.0), dc, &cmd).ok());
  for (const Pose2D& p : cmd.trajectory) EXPECT_TRUE(isTraversable(m.costAt(p.x, p.y), cc));
}
