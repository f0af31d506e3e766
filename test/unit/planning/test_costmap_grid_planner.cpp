#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <utility>
#include <vector>

#include "splam_mm/core/planning/grid_planner.h"
#include "splam_mm/core/planning/local_costmap.h"

using namespace splam_mm::core;

namespace {

OccupancyGrid freeGrid(int w, int h, double res) {
  OccupancyGrid g;
  g.resolution = res;
  g.width = w;
  g.height = h;
  g.cells.assign(static_cast<size_t>(w) * h, OccupancyGrid::kFree);
  return g;
}

void setCell(OccupancyGrid* g, int c, int r, int8_t v) { g->cells[static_cast<size_t>(r) * g->width + c] = v; }

CostmapConfig noInflation() {
  CostmapConfig c;
  c.robot_radius = 0.0;
  c.footprint_padding = 0.0;  // the inscribed radius is robot_radius here
  c.inflation_radius = 0.0;
  return c;
}

// Reference: plain Dijkstra over the same 8-connected moves (no heuristic).
double bruteForceCost(const Costmap& m, GridCell s, GridCell g, const GridPlannerConfig& config) {
  const int dc[8] = {1, -1, 0, 0, 1, 1, -1, -1}, dr[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  std::vector<double> dist(m.cost.size(), std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  dist[s.row * m.width + s.col] = 0;
  open.emplace(0.0, s.row * m.width + s.col);
  while (!open.empty()) {
    auto [d, i] = open.top();
    open.pop();
    if (d > dist[i]) continue;
    const int c = i % m.width, r = i / m.width;
    for (int k = 0; k < 8; ++k) {
      const int nc = c + dc[k], nr = r + dr[k];
      if (!m.inside(nc, nr)) continue;
      if (k >= 4 && (!isTraversable(m.at(nc, r), config.costmap) || !isTraversable(m.at(c, nr), config.costmap))) continue;
      const double nd = d + gridStepCost(m.at(nc, nr), (k < 4 ? 1.0 : std::sqrt(2.0)) * m.resolution, config);
      if (nd < dist[nr * m.width + nc]) {
        dist[nr * m.width + nc] = nd;
        open.emplace(nd, nr * m.width + nc);
      }
    }
  }
  return dist[g.row * m.width + g.col];
}

Pose2D centre(const Costmap& m, int c, int r) {
  Pose2D p;
  m.centerOf(c, r, &p.x, &p.y);
  return p;
}

}  // namespace

// Obstacle points anywhere in their cells (as laser hits mark them) and the robot's centre anywhere
// in a traversable cell: with the default footprint padding the robot's disc (robot_radius) never
// reaches a point; without it, it does (the cell-centre distance hides up to a cell's diagonal).
int footprintOverlaps(double padding, int* traversable_samples) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Costmap m;
  m.resolution = 0.05;
  m.width = m.height = 80;
  m.cost.assign(80 * 80, Costmap::kFreeCost);
  std::vector<std::pair<double, double>> hits;
  for (int k = 0; k < 40; ++k) {  // scattered points, none near the border
    const double x = 0.5 + 3.0 * u(rng), y = 0.5 + 3.0 * u(rng);
    int c = 0, r = 0;
    if (!m.cellOf(x, y, &c, &r)) continue;
    m.at(c, r) = Costmap::kLethal;
    hits.emplace_back(x, y);
  }
  CostmapConfig config;
  config.footprint_padding = padding;
  EXPECT_TRUE(config.validate().ok());
  inflateCostmap(config, &m);
  int overlaps = 0;
  *traversable_samples = 0;
  for (int k = 0; k < 200000; ++k) {
    const double x = 0.5 + 3.0 * u(rng), y = 0.5 + 3.0 * u(rng);
    if (!isTraversable(m.costAt(x, y), config)) continue;
    ++*traversable_samples;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& h : hits) nearest = std::min(nearest, std::hypot(x - h.first, y - h.second));
    if (nearest < config.robot_radius) ++overlaps;
  }
  return overlaps;
}

