#include <cmath>
#include <limits>
#include <string>

#include "splam_mm/core/sim/sensors.h"

namespace splam_mm {
namespace core {
namespace sim {
namespace {

Status bad(const std::string& field, const std::string& what) {
  return Status(StatusCode::kInvalidArgument, field + ": " + what);
}

}  // namespace

Pose2D sensorPose(const Pose2D& base_pose, double x, double y, double yaw) {
  return base_pose * Pose2D(x, y, yaw);
}

Status LaserConfig::validate() const {
  if (!(fov_deg > 0.0 && fov_deg <= 360.0)) return bad("laser/fov_deg", "must be in (0, 360]");
  if (beams < 2 || beams > 100000) return bad("laser/beams", "must be in [2, 100000]");
  if (!(range_min >= 0.0 && range_max > range_min && range_max <= 100.0))
    return bad("laser/range_min, laser/range_max", "need 0 <= range_min < range_max <= 100 m");
  if (!(rate > 0.0 && rate <= 100.0)) return bad("laser/rate", "must be in (0, 100] Hz");
  if (!(noise_std >= 0.0 && noise_std <= 1.0)) return bad("laser/noise_std", "must be in [0, 1] m");
  if (!(z > 0.0 && z < 10.0) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(yaw))
    return bad("laser/x,y,z,yaw", "mount must be finite with 0 < z < 10 m");
  return Status::Ok();
}

double LaserConfig::angleMin() const { return -0.5 * fov_deg * M_PI / 180.0; }
double LaserConfig::angleIncrement() const { return fov_deg * M_PI / 180.0 / (beams - 1); }

void LaserSimulator::scan(const Scene& scene, const Pose2D& base_pose, LaserScanData* out) {
  const LaserConfig& c = config_;
  out->angle_min = c.angleMin();
  out->angle_increment = c.angleIncrement();
  out->range_min = static_cast<float>(c.range_min);
  out->range_max = static_cast<float>(c.range_max);
  out->ranges.resize(c.beams);
  const Pose2D lp = sensorPose(base_pose, c.x, c.y, c.yaw);
  const Eigen::Vector2d o = lp.translation();
  for (int i = 0; i < c.beams; ++i) {
    const double a = lp.theta + out->angle_min + i * out->angle_increment;
    const Eigen::Vector2d d(std::cos(a), std::sin(a));
    const float noise = normal_(rng_) * static_cast<float>(c.noise_std);  // drawn for every beam
    const double r = scene.rangeAtHeight(o, d, c.z, c.range_max + 4.0 * c.noise_std + 1e-6);
    float measured = static_cast<float>(r) + noise;
    if (!std::isfinite(r) || measured > c.range_max || measured < c.range_min)
      measured = std::numeric_limits<float>::infinity();
    out->ranges[i] = measured;
  }
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
