// 3D-2D registration (PnP) of two nodes' words and the estimation dispatch (registration.h).
#include <algorithm>
#include <cctype>
#include <cmath>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "splam_mm/core/vision/registration.h"

namespace splam_mm {
namespace core {

const char* estimationTypeName(EstimationType type) {
  return type == EstimationType::kPnp ? "pnp" : "3d3d";
}

Status parseEstimationType(const std::string& name, EstimationType* type) {
  std::string n;
  for (char c : name) n += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (n == "3d3d" || n == "0") {
    *type = EstimationType::k3d3d;
  } else if (n == "pnp" || n == "1") {
    *type = EstimationType::kPnp;
  } else {
    return Status(StatusCode::kInvalidArgument,
                  "registration/estimation: unknown '" + name + "' (3d3d, pnp)");
  }
  return Status::Ok();
}

namespace {

struct PnpProblem {
  std::vector<std::pair<int, int>> pairs;  // (index in from, index in to)
  std::vector<cv::Point3f> object;         // from's 3D points (from's base frame)
  std::vector<cv::Point2f> image;          // to's keypoints (px)
  cv::Matx33d k;
};

/** Inliers of the camera pose (rvec, tvec): in front of the camera, reprojection error below the
 *  threshold; `depths` gets their depth in the camera, `sq_px` the sum of squared errors. */
std::vector<int> pnpInliers(const PnpProblem& p, const cv::Vec3d& rvec, const cv::Vec3d& tvec,
                            double threshold, std::vector<double>* depths, double* sq_px) {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  std::vector<int> out;
  depths->clear();
  *sq_px = 0.0;
  for (size_t i = 0; i < p.object.size(); ++i) {
    const cv::Vec3d o(p.object[i].x, p.object[i].y, p.object[i].z);
    const cv::Vec3d c = r * o + tvec;
    if (!(c[2] > 1e-3)) continue;
    const double u = p.k(0, 0) * c[0] / c[2] + p.k(0, 2);
    const double v = p.k(1, 1) * c[1] / c[2] + p.k(1, 2);
    const double e2 = (u - p.image[i].x) * (u - p.image[i].x) + (v - p.image[i].y) * (v - p.image[i].y);
    if (!(e2 < threshold * threshold)) continue;
    out.push_back(static_cast<int>(i));
    depths->push_back(c[2]);
    *sq_px += e2;
  }
  return out;
}

/** Covariance from the reprojection error back-projected at the inliers' depths (see header). */
void fillPnpCovariance(const PnpProblem& p, const std::vector<int>& inliers,
                       const std::vector<double>& depths, double sq_px, RegistrationResult* r) {
  const double n = static_cast<double>(inliers.size());
  const double f = 0.5 * (p.k(0, 0) + p.k(1, 1));
  const double rms_px = std::sqrt(sq_px / n);
  double sq_m = 0.0;  // the rms reprojection error as a lateral offset at each inlier's depth
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (size_t k = 0; k < inliers.size(); ++k) {
    sq_m += (rms_px * depths[k] / f) * (rms_px * depths[k] / f);
    const cv::Point3f& o = p.object[inliers[k]];
    centroid += Eigen::Vector3d(o.x, o.y, o.z);
  }
  centroid /= n;
  double spread = 0.0;
  for (int i : inliers) {
    const cv::Point3f& o = p.object[i];
    spread += (Eigen::Vector3d(o.x, o.y, o.z) - centroid).squaredNorm();
  }
  spread /= n;
  r->rms_error = rms_px;
  const double var_t = std::max(1e-6, sq_m / n);
  const double var_r = std::max(1e-6, var_t / std::max(spread, 1e-4));
  r->covariance.setZero();
  r->covariance.diagonal() << var_t, var_t, var_t, var_r, var_r, var_r;
  r->information = r->covariance.inverse();
  r->information2d = Eigen::Vector3d(1.0 / var_t, 1.0 / var_t, 1.0 / var_r).asDiagonal();
}

/** Pose of `to`'s base in `from`'s base from the camera pose (p_cam = R p_from + t). */
Rigid3 pnpTransform(const cv::Vec3d& rvec, const cv::Vec3d& tvec, const Rigid3& mount) {
  cv::Matx33d r;
  cv::Rodrigues(rvec, r);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j);
    m(i, 3) = tvec[i];
  }
  return (mount * Rigid3::fromMatrix(m)).inverse();  // base_to <- from, inverted
}

/** One RANSAC kernel: the pose refined (Levenberg-Marquardt) on the RANSAC inliers from the pose
 *  solvePnPRansac returns; false when RANSAC found nothing. */
bool ransacPose(const PnpProblem& p, const RegistrationConfig& config, int kernel, cv::Vec3d* rvec,
                cv::Vec3d* tvec) {
  std::vector<int> ransac_inliers;
  const bool ok = cv::solvePnPRansac(p.object, p.image, p.k, cv::noArray(), *rvec, *tvec, false,
                                     config.iterations, config.pnp_reprojection_error, 0.99,
                                     ransac_inliers, kernel);
  if (!ok || ransac_inliers.size() < 4) return false;
  std::vector<cv::Point3f> o;
  std::vector<cv::Point2f> im;
  for (int i : ransac_inliers) {
    o.push_back(p.object[i]);
    im.push_back(p.image[i]);
  }
  cv::solvePnPRefineLM(o, im, p.k, cv::noArray(), *rvec, *tvec);
  return true;
}

/** A planar textured patch seen from afar has two poses of similar reprojection error (the
 *  planar flip ambiguity); EPnP and AP3P RANSAC each fall into the wrong one on some views of a
 *  simulated poster (test/unit/sim/test_registration_pnp.cpp), so both run and the pose with more
 *  inliers wins. */
bool solvePnp(const PnpProblem& p, const RegistrationConfig& config, cv::Vec3d* rvec,
              cv::Vec3d* tvec, std::string* why) {
  size_t best = 0;
  try {
    for (int kernel : {cv::SOLVEPNP_EPNP, cv::SOLVEPNP_AP3P}) {
      cv::Vec3d r, t;
      if (!ransacPose(p, config, kernel, &r, &t)) continue;
      std::vector<double> depths;
      double sq = 0.0;
      const size_t n = pnpInliers(p, r, t, config.pnp_reprojection_error, &depths, &sq).size();
      if (n > best) {
        best = n;
        *rvec = r;
        *tvec = t;
      }
    }
  } catch (const cv::Exception& e) {
    return *why = std::string("PnP failed: ") + e.what(), false;
  }
  if (best == 0) return *why = "PnP RANSAC found no pose", false;
  return true;
}

}  // namespace

