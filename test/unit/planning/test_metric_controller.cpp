// MetricController (the MetricPlanner's control loop) and PatrolSequencer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "splam_mm/core/planning/metric_controller.h"
#include "splam_mm/core/planning/patrol.h"

using namespace splam_mm::core;

namespace {

// A 10 m x 4 m corridor (walls on the border, 0.05 m cells) with an optional wall across it at
// x = 5 leaving a gap of `gap` m at the top (0: fully closed).
Costmap corridor(double gap, bool inflate = true) {
  OccupancyGrid g;
  g.resolution = 0.05;
  g.width = 200;
  g.height = 80;
  g.cells.assign(static_cast<size_t>(g.width) * g.height, OccupancyGrid::kFree);
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const double x = (c + 0.5) * g.resolution, y = (r + 0.5) * g.resolution;
      const bool border = c == 0 || r == 0 || c == g.width - 1 || r == g.height - 1;
      const bool across = gap >= 0.0 && std::fabs(x - 5.0) < 0.1 && y < 4.0 - gap;
      if (border || across) g.cells[static_cast<size_t>(r) * g.width + c] = OccupancyGrid::kOccupied;
    }
  }
  Costmap m;
  CostmapConfig cc;
  if (!inflate) cc.inflation_radius = cc.inscribedRadius();
  EXPECT_TRUE(buildCostmap(g, cc, &m).ok());
  return m;
}

// Drives the unicycle with the controller's commands (perfect execution, 0.1 s steps).
MetricState drive(MetricController* mc, const Costmap& map, Pose2D* robot, double max_time, double* min_clearance_cost,
                  double* y_at_x5 = nullptr) {
  double v = 0, w = 0;
  *min_clearance_cost = 0;
  for (double t = 0; t < max_time; t += 0.1) {
    const MetricCommand c = mc->step(Costmap(), *robot, v, w, t);
    if (c.state == MetricState::kSucceeded || c.state == MetricState::kFailed) return c.state;
    v = c.v;
    w = c.w;
    const Pose2D before = *robot;
    *robot = integrateUnicycle(*robot, v, w, 0.1);
    if (y_at_x5 && before.x < 5.0 && robot->x >= 5.0) *y_at_x5 = robot->y;
    *min_clearance_cost = std::max<double>(*min_clearance_cost, map.costAt(robot->x, robot->y));
  }
  return mc->state();
}

}  // namespace

TEST(MetricController, ReachesAGoalThroughAGapWithoutTouchingWalls) {
  const Costmap map = corridor(1.2);
  MetricController mc;
  ASSERT_TRUE(mc.init().ok());
  mc.setGlobalCostmap(map);
  ASSERT_TRUE(mc.setGoal(Pose2D(8.5, 1.0, 0)).ok());
  Pose2D robot(1.0, 1.0, 0);
  double worst = 0, y_at_x5 = -1;
  EXPECT_EQ(drive(&mc, map, &robot, 120.0, &worst, &y_at_x5), MetricState::kSucceeded);
  EXPECT_LE(std::hypot(robot.x - 8.5, robot.y - 1.0), 0.2 + 1e-9);
  EXPECT_LT(worst, Costmap::kInscribed);  // the centre never entered the inscribed zone
  // the only way is the gap (y from 2.8 to 4 less the robot radius): the robot crossed x = 5 there
  EXPECT_GT(y_at_x5, 2.8 + 0.3);
  EXPECT_LT(y_at_x5, 4.0 - 0.3);
}

