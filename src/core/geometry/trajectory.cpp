#include "splam_mm/core/geometry/trajectory.h"

#include <cmath>
#include <fstream>
#include <iomanip>

namespace splam_mm {
namespace core {

Pose2D alignRigid2D(const std::vector<Pose2D>& est, const std::vector<Pose2D>& gt) {
  const size_t n = std::min(est.size(), gt.size());
  if (n == 0) return Pose2D();
  Eigen::Vector2d me(0, 0), mg(0, 0);
  for (size_t i = 0; i < n; ++i) {
    me += est[i].translation();
    mg += gt[i].translation();
  }
  me /= static_cast<double>(n);
  mg /= static_cast<double>(n);
  double sin_sum = 0.0, cos_sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d e = est[i].translation() - me, g = gt[i].translation() - mg;
    cos_sum += e.x() * g.x() + e.y() * g.y();
    sin_sum += e.x() * g.y() - e.y() * g.x();
  }
  const double theta = (sin_sum == 0.0 && cos_sum == 0.0) ? 0.0 : std::atan2(sin_sum, cos_sum);
  const Eigen::Vector2d t = mg - Pose2D(0, 0, theta).transformPoint(me);
  return Pose2D(t.x(), t.y(), theta);
}

double absoluteTrajectoryError(const std::vector<Pose2D>& est, const std::vector<Pose2D>& gt) {
  const size_t n = std::min(est.size(), gt.size());
  if (n == 0) return 0.0;
  const Pose2D align = alignRigid2D(est, gt);
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) {
    sum += (align.transformPoint(est[i].translation()) - gt[i].translation()).squaredNorm();
  }
  return std::sqrt(sum / static_cast<double>(n));
}

std::vector<std::pair<size_t, size_t>> relativePosePairs(const std::vector<Pose2D>& gt, double min_travel) {
  std::vector<std::pair<size_t, size_t>> out;
  const size_t n = gt.size();
  std::vector<double> travel(n, 0.0);
  for (size_t i = 1; i < n; ++i) travel[i] = travel[i - 1] + translationDistance(gt[i - 1], gt[i]);
  size_t j = 0;
  for (size_t i = 0; i < n; ++i) {
    j = std::max(j, i + 1);
    while (j < n && travel[j] - travel[i] < min_travel) ++j;
    if (j >= n) break;
    out.emplace_back(i, j);
  }
  return out;
}

RelativeError relativePoseError(const std::vector<Pose2D>& est, const std::vector<Pose2D>& gt,
                                double min_travel) {
  RelativeError r;
  const size_t n = std::min(est.size(), gt.size());
  std::vector<double> te, re;
  for (const auto& ij : relativePosePairs(std::vector<Pose2D>(gt.begin(), gt.begin() + n), min_travel)) {
    const size_t i = ij.first, j = ij.second;
    const Pose2D e = (gt[i].inverse() * gt[j]).inverse() * (est[i].inverse() * est[j]);
    te.push_back(e.norm());
    re.push_back(std::abs(e.theta) * 180.0 / M_PI);
  }
  auto stats = [](const std::vector<double>& v, double* mean, double* sd) {
    double s = 0.0, s2 = 0.0;
    for (double x : v) { s += x; s2 += x * x; }
    const double m = v.empty() ? 0.0 : s / v.size();
    *mean = m;
    *sd = v.empty() ? 0.0 : std::sqrt(std::max(0.0, s2 / v.size() - m * m));
  };
  stats(te, &r.trans_mean, &r.trans_std);
  stats(re, &r.rot_mean, &r.rot_std);
  r.pairs = te.size();
  return r;
}

Status OdometryNoiseModel::validate() const {
  for (double v : {translation_sigma_ratio, rotation_sigma_ratio, rotation_sigma_per_meter}) {
    if (!(std::isfinite(v) && v >= 0.0)) {
      return Status(StatusCode::kInvalidArgument, "odometry noise sigmas must be finite and >= 0");
    }
  }
  if (!std::isfinite(distance_scale_error) || !std::isfinite(heading_drift_per_meter)) {
    return Status(StatusCode::kInvalidArgument, "odometry systematic errors must be finite");
  }
  return Status::Ok();
}

OdometryNoise::OdometryNoise(const OdometryNoiseModel& model, uint32_t seed) : model_(model), rng_(seed) {}

Pose2D OdometryNoise::apply(const Pose2D& clean) {
  if (!started_) {
    started_ = true;
    last_clean_ = last_noisy_ = clean;
    return clean;
  }
  const Pose2D step = last_clean_.inverse() * clean;
  last_clean_ = clean;
  const double d = step.norm();
  std::normal_distribution<double> unit(0.0, 1.0);
  const double sigma_t = model_.translation_sigma_ratio * d;
  const double sigma_r = model_.rotation_sigma_ratio * std::abs(step.theta) + model_.rotation_sigma_per_meter * d;
  const double scale = 1.0 + model_.distance_scale_error;
  const double nx = unit(rng_), ny = unit(rng_), nr = unit(rng_);  // always three draws per step
  const Pose2D noisy_step(step.x * scale + sigma_t * nx, step.y * scale + sigma_t * ny,
                          step.theta + sigma_r * nr + model_.heading_drift_per_meter * d);
  last_noisy_ = last_noisy_ * noisy_step;
  return last_noisy_;
}

void writeTum(std::ostream& out, const std::vector<StampedPose>& trajectory) {
  out << std::fixed;
  for (const StampedPose& p : trajectory) {
    out << std::setprecision(6) << p.stamp << ' ' << std::setprecision(6) << p.pose.x << ' ' << p.pose.y
        << " 0 0 0 " << std::setprecision(9) << std::sin(p.pose.theta / 2) << ' '
        << std::cos(p.pose.theta / 2) << '\n';
  }
}

Status writeTumFile(const std::string& path, const std::vector<StampedPose>& trajectory) {
  std::ofstream out(path);
  if (!out) return Status(StatusCode::kIoError, "cannot write '" + path + "'");
  writeTum(out, trajectory);
  out.close();
  if (!out) return Status(StatusCode::kIoError, "writing '" + path + "' failed");
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