TEST(Costmap, FootprintPaddingKeepsTheDiscOffObstaclesWhateverTheirPlaceInTheCell) {
  int samples = 0;
  EXPECT_EQ(footprintOverlaps(CostmapConfig().footprint_padding, &samples), 0);
  EXPECT_GT(samples, 10000);
  EXPECT_GT(footprintOverlaps(0.0, &samples), 0);  // the grazes of the long-term runs' corners
  EXPECT_GT(footprintOverlaps(0.03, &samples), 0);
  CostmapConfig bad;
  bad.footprint_padding = -0.01;
  EXPECT_FALSE(bad.validate().ok());
  bad.footprint_padding = 0.4;  // inflation_radius 0.6 < 0.3 + 0.4
  EXPECT_FALSE(bad.validate().ok());
}

TEST(Costmap, InflationByTheRobotRadiusWithDecay) {
  OccupancyGrid g = freeGrid(21, 21, 0.1);
  setCell(&g, 10, 10, OccupancyGrid::kOccupied);
  setCell(&g, 0, 0, OccupancyGrid::kUnknown);
  setCell(&g, 10, 12, OccupancyGrid::kUnknown);
  CostmapConfig config;
  config.robot_radius = 0.25;
  config.footprint_padding = 0.0;  // the inscribed radius is robot_radius here
  config.inflation_radius = 0.45;
  config.cost_scaling = 5.0;
  Costmap m;
  ASSERT_TRUE(buildCostmap(g, config, &m).ok());
  EXPECT_EQ(m.at(10, 10), Costmap::kLethal);
  EXPECT_EQ(m.at(12, 10), Costmap::kInscribed);  // 0.2 m
  EXPECT_EQ(m.at(11, 11), Costmap::kInscribed);  // 0.141 m
  EXPECT_EQ(m.at(13, 10), std::lround(252 * std::exp(-5 * 0.05)));  // 0.3 m: 196
  EXPECT_EQ(m.at(14, 10), std::lround(252 * std::exp(-5 * 0.15)));  // 0.4 m: 119
  EXPECT_EQ(m.at(15, 10), 0);  // 0.5 m: beyond the inflation radius
  EXPECT_EQ(m.at(0, 0), Costmap::kUnknownCost);
  EXPECT_EQ(m.at(10, 12), Costmap::kInscribed);  // unknown, but next to the obstacle
  EXPECT_FALSE(isTraversable(Costmap::kInscribed, config));
  EXPECT_TRUE(isTraversable(Costmap::kUnknownCost, config));
  config.allow_unknown = false;
  EXPECT_FALSE(isTraversable(Costmap::kUnknownCost, config));
  EXPECT_EQ(m.costAt(-1.0, 0.0), Costmap::kLethal);  // outside
  OccupancyGrid bad = g;
  bad.cells.pop_back();
  EXPECT_EQ(buildCostmap(bad, config, &m).code(), StatusCode::kInvalidArgument);
  config.inflation_radius = 0.1;  // < robot radius
  EXPECT_FALSE(config.validate().ok());
}

TEST(GridPlanner, HandComputedCostOnAnEmptyGrid) {
  Costmap m;
  ASSERT_TRUE(buildCostmap(freeGrid(5, 5, 1.0), noInflation(), &m).ok());
  GridPlannerConfig config;
  config.costmap = noInflation();
  GridPath path;
  ASSERT_TRUE(planGridPath(m, centre(m, 0, 0), centre(m, 4, 2), config, &path).ok());
  EXPECT_NEAR(path.cost, 2 * std::sqrt(2.0) + 2, 1e-12);  // two diagonals, two straight steps
  EXPECT_EQ(path.cells.size(), 5u);
  EXPECT_EQ(path.cells.front(), (GridCell{0, 0}));
  EXPECT_EQ(path.cells.back(), (GridCell{4, 2}));
}

