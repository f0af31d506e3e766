#include "splam_mm/core/sim/robot.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace splam_mm {
namespace core {
namespace sim {
namespace {

Status bad(const std::string& field, const std::string& what) {
  return Status(StatusCode::kInvalidArgument, field + ": " + what);
}

constexpr double kContactRelease = 0.05;  // m

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool nonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

double approach(double value, double target, double max_delta) {
  return value + std::clamp(target - value, -max_delta, max_delta);
}

}  // namespace

Status RobotConfig::validate() const {
  if (!positive(footprint_radius) || footprint_radius > 2.0) return bad("robot/footprint_radius", "must be in (0, 2] m");
  if (!positive(height)) return bad("robot/height", "must be > 0 m");
  if (!positive(max_linear_speed) || max_linear_speed > 5.0) return bad("robot/max_linear_speed", "must be in (0, 5] m/s");
  if (!positive(max_angular_speed) || max_angular_speed > 10.0) return bad("robot/max_angular_speed", "must be in (0, 10] rad/s");
  if (!positive(max_linear_accel)) return bad("robot/max_linear_accel", "must be > 0 m/s^2");
  if (!positive(max_angular_accel)) return bad("robot/max_angular_accel", "must be > 0 rad/s^2");
  if (!positive(cmd_timeout)) return bad("robot/cmd_timeout", "must be > 0 s");
  if (!(absurd_factor >= 1.0)) return bad("robot/absurd_factor", "must be >= 1");
  return Status::Ok();
}

Status OdometryNoiseConfig::validate() const {
  const double biases[] = {linear_bias, angular_bias, curvature_bias};
  for (double b : biases) {
    if (!std::isfinite(b) || std::abs(b) > 0.5) return bad("odometry/*_bias", "must be finite and within +-0.5");
  }
  const double vars[] = {var_lin_per_m, var_lin_per_rad, var_ang_per_rad, var_ang_per_m};
  for (double v : vars) {
    if (!nonNegative(v) || v > 1.0) return bad("odometry/var_*", "must be in [0, 1]");
  }
  return Status::Ok();
}

Status DiffDrive::setCommand(double linear, double angular, double t) {
  if (!std::isfinite(linear) || !std::isfinite(angular))
    return bad("cmd_vel", "non-finite velocity command ignored");
  if (std::abs(linear) > config_.absurd_factor * config_.max_linear_speed ||
      std::abs(angular) > config_.absurd_factor * config_.max_angular_speed)
    return bad("cmd_vel", "absurd velocity command ignored (" + std::to_string(linear) + " m/s, " +
                              std::to_string(angular) + " rad/s)");
  v_cmd_ = std::clamp(linear, -config_.max_linear_speed, config_.max_linear_speed);
  w_cmd_ = std::clamp(angular, -config_.max_angular_speed, config_.max_angular_speed);
  cmd_time_ = t;
  return Status::Ok();
}

void DiffDrive::setPose(const Pose2D& pose) {
  pose_ = pose;
  v_ = w_ = v_cmd_ = w_cmd_ = 0.0;
  in_contact_ = false;
}

void DiffDrive::step(double dt, double t, const Scene& scene, double* ds, double* dth) {
  *ds = *dth = 0.0;
  const bool fresh = t - cmd_time_ <= config_.cmd_timeout;
  const double vt = fresh ? v_cmd_ : 0.0, wt = fresh ? w_cmd_ : 0.0;
  v_ = approach(v_, vt, config_.max_linear_accel * dt);
  w_ = approach(w_, wt, config_.max_angular_accel * dt);
  if (v_ == 0.0 && w_ == 0.0) return;
  // Exact arc for constant (v, w) over dt.
  const double a = w_ * dt, d = v_ * dt;
  Pose2D delta;
  if (std::abs(a) < 1e-9) {
    delta = Pose2D(d, 0.0, 0.0);
  } else {
    const double r = d / a;
    delta = Pose2D(r * std::sin(a), r * (1.0 - std::cos(a)), a);
  }
  const Pose2D next = pose_ * delta;
  const double r = config_.footprint_radius;
  const double before = scene.clearance(pose_.translation(), config_.height);
  const double after = scene.clearance(next.translation(), config_.height);
  if (after < r && after < before) {
    // Blocked: the robot stops; one collision per contact, static if the step is blocked without
    // the people too.
    if (!in_contact_) {
      const double before_static = scene.clearance(pose_.translation(), config_.height, false);
      const double after_static = scene.clearance(next.translation(), config_.height, false);
      if (after_static < r && after_static < before_static) {
        ++static_collisions_;
      } else {
        ++person_collisions_;
      }
    }
    in_contact_ = true;
    v_ = w_ = 0.0;
    return;
  }
  // Contact ends once the robot is clearly off the obstacle (hysteresis: creeping forward after a
  // stop is the same collision).
  if (after > r + kContactRelease) in_contact_ = false;
  pose_ = next;
  *ds = d;
  *dth = a;
}

void WheelOdometry::integrate(double ds, double dth) {
  const OdometryNoiseConfig& c = config_;
  const double ads = std::abs(ds), adt = std::abs(dth);
  const double var_s = c.var_lin_per_m * ads + c.var_lin_per_rad * adt;
  const double var_t = c.var_ang_per_rad * adt + c.var_ang_per_m * ads;
  double ms = ds * (1.0 + c.linear_bias);
  double mt = dth * (1.0 + c.angular_bias) + c.curvature_bias * ds;
  // Draw both normals every call so that the random sequence does not depend on the motion.
  const double n1 = normal_(rng_), n2 = normal_(rng_);
  if (ads > 0.0 || adt > 0.0) {
    ms += std::sqrt(var_s) * n1;
    mt += std::sqrt(var_t) * n2;
  } else {
    ms = mt = 0.0;  // a robot at rest reads no motion
  }
  last_ds_ = ms;
  last_dth_ = mt;
  const double mid = pose_.theta + 0.5 * mt;
  pose_ = Pose2D(pose_.x + ms * std::cos(mid), pose_.y + ms * std::sin(mid), pose_.theta + mt);
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
