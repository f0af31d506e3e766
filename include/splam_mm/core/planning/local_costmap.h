// Local costmap of the metrical path planner (issue 7): a rolling window around the robot in the
// map (or odom) frame with two layers, inflated into a Costmap on request:
//  - laser layer: each beam clears the cells it crosses (up to raytrace_range) and marks its hit
//    (when closer than range_max and obstacle_range); beams without a return only clear;
//  - depth layer (ObstacleDetection): obstacle points mark, ground points clear, so obstacles below
//    the laser plane are not erased by the laser. Seen from a known viewpoint, a ground point clears
//    every cell where the line of sight to it passes below clearing_height (an obstacle taller than
//    that there would have hidden the point), so the floor seen between the decimated ground points
//    (rows 0.1-0.2 m apart at 3-4 m) clears too, and a person who walked away leaves no trail; a low
//    obstacle under a higher part of the line of sight stays marked.
// Cells never observed are unknown.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/planning/costmap.h"

namespace splam_mm {
namespace core {

struct LocalCostmapConfig {
  /** `local_costmap/width`, `height` (m) of the window centred on the robot. */
  double width = 6.0, height = 6.0;
  /** `local_costmap/resolution` (m per cell). */
  double resolution = 0.05;
  /** `local_costmap/obstacle_range` (m): hits farther than this do not mark. */
  double obstacle_range = 4.0;
  /** `local_costmap/raytrace_range` (m): beams clear up to this. */
  double raytrace_range = 4.5;
  /** `local_costmap/clearing_height` (m): see above; like obstacles/min_obstacle_height (lower
   *  obstacles are not detected). 0: a ground point clears its own cell only. */
  double clearing_height = 0.05;
  /** Inflation (robot radius) and unknown handling. */
  CostmapConfig costmap;
  Status validate() const;
};

/** A laser scan as the sensor gave it (sensor_msgs/LaserScan fields). */
struct PlanarScan {
  Pose2D sensor_pose;               // laser pose in the costmap's frame (m, rad)
  double angle_min = 0.0;           // rad
  double angle_increment = 0.0;     // rad
  double range_min = 0.0, range_max = 0.0;  // m
  std::vector<float> ranges;        // m; NaN/inf/out of [range_min, range_max] = no return
};

class LocalCostmap {
 public:
  Status init(const LocalCostmapConfig& config);
  /** Moves the window so that (x, y) is its centre (cell-aligned); overlapping cells are kept. */
  void recenter(double x, double y);
  /** Laser marking and clearing. */
  Status addScan(const PlanarScan& scan);
  /** Depth-camera obstacles and ground points (costmap frame, m): ground points clear their cell,
   *  then obstacle points mark theirs (marks win). */
  void addDepthPoints(const std::vector<Eigen::Vector2d>& obstacles, const std::vector<Eigen::Vector2d>& ground);
  /** The same with heights (z above the floor) and the camera's position `viewpoint` (costmap
   *  frame, z its height): ground points also clear along their line of sight (see above). A
   *  non-finite viewpoint: own cells only. */
  void addDepthPoints(const Eigen::Vector3d& viewpoint, const std::vector<Eigen::Vector3d>& obstacles,
                      const std::vector<Eigen::Vector3d>& ground);
  /** The inflated costmap of both layers. */
  Costmap costmap() const;

  static constexpr int8_t kUnknown = -1, kFree = 0, kObstacle = 1;
  /** Layer value at a point (kUnknown outside the window). */
  int8_t laserAt(double x, double y) const;
  int8_t depthAt(double x, double y) const;

 private:
  bool cellOf(double x, double y, int* col, int* row) const;
  void clearRay(double x0, double y0, double x1, double y1);

  LocalCostmapConfig config_;
  int cols_ = 0, rows_ = 0;
  double origin_x_ = 0.0, origin_y_ = 0.0;
  std::vector<int8_t> laser_, depth_;
};

}  // namespace core
}  // namespace splam_mm
