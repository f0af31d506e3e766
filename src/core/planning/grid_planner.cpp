#include "splam_mm/core/planning/grid_planner.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace splam_mm {
namespace core {

namespace {
constexpr int kDc[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDr[8] = {0, 0, 1, -1, 1, -1, 1, -1};

// Nearest traversable cell to `goal` within `radius` cells (ties: row-major order); false if none.
bool nearestFree(const Costmap& m, const GridPlannerConfig& config, int radius, GridCell* goal) {
  double best = std::numeric_limits<double>::infinity();
  GridCell found = *goal;
  for (int dr = -radius; dr <= radius; ++dr) {
    for (int dc = -radius; dc <= radius; ++dc) {
      const int c = goal->col + dc, r = goal->row + dr;
      const double d = std::hypot(dc, dr);
      if (d > radius || !m.inside(c, r) || !isTraversable(m.at(c, r), config.costmap) || d >= best) continue;
      best = d;
      found = {c, r};
    }
  }
  if (!std::isfinite(best)) return false;
  *goal = found;
  return true;
}
}  // namespace

Status GridPlannerConfig::validate() const {
  if (!(cost_weight >= 0.0 && std::isfinite(cost_weight))) {
    return Status(StatusCode::kInvalidArgument, "global_planner/cost_weight must be >= 0");
  }
  if (!(goal_tolerance >= 0.0 && std::isfinite(goal_tolerance))) {
    return Status(StatusCode::kInvalidArgument, "global_planner/goal_tolerance must be >= 0");
  }
  return costmap.validate();
}

double gridStepCost(uint8_t cost, double step, const GridPlannerConfig& config) {
  if (!isTraversable(cost, config.costmap)) return std::numeric_limits<double>::infinity();
  const double c = cost == Costmap::kUnknownCost ? config.costmap.unknown_cost : cost;
  return step * (1.0 + config.cost_weight * c / 252.0);
}

namespace {
struct AStarResult {
  std::vector<double> cost;
  std::vector<int32_t> parent;
  bool reached = false;
  size_t closed = 0;          // cells expanded
  bool left_start = false;    // a traversable cell was reached (the escape, if any, got out)
};

// Escape from a blocked start: a robot grazing an obstacle (its cell kInscribed) may cross the
// kInscribed cells within the inscribed radius of the start, at the highest traversable cost; lethal and
// unknown cells keep their rule. Without it A* could not leave the start cell.
struct Passable {
  const Costmap& m;
  const GridPlannerConfig& config;
  GridCell start;
  int escape_cells;  // 0: the start is traversable, no escape
  bool operator()(int c, int r) const {
    const uint8_t cost = m.at(c, r);
    if (isTraversable(cost, config.costmap)) return true;
    if (escape_cells <= 0 || cost != Costmap::kInscribed) return false;
    const int dc = c - start.col, dr = r - start.row;
    return dc * dc + dr * dr <= escape_cells * escape_cells;
  }
  double stepCost(int c, int r, double step) const {
    return isTraversable(m.at(c, r), config.costmap) ? gridStepCost(m.at(c, r), step, config)
                                                     : gridStepCost(Costmap::kInscribed - 1, step, config);
  }
};

// 8-connected A* with the octile heuristic (admissible: a step costs at least its length).
AStarResult runAStar(const Costmap& m, GridCell s, GridCell g, const GridPlannerConfig& config) {
  const int escape = isTraversable(m.at(s.col, s.row), config.costmap)
                         ? 0 : static_cast<int>(std::ceil(config.costmap.inscribedRadius() / m.resolution)) + 1;
  const Passable passable{m, config, s, escape};
  const size_t n = m.cost.size();
  const double res = m.resolution;
  auto idx = [&](int c, int r) { return static_cast<size_t>(r) * m.width + c; };
  auto h = [&](int c, int r) {
    const double dx = std::abs(c - g.col), dy = std::abs(r - g.row);
    return res * (std::max(dx, dy) + (std::sqrt(2.0) - 1.0) * std::min(dx, dy));
  };
  AStarResult a;
  a.cost.assign(n, std::numeric_limits<double>::infinity());
  a.parent.assign(n, -1);
  std::vector<uint8_t> closed(n, 0);
  using Item = std::pair<double, int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> open;
  const size_t si = idx(s.col, s.row), gi = idx(g.col, g.row);
  a.cost[si] = 0.0;
  open.emplace(h(s.col, s.row), static_cast<int32_t>(si));
  while (!open.empty()) {
    const size_t cur = static_cast<size_t>(open.top().second);
    open.pop();
    if (closed[cur]) continue;
    closed[cur] = 1;
    ++a.closed;
    if (cur == gi) break;
    const int c = static_cast<int>(cur % m.width), r = static_cast<int>(cur / m.width);
    a.left_start |= isTraversable(m.cost[cur], config.costmap);
    for (int k = 0; k < 8; ++k) {
      const int nc = c + kDc[k], nr = r + kDr[k];
      if (!m.inside(nc, nr) || closed[idx(nc, nr)]) continue;
      if (!passable(nc, nr)) continue;
      if (k >= 4 && (!passable(nc, r) || !passable(c, nr))) continue;  // no corner cutting
      const double step = passable.stepCost(nc, nr, k < 4 ? res : res * std::sqrt(2.0));
      const size_t ni = idx(nc, nr);
      if (a.cost[cur] + step < a.cost[ni]) {
        a.cost[ni] = a.cost[cur] + step;
        a.parent[ni] = static_cast<int32_t>(cur);
        open.emplace(a.cost[ni] + h(nc, nr), static_cast<int32_t>(ni));
      }
    }
  }
  a.reached = closed[gi] != 0;
  return a;
}
}  // namespace

Status planGridPath(const Costmap& m, const Pose2D& start, const Pose2D& goal, const GridPlannerConfig& config,
                    GridPath* path) {
  *path = GridPath();
  Status st = config.validate();
  if (!st.ok()) return st;
  if (m.width <= 0 || m.height <= 0 || m.cost.size() != static_cast<size_t>(m.width) * m.height ||
      !(m.resolution > 0.0)) {
    return Status(StatusCode::kInvalidArgument, "the costmap is empty or inconsistent");
  }
  if (!start.isFinite() || !goal.isFinite()) return Status(StatusCode::kInvalidArgument, "start or goal pose is not finite");
  GridCell s, g;
  if (!m.cellOf(start.x, start.y, &s.col, &s.row)) return Status(StatusCode::kNotFound, "the start is outside the costmap");
  if (!m.cellOf(goal.x, goal.y, &g.col, &g.row)) return Status(StatusCode::kNotFound, "the goal is outside the costmap");
  const GridCell requested_goal = g;
  if (!isTraversable(m.at(g.col, g.row), config.costmap) &&
      !nearestFree(m, config, static_cast<int>(config.goal_tolerance / m.resolution), &g)) {
    return Status(StatusCode::kNotFound, "the goal is in an obstacle");
  }
  const AStarResult a = runAStar(m, s, g, config);
  const size_t gi = static_cast<size_t>(g.row) * m.width + g.col;
  if (!a.reached && !a.left_start) {  // the search never got out of the start's obstacle or inflation
    return Status(StatusCode::kNotFound, "no path to the goal in the costmap: the start is enclosed (start cell cost " +
                                             std::to_string(m.at(s.col, s.row)) + ", " + std::to_string(a.closed) +
                                             " cells reachable)");
  }
  if (!a.reached) {
    return Status(StatusCode::kNotFound, "no path to the goal in the costmap (" + std::to_string(a.closed) +
                                             " cells reachable from the start)");
  }
  for (int64_t i = static_cast<int64_t>(gi); i >= 0; i = a.parent[i]) {
    path->cells.push_back({static_cast<int>(i % m.width), static_cast<int>(i / m.width)});
  }
  std::reverse(path->cells.begin(), path->cells.end());
  path->cost = a.cost[gi];
  for (const GridCell& c : path->cells) {
    Pose2D p;
    m.centerOf(c.col, c.row, &p.x, &p.y);
    path->poses.push_back(p);
  }
  for (size_t i = 0; i + 1 < path->poses.size(); ++i) {
    path->poses[i].theta = std::atan2(path->poses[i + 1].y - path->poses[i].y, path->poses[i + 1].x - path->poses[i].x);
  }
  path->poses.back().theta = goal.theta;
  if (g == requested_goal) path->poses.back() = goal;  // ends exactly at the goal
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
