#include "splam_mm/core/planning/dwa.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace splam_mm {
namespace core {

Status DwaConfig::validate() const {
  auto pos = [](double x) { return x > 0.0 && std::isfinite(x); };
  if (!pos(max_v) || !(min_v <= max_v && std::isfinite(min_v)) || !pos(max_w)) {
    return Status(StatusCode::kInvalidArgument, "local_planner velocity limits must be finite, max > 0, min <= max");
  }
  if (!pos(acc_v) || !pos(acc_w) || !pos(control_period) || !pos(sim_time) || !pos(sim_step) || sim_step > sim_time) {
    return Status(StatusCode::kInvalidArgument, "local_planner accelerations and times must be > 0 (sim_step <= sim_time)");
  }
  if (v_samples < 1 || w_samples < 1 || v_samples * w_samples > 100000) {
    return Status(StatusCode::kInvalidArgument, "local_planner sample counts must be >= 1 (product <= 1e5)");
  }
  for (double x : {goal_weight, heading_weight, clearance_weight, velocity_weight, goal_tolerance}) {
    if (!(x >= 0.0 && std::isfinite(x))) return Status(StatusCode::kInvalidArgument, "local_planner weights must be >= 0");
  }
  return costmap.validate();
}

Pose2D integrateUnicycle(const Pose2D& p, double v, double w, double dt) {
  if (std::fabs(w) < 1e-9) return Pose2D(p.x + v * dt * std::cos(p.theta), p.y + v * dt * std::sin(p.theta), p.theta);
  const double th = p.theta + w * dt, r = v / w;
  return Pose2D(p.x + r * (std::sin(th) - std::sin(p.theta)), p.y - r * (std::cos(th) - std::cos(p.theta)), th);
}

Pose2D selectLookahead(const std::vector<Pose2D>& path, const Pose2D& robot, double distance) {
  if (path.empty()) return robot;
  size_t nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < path.size(); ++i) {
    const double d = translationDistance(path[i], robot);
    if (d < best) {
      best = d;
      nearest = i;
    }
  }
  double travelled = 0.0;
  for (size_t i = nearest; i + 1 < path.size(); ++i) {
    travelled += translationDistance(path[i], path[i + 1]);
    if (travelled >= distance) return path[i + 1];
  }
  return path.back();
}

namespace {
// Score of one roll-out; infinite if it enters a non-traversable cell. `escape` > 0 (the robot
// stands on a blocked cell, grazing an obstacle): kInscribed cells within `escape` metres of the
// start are allowed, so the robot can get out (lethal ones never are).
double rollout(const Costmap& m, const Pose2D& robot, double v, double w, const Pose2D& goal, const DwaConfig& c,
               double escape, std::vector<Pose2D>* traj) {
  traj->clear();
  Pose2D p = robot;
  uint8_t worst = 0;
  const int steps = static_cast<int>(std::ceil(c.sim_time / c.sim_step - 1e-9));
  for (int i = 0; i < steps; ++i) {
    p = integrateUnicycle(p, v, w, c.sim_step);
    const uint8_t cost = m.costAt(p.x, p.y);
    if (!isTraversable(cost, c.costmap) &&
        !(cost == Costmap::kInscribed && translationDistance(p, robot) <= escape)) {
      return std::numeric_limits<double>::infinity();
    }
    worst = std::max<uint8_t>(worst, cost == Costmap::kUnknownCost ? c.costmap.unknown_cost : cost);
    traj->push_back(p);
    if (translationDistance(p, goal) <= c.goal_tolerance) break;  // no need to go past the goal
  }
  const double d = translationDistance(p, goal);
  const double heading = d > c.goal_tolerance ? std::fabs(normalizeAngle(std::atan2(goal.y - p.y, goal.x - p.x) - p.theta)) : 0.0;
  return c.goal_weight * d + c.heading_weight * heading + c.clearance_weight * worst / 252.0 - c.velocity_weight * v;
}
}  // namespace

Status computeDwaCommand(const Costmap& m, const Pose2D& robot, double v0, double w0, const Pose2D& goal,
                         const DwaConfig& c, DwaCommand* cmd) {
  *cmd = DwaCommand();
  Status st = c.validate();
  if (!st.ok()) return st;
  if (m.width <= 0 || m.height <= 0 || m.cost.size() != static_cast<size_t>(m.width) * m.height) {
    return Status(StatusCode::kInvalidArgument, "the costmap is empty or inconsistent");
  }
  if (!robot.isFinite() || !goal.isFinite() || !std::isfinite(v0) || !std::isfinite(w0)) {
    return Status(StatusCode::kInvalidArgument, "robot pose, velocity or goal is not finite");
  }
  const double dv = c.acc_v * c.control_period, dw = c.acc_w * c.control_period;
  const double goal_distance = translationDistance(robot, goal);
  if (goal_distance <= c.goal_tolerance) {  // arrived: brake within the acceleration limits
    cmd->arrived = true;
    cmd->v = v0 > 0 ? std::max(0.0, v0 - dv) : std::min(0.0, v0 + dv);
    cmd->w = w0 > 0 ? std::max(0.0, w0 - dw) : std::min(0.0, w0 + dw);
    return Status::Ok();
  }
  const double v_lo = std::max(c.min_v, std::min(v0, c.max_v) - dv);
  // Able to stop at the goal: v <= sqrt(2 a (d - tolerance)) (never binds for a lookahead point far
  // enough ahead).
  const double v_stop = std::sqrt(2.0 * c.acc_v * std::max(0.0, goal_distance - c.goal_tolerance));
  const double v_hi = std::max(v_lo, std::min({c.max_v, std::max(v0, c.min_v) + dv, v_stop}));
  const double w_lo = std::max(-c.max_w, std::min(w0, c.max_w) - dw);
  const double w_hi = std::min(c.max_w, std::max(w0, -c.max_w) + dw);
  double best = std::numeric_limits<double>::infinity();
  std::vector<Pose2D> traj;
  const double escape = isTraversable(m.costAt(robot.x, robot.y), c.costmap) ? 0.0 : c.costmap.inscribedRadius() + m.resolution;
  for (int i = 0; i < c.v_samples; ++i) {
    const double v = c.v_samples == 1 ? v_hi : v_lo + (v_hi - v_lo) * i / (c.v_samples - 1);
    for (int j = 0; j < c.w_samples; ++j) {
      const double w = c.w_samples == 1 ? 0.5 * (w_lo + w_hi) : w_lo + (w_hi - w_lo) * j / (c.w_samples - 1);
      const double score = rollout(m, robot, v, w, goal, c, escape, &traj);
      if (score < best) {
        best = score;
        cmd->v = v;
        cmd->w = w;
        cmd->trajectory = traj;
      }
    }
  }
  if (!std::isfinite(best)) {
    *cmd = DwaCommand();
    return Status(StatusCode::kNotFound, "no admissible velocity: every trajectory collides");
  }
  cmd->score = best;
  return Status::Ok();
}

}  // namespace core
}  // namespace splam_mm
