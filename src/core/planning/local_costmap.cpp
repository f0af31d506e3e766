#include "splam_mm/core/planning/local_costmap.h"

#include <cmath>

namespace splam_mm {
namespace core {

Status LocalCostmapConfig::validate() const {
  if (!(resolution > 0.0 && std::isfinite(resolution))) {
    return Status(StatusCode::kInvalidArgument, "local_costmap/resolution must be > 0");
  }
  if (!(width >= resolution && height >= resolution && std::isfinite(width) && std::isfinite(height)) ||
      width * height / (resolution * resolution) > 1e8) {
    return Status(StatusCode::kInvalidArgument, "local_costmap/width and height must hold 1 to 1e8 cells");
  }
  if (!(obstacle_range > 0.0 && raytrace_range > 0.0 && std::isfinite(obstacle_range) && std::isfinite(raytrace_range))) {
    return Status(StatusCode::kInvalidArgument, "local_costmap/obstacle_range and raytrace_range must be > 0");
  }
  if (!(clearing_height >= 0.0 && std::isfinite(clearing_height))) {
    return Status(StatusCode::kInvalidArgument, "local_costmap/clearing_height must be >= 0");
  }
  return costmap.validate();
}

Status LocalCostmap::init(const LocalCostmapConfig& config) {
  Status st = config.validate();
  if (!st.ok()) return st;
  config_ = config;
  cols_ = static_cast<int>(std::lround(config.width / config.resolution));
  rows_ = static_cast<int>(std::lround(config.height / config.resolution));
  laser_.assign(static_cast<size_t>(cols_) * rows_, kUnknown);
  depth_ = laser_;
  origin_x_ = -(cols_ / 2) * config.resolution;  // window centred on the frame's origin
  origin_y_ = -(rows_ / 2) * config.resolution;
  return Status::Ok();
}

bool LocalCostmap::cellOf(double x, double y, int* col, int* row) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return false;
  const double c = std::floor((x - origin_x_) / config_.resolution), r = std::floor((y - origin_y_) / config_.resolution);
  if (c < 0 || r < 0 || c >= cols_ || r >= rows_) return false;
  *col = static_cast<int>(c);
  *row = static_cast<int>(r);
  return true;
}

void LocalCostmap::recenter(double x, double y) {
  if (!std::isfinite(x) || !std::isfinite(y) || cols_ == 0) return;
  const double res = config_.resolution;
  const double ox = (std::floor(x / res) - cols_ / 2) * res, oy = (std::floor(y / res) - rows_ / 2) * res;
  const long dc = std::lround((ox - origin_x_) / res), dr = std::lround((oy - origin_y_) / res);
  if (dc == 0 && dr == 0) return;
  auto shift = [&](std::vector<int8_t>& layer) {
    std::vector<int8_t> moved(layer.size(), kUnknown);
    for (int r = 0; r < rows_; ++r) {
      const long sr = r + dr;
      if (sr < 0 || sr >= rows_) continue;
      for (int c = 0; c < cols_; ++c) {
        const long sc = c + dc;
        if (sc >= 0 && sc < cols_) moved[static_cast<size_t>(r) * cols_ + c] = layer[static_cast<size_t>(sr) * cols_ + sc];
      }
    }
    layer.swap(moved);
  };
  shift(laser_);
  shift(depth_);
  origin_x_ = ox;
  origin_y_ = oy;
}

void LocalCostmap::clearRay(double x0, double y0, double x1, double y1) {
  const double length = std::hypot(x1 - x0, y1 - y0), step = config_.resolution * 0.5;
  const int n = static_cast<int>(length / step);
  for (int i = 0; i < n; ++i) {  // stops short of the end point (the hit cell)
    const double t = i * step / std::max(length, 1e-12);
    int c = 0, r = 0;
    if (cellOf(x0 + t * (x1 - x0), y0 + t * (y1 - y0), &c, &r)) laser_[static_cast<size_t>(r) * cols_ + c] = kFree;
  }
}

Status LocalCostmap::addScan(const PlanarScan& scan) {
  if (cols_ == 0) return Status(StatusCode::kInvalidArgument, "local costmap not initialized");
  if (!scan.sensor_pose.isFinite() || !std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment) ||
      !(scan.range_max > 0.0)) {
    return Status(StatusCode::kInvalidArgument, "laser scan with a non-finite pose or geometry");
  }
  const Pose2D& s = scan.sensor_pose;
  std::vector<std::pair<int, int>> hits;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const double r = scan.ranges[i];
    const bool valid = std::isfinite(r) && r >= scan.range_min && r < scan.range_max;
    const double a = s.theta + scan.angle_min + i * scan.angle_increment;
    const double reach = valid ? std::min(r, config_.raytrace_range) : std::min(scan.range_max, config_.raytrace_range);
    if (!valid && std::isfinite(r) && r < scan.range_min) continue;  // too close: no information
    const double ex = s.x + reach * std::cos(a), ey = s.y + reach * std::sin(a);
    clearRay(s.x, s.y, ex, ey);
    int c = 0, row = 0;
    if (valid && r <= config_.obstacle_range && cellOf(ex, ey, &c, &row)) hits.emplace_back(c, row);
  }
  for (const auto& h : hits) laser_[static_cast<size_t>(h.second) * cols_ + h.first] = kObstacle;  // marks win
  return Status::Ok();
}

