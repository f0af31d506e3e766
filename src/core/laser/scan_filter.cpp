#include "splam_mm/core/laser/scan_filter.h"

#include <cmath>

namespace splam_mm {
namespace core {

float clampLaserRange(float declared) {
  if (!std::isfinite(declared) || declared <= 0.f || declared > kMaxLaserRange) return kMaxLaserRange;
  return declared;
}

ScanFilterCounts filterScan(const LaserScan2D& in, int max_points, LaserScan2D* out) {
  ScanFilterCounts c;
  out->laser_pose = in.laser_pose;
  out->max_range = clampLaserRange(in.max_range);
  out->points.clear();
  const Eigen::Vector2f origin(static_cast<float>(in.laser_pose.x), static_cast<float>(in.laser_pose.y));
  const bool origin_ok = origin.allFinite();
  const float limit = out->max_range + 1e-3f;
  std::vector<Eigen::Vector2f> kept;
  kept.reserve(in.points.size());
  for (const Eigen::Vector2f& p : in.points) {
    if (!p.allFinite()) {
      ++c.non_finite;
    } else if (!origin_ok || (p - origin).norm() > limit) {
      ++c.out_of_range;
    } else {
      kept.push_back(p);
    }
  }
  if (max_points <= 0 || kept.size() <= static_cast<size_t>(max_points)) {
    out->points = std::move(kept);
    return c;
  }
  // Evenly spaced in beam order: point i of the budget is kept point floor(i * n / budget).
  const size_t n = kept.size(), budget = static_cast<size_t>(max_points);
  out->points.reserve(budget);
  for (size_t i = 0; i < budget; ++i) out->points.push_back(kept[i * n / budget]);
  c.decimated = n - budget;
  return c;
}

}  // namespace core
}  // namespace splam_mm
