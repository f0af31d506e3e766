// Geometric verification of a loop closure hypothesis (DESIGN.md §1 step 3).
//
// registerWords3d: correspondences are the words present exactly once in each node and with a 3D
// point in both; RANSAC (seeded) over 3-point samples with a closed-form rigid fit (Umeyama, no
// scale), refit on the inliers; accepted with >= min_inliers inliers (I,
// `registration/min_inliers`). The transform is the pose of `to` in the frame of `from` (both base
// frames), the convention of Link::transform: p_from = T * p_to. Its covariance comes from the
// inlier residuals.
//
// Seam for 2D ICP refinement (laser issue): take result.transform.toPose2D() as the initial guess
// of the scan matcher between the two nodes' scans; if ICP succeeds, replace the planar transform
// and information by ICP's, else keep result.information2d. The registration does not depend on
// the laser module.
//
// registerWordsPnp (`registration/estimation` pnp, RTAB-Map's Vis/EstimationType 1): 3D-2D. The
// correspondences are the unique words with a 3D point in `from` only; `to` contributes its
// keypoints (pixels of its own image, with or without depth), so features beyond the camera's
// depth range in the new frame still count. cv::solvePnPRansac with `to`'s intrinsics and
// reprojection threshold pnp_reprojection_error, once with EPnP and once with AP3P samples
// (deterministic: OpenCV's RANSAC has a fixed seed), each refined by Levenberg-Marquardt on its
// inliers; the pose with more inliers wins (a far planar poster has two poses of similar error,
// each kernel falls into the wrong one on some views); accepted with >= min_inliers inliers. Same
// transform convention as registerWords3d (the camera mount of `to` is applied). Covariance: the
// inliers' reprojection error back-projected at their depth in `to`'s camera (per-axis variance,
// not divided by the number of inliers), rotation variance at the points' spread, as in
// registerWords3d.
//
// registerWords: the estimation the config names. pnp runs in both directions where the cameras
// allow (from's points vs to's keypoints with to's intrinsics, and to's points vs from's
// keypoints with from's; a node retrieved from LTM without its sensor data has no intrinsics) and
// keeps the accepted one with more inliers; without any valid intrinsics it falls back to 3D-3D.
//
// verifyEpipolar: for nodes without depth (image sequences), a fundamental-matrix RANSAC over the
// same unique-word correspondences in pixels; it proves geometric consistency, not a metric pose.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/rigid3.h"
#include "splam_mm/core/memory/node.h"

namespace splam_mm {
namespace core {

enum class EstimationType { k3d3d = 0, kPnp };
const char* estimationTypeName(EstimationType type);
/** "3d3d" (or "0") or "pnp" (or "1"), case-insensitive. */
Status parseEstimationType(const std::string& name, EstimationType* type);

struct RegistrationConfig {
  /** `registration/estimation`: 3d3d or pnp (see above). */
  EstimationType estimation = EstimationType::k3d3d;
  /** `registration/pnp_reprojection_error` (px): max reprojection error of a PnP inlier. */
  double pnp_reprojection_error = 2.0;
  /** I (`registration/min_inliers`). */
  int min_inliers = 5;
  /** `registration/inlier_distance` (m): max 3D residual of an inlier. */
  double inlier_distance = 0.1;
  /** `registration/iterations`: RANSAC samples. */
  int iterations = 300;
  /** `registration/seed`: RANSAC generator seed. */
  uint32_t seed = 1;
  /** `registration/epipolar_distance` (px) and `registration/epipolar_min_inliers`. A fundamental
   *  matrix fits any 8 pairs, so this minimum is well above 8. */
  double epipolar_distance = 3.0;
  int epipolar_min_inliers = 20;
  Status validate() const;
};

struct RegistrationResult {
  bool accepted = false;
  /** Pose of `to` in the frame of `from` (identity when not estimated). */
  Rigid3 transform;
  int correspondences = 0;
  int inliers = 0;
  /** Indices (into from, into to) of the inlier correspondences. */
  std::vector<std::pair<int, int>> inlier_pairs;
  double rms_error = 0.0;  // m (px for epipolar)
  /** Covariance of (x, y, z, roll, pitch, yaw) for a right perturbation, and its inverse. */
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Identity();
  /** Planar information (x, y, theta) for Link::information. */
  Eigen::Matrix3d information2d = Eigen::Matrix3d::Identity();
  std::string reason;  // why it was rejected (empty when accepted)
};

/** Unique-word correspondences (index in a, index in b); with `need_points`, only words with a 3D
 *  point in both. */
std::vector<std::pair<int, int>> uniqueWordCorrespondences(const std::vector<VisualWord>& a,
                                                           const std::vector<VisualWord>& b,
                                                           bool need_points);

Status registerWords3d(const std::vector<VisualWord>& from, const std::vector<VisualWord>& to,
                       const RegistrationConfig& config, RegistrationResult* result);

Status registerWordsPnp(const std::vector<VisualWord>& from, const std::vector<VisualWord>& to,
                        const CameraModel& to_camera, const RegistrationConfig& config,
                        RegistrationResult* result);

/** Either camera may be null or invalid (that direction is skipped; 3D-3D when both are). */
Status registerWords(const std::vector<VisualWord>& from, const std::vector<VisualWord>& to,
                     const CameraModel* from_camera, const CameraModel* to_camera,
                     const RegistrationConfig& config, RegistrationResult* result);

Status verifyEpipolar(const std::vector<VisualWord>& from, const std::vector<VisualWord>& to,
                      const RegistrationConfig& config, RegistrationResult* result);

}  // namespace core
}  // namespace splam_mm