Status registerWordsPnp(const std::vector<VisualWord>& from, const std::vector<VisualWord>& to,
                        const CameraModel& to_camera, const RegistrationConfig& config,
                        RegistrationResult* result) {
  if (result == nullptr) return Status(StatusCode::kInvalidArgument, "registration: null result");
  *result = RegistrationResult();
  Status s = config.validate();
  if (!s.ok()) return s;
  if (!to_camera.isValid()) {
    return Status(StatusCode::kInvalidArgument, "registration (pnp): invalid camera intrinsics");
  }
  PnpProblem p;
  p.k = cv::Matx33d(to_camera.fx, 0, to_camera.cx, 0, to_camera.fy, to_camera.cy, 0, 0, 1);
  for (const auto& c : uniqueWordCorrespondences(from, to, false)) {
    if (!from[c.first].has_point) continue;
    p.pairs.push_back(c);
    const Eigen::Vector3f& o = from[c.first].point;
    p.object.emplace_back(o.x(), o.y(), o.z());
    p.image.emplace_back(to[c.second].keypoint.x, to[c.second].keypoint.y);
  }
  result->correspondences = static_cast<int>(p.pairs.size());
  const size_t needed = static_cast<size_t>(std::max(config.min_inliers, 5));
  if (p.pairs.size() < needed) {
    result->reason = "too few 3D-2D correspondences (" + std::to_string(p.pairs.size()) + " < " +
                     std::to_string(needed) + ")";
    return Status::Ok();
  }
  cv::Vec3d rvec, tvec;
  if (!solvePnp(p, config, &rvec, &tvec, &result->reason)) return Status::Ok();
  std::vector<double> depths;
  double sq_px = 0.0;
  const std::vector<int> in =
      pnpInliers(p, rvec, tvec, config.pnp_reprojection_error, &depths, &sq_px);
  result->inliers = static_cast<int>(in.size());
  if (result->inliers < config.min_inliers) {
    result->reason = "too few PnP inliers (" + std::to_string(result->inliers) + " < " +
                     std::to_string(config.min_inliers) + ")";
    return Status::Ok();
  }
  result->transform = pnpTransform(rvec, tvec, to_camera.local_transform);
  if (!result->transform.isFinite()) {
    result->reason = "non-finite transform";
    return Status::Ok();
  }
  for (int i : in) result->inlier_pairs.push_back(p.pairs[i]);
  fillPnpCovariance(p, in, depths, sq_px, result);
  result->accepted = true;
  return Status::Ok();
}

Status registerWords(const std::vector<VisualWord>& from, const std::vector<VisualWord>& to,
                     const CameraModel* from_camera, const CameraModel* to_camera,
                     const RegistrationConfig& config, RegistrationResult* result) {
  if (result == nullptr) return Status(StatusCode::kInvalidArgument, "registration: null result");
  const bool forward = to_camera != nullptr && to_camera->isValid();
  const bool backward = from_camera != nullptr && from_camera->isValid();
  if (config.estimation != EstimationType::kPnp || !(forward || backward)) {
    return registerWords3d(from, to, config, result);
  }
  RegistrationResult fw, bw;
  if (forward) {
    Status s = registerWordsPnp(from, to, *to_camera, config, &fw);
    if (!s.ok()) return s;
  }
  if (backward) {  // to's 3D points against from's keypoints: the pose of `from` in `to`
    Status s = registerWordsPnp(to, from, *from_camera, config, &bw);
    if (!s.ok()) return s;
    if (bw.accepted) {
      bw.transform = bw.transform.inverse();
      for (auto& p : bw.inlier_pairs) std::swap(p.first, p.second);
    }
  }
  const bool take_bw = backward && bw.accepted && (!forward || !fw.accepted || bw.inliers > fw.inliers);
  if (take_bw) {
    *result = bw;
  } else {
    *result = forward ? fw : bw;
    if (forward && backward && !fw.accepted) result->reason = fw.reason + "; reverse: " + bw.reason;
  }
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
