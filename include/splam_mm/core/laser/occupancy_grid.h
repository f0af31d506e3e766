// Occupancy grid assembled from the scans of a map (DESIGN.md §1 step 8): free space along each
// ray from the laser origin, occupied at the hits, unknown elsewhere. Map frame, metres.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

struct OccupancyGridConfig {
  /** `grid/resolution` (m per cell). */
  double resolution = 0.05;
  /** `grid/occupied_ratio`: a cell is occupied when hits / (hits + misses) reaches this. */
  double occupied_ratio = 0.4;
  /** `grid/max_cells`: refuse to build grids larger than this (a sign of a broken map). */
  int64_t max_cells = 100000000;
  Status validate() const;
};

struct OccupancyGrid {
  static constexpr int8_t kUnknown = -1, kFree = 0, kOccupied = 100;  // nav_msgs values
  double resolution = 0.05;        // m per cell
  double origin_x = 0, origin_y = 0;  // map-frame position (m) of the corner of cell (0, 0)
  int width = 0, height = 0;       // cells; row-major from (origin_x, origin_y), x along columns
  std::vector<int8_t> cells;
  int8_t at(int col, int row) const { return cells[static_cast<size_t>(row) * width + col]; }
  bool cellOf(double x, double y, int* col, int* row) const;
};

struct PlacedScan {
  Pose2D pose;  // base pose in the map frame
  const LaserScan2D* scan = nullptr;
};

Status buildOccupancyGrid(const std::vector<PlacedScan>& scans, const OccupancyGridConfig& config,
                          OccupancyGrid* grid);

/** map_server format: PREFIX.pgm (free 254, occupied 0, unknown 205) and PREFIX.yaml. */
Status writeMapServerFiles(const OccupancyGrid& grid, const std::string& prefix);

}  // namespace core
}  // namespace splam_mm