TEST(GridPlanner, AroundAWallWithoutCuttingCorners) {
  OccupancyGrid g = freeGrid(5, 5, 1.0);
  for (int r = 0; r < 4; ++r) setCell(&g, 2, r, OccupancyGrid::kOccupied);  // open at row 4 only
  Costmap m;
  ASSERT_TRUE(buildCostmap(g, noInflation(), &m).ok());
  GridPlannerConfig config;
  config.costmap = noInflation();
  GridPath path;
  ASSERT_TRUE(planGridPath(m, centre(m, 0, 0), centre(m, 4, 0), config, &path).ok());
  // The gap (2,4) can only be entered from (1,4) and left to (3,4): the wall cell (2,3) forbids the
  // diagonals (1,3)->(2,4) and (2,4)->(3,3). (0,0)->(1,4): 1 diagonal + 3 straight; (1,4)->(3,4): 2;
  // (3,4)->(4,0): 1 diagonal + 3 straight. Total 2 sqrt(2) + 8.
  EXPECT_NEAR(path.cost, 2 * std::sqrt(2.0) + 8, 1e-12);
  EXPECT_NEAR(path.cost, bruteForceCost(m, {0, 0}, {4, 0}, config), 1e-12);
  for (const GridCell& c : path.cells) EXPECT_NE(m.at(c.col, c.row), Costmap::kLethal);
}

TEST(GridPlanner, OptimalAgainstBruteForceOnRandomGrids) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int solved = 0;
  for (int trial = 0; trial < 40; ++trial) {
    OccupancyGrid g = freeGrid(15, 12, 0.1);
    for (auto& c : g.cells) c = u(rng) < 0.25 ? OccupancyGrid::kOccupied : u(rng) < 0.1 ? OccupancyGrid::kUnknown : 0;
    setCell(&g, 0, 0, 0);
    setCell(&g, 14, 11, 0);
    CostmapConfig cc;
    cc.robot_radius = 0.0;
    cc.footprint_padding = 0.0;  // the inscribed radius is robot_radius here
    cc.inflation_radius = 0.25;  // decaying costs make the weighted cost matter
    Costmap m;
    ASSERT_TRUE(buildCostmap(g, cc, &m).ok());
    GridPlannerConfig config;
    config.costmap = cc;
    config.goal_tolerance = 0.0;
    GridPath path;
    const Status st = planGridPath(m, centre(m, 0, 0), centre(m, 14, 11), config, &path);
    const double reference = bruteForceCost(m, {0, 0}, {14, 11}, config);
    if (std::isinf(reference)) {
      EXPECT_EQ(st.code(), StatusCode::kNotFound) << trial;
      continue;
    }
    ASSERT_TRUE(st.ok()) << trial << " " << st.message();
    EXPECT_NEAR(path.cost, reference, 1e-9) << trial;
    ++solved;
  }
  EXPECT_GT(solved, 10);
}

TEST(GridPlanner, FailuresGiveAStatus) {
  OccupancyGrid g = freeGrid(10, 10, 0.1);
  for (auto& c : g.cells) c = OccupancyGrid::kOccupied;
  Costmap m;
  ASSERT_TRUE(buildCostmap(g, CostmapConfig(), &m).ok());
  GridPlannerConfig config;
  GridPath path;
  EXPECT_EQ(planGridPath(m, Pose2D(0.15, 0.15, 0), Pose2D(0.85, 0.85, 0), config, &path).code(), StatusCode::kNotFound);
  EXPECT_EQ(planGridPath(m, Pose2D(std::nan(""), 0, 0), Pose2D(0.5, 0.5, 0), config, &path).code(),
            StatusCode::kInvalidArgument);
  ASSERT_TRUE(buildCostmap(freeGrid(10, 10, 0.1), noInflation(), &m).ok());
  config.costmap = noInflation();
  EXPECT_EQ(planGridPath(m, Pose2D(0.5, 0.5, 0), Pose2D(5, 5, 0), config, &path).code(), StatusCode::kNotFound);
  // The goal enclosed by a ring of obstacles.
  OccupancyGrid ring = freeGrid(10, 10, 0.1);
  for (int c = 5; c <= 7; ++c)
    for (int r = 5; r <= 7; ++r)
      if (c != 6 || r != 6) setCell(&ring, c, r, OccupancyGrid::kOccupied);
  ASSERT_TRUE(buildCostmap(ring, noInflation(), &m).ok());
  const Status st = planGridPath(m, Pose2D(0.05, 0.05, 0), Pose2D(0.65, 0.65, 0), config, &path);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_TRUE(path.cells.empty());
  // A goal in an obstacle moves to the nearest free cell within the tolerance.
  ASSERT_TRUE(buildCostmap(ring, noInflation(), &m).ok());
  config.goal_tolerance = 0.15;
  ASSERT_TRUE(planGridPath(m, Pose2D(0.05, 0.05, 0), Pose2D(0.55, 0.55, 0), config, &path).ok());
  EXPECT_EQ(path.cells.back(), (GridCell{5, 4}));
}

