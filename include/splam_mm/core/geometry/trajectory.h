// Trajectories: evaluation against ground truth (ATE, relative pose error), the documented odometry
// noise model for replaying corrected logs, and TUM-format output for external tools (evo).
#pragma once

#include <cstdint>
#include <ostream>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"

namespace splam_mm {
namespace core {

struct StampedPose {
  double stamp = 0.0;  // s
  Pose2D pose;
};

/** The rigid 2D transform T minimizing sum |T * estimate_i - truth_i|^2 (closed form). */
Pose2D alignRigid2D(const std::vector<Pose2D>& estimate, const std::vector<Pose2D>& truth);

/** Absolute trajectory error: RMSE of positions (m) after alignRigid2D. Equal sizes required. */
double absoluteTrajectoryError(const std::vector<Pose2D>& estimate, const std::vector<Pose2D>& truth);

struct RelativeError {
  double trans_mean = 0.0, trans_std = 0.0;  // m
  double rot_mean = 0.0, rot_std = 0.0;      // deg
  size_t pairs = 0;
};

/** The pairs of the relative pose error: for each i, the first later j with at least `min_travel`
 *  m of ground-truth path between them (indices into `truth`). */
std::vector<std::pair<size_t, size_t>> relativePosePairs(const std::vector<Pose2D>& truth, double min_travel = 1.0);

/** Over relativePosePairs(truth, min_travel): error of (GT_i^-1 GT_j)^-1 (EST_i^-1 EST_j),
 *  translation (m) and rotation (deg). */
RelativeError relativePoseError(const std::vector<Pose2D>& estimate, const std::vector<Pose2D>& truth,
                                double min_travel = 1.0);

struct OdometryNoiseModel {
  double translation_sigma_ratio = 0.05;       // sigma of translation noise / distance travelled
  double rotation_sigma_ratio = 0.05;          // sigma of rotation noise / rotation
  double rotation_sigma_per_meter = 0.01;      // rad of rotation noise sigma per metre travelled
  double distance_scale_error = 0.01;          // systematic: +1% distance
  double heading_drift_per_meter = 0.3 * M_PI / 180.0;  // systematic: rad per metre travelled
  Status validate() const;
};

/** Adds seeded noise to an odometry sequence step by step (relative motions), the first pose kept. */
class OdometryNoise {
 public:
  OdometryNoise(const OdometryNoiseModel& model, uint32_t seed);
  /** Next noisy pose for the next clean odometry pose. */
  Pose2D apply(const Pose2D& clean);

 private:
  OdometryNoiseModel model_;
  std::mt19937 rng_;
  bool started_ = false;
  Pose2D last_clean_, last_noisy_;
};

/** Writes `timestamp x y z qx qy qz qw` lines (z = 0, rotation about z). */
void writeTum(std::ostream& out, const std::vector<StampedPose>& trajectory);
Status writeTumFile(const std::string& path, const std::vector<StampedPose>& trajectory);

}  // namespace core
}  // namespace splam_mm
