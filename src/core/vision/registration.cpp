#include "splam_mm/core/vision/registration.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include <Eigen/Geometry>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

namespace splam_mm {
namespace core {

Status RegistrationConfig::validate() const {
  if (min_inliers < 3) {
    return Status(StatusCode::kInvalidArgument, "registration/min_inliers must be >= 3");
  }
  if (!(inlier_distance > 0.0) || !std::isfinite(inlier_distance)) {
    return Status(StatusCode::kInvalidArgument, "registration/inlier_distance must be > 0");
  }
  if (!(pnp_reprojection_error > 0.0) || !std::isfinite(pnp_reprojection_error)) {
    return Status(StatusCode::kInvalidArgument, "registration/pnp_reprojection_error must be > 0");
  }
  if (iterations < 1) return Status(StatusCode::kInvalidArgument, "registration/iterations >= 1");
  if (!(epipolar_distance > 0.0)) {
    return Status(StatusCode::kInvalidArgument, "registration/epipolar_distance must be > 0");
  }
  if (epipolar_min_inliers < 8) {
    return Status(StatusCode::kInvalidArgument, "registration/epipolar_min_inliers must be >= 8");
  }
  return Status::Ok();
}

std::vector<std::pair<int, int>> uniqueWordCorrespondences(const std::vector<VisualWord>& a,
                                                           const std::vector<VisualWord>& b,
                                                           bool need_points) {
  // index + 1 when unique, -1 when the word appears more than once
  auto uniques = [](const std::vector<VisualWord>& words) {
    std::unordered_map<WordId, int> m;
    for (size_t i = 0; i < words.size(); ++i) {
      if (words[i].word_id < 0) continue;
      auto r = m.emplace(words[i].word_id, static_cast<int>(i));
      if (!r.second) r.first->second = -1;
    }
    return m;
  };
  const auto ua = uniques(a), ub = uniques(b);
  std::vector<std::pair<int, int>> out;
  for (const auto& kv : ua) {
    if (kv.second < 0) continue;
    auto it = ub.find(kv.first);
    if (it == ub.end() || it->second < 0) continue;
    if (need_points && !(a[kv.second].has_point && b[it->second].has_point)) continue;
    out.emplace_back(kv.second, it->second);
  }
  std::sort(out.begin(), out.end());
  return out;
}

namespace {

using Points = std::vector<Eigen::Vector3d>;

Eigen::Matrix4d fit(const Points& src, const Points& dst, const std::vector<int>& idx) {
  Eigen::Matrix3Xd s(3, idx.size()), d(3, idx.size());
  for (size_t k = 0; k < idx.size(); ++k) {
    s.col(k) = src[idx[k]];
    d.col(k) = dst[idx[k]];
  }
  return Eigen::umeyama(s, d, false);
}

std::vector<int> inliersOf(const Points& src, const Points& dst, const Eigen::Matrix4d& t,
                           double threshold, double* sq_error) {
  std::vector<int> out;
  double err = 0.0;
  const Eigen::Matrix3d r = t.block<3, 3>(0, 0);
  const Eigen::Vector3d tr = t.block<3, 1>(0, 3);
  for (size_t i = 0; i < src.size(); ++i) {
    const double e = (r * src[i] + tr - dst[i]).squaredNorm();
    if (e < threshold * threshold) {
      out.push_back(static_cast<int>(i));
      err += e;
    }
  }
  *sq_error = err;
  return out;
}

bool degenerate(const Points& p, int a, int b, int c) {
  const double area = (p[b] - p[a]).cross(p[c] - p[a]).norm();
  return !(area > 1e-6);  // 2 x triangle area (m^2): collinear or repeated points
}

/** Seeded RANSAC over 3-point samples, then refits on the inliers until they stop changing. */
std::vector<int> ransac(const Points& src, const Points& dst, const RegistrationConfig& config,
                        Eigen::Matrix4d* best_t) {
  std::mt19937 rng(config.seed);
  std::uniform_int_distribution<int> pick(0, static_cast<int>(src.size()) - 1);
  std::vector<int> best;
  double best_err = 0.0;
  for (int it = 0; it < config.iterations && best.size() < src.size(); ++it) {
    const int a = pick(rng), b = pick(rng), c = pick(rng);
    if (a == b || b == c || a == c || degenerate(src, a, b, c) || degenerate(dst, a, b, c))
      continue;
    const Eigen::Matrix4d t = fit(src, dst, {a, b, c});
    if (!t.allFinite()) continue;
    double err = 0.0;
    std::vector<int> in = inliersOf(src, dst, t, config.inlier_distance, &err);
    if (in.size() > best.size() || (in.size() == best.size() && err < best_err)) {
      best = std::move(in);
      best_err = err;
      *best_t = t;
    }
  }
  for (int refine = 0; refine < 5 && best.size() >= 3; ++refine) {
    const Eigen::Matrix4d t = fit(src, dst, best);
    double err = 0.0;
    std::vector<int> in = inliersOf(src, dst, t, config.inlier_distance, &err);
    if (!t.allFinite() || in.size() < best.size()) break;
    const bool same = in == best;
    best = std::move(in);
    *best_t = t;
    if (same) break;
  }
  return best;
}

void fillCovariance(const Points& src, const Points& dst, const Eigen::Matrix4d& t,
                    const std::vector<int>& inliers, RegistrationResult* r) {
  const Eigen::Matrix3d rot = t.block<3, 3>(0, 0);
  const Eigen::Vector3d tr = t.block<3, 1>(0, 3);
  double sq = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i : inliers) {
    sq += (rot * src[i] + tr - dst[i]).squaredNorm();
    centroid += dst[i];
  }
  const double n = static_cast<double>(inliers.size());
  centroid /= n;
  double spread = 0.0;
  for (int i : inliers) spread += (dst[i] - centroid).squaredNorm();
  spread /= n;
  r->rms_error = std::sqrt(sq / n);
  // Per-axis variance of a point residual (conservative: not divided by the number of inliers),
  // and the rotation variance it implies at the points' mean lever arm.
  const double var_t = std::max(1e-6, sq / (3.0 * n));
  const double var_r = std::max(1e-6, var_t / std::max(spread, 1e-4));
  r->covariance.setZero();
  r->covariance.diagonal() << var_t, var_t, var_t, var_r, var_r, var_r;
  r->information = r->covariance.inverse();
  r->information2d = Eigen::Vector3d(1.0 / var_t, 1.0 / var_t, 1.0 / var_r).asDiagonal();
}

}  // namespace

Status registerWords3d(const std::vector<VisualWord>& from, const std::vector<VisualWord>& to,
                       const RegistrationConfig& config, RegistrationResult* result) {
  if (result == nullptr) return Status(StatusCode::kInvalidArgument, "registration: null result");
  *result = RegistrationResult();
  Status s = config.validate();
  if (!s.ok()) return s;
  const auto pairs = uniqueWordCorrespondences(from, to, true);
  result->correspondences = static_cast<int>(pairs.size());
  if (static_cast<int>(pairs.size()) < config.min_inliers) {
    result->reason = "too few 3D correspondences (" + std::to_string(pairs.size()) + " < " +
                     std::to_string(config.min_inliers) + ")";
    return Status::Ok();
  }
  Points src, dst;  // p_from = T * p_to: src are the `to` points
  for (const auto& p : pairs) {
    src.push_back(to[p.second].point.cast<double>());
    dst.push_back(from[p.first].point.cast<double>());
  }
  Eigen::Matrix4d best_t = Eigen::Matrix4d::Identity();
  const std::vector<int> best = ransac(src, dst, config, &best_t);
  result->inliers = static_cast<int>(best.size());
  if (result->inliers < config.min_inliers) {
    result->reason = "too few inliers (" + std::to_string(result->inliers) + " < " +
                     std::to_string(config.min_inliers) + ")";
    return Status::Ok();
  }
  result->transform = Rigid3::fromMatrix(best_t);
  if (!result->transform.isFinite()) {
    result->reason = "non-finite transform";
    return Status::Ok();
  }
  for (int i : best) result->inlier_pairs.push_back(pairs[i]);
  fillCovariance(src, dst, best_t, best, result);
  result->accepted = true;
  return Status::Ok();
}

Status verifyEpipolar(const std::vector<VisualWord>& from, const std::vector<VisualWord>& to,
                      const RegistrationConfig& config, RegistrationResult* result) {
  if (result == nullptr) return Status(StatusCode::kInvalidArgument, "registration: null result");
  *result = RegistrationResult();
  Status s = config.validate();
  if (!s.ok()) return s;
  const auto pairs = uniqueWordCorrespondences(from, to, false);
  result->correspondences = static_cast<int>(pairs.size());
  if (static_cast<int>(pairs.size()) < config.epipolar_min_inliers) {
    result->reason = "too few correspondences (" + std::to_string(pairs.size()) + " < " +
                     std::to_string(config.epipolar_min_inliers) + ")";
    return Status::Ok();
  }
  std::vector<cv::Point2f> pa, pb;
  for (const auto& p : pairs) {
    pa.emplace_back(from[p.first].keypoint.x, from[p.first].keypoint.y);
    pb.emplace_back(to[p.second].keypoint.x, to[p.second].keypoint.y);
  }
  std::vector<uchar> mask;
  try {
    cv::setRNGSeed(static_cast<int>(config.seed));
    cv::findFundamentalMat(pa, pb, cv::FM_RANSAC, config.epipolar_distance, 0.99, mask);
  } catch (const cv::Exception& e) {
    result->reason = std::string("fundamental matrix estimation failed: ") + e.what();
    return Status::Ok();
  }
  for (size_t i = 0; i < mask.size() && i < pairs.size(); ++i) {
    if (mask[i]) result->inlier_pairs.push_back(pairs[i]);
  }
  result->inliers = static_cast<int>(result->inlier_pairs.size());
  if (result->inliers < config.epipolar_min_inliers) {
    result->reason = "too few epipolar inliers (" + std::to_string(result->inliers) + " < " +
                     std::to_string(config.epipolar_min_inliers) + ")";
    return Status::Ok();
  }
  result->accepted = true;
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
