#include "splam_mm/core/planning/metric_controller.h"

#include <algorithm>
#include <cmath>

namespace splam_mm {
namespace core {

Status MetricControllerConfig::validate() const {
  auto pos = [](double x) { return x > 0.0 && std::isfinite(x); };
  if (!pos(lookahead) || !pos(goal_tolerance) || !pos(replan_period) || !pos(stuck_time) ||
      !(progress_distance >= 0.0 && std::isfinite(progress_distance)) || !pos(blocked_time)) {
    return Status(StatusCode::kInvalidArgument,
                  "controller/lookahead, goal_tolerance, replan_period, stuck_time, blocked_time must be > 0");
  }
  if (!(rotate_time >= 0.0 && std::isfinite(rotate_time)) || !pos(rotate_speed) ||
      !(backup_distance >= 0.0 && std::isfinite(backup_distance)) || !pos(backup_speed) || max_recoveries < 0) {
    return Status(StatusCode::kInvalidArgument, "recovery/* must be finite, speeds > 0, max_recoveries >= 0");
  }
  Status s = global_planner.validate();
  return s.ok() ? local_planner.validate() : s;
}

const char* metricStateName(MetricState state) {
  switch (state) {
    case MetricState::kIdle: return "idle";
    case MetricState::kDriving: return "driving";
    case MetricState::kRotating: return "recovery: rotating";
    case MetricState::kBackingUp: return "recovery: backing up";
    case MetricState::kSucceeded: return "succeeded";
    case MetricState::kFailed: return "failed";
  }
  return "unknown";
}

void mergeCostmap(const Costmap& from, Costmap* into) {
  for (int row = 0; row < into->height; ++row) {
    for (int col = 0; col < into->width; ++col) {
      double x, y;
      into->centerOf(col, row, &x, &y);
      int c, r;
      if (!from.cellOf(x, y, &c, &r)) continue;
      const uint8_t a = into->at(col, row), b = from.at(c, r);
      if (b == Costmap::kUnknownCost) continue;
      into->at(col, row) = a == Costmap::kUnknownCost ? b : std::max(a, b);
    }
  }
}

MetricController::MetricController(const MetricControllerConfig& config) : config_(config) {
  config_status_ = config_.validate();
}

Status MetricController::init() {
  config_status_ = config_.validate();
  return config_status_;
}

void MetricController::setGlobalCostmap(const Costmap& costmap) {
  global_ = costmap;
  global_changed_ = true;
}

Status MetricController::setGoal(const Pose2D& goal) {
  if (!goal.isFinite()) return Status(StatusCode::kInvalidArgument, "the goal pose is not finite");
  goal_ = goal;
  state_ = MetricState::kDriving;
  reason_.clear();
  path_ = GridPath();
  need_plan_ = true;
  progress_ref_time_ = -1.0;  // set at the first step
  blocked_since_ = -1.0;
  recoveries_ = 0;
  return Status::Ok();
}

void MetricController::cancel() {
  state_ = MetricState::kIdle;
  path_ = GridPath();
}

MetricCommand MetricController::fail(const std::string& reason) {
  state_ = MetricState::kFailed;
  reason_ = reason;
  MetricCommand c;
  c.state = state_;
  c.reason = reason;
  return c;
}

bool MetricController::replan(const Costmap& local, const Pose2D& robot, double now, std::string* why) {
  Costmap merged = global_;
  mergeCostmap(local, &merged);
  GridPath path;
  Status s = planGridPath(merged, robot, goal_, config_.global_planner, &path);
  if (!s.ok()) s = planGridPath(global_, robot, goal_, config_.global_planner, &path);
  last_plan_ = now;
  if (!s.ok()) {
    *why = "global planner: " + s.message();
    return false;
  }
  path_ = std::move(path);
  need_plan_ = global_changed_ = false;
  return true;
}

MetricCommand MetricController::startRecovery(const Pose2D& robot, double now, const std::string& why) {
  if (recoveries_ >= config_.max_recoveries) return fail("stuck: " + why + " after " + std::to_string(recoveries_) + " recoveries");
  ++recoveries_;
  state_ = MetricState::kRotating;
  recovery_start_ = now;
  recovery_pose_ = robot;
  MetricCommand c;
  c.state = state_;
  c.reason = why;
  return c;
}

MetricCommand MetricController::recover(const Costmap& local, const Pose2D& robot, double now) {
  MetricCommand c;
  if (state_ == MetricState::kRotating) {
    if (now - recovery_start_ < config_.rotate_time) {
      c.w = config_.rotate_speed;
    } else {
      state_ = MetricState::kBackingUp;
      recovery_start_ = now;
      recovery_pose_ = robot;
    }
  }
  if (state_ == MetricState::kBackingUp) {
    // The cells behind, in the local costmap merged with the global one, must be known and free:
    // the laser's blind sector and the camera leave the local map unknown behind the robot, and
    // backing into unknown space hit walls the SLAM map had (lt18, session 2).
    const Pose2D behind = integrateUnicycle(robot, -config_.backup_speed, 0.0, 1.0);
    const double backed = translationDistance(robot, recovery_pose_);
    Costmap window = local.width > 0 ? local : global_;
    if (local.width > 0) mergeCostmap(global_, &window);
    const uint8_t cost = window.costAt(behind.x, behind.y);
    const bool free = cost != Costmap::kUnknownCost && isTraversable(cost, config_.global_planner.costmap);
    const double max_time = 3.0 * config_.backup_distance / config_.backup_speed;
    if (free && backed < config_.backup_distance && now - recovery_start_ < max_time) {
      c.v = -config_.backup_speed;
    } else {
      state_ = MetricState::kDriving;
      need_plan_ = true;
      progress_ref_time_ = -1.0;
      blocked_since_ = -1.0;
    }
  }
  c.state = state_;
  return c;
}

MetricCommand MetricController::step(const Costmap& local, const Pose2D& robot, double v, double w, double now) {
  MetricCommand c;
  c.state = state_;
  if (!config_status_.ok()) return fail(config_status_.message());
  if (state_ == MetricState::kIdle || state_ == MetricState::kSucceeded || state_ == MetricState::kFailed) {
    c.reason = reason_;
    return c;
  }
  if (!robot.isFinite() || !std::isfinite(v) || !std::isfinite(w) || !std::isfinite(now)) {
    c.reason = "the robot pose or velocity is not finite";
    return c;
  }
  if (!hasGlobalCostmap()) {
    c.reason = "no global costmap yet";
    return c;
  }
  const double to_goal = translationDistance(robot, goal_);
  if (to_goal <= config_.goal_tolerance) {
    state_ = MetricState::kSucceeded;
    path_ = GridPath();
    c.state = state_;
    return c;
  }
  if (state_ == MetricState::kRotating || state_ == MetricState::kBackingUp) {
    c = recover(local, robot, now);
    if (state_ != MetricState::kDriving) return c;
  }
  if (progress_ref_time_ < 0.0 || to_goal < progress_ref_distance_ - config_.progress_distance) {
    progress_ref_time_ = now;
    progress_ref_distance_ = to_goal;
  } else if (now - progress_ref_time_ > config_.stuck_time) {
    return startRecovery(robot, now, "no progress for " + std::to_string(config_.stuck_time) + " s");
  }
  if (need_plan_ || global_changed_ || now - last_plan_ >= config_.replan_period) {
    std::string why;
    if (!replan(local, robot, now, &why)) {
      // As move_base: the recoveries first (a turn shows the sensors the robot's surroundings, a
      // step back leaves an obstacle grazed), then the failure. A robot whose start cell a person
      // had blocked stayed in place for 22 simulated minutes, every goal failing at once (lt17).
      return startRecovery(robot, now, why);  // fails once max_recoveries are used
    }
    c.replanned = true;
  }
  Costmap window = local.width > 0 ? local : global_;
  if (local.width > 0) mergeCostmap(global_, &window);
  const bool near_end = translationDistance(robot, path_.poses.back()) <= config_.lookahead;
  const Pose2D target = near_end ? goal_ : selectLookahead(path_.poses, robot, config_.lookahead);
  DwaConfig dwa = config_.local_planner;
  dwa.goal_tolerance = std::min(dwa.goal_tolerance, config_.goal_tolerance);
  DwaCommand cmd;
  const Status s = computeDwaCommand(window, robot, v, w, target, dwa, &cmd);
  if (s.code() == StatusCode::kInvalidArgument) return fail("local planner: " + s.message());
  if (!s.ok()) {
    if (blocked_since_ < 0.0) blocked_since_ = now;
    if (now - blocked_since_ > config_.blocked_time) return startRecovery(robot, now, "no admissible velocity");
    c.reason = "no admissible velocity";
    c.state = state_;
    return c;
  }
  blocked_since_ = -1.0;
  c.v = cmd.v;
  c.w = cmd.w;
  c.state = state_;
  return c;
}

}  // namespace core
}  // namespace splam_mm
