// The simulated robot: a differential drive following velocity commands with acceleration limits and
// a circular footprint (collisions stop it and are counted, people apart from static things), and
// its wheel odometry with seeded noise.
#pragma once

#include <cstdint>
#include <random>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/geometry/pose2d.h"
#include "splam_mm/core/sim/scene.h"

namespace splam_mm {
namespace core {
namespace sim {

struct RobotConfig {
  double footprint_radius = 0.3;   // m (AZIMUT-3: about 0.6 m wide)
  double height = 0.8;             // m; obstacles whose bottom is below this collide
  double max_linear_speed = 1.0;   // m/s
  double max_angular_speed = 1.5;  // rad/s
  double max_linear_accel = 0.8;   // m/s^2
  double max_angular_accel = 2.5;  // rad/s^2
  double cmd_timeout = 0.5;        // s without a command -> the command becomes zero
  /** Commands beyond absurd_factor x the maximum speed are refused (not clamped). */
  double absurd_factor = 10.0;
  Status validate() const;
};

/** Wheel odometry noise, per unit of true motion (a random walk, independent of the step size):
 *  measured ds = ds (1 + linear_bias) + N(0, var_lin_per_m |ds| + var_lin_per_rad |dth|)
 *  measured dth = dth (1 + angular_bias) + curvature_bias ds + N(0, var_ang_per_rad |dth| + var_ang_per_m |ds|)
 *  (ds in m, dth in rad, variances in m^2 or rad^2 per m or rad of motion). */
struct OdometryNoiseConfig {
  double linear_bias = 0.01;        // relative scale error of distance (1 %)
  double angular_bias = 0.005;      // relative scale error of rotation
  double curvature_bias = 0.002;    // rad of heading drift per m travelled (unequal wheels)
  double var_lin_per_m = 1e-4;      // m^2 / m  (1 cm std after 1 m)
  double var_lin_per_rad = 1e-5;    // m^2 / rad
  double var_ang_per_rad = 2.5e-4;  // rad^2 / rad (0.9 deg std after 1 rad)
  double var_ang_per_m = 1e-4;      // rad^2 / m  (0.57 deg std after 1 m)
  Status validate() const;
};

class DiffDrive {
 public:
  explicit DiffDrive(const RobotConfig& config = RobotConfig()) : config_(config) {}

  /** Velocity command (m/s, rad/s) at time t (s). Non-finite or absurd values are refused with
   *  kInvalidArgument and the previous command stays; in-range values beyond the limits are clamped. */
  Status setCommand(double linear, double angular, double t);
  /** Advances by dt at time t; returns the true motion in the robot frame: *ds (m), *dth (rad). */
  void step(double dt, double t, const Scene& scene, double* ds, double* dth);

  const Pose2D& pose() const { return pose_; }
  void setPose(const Pose2D& pose);
  double linearVelocity() const { return v_; }
  double angularVelocity() const { return w_; }
  /** Contacts so far (one per contact, however long the robot pushes): all of them, and split by
   *  what was hit: static (a wall, door or obstacle also blocks the step without people) or a
   *  person (only people block it). collisions() == staticCollisions() + personCollisions(). */
  int collisions() const { return static_collisions_ + person_collisions_; }
  int staticCollisions() const { return static_collisions_; }
  int personCollisions() const { return person_collisions_; }
  bool inContact() const { return in_contact_; }
  const RobotConfig& config() const { return config_; }

 private:
  RobotConfig config_;
  Pose2D pose_;
  double v_ = 0.0, w_ = 0.0, v_cmd_ = 0.0, w_cmd_ = 0.0, cmd_time_ = -1e9;
  int static_collisions_ = 0, person_collisions_ = 0;
  bool in_contact_ = false;
};

class WheelOdometry {
 public:
  WheelOdometry(const OdometryNoiseConfig& config, uint32_t seed) : config_(config), rng_(seed) {}
  /** Adds one true motion increment (robot frame) with noise; midpoint integration. */
  void integrate(double ds, double dth);
  /** Pose in the odom frame (m, rad). */
  const Pose2D& pose() const { return pose_; }
  /** Measured velocities of the last increment divided by dt (for nav_msgs/Odometry twist). */
  void lastIncrement(double* ds, double* dth) const {
    *ds = last_ds_;
    *dth = last_dth_;
  }
  void reset(const Pose2D& pose = Pose2D()) { pose_ = pose; }

 private:
  OdometryNoiseConfig config_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Pose2D pose_;
  double last_ds_ = 0.0, last_dth_ = 0.0;
};

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
