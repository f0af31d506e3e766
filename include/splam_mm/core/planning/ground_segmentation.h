// Ground segmentation of ObstacleDetection (issue 7, DESIGN.md §1): the depth image becomes points
// in the base frame (z up, the floor at z = 0); a point is ground when its surface normal is within
// Z (`obstacles/ground_max_angle`) of the z axis and it lies at most max_ground_height above the
// floor; the other points between min_obstacle_height and U (`obstacles/max_height`) are obstacles
// (higher ones are above the robot and ignored, lower ones with a tilted normal dropped). segmentDepthImage (what ObstacleDetection uses) estimates the normals on the
// organized depth grid: a least-squares plane (covariance) of the pixels within normal_step pixels
// on the same surface, which stays well defined on a floor seen at grazing angles where radius
// neighbourhoods of decimated points are sparse and nearly collinear. segmentGround (unorganized
// points) uses PCL's radius PCA; PCL stays in the .cpp.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/node.h"
#include "splam_mm/core/vision/image.h"

namespace splam_mm {
namespace core {

struct GroundSegmentationConfig {
  /** Z (`obstacles/ground_max_angle`, rad). */
  double ground_max_angle = 0.1;
  /** U (`obstacles/max_height`, m): points above are ignored. */
  double max_height = 0.4;
  /** `obstacles/max_ground_height` (m): horizontal surfaces higher than this (box or table tops)
   *  are obstacles, not ground. */
  double max_ground_height = 0.05;
  /** `obstacles/min_obstacle_height` (m): lower points are never obstacles (costmap_2d's name): a
   *  floor point whose normal the depth noise tilts beyond Z (far away, at grazing angles) is ground
   *  when its normal is vertical or unreliable and dropped otherwise. 0 <= this <= max_ground_height. */
  double min_obstacle_height = 0.05;
  /** `obstacles/normal_radius` (m): neighbourhood of the normal estimation. */
  double normal_radius = 0.08;
  /** `obstacles/min_neighbors`: points with fewer neighbours (in the radius, or in the window) (no reliable normal) are obstacles if
   *  above max_ground_height, ground otherwise. */
  int min_neighbors = 5;
  /** `obstacles/decimation`: one depth pixel of decimation x decimation. */
  int decimation = 4;
  /** `obstacles/max_depth` (m): farther depth readings are dropped. */
  double max_depth = 4.0;
  /** `obstacles/normal_step` (px): segmentDepthImage's normal window is (2 step + 1)^2 pixels. */
  int normal_step = 4;
  /** `obstacles/max_depth_jump`: a neighbour whose depth differs from the pixel's by more than this
   *  fraction of it is across an edge and is not used for the normal. */
  double max_depth_jump = 0.05;
  Status validate() const;
};

struct GroundSegmentation {
  std::vector<Eigen::Vector3f> ground;     // base frame (m)
  std::vector<Eigen::Vector3f> obstacles;  // base frame (m), z <= U
};

/** Depth image -> base-frame points (camera.local_transform is the optical frame in the base frame),
 *  one per decimation block, 0/NaN/too far readings dropped. */
Status depthToBasePoints(const DepthImage& depth, const CameraModel& camera, const GroundSegmentationConfig& config,
                         std::vector<Eigen::Vector3f>* points);

/** Segments an organized depth image (one pixel per decimation block) with grid normals; pixels
 *  whose normal has no valid neighbour pair are classified like unreliable normals (ground if low). */
Status segmentDepthImage(const DepthImage& depth, const CameraModel& camera, const GroundSegmentationConfig& config,
                         GroundSegmentation* out);

/** Segments base-frame points (non-finite ones are dropped). */
Status segmentGround(const std::vector<Eigen::Vector3f>& points, const GroundSegmentationConfig& config,
                     GroundSegmentation* out);

}  // namespace core
}  // namespace splam_mm
