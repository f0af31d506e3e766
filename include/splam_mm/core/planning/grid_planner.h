// Global grid planner of the metrical path planner (issue 7): A* on a costmap, 8-connected.
// Step cost = step length (m) * (1 + cost_weight * cell_cost / 252) of the cell entered (unknown
// cells at CostmapConfig::unknown_cost); diagonal steps may not cut the corner of a blocked cell.
// The heuristic is the octile distance (admissible), so the path is optimal for this cost.
#pragma once

#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/planning/costmap.h"

namespace splam_mm {
namespace core {

struct GridPlannerConfig {
  /** `global_planner/cost_weight`: how much cell costs lengthen a step (0 = shortest path). */
  double cost_weight = 3.0;
  /** `global_planner/goal_tolerance` (m): a blocked goal moves to the nearest free cell within this. */
  double goal_tolerance = 0.3;
  /** Traversability (robot radius, unknown space) as the costmap was built with. */
  CostmapConfig costmap;
  Status validate() const;
};

struct GridCell {
  int col = 0, row = 0;
  bool operator==(const GridCell& o) const { return col == o.col && row == o.row; }
};

struct GridPath {
  std::vector<GridCell> cells;   // start cell first
  std::vector<Pose2D> poses;     // cell centres (map frame), theta along the path; the last is the goal
                                 // pose itself (unless moved by goal_tolerance)
  double cost = 0.0;             // sum of step costs (m, weighted)
};

/** Step cost of entering `cost` from a neighbor at `step` metres (infinite if not traversable). */
double gridStepCost(uint8_t cost, double step, const GridPlannerConfig& config);

/** A* from `start` to `goal` (map frame). A start cell that is blocked (the robot grazing an obstacle)
 *  is allowed, and the path may then cross the kInscribed (not lethal) cells within robot_radius of
 *  the start (one cell more) to get out, at cost 252; errors: bad config/costmap or non-finite poses (kInvalidArgument), start or goal
 *  outside the map, goal blocked beyond goal_tolerance, or no path (kNotFound). */
Status planGridPath(const Costmap& costmap, const Pose2D& start, const Pose2D& goal,
                    const GridPlannerConfig& config, GridPath* path);

}  // namespace core
}  // namespace splam_mm
