// Costmaps of the metrical path planner (issue 7): costmap_2d-like cell costs on a grid.
//   kFreeCost 0 .. kInscribed - 1: traversable, the cost decaying with the distance to obstacles;
//   kInscribed 253: the robot's centre here may touch an obstacle (within inscribedRadius());
//   kLethal 254: an obstacle; kUnknownCost 255: unknown space (traversable only if allow_unknown).
#pragma once

#include <cstdint>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/laser/occupancy_grid.h"

namespace splam_mm {
namespace core {

struct CostmapConfig {
  /** `costmap/robot_radius` (m): the robot's circular footprint. */
  double robot_radius = 0.3;
  /** `costmap/footprint_padding` (m, >= 0): added to robot_radius for the inscribed test, as
   *  costmap_2d's footprint_padding. Costs are of cell centres: the robot's centre lies anywhere in
   *  its cell and an obstacle anywhere in its own, so two cells' centres that are d apart hold points
   *  as close as d - resolution * sqrt(2). The default, 0.07 m, covers that at 0.05 m cells. */
  double footprint_padding = 0.07;
  /** `costmap/inflation_radius` (m, >= inscribedRadius()): beyond that the cost decays to 0 here. */
  double inflation_radius = 0.6;
  /** `costmap/cost_scaling` (1/m): cost = 252 * exp(-scaling * (distance - inscribedRadius())). */
  double cost_scaling = 5.0;
  /** `costmap/allow_unknown`: unknown cells can be crossed (at unknown_cost) instead of blocking. */
  bool allow_unknown = true;
  /** `costmap/unknown_cost` (1..252): the cost used for unknown cells when crossed. */
  int unknown_cost = 100;
  /** Cells whose centre is this close to an obstacle cell's are kInscribed (m). */
  double inscribedRadius() const { return robot_radius + footprint_padding; }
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

/** Inflates the lethal cells of `costmap` in place (kInscribed within inscribedRadius(), decaying cost up
 *  to inflation_radius); unknown cells stay unknown unless inflated. */
void inflateCostmap(const CostmapConfig& config, Costmap* costmap);

/** Costmap of an occupancy grid (nav_msgs values: 100 lethal, 0 free, -1 unknown, other values
 *  lethal from 65 up), inflated. kInvalidArgument for a bad config or an inconsistent grid. */
Status buildCostmap(const OccupancyGrid& grid, const CostmapConfig& config, Costmap* costmap);

/** True when the robot (centre) may be in a cell of this cost under `config`. */
bool isTraversable(uint8_t cost, const CostmapConfig& config);

}  // namespace core
}  // namespace splam_mm
