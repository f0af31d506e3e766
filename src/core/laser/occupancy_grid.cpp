#include "splam_mm/core/laser/occupancy_grid.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>

namespace splam_mm {
namespace core {

Status OccupancyGridConfig::validate() const {
  if (!(std::isfinite(resolution) && resolution > 0.0)) {
    return Status(StatusCode::kInvalidArgument, "parameter grid/resolution must be > 0 (m)");
  }
  if (!(occupied_ratio > 0.0 && occupied_ratio <= 1.0)) {
    return Status(StatusCode::kInvalidArgument, "parameter grid/occupied_ratio must be in (0, 1]");
  }
  if (max_cells < 1) return Status(StatusCode::kInvalidArgument, "parameter grid/max_cells must be >= 1");
  return Status::Ok();
}

bool OccupancyGrid::cellOf(double x, double y, int* col, int* row) const {
  *col = static_cast<int>(std::floor((x - origin_x) / resolution));
  *row = static_cast<int>(std::floor((y - origin_y) / resolution));
  return *col >= 0 && *row >= 0 && *col < width && *row < height;
}

namespace {

struct Bounds {
  double min_x = std::numeric_limits<double>::max(), min_y = min_x;
  double max_x = std::numeric_limits<double>::lowest(), max_y = max_x;
  void add(const Eigen::Vector2d& p) {
    min_x = std::min(min_x, p.x()); min_y = std::min(min_y, p.y());
    max_x = std::max(max_x, p.x()); max_y = std::max(max_y, p.y());
  }
};

/** Walks the cells from (c0, r0) to (c1, r1) (Bresenham), counting misses before the last. */
void traceRay(int c0, int r0, int c1, int r1, int width, std::vector<uint16_t>* misses) {
  const int dc = std::abs(c1 - c0), dr = -std::abs(r1 - r0);
  const int sc = c0 < c1 ? 1 : -1, sr = r0 < r1 ? 1 : -1;
  int err = dc + dr;
  while (c0 != c1 || r0 != r1) {
    uint16_t& m = (*misses)[static_cast<size_t>(r0) * width + c0];
    if (m < 65535) ++m;
    const int e2 = 2 * err;
    if (e2 >= dr) { err += dr; c0 += sc; }
    if (e2 <= dc) { err += dc; r0 += sr; }
  }
}

}  // namespace

Status buildOccupancyGrid(const std::vector<PlacedScan>& scans, const OccupancyGridConfig& config,
                          OccupancyGrid* grid) {
  Status s = config.validate();
  if (!s.ok()) return s;
  Bounds b;
  for (const PlacedScan& ps : scans) {
    if (!ps.scan || !ps.pose.isFinite()) continue;
    b.add((ps.pose * ps.scan->laser_pose).translation());
    for (const auto& p : ps.scan->points) b.add(ps.pose.transformPoint(p.cast<double>()));
  }
  *grid = OccupancyGrid();
  grid->resolution = config.resolution;
  if (b.min_x > b.max_x) return Status::Ok();  // nothing to draw: an empty grid
  const double r = config.resolution;
  grid->origin_x = std::floor(b.min_x / r) * r - r;
  grid->origin_y = std::floor(b.min_y / r) * r - r;
  const double w = std::ceil((b.max_x - grid->origin_x) / r) + 2, h = std::ceil((b.max_y - grid->origin_y) / r) + 2;
  if (w * h > static_cast<double>(config.max_cells)) {
    return Status(StatusCode::kInvalidArgument, "occupancy grid of " + std::to_string(w) + " x " +
                                                    std::to_string(h) + " cells exceeds grid/max_cells");
  }
  grid->width = static_cast<int>(w);
  grid->height = static_cast<int>(h);
  const size_t n = static_cast<size_t>(grid->width) * grid->height;
  std::vector<uint16_t> hits(n, 0), misses(n, 0);
  for (const PlacedScan& ps : scans) {
    if (!ps.scan || !ps.pose.isFinite()) continue;
    int c0, r0, c1, r1;
    const Eigen::Vector2d o = (ps.pose * ps.scan->laser_pose).translation();
    grid->cellOf(o.x(), o.y(), &c0, &r0);
    for (const auto& p : ps.scan->points) {
      const Eigen::Vector2d q = ps.pose.transformPoint(p.cast<double>());
      grid->cellOf(q.x(), q.y(), &c1, &r1);
      traceRay(c0, r0, c1, r1, grid->width, &misses);
      uint16_t& hcount = hits[static_cast<size_t>(r1) * grid->width + c1];
      if (hcount < 65535) ++hcount;
    }
  }
  grid->cells.assign(n, OccupancyGrid::kUnknown);
  for (size_t i = 0; i < n; ++i) {
    const double total = static_cast<double>(hits[i]) + misses[i];
    if (hits[i] > 0 && hits[i] >= config.occupied_ratio * total) grid->cells[i] = OccupancyGrid::kOccupied;
    else if (misses[i] > 0) grid->cells[i] = OccupancyGrid::kFree;
  }
  return Status::Ok();
}

Status writeMapServerFiles(const OccupancyGrid& grid, const std::string& prefix) {
  std::ofstream pgm(prefix + ".pgm", std::ios::binary);
  if (!pgm) return Status(StatusCode::kIoError, "cannot write '" + prefix + ".pgm'");
  pgm << "P5\n" << grid.width << ' ' << grid.height << "\n255\n";
  for (int row = grid.height - 1; row >= 0; --row) {  // PGM's first row is the top (max y)
    for (int col = 0; col < grid.width; ++col) {
      const int8_t v = grid.at(col, row);
      pgm.put(static_cast<char>(v == OccupancyGrid::kOccupied ? 0 : v == OccupancyGrid::kFree ? 254 : 205));
    }
  }
  std::ofstream yaml(prefix + ".yaml");
  if (!yaml) return Status(StatusCode::kIoError, "cannot write '" + prefix + ".yaml'");
  const std::string image = prefix.substr(prefix.find_last_of('/') + 1) + ".pgm";
  yaml << "image: " << image << "\nresolution: " << grid.resolution << "\norigin: [" << grid.origin_x
       << ", " << grid.origin_y << ", 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  if (!pgm || !yaml) return Status(StatusCode::kIoError, "writing '" + prefix + "' map files failed");
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