// No path: the recoveries first (as move_base: a turn, a step back), each followed by a new plan,
// then the failure with a zero command; max_recoveries 0 fails at once.
TEST(MetricController, ClosedCorridorRecoversThenFailsWithZeroCommand) {
  const Costmap map = corridor(0.0);
  MetricControllerConfig cfg;
  cfg.max_recoveries = 2;
  MetricController mc(cfg);
  mc.setGlobalCostmap(map);
  ASSERT_TRUE(mc.setGoal(Pose2D(8.5, 1.0, 0)).ok());
  MetricCommand c = mc.step(Costmap(), Pose2D(1, 1, 0), 0, 0, 0.0);
  EXPECT_EQ(c.state, MetricState::kRotating);
  EXPECT_NE(c.reason.find("global planner"), std::string::npos) << c.reason;
  for (double t = 0.1; t < 60.0 && c.state != MetricState::kFailed; t += 0.1) {
    c = mc.step(Costmap(), Pose2D(1, 1, 0), 0, 0, t);
  }
  EXPECT_EQ(c.state, MetricState::kFailed);
  EXPECT_EQ(mc.recoveries(), 2);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.w, 0.0);
  EXPECT_NE(c.reason.find("global planner"), std::string::npos) << c.reason;
  cfg.max_recoveries = 0;
  MetricController at_once(cfg);
  at_once.setGlobalCostmap(map);
  ASSERT_TRUE(at_once.setGoal(Pose2D(8.5, 1.0, 0)).ok());
  c = at_once.step(Costmap(), Pose2D(1, 1, 0), 0, 0, 0.0);
  EXPECT_EQ(c.state, MetricState::kFailed);
  EXPECT_EQ(c.w, 0.0);
}

TEST(MetricController, AllOccupiedCostmapFails) {
  Costmap map = corridor(-1.0);
  std::fill(map.cost.begin(), map.cost.end(), Costmap::kLethal);
  MetricController mc;
  mc.setGlobalCostmap(map);
  ASSERT_TRUE(mc.setGoal(Pose2D(8.5, 1.0, 0)).ok());
  MetricCommand c = mc.step(Costmap(), Pose2D(1, 1, 0), 0, 0, 0.0);
  for (double t = 0.1; t < 120.0 && c.state != MetricState::kFailed; t += 0.1) {
    c = mc.step(Costmap(), Pose2D(1, 1, 0), 0, 0, t);
  }
  EXPECT_EQ(c.state, MetricState::kFailed);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.w, 0.0);
  EXPECT_NE(c.reason.find("the goal is in an obstacle"), std::string::npos) << c.reason;
}

TEST(MetricController, NonFiniteInputsGiveZeroAndNoCrash) {
  MetricController mc;
  mc.setGlobalCostmap(corridor(-1.0));
  EXPECT_FALSE(mc.setGoal(Pose2D(NAN, 1, 0)).ok());
  EXPECT_EQ(mc.state(), MetricState::kIdle);
  ASSERT_TRUE(mc.setGoal(Pose2D(8, 1, 0)).ok());
  const MetricCommand c = mc.step(Costmap(), Pose2D(1, NAN, 0), 0, 0, 0.0);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.w, 0.0);
  EXPECT_EQ(c.state, MetricState::kDriving);
  EXPECT_FALSE(c.reason.empty());
}

TEST(MetricController, NoGlobalCostmapGivesZero) {
  MetricController mc;
  ASSERT_TRUE(mc.setGoal(Pose2D(8, 1, 0)).ok());
  const MetricCommand c = mc.step(Costmap(), Pose2D(1, 1, 0), 0, 0, 0.0);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.w, 0.0);
  EXPECT_EQ(c.reason, "no global costmap yet");
}

TEST(MetricController, StuckRobotRotatesThenBacksUpThenFails) {
  MetricControllerConfig cfg;
  cfg.max_recoveries = 1;
  cfg.stuck_time = 2.0;
  MetricController mc(cfg);
  mc.setGlobalCostmap(corridor(-1.0));
  ASSERT_TRUE(mc.setGoal(Pose2D(8, 1, 0)).ok());
  // the robot never moves (wheels blocked): stuck after 2 s, one recovery, then failure
  bool rotated = false, backed = false;
  MetricState last = MetricState::kDriving;
  for (double t = 0; t < 30.0 && last != MetricState::kFailed; t += 0.1) {
    const MetricCommand c = mc.step(Costmap(), Pose2D(2, 1, 0), 0, 0, t);
    rotated |= c.state == MetricState::kRotating && c.v == 0.0 && c.w > 0.0;
    backed |= c.state == MetricState::kBackingUp && c.v < 0.0 && c.w == 0.0;
    last = c.state;
  }
  EXPECT_TRUE(rotated);
  EXPECT_TRUE(backed);
  EXPECT_EQ(last, MetricState::kFailed);
  EXPECT_EQ(mc.recoveries(), 1);
}

