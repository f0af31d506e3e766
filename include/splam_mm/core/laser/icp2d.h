// Icp2D: point-to-line ICP between two 2D laser scans (DESIGN.md §1 steps 2, 3, 5).
//
// Convention (the link's): align(reference, moving, guess) estimates T = pose of the moving scan's
// base frame in the reference scan's base frame, i.e. the transform of a link reference -> moving.
// Scan points are in each scan's base frame (LaserScan2D); laser_pose plays no part here.
//
// The correspondence distance is annealed from initial_correspondence_distance down to
// max_correspondence_distance; convergence is tested once it has reached the final value.
// correspondence_ratio = (moving points whose nearest reference point is within
// max_correspondence_distance at the final T) / (moving points). A result is `accepted` when ICP
// converged, the ratio is >= C, and the correction from the guess is within the limits.
// information: Fisher information of the point-to-line residuals, normalized per point
// ((J^T J / N) / sigma^2, sigma^2 the residual variance), expressed for a right perturbation
// (x, y, theta) of T as Link::information expects; eigenvalues floored so that it stays positive
// definite along degenerate directions (corridors), where it is tiny; then times information_scale.
#pragma once

#include <string>

#include <Eigen/Core>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

struct IcpConfig {
  /** C (`icp/correspondence_ratio`): minimum matched / moving points to accept. */
  double correspondence_ratio = 0.3;
  /** `icp/max_correspondence_distance` (m): final matching distance, also the one of the ratio. */
  double max_correspondence_distance = 0.1;
  /** `icp/initial_correspondence_distance` (m): first iteration's matching distance (annealed). */
  double initial_correspondence_distance = 1.0;
  /** `icp/iterations`: maximum iterations. */
  int max_iterations = 50;
  /** `icp/epsilon`: convergence when the last update is below this (m and rad). */
  double epsilon = 1e-4;
  /** `icp/min_points`: scans with fewer valid points are an error. */
  int min_points = 20;
  /** `icp/max_translation` (m) / `icp/max_rotation` (rad): larger corrections of the guess are
   *  rejected (0 disables). */
  double max_translation = 1.0;
  double max_rotation = 0.8;
  /** `icp/normal_neighbors`: reference neighbours used to fit each point's line. */
  int normal_neighbors = 5;
  /** `icp/min_sigma` (m): floor of the residual standard deviation used in the information. */
  double min_sigma = 0.01;
  /** `icp/information_scale`: multiplies the information (calibration against measured link
   *  errors: mean chi2 of the links ~ 3, git history of docs/carmen_replay_history.md). */
  double information_scale = 1.0;

  Status validate() const;
};

struct IcpResult {
  Pose2D transform;                 // pose of moving in reference (the guess if not converged)
  double correspondence_ratio = 0.0;
  int correspondences = 0;          // matched moving points at the final T
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  double rmse = 0.0;                // m, point-to-line residual of the matched points
  /** How well the matched points constrain the translation in its weakest direction: smallest
   *  eigenvalue of the translation block of the normal matrix (J^T J at the final T, rotation held)
   *  over its trace, in [0, 0.5]; ~0 along a corridor (every normal across it), 0.5 isotropic. */
  double translation_constraint = 0.0;
  int iterations = 0;
  bool converged = false;
  bool accepted = false;
  std::string reason;               // why it was not accepted (empty when accepted)
};

class Icp2D {
 public:
  using Config = IcpConfig;
  explicit Icp2D(const Config& config = Config()) : config_(config) {}

  /** Errors (kInvalidArgument): invalid config, NaN/Inf in a scan or the guess, a scan with fewer
   *  than min_points points. Otherwise OK, and result->accepted tells whether to use it. */
  Status align(const LaserScan2D& reference, const LaserScan2D& moving, const Pose2D& guess,
               IcpResult* result) const;

  const Config& config() const { return config_; }

 private:
  Config config_;
};

}  // namespace core
}  // namespace splam_mm