TEST(LocalCostmap, MarksHitsAndClearsAlongBeams) {
  LocalCostmapConfig config;
  config.width = config.height = 6.0;
  config.costmap.robot_radius = 0.0;
  config.costmap.footprint_padding = 0.0;  // the inscribed radius is robot_radius here
  config.costmap.inflation_radius = 0.0;
  LocalCostmap lc;
  ASSERT_TRUE(lc.init(config).ok());
  EXPECT_EQ(lc.laserAt(1.0, 0.02), LocalCostmap::kUnknown);
  PlanarScan scan;
  scan.angle_min = 0.0;
  scan.angle_increment = 0.01;
  scan.range_min = 0.05;
  scan.range_max = 4.0;
  scan.ranges = {2.02f};
  scan.sensor_pose = Pose2D(0.0, 0.02, 0.0);
  ASSERT_TRUE(lc.addScan(scan).ok());
  EXPECT_EQ(lc.laserAt(1.0, 0.02), LocalCostmap::kFree);
  EXPECT_EQ(lc.laserAt(2.02, 0.02), LocalCostmap::kObstacle);
  EXPECT_EQ(lc.laserAt(2.5, 0.02), LocalCostmap::kUnknown);  // behind the hit
  EXPECT_EQ(lc.costmap().costAt(2.02, 0.02), Costmap::kLethal);
  // The obstacle went away: a beam without a return (inf) clears up to the raytrace range.
  scan.ranges = {std::numeric_limits<float>::infinity()};
  ASSERT_TRUE(lc.addScan(scan).ok());
  EXPECT_EQ(lc.laserAt(2.02, 0.02), LocalCostmap::kFree);
  EXPECT_EQ(lc.laserAt(2.9, 0.02), LocalCostmap::kFree);
  // Depth obstacles survive laser clearing; depth ground points clear them.
  lc.addDepthPoints({Eigen::Vector2d(1.0, 0.02)}, {});
  ASSERT_TRUE(lc.addScan(scan).ok());
  EXPECT_EQ(lc.costmap().costAt(1.0, 0.02), Costmap::kLethal);
  lc.addDepthPoints({}, {Eigen::Vector2d(1.0, 0.02)});
  EXPECT_EQ(lc.costmap().costAt(1.0, 0.02), Costmap::kFreeCost);
  // Rolling window: cells keep their map position.
  lc.addDepthPoints({Eigen::Vector2d(1.5, 0.52)}, {});
  lc.recenter(1.0, 1.0);
  EXPECT_EQ(lc.depthAt(1.5, 0.52), LocalCostmap::kObstacle);
  EXPECT_EQ(lc.laserAt(2.02, 0.02), LocalCostmap::kFree);
  EXPECT_EQ(lc.laserAt(-2.5, 0.02), LocalCostmap::kUnknown);  // now outside the window
  scan.sensor_pose.x = std::nan("");
  EXPECT_EQ(lc.addScan(scan).code(), StatusCode::kInvalidArgument);
}

