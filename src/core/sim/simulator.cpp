#include "splam_mm/core/sim/simulator.h"

#include <cmath>

namespace splam_mm {
namespace core {
namespace sim {
namespace {

// Independent random streams derived from the seed (one per component).
uint32_t streamSeed(uint32_t seed, uint32_t stream) { return seed * 2654435761u + stream * 40503u + 1u; }

/** True when a sensor at `rate` Hz falls due between physics ticks k-1 and k. */
bool due(uint64_t k, double rate, double physics_rate) {
  const auto count = [&](uint64_t t) { return static_cast<int64_t>(std::floor(t * rate / physics_rate + 1e-9)); };
  return k == 0 || count(k) > count(k - 1);
}

}  // namespace

Status SimulatorConfig::validate() const {
  Status s = robot.validate();
  if (s.ok()) s = odometry.validate();
  if (s.ok()) s = laser.validate();
  if (s.ok()) s = camera.validate();
  if (!s.ok()) return s;
  if (!(physics_rate >= 10.0 && physics_rate <= 2000.0))
    return Status(StatusCode::kInvalidArgument, "physics_rate: must be in [10, 2000] Hz");
  if (laser.rate > physics_rate || camera.rate > physics_rate)
    return Status(StatusCode::kInvalidArgument, "laser/rate, camera/rate: must not exceed physics_rate");
  if (!(exposure > 0.05 && exposure < 20.0)) return Status(StatusCode::kInvalidArgument, "exposure: must be in (0.05, 20)");
  if (!(exposure_variation >= 0.0 && exposure_variation < 0.9))
    return Status(StatusCode::kInvalidArgument, "exposure_variation: must be in [0, 0.9)");
  return Status::Ok();
}

Simulator::Simulator() = default;
Simulator::~Simulator() = default;

Status Simulator::init(const World& world, const SimulatorConfig& config, std::vector<std::string>* warnings) {
  Status s = config.validate();
  if (!s.ok()) return s;
  config_ = config;
  world_ = world;
  if (!(s = textures_.build(world_, warnings)).ok()) return s;
  if (!(s = scene_.build(world_, &textures_)).ok()) return s;
  robot_ = DiffDrive(config_.robot);
  robot_.setPose(world_.start_pose);
  odometry_ = std::make_unique<WheelOdometry>(config_.odometry, streamSeed(config_.seed, 1));
  laser_ = std::make_unique<LaserSimulator>(config_.laser, streamSeed(config_.seed, 2));
  camera_ = std::make_unique<CameraRenderer>(config_.camera, streamSeed(config_.seed, 3));
  session_rng_.seed(streamSeed(config_.seed, 4));
  tick_ = 0;
  session_ = 0;
  exposure_ = config_.exposure;
  door_overrides_.assign(world_.doors.size(), DoorOverride());
  door_state_.assign(world_.doors.size(), false);
  updateScene();
  return Status::Ok();
}

void Simulator::updateScene() {
  const double t = time();
  for (size_t i = 0; i < world_.doors.size(); ++i) {
    const bool scheduled = World::scheduledOpen(world_.doors[i], t);
    DoorOverride& o = door_overrides_[i];
    if (o.active && scheduled != o.scheduled_at_override) o.active = false;  // the schedule moved on
    door_state_[i] = o.active ? o.open : scheduled;
  }
  scene_.update(t, door_state_, session_);
}

StepEvents Simulator::step() {
  const double dt = 1.0 / config_.physics_rate;
  ++tick_;
  updateScene();
  double ds = 0.0, dth = 0.0;
  robot_.step(dt, time(), scene_, &ds, &dth);
  odometry_->integrate(ds, dth);
  StepEvents e;
  e.scan = due(tick_, config_.laser.rate, config_.physics_rate);
  e.camera = due(tick_, config_.camera.rate, config_.physics_rate);
  return e;
}

Status Simulator::setCommand(double linear, double angular) { return robot_.setCommand(linear, angular, time()); }

void Simulator::scan(LaserScanData* out) { laser_->scan(scene_, robot_.pose(), out); }

void Simulator::renderCamera(RgbdImage* out) { camera_->render(scene_, robot_.pose(), exposure_, out); }

Status Simulator::teleport(const Pose2D& pose) {
  if (!pose.isFinite()) return Status(StatusCode::kInvalidArgument, "teleport: non-finite pose");
  const Eigen::Vector2d p = pose.translation();
  if ((p.array() < world_.min_corner.array()).any() || (p.array() > world_.max_corner.array()).any())
    return Status(StatusCode::kInvalidArgument, "teleport: pose outside the world's bounds");
  if (scene_.clearance(p, config_.robot.height, false) < config_.robot.footprint_radius)
    return Status(StatusCode::kInvalidArgument, "teleport: the footprint would overlap an obstacle");
  robot_.setPose(pose);
  return Status::Ok();
}

void Simulator::resetOdometry() {
  odometry_->reset();
  ++session_;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  exposure_ = config_.exposure * (1.0 + config_.exposure_variation * u(session_rng_));
  updateScene();  // the new session's people
}

Status Simulator::resume(double time, int session, const Pose2D& pose) {
  if (!(time >= 0.0 && time < 1e9) || session < 0 || session > 100000) {
    return Status(StatusCode::kInvalidArgument, "resume: time must be in [0, 1e9) s and session in [0, 100000]");
  }
  const uint64_t tick = tick_;
  const int begun = session_;
  const double exposure = exposure_;
  const std::mt19937 rng = session_rng_;
  tick_ = static_cast<uint64_t>(std::llround(time * config_.physics_rate));
  while (session_ < session) {  // the exposure sequence of a run that never stopped
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    exposure_ = config_.exposure * (1.0 + config_.exposure_variation * u(session_rng_));
    ++session_;
  }
  updateScene();  // the people and doors at that time: teleport checks the footprint against them
  const Status s = teleport(pose);
  if (!s.ok()) {  // refused: as before the call
    tick_ = tick;
    session_ = begun;
    exposure_ = exposure;
    session_rng_ = rng;
    updateScene();
    return s;
  }
  odometry_->reset();
  return Status::Ok();
}

Status Simulator::setDoor(const std::string& name, bool open) {
  const int i = world_.findDoor(name);
  if (i < 0) return Status(StatusCode::kNotFound, "no door named '" + name + "'");
  DoorOverride& o = door_overrides_[i];
  o.active = true;
  o.open = open;
  o.scheduled_at_override = World::scheduledOpen(world_.doors[i], time());
  updateScene();
  return Status::Ok();
}

bool Simulator::doorOpen(size_t index) const { return index < door_state_.size() && door_state_[index]; }

void Simulator::odometryVelocity(double* linear, double* angular) const {
  double ds = 0.0, dth = 0.0;
  odometry_->lastIncrement(&ds, &dth);
  *linear = ds * config_.physics_rate;
  *angular = dth * config_.physics_rate;
}

}  // namespace sim
}  // namespace core
}  // namespace splam_mm
