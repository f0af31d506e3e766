#include "splam_mm/core/planning/costmap.h"

#include <algorithm>
#include <cmath>

namespace splam_mm {
namespace core {

Status CostmapConfig::validate() const {
  if (!(robot_radius >= 0.0 && std::isfinite(robot_radius))) {
    return Status(StatusCode::kInvalidArgument, "costmap/robot_radius must be >= 0");
  }
  if (!(footprint_padding >= 0.0 && std::isfinite(footprint_padding))) {
    return Status(StatusCode::kInvalidArgument, "costmap/footprint_padding must be >= 0");
  }
  if (!(inflation_radius >= inscribedRadius() && std::isfinite(inflation_radius))) {
    return Status(StatusCode::kInvalidArgument,
                  "costmap/inflation_radius must be >= costmap/robot_radius + costmap/footprint_padding");
  }
  if (!(cost_scaling >= 0.0 && std::isfinite(cost_scaling))) {
    return Status(StatusCode::kInvalidArgument, "costmap/cost_scaling must be >= 0");
  }
  if (unknown_cost < 1 || unknown_cost > 252) {
    return Status(StatusCode::kInvalidArgument, "costmap/unknown_cost must be in [1, 252]");
  }
  return Status::Ok();
}

bool Costmap::cellOf(double x, double y, int* col, int* row) const {
  if (!std::isfinite(x) || !std::isfinite(y) || resolution <= 0.0) return false;
  const double c = std::floor((x - origin_x) / resolution), r = std::floor((y - origin_y) / resolution);
  if (c < 0 || r < 0 || c >= width || r >= height) return false;
  *col = static_cast<int>(c);
  *row = static_cast<int>(r);
  return true;
}

void Costmap::centerOf(int col, int row, double* x, double* y) const {
  *x = origin_x + (col + 0.5) * resolution;
  *y = origin_y + (row + 0.5) * resolution;
}

uint8_t Costmap::costAt(double x, double y) const {
  int c = 0, r = 0;
  return cellOf(x, y, &c, &r) ? at(c, r) : kLethal;
}

bool isTraversable(uint8_t cost, const CostmapConfig& config) {
  if (cost == Costmap::kUnknownCost) return config.allow_unknown;
  return cost < Costmap::kInscribed;
}

void inflateCostmap(const CostmapConfig& config, Costmap* map) {
  // One stamp (a disk of cell offsets with their costs) applied at every lethal cell, keeping the max.
  const double res = map->resolution;
  const int reach = static_cast<int>(std::ceil(config.inflation_radius / res));
  struct Offset {
    int dc, dr;
    uint8_t cost;
  };
  std::vector<Offset> stamp;
  for (int dr = -reach; dr <= reach; ++dr) {
    for (int dc = -reach; dc <= reach; ++dc) {
      const double d = std::hypot(dc, dr) * res;
      if ((dc == 0 && dr == 0) || d > config.inflation_radius) continue;
      uint8_t cost = Costmap::kInscribed;
      if (d > config.inscribedRadius()) {
        const double c = 252.0 * std::exp(-config.cost_scaling * (d - config.inscribedRadius()));
        cost = static_cast<uint8_t>(std::clamp(std::lround(c), 0L, 252L));
      }
      if (cost > 0) stamp.push_back({dc, dr, cost});
    }
  }
  const std::vector<uint8_t> source = map->cost;
  for (int r = 0; r < map->height; ++r) {
    for (int c = 0; c < map->width; ++c) {
      if (source[static_cast<size_t>(r) * map->width + c] != Costmap::kLethal) continue;
      for (const Offset& o : stamp) {
        const int cc = c + o.dc, rr = r + o.dr;
        if (!map->inside(cc, rr)) continue;
        uint8_t& cell = map->at(cc, rr);
        if (cell == Costmap::kLethal) continue;
        if (cell == Costmap::kUnknownCost || cell < o.cost) cell = o.cost;
      }
    }
  }
}

Status buildCostmap(const OccupancyGrid& grid, const CostmapConfig& config, Costmap* costmap) {
  Status st = config.validate();
  if (!st.ok()) return st;
  if (grid.width <= 0 || grid.height <= 0 || !(grid.resolution > 0.0) ||
      grid.cells.size() != static_cast<size_t>(grid.width) * grid.height || !std::isfinite(grid.origin_x) ||
      !std::isfinite(grid.origin_y)) {
    return Status(StatusCode::kInvalidArgument, "the occupancy grid is empty or inconsistent");
  }
  Costmap& m = *costmap;
  m.resolution = grid.resolution;
  m.origin_x = grid.origin_x;
  m.origin_y = grid.origin_y;
  m.width = grid.width;
  m.height = grid.height;
  m.cost.resize(grid.cells.size());
  for (size_t i = 0; i < grid.cells.size(); ++i) {
    const int8_t v = grid.cells[i];
    m.cost[i] = v < 0 ? Costmap::kUnknownCost : v >= 65 ? Costmap::kLethal : Costmap::kFreeCost;
  }
  inflateCostmap(config, &m);
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