// The patrol with obstacle detection blocked (issue 7): a depth-layer mark was cleared only by a
// ground point in its own cell, but the decimated ground points of the pitched camera (1 m high)
// come in rows 0.1-0.2 m apart at 2-4 m, so most cells between them never cleared and a person
// walking by (and every false obstacle) left a permanent trail. Ground points 0.1 m apart along
// x (at 2 m the camera's rows are about that far apart); a person's mark at x = 2.02 lies in no
// ground point's cell (the cells are 0.05 m). Heights decide, independently of the layer: the line
// of sight to the floor at x = 2.05 is below 0.05 m from x = 1.95 on (s0 = 0.95 of 2.05 m); the one
// to x = 3.05 passes over a 0.12 m chair base at x = 1.02 at 0.66 m, which it must not clear.
TEST(LocalCostmap, DepthGroundClearsAlongTheLineOfSightBelowTheClearingHeight) {
  LocalCostmapConfig config;  // clearing_height 0.05, resolution 0.05
  config.costmap.robot_radius = config.costmap.inflation_radius = 0.0;
  config.costmap.footprint_padding = 0.0;  // the inscribed radius is robot_radius here
  LocalCostmap lc;
  ASSERT_TRUE(lc.init(config).ok());
  const Eigen::Vector3d camera(0.0, 0.0, 1.0);
  lc.addDepthPoints(camera, {Eigen::Vector3d(2.02, 0.02, 1.2), Eigen::Vector3d(1.02, 0.02, 0.12)}, {});
  ASSERT_EQ(lc.depthAt(2.02, 0.02), LocalCostmap::kObstacle);
  std::vector<Eigen::Vector3d> floor;
  for (double x = 1.55; x < 3.1; x += 0.1) floor.push_back(Eigen::Vector3d(x, 0.02, 0.0));
  lc.addDepthPoints(camera, {}, floor);
  EXPECT_EQ(lc.depthAt(2.02, 0.02), LocalCostmap::kFree) << "the person walked away: the floor behind clears";
  EXPECT_EQ(lc.depthAt(1.02, 0.02), LocalCostmap::kObstacle) << "the chair base is under higher lines of sight";
  EXPECT_EQ(lc.depthAt(1.42, 0.02), LocalCostmap::kUnknown) << "before the first low segment (from 0.95 * 1.55 m)";
  // Without a viewpoint (or with the 2D overload) only the ground points' own cells clear.
  LocalCostmap own;
  ASSERT_TRUE(own.init(config).ok());
  own.addDepthPoints(Eigen::Vector3d(0, 0, std::nan("")), {Eigen::Vector3d(2.02, 0.02, 1.2)}, floor);
  EXPECT_EQ(own.depthAt(2.02, 0.02), LocalCostmap::kObstacle);
  config.clearing_height = -1.0;
  EXPECT_FALSE(lc.init(config).ok());
}