void LocalCostmap::addDepthPoints(const std::vector<Eigen::Vector2d>& obstacles,
                                  const std::vector<Eigen::Vector2d>& ground) {
  int c = 0, r = 0;
  for (const auto& p : ground) {
    if (cellOf(p.x(), p.y(), &c, &r)) depth_[static_cast<size_t>(r) * cols_ + c] = kFree;
  }
  for (const auto& p : obstacles) {
    if (cellOf(p.x(), p.y(), &c, &r)) depth_[static_cast<size_t>(r) * cols_ + c] = kObstacle;
  }
}

void LocalCostmap::addDepthPoints(const Eigen::Vector3d& viewpoint, const std::vector<Eigen::Vector3d>& obstacles,
                                  const std::vector<Eigen::Vector3d>& ground) {
  const double h = config_.clearing_height, step = 0.5 * config_.resolution;
  const bool sight = viewpoint.allFinite() && viewpoint.z() > h;
  int c = 0, r = 0;
  for (const Eigen::Vector3d& g : ground) {
    if (!g.allFinite()) continue;
    if (cellOf(g.x(), g.y(), &c, &r)) depth_[static_cast<size_t>(r) * cols_ + c] = kFree;
    if (!sight || g.z() >= h) continue;
    // The line of sight viewpoint -> g is below h from the fraction s0 of its length on.
    const double s0 = (viewpoint.z() - h) / (viewpoint.z() - g.z());
    const Eigen::Vector2d a = viewpoint.head<2>() + s0 * (g.head<2>() - viewpoint.head<2>()), b = g.head<2>();
    const int n = static_cast<int>((b - a).norm() / step);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d p = a + (i * step / std::max((b - a).norm(), 1e-12)) * (b - a);
      if (cellOf(p.x(), p.y(), &c, &r)) depth_[static_cast<size_t>(r) * cols_ + c] = kFree;
    }
  }
  for (const Eigen::Vector3d& p : obstacles) {
    if (cellOf(p.x(), p.y(), &c, &r)) depth_[static_cast<size_t>(r) * cols_ + c] = kObstacle;
  }
}

int8_t LocalCostmap::laserAt(double x, double y) const {
  int c = 0, r = 0;
  return cellOf(x, y, &c, &r) ? laser_[static_cast<size_t>(r) * cols_ + c] : kUnknown;
}

int8_t LocalCostmap::depthAt(double x, double y) const {
  int c = 0, r = 0;
  return cellOf(x, y, &c, &r) ? depth_[static_cast<size_t>(r) * cols_ + c] : kUnknown;
}

Costmap LocalCostmap::costmap() const {
  Costmap m;
  m.resolution = config_.resolution;
  m.origin_x = origin_x_;
  m.origin_y = origin_y_;
  m.width = cols_;
  m.height = rows_;
  m.cost.resize(laser_.size());
  for (size_t i = 0; i < laser_.size(); ++i) {
    const int8_t a = laser_[i], b = depth_[i];
    m.cost[i] = (a == kObstacle || b == kObstacle) ? Costmap::kLethal
                : (a == kFree || b == kFree)       ? Costmap::kFreeCost
                                                   : Costmap::kUnknownCost;
  }
  inflateCostmap(config_.costmap, &m);
  return m;
}

}  // namespace core
}  // namespace splam_mm