TEST(MetricController, MergeTakesTheHigherKnownCost) {
  Costmap a, b;
  a.width = b.width = 2;
  a.height = b.height = 1;
  a.cost = {10, Costmap::kUnknownCost};
  b.cost = {Costmap::kUnknownCost, 50};
  Costmap into = a;
  mergeCostmap(b, &into);
  EXPECT_EQ(into.cost[0], 10);   // unknown in `from` keeps `into`
  EXPECT_EQ(into.cost[1], 50);   // unknown in `into` takes `from`
  b.cost = {200, 20};
  into = a;
  mergeCostmap(b, &into);
  EXPECT_EQ(into.cost[0], 200);
}

TEST(PatrolSequencer, CyclesCountsAndRestarts) {
  PatrolSequencer p;
  EXPECT_FALSE(p.start().ok());  // no waypoints
  EXPECT_FALSE(p.setWaypoints({}).ok());
  PatrolWaypoint a, b, c;
  ASSERT_TRUE(parseWaypoint("12", &a).ok());
  ASSERT_TRUE(parseWaypoint("wp2", &b).ok());
  ASSERT_TRUE(parseWaypoint("0", &c).ok());
  EXPECT_EQ(a.id, 12);
  EXPECT_EQ(b.label, "wp2");
  EXPECT_EQ(c.label, "0");  // id 0 is "no node": taken as a label
  EXPECT_FALSE(parseWaypoint("", &c).ok());
  ASSERT_TRUE(p.setWaypoints({a, b}).ok());
  ASSERT_TRUE(p.start().ok());
  EXPECT_EQ(p.current().id, 12);
  p.onResult(true);
  EXPECT_EQ(p.current().label, "wp2");
  p.onResult(false);
  EXPECT_EQ(p.currentIndex(), 0);  // restarted from the first
  EXPECT_EQ(p.counters().cycles, 1);
  EXPECT_EQ(p.counters().successes, 1);
  EXPECT_EQ(p.counters().failures, 1);
  p.stop();
  p.onResult(true);  // ignored when stopped
  EXPECT_EQ(p.counters().successes, 1);
  EXPECT_EQ(p.currentIndex(), -1);
}

// The step back of a recovery needs the cells behind known and free in the local costmap merged
// with the global one: with a local map unknown behind the robot (the laser's blind sector), a
// wall the global map has stops it; free space the global map has lets it back up.
TEST(MetricController, BackingUpNeedsKnownFreeCellsBehind) {
  const Costmap global = corridor(-1.0);
  Costmap unknown_local = global;
  std::fill(unknown_local.cost.begin(), unknown_local.cost.end(), Costmap::kUnknownCost);
  auto backsUp = [&](const Pose2D& robot) {
    MetricControllerConfig cfg;
    cfg.max_recoveries = 1;
    cfg.stuck_time = 1.0;
    cfg.rotate_time = 0.5;
    MetricController mc(cfg);
    mc.setGlobalCostmap(global);
    EXPECT_TRUE(mc.setGoal(Pose2D(8, 2, 0)).ok());
    for (double t = 0; t < 10.0; t += 0.1) {
      const MetricCommand c = mc.step(unknown_local, robot, 0, 0, t);  // wheels blocked: stuck
      if (c.state == MetricState::kBackingUp && c.v < 0.0) return true;
      if (c.state == MetricState::kFailed) break;
    }
    return false;
  };
  const double behind_x = 0.05 + 0.5 * CostmapConfig().inscribedRadius();  // within the end wall's inscribed band
  int c = 0, r = 0;
  ASSERT_TRUE(global.cellOf(behind_x, 2.0, &c, &r));
  ASSERT_FALSE(isTraversable(global.at(c, r), CostmapConfig()));
  EXPECT_FALSE(backsUp(Pose2D(behind_x + 0.15, 2.0, 0.0)));  // 1 s of backing up (0.15 m) ends there
  EXPECT_TRUE(backsUp(Pose2D(4.0, 2.0, 0.0)));               // free behind
}
