// Simulator: the built-in robot in its world (DESIGN.md §6), ROS-free. Fixed physics step; the laser
// and the camera fall due at their own rates; the caller (the Simulator nodelet, the recording tool,
// tests) steps it and reads the sensors when they are due. Same world, config, seed and command
// sequence -> the same outputs, bit for bit.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/sim/robot.h"
#include "splam_mm/core/sim/scene.h"
#include "splam_mm/core/sim/sensors.h"
#include "splam_mm/core/sim/texture.h"
#include "splam_mm/core/sim/world.h"

namespace splam_mm {
namespace core {
namespace sim {

struct SimulatorConfig {
  RobotConfig robot;
  OdometryNoiseConfig odometry;
  LaserConfig laser;
  CameraConfig camera;
  double physics_rate = 100.0;  // Hz, fixed step 1 / physics_rate
  uint32_t seed = 1;            // every random stream derives from it
  /** Camera exposure: session k uses exposure * (1 + exposure_variation * U(-1, 1)) (session 0: 1). */
  double exposure = 1.0;
  double exposure_variation = 0.2;
  Status validate() const;
};

struct StepEvents {
  bool scan = false;    // a laser scan is due at time()
  bool camera = false;  // a camera frame is due at time()
};

class Simulator {
 public:
  Simulator();
  ~Simulator();
  /** Loads textures and builds the scene; the robot starts at world.start_pose, odometry at 0.
   *  Warnings (e.g. a photo replaced by its fallback) are appended to *warnings. */
  Status init(const World& world, const SimulatorConfig& config,
              std::vector<std::string>* warnings = nullptr);

  /** Advances one physics step (1 / physics_rate s). */
  StepEvents step();
  /** Velocity command (m/s, rad/s); refused (kInvalidArgument, previous command kept) when
   *  non-finite or absurd. Commands time out after robot.cmd_timeout s. */
  Status setCommand(double linear, double angular);

  void scan(LaserScanData* out);
  void renderCamera(RgbdImage* out);

  /** Moves the robot (world frame) without touching odometry, like carrying it; refused inside
   *  an obstacle or outside the world's bounds. */
  Status teleport(const Pose2D& pose);
  /** New session: odometry restarts at the identity at the current pose; the exposure changes;
   *  the scene at once holds the people of the new session (Person::sessions). */
  void resetOdometry();
  /** Continues an earlier run, as a robot restarted after a shutdown: the clock at `time` s (door
   *  schedules and people where they are then), `session` sessions begun (the exposures drawn as
   *  that many resetOdometry() calls would have: the same sequence), odometry at the identity at
   *  `pose` (world frame; refused like teleport). Call right after init. */
  Status resume(double time, int session, const Pose2D& pose);
  /** Opens or closes a door until its schedule next changes its state. */
  Status setDoor(const std::string& name, bool open);
  bool doorOpen(size_t index) const;

  double time() const { return tick_ / config_.physics_rate; }  // s since start
  uint64_t tick() const { return tick_; }
  const Pose2D& groundTruth() const { return robot_.pose(); }
  const Pose2D& odometry() const { return odometry_->pose(); }
  /** Velocities measured by the odometry over the last step (m/s, rad/s). */
  void odometryVelocity(double* linear, double* angular) const;
  double trueLinearVelocity() const { return robot_.linearVelocity(); }
  double trueAngularVelocity() const { return robot_.angularVelocity(); }
  /** Collisions so far: all, with walls/doors/obstacles, with people (all = static + people). */
  int collisions() const { return robot_.collisions(); }
  int staticCollisions() const { return robot_.staticCollisions(); }
  int personCollisions() const { return robot_.personCollisions(); }
  /** 0 at init, +1 per resetOdometry(). */
  int session() const { return session_; }
  double exposure() const { return exposure_; }
  const World& world() const { return world_; }
  const Scene& scene() const { return scene_; }
  const SimulatorConfig& config() const { return config_; }
  CameraModel cameraModel() const { return config_.camera.model(); }

 private:
  void updateScene();
  SimulatorConfig config_;
  World world_;
  TextureLibrary textures_;
  Scene scene_;
  DiffDrive robot_;
  std::unique_ptr<WheelOdometry> odometry_;
  std::unique_ptr<LaserSimulator> laser_;
  std::unique_ptr<CameraRenderer> camera_;
  std::mt19937 session_rng_;
  uint64_t tick_ = 0;
  int session_ = 0;
  double exposure_ = 1.0;
  struct DoorOverride {
    bool active = false, open = false, scheduled_at_override = false;
  };
  std::vector<DoorOverride> door_overrides_;
  std::vector<bool> door_state_;
};

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
