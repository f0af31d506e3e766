// Costmaps of the metrical path planner (issue 7): costmap_2d-like cell costs on a grid.
//   kFreeCost 0 .. kInscribed - 1: traversable, the cost decaying with the distance to obstacles;
//   kInscribed 253: the robot's centre here touches an obstacle (within robot_radius);
//   kLethal 254: an obstacle; kUnknownCost 255: unknown space (traversable only if allow_unknown).
#pragma once

#include <cstdint>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/laser/occupancy_grid.h"

namespace splam_mm {
namespace core {

struct CostmapConfig {
  /** `costmap/robot_radius` (m): cells closer than this to an obstacle are kInscribed. */
  double robot_radius = 0.3;
  /** `costmap/inflation_radius` (m, >= robot_radius): beyond robot_radius the cost decays to 0 here. */
  double inflation_radius = 0.6;
  /** `costmap/cost_scaling` (1/m): cost = 252 * exp(-scaling * (distance - robot_radius)). */
  double cost_scaling = 5.0;
  /** `costmap/allow_unknown`: unknown cells can be crossed (at unknown_cost) instead of blocking. */
  bool allow_unknown = true;
  /** `costmap/unknown_cost` (1..252): the cost used for unknown cells when crossed. */
  int unknown_cost = 100;
  Status validate() const;
};

struct Costmap {
  static constexpr uint8_t kFreeCost = 0, kInscribed = 253, kLethal = 254, kUnknownCost = 255;
  double resolution = 0.05;           // m per cell
  double origin_x = 0, origin_y = 0;  // map-frame corner of cell (0, 0), m
  int width = 0, height = 0;          // cells, row-major, x along columns
  std::vector<uint8_t> cost;

  bool inside(int col, int row) const { return col >= 0 && row >= 0 && col < width && row < height; }
  uint8_t at(int col, int row) const { return cost[static_cast<size_t>(row) * width + col]; }
  uint8_t& at(int col, int row) { return cost[static_cast<size_t>(row) * width + col]; }
  bool cellOf(double x, double y, int* col, int* row) const;
  /** Map-frame centre of a cell (m). */
  void centerOf(int col, int row, double* x, double* y) const;
  /** Cost at a map-frame point; kLethal outside the map or for a non-finite point. */
  uint8_t costAt(double x, double y) const;
};

/** Inflates the lethal cells of `costmap` in place (kInscribed within robot_radius, decaying cost up
 *  to inflation_radius); unknown cells stay unknown unless inflated. */
void inflateCostmap(const CostmapConfig& config, Costmap* costmap);

/** Costmap of an occupancy grid (nav_msgs values: 100 lethal, 0 free, -1 unknown, other values
 *  lethal from 65 up), inflated. kInvalidArgument for a bad config or an inconsistent grid. */
Status buildCostmap(const OccupancyGrid& grid, const CostmapConfig& config, Costmap* costmap);

/** True when the robot (centre) may be in a cell of this cost under `config`. */
bool isTraversable(uint8_t cost, const CostmapConfig& config);

}  // namespace core
}  // namespace splam_mm