TEST(GridPlanner, EscapesFromABlockedStartThroughInscribedCellsOnly) {
  // A 1 m wide corridor (walls on rows 0 and 19 at 0.05 m), robot radius 0.3 m: the free band is
  // y in (0.35, 0.65) m. The robot grazes the bottom wall (y 0.22 m, 0.17 m from the wall cell's
  // centre, a kInscribed cell) after a collision: before, A* could not leave the start.
  OccupancyGrid g = freeGrid(40, 20, 0.05);
  for (int c = 0; c < 40; ++c) {
    setCell(&g, c, 0, OccupancyGrid::kOccupied);
    setCell(&g, c, 19, OccupancyGrid::kOccupied);
  }
  CostmapConfig cc;
  cc.robot_radius = 0.3;
  cc.footprint_padding = 0.0;  // the inscribed radius is robot_radius here
  cc.inflation_radius = 0.4;
  Costmap m;
  ASSERT_TRUE(buildCostmap(g, cc, &m).ok());
  GridPlannerConfig config;
  config.costmap = cc;
  int sc, sr;
  ASSERT_TRUE(m.cellOf(0.3, 0.22, &sc, &sr));
  ASSERT_EQ(m.at(sc, sr), Costmap::kInscribed);
  GridPath path;
  const Status st = planGridPath(m, Pose2D(0.3, 0.22, 0), Pose2D(1.8, 0.5, 0), config, &path);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(path.cells.back(), (GridCell{36, 10}));
  const double escape = cc.robot_radius + 2 * m.resolution;  // the radius in cells rounded up, plus one
  bool left = false;
  for (const GridCell& c : path.cells) {
    EXPECT_NE(m.at(c.col, c.row), Costmap::kLethal);
    double x, y;
    m.centerOf(c.col, c.row, &x, &y);
    if (isTraversable(m.at(c.col, c.row), cc)) left = true;
    // Blocked cells only near the start, and never again once out.
    if (!isTraversable(m.at(c.col, c.row), cc)) {
      EXPECT_LE(std::hypot(x - 0.3, y - 0.22), escape);
      EXPECT_FALSE(left);
    }
  }
  EXPECT_TRUE(left);
  // A start on a lethal cell (an obstacle mapped where the robot stands) escapes the same way; a
  // traversable start gets no escape: a goal behind an inscribed-only gap stays unreachable.
  EXPECT_TRUE(planGridPath(m, Pose2D(0.3, 0.02, 0), Pose2D(1.8, 0.5, 0), config, &path).ok());
  OccupancyGrid narrow = freeGrid(40, 20, 0.05);
  for (int r = 0; r < 20; ++r) {
    if (r < 8 || r > 11) setCell(&narrow, 20, r, OccupancyGrid::kOccupied);  // a 0.2 m gap: inscribed
  }
  ASSERT_TRUE(buildCostmap(narrow, cc, &m).ok());
  EXPECT_EQ(planGridPath(m, Pose2D(0.3, 0.5, 0), Pose2D(1.8, 0.5, 0), config, &path).code(), StatusCode::kNotFound);
}

// A start walled in (a closed ring of obstacle cells 0.5 m around it) and a goal outside: the
// failure says the start is enclosed; a goal cut off by a wall across the corridor says how far
// the search got instead.
TEST(GridPlanner, NoPathSaysWhetherTheStartIsEnclosed) {
  OccupancyGrid g = freeGrid(60, 60, 0.05);
  for (int c = 10; c <= 30; ++c) {
    setCell(&g, c, 10, OccupancyGrid::kOccupied);
    setCell(&g, c, 30, OccupancyGrid::kOccupied);
    setCell(&g, 10, c, OccupancyGrid::kOccupied);
    setCell(&g, 30, c, OccupancyGrid::kOccupied);
  }
  CostmapConfig cc;
  cc.robot_radius = 0.3;
  cc.footprint_padding = 0.0;
  cc.inflation_radius = 0.4;
  Costmap m;
  ASSERT_TRUE(buildCostmap(g, cc, &m).ok());
  GridPlannerConfig config;
  config.costmap = cc;
  GridPath path;
  Status st = planGridPath(m, Pose2D(1.0, 1.0, 0), Pose2D(2.6, 2.6, 0), config, &path);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_EQ(st.message().find("enclosed"), std::string::npos) << st.message();  // inside the ring: free, just cut off
  // The ring shrunk to the robot's own inflation: no traversable cell around the start.
  OccupancyGrid tight = freeGrid(60, 60, 0.05);
  for (int c = 17; c <= 23; ++c) {
    setCell(&tight, c, 17, OccupancyGrid::kOccupied);
    setCell(&tight, c, 23, OccupancyGrid::kOccupied);
    setCell(&tight, 17, c, OccupancyGrid::kOccupied);
    setCell(&tight, 23, c, OccupancyGrid::kOccupied);
  }
  ASSERT_TRUE(buildCostmap(tight, cc, &m).ok());
  st = planGridPath(m, Pose2D(1.02, 1.02, 0), Pose2D(2.6, 2.6, 0), config, &path);
  EXPECT_EQ(st.code(), StatusCode::kNotFound);
  EXPECT_NE(st.message().find("the start is enclosed"), std::string::npos) << st.message();
}
