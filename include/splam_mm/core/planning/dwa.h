// Dynamic Window Approach local planner (Fox, Burgard & Thrun 1997) of the metrical path planner
// (issue 7). Samples (v, w) in the dynamic window (current velocity +/- acceleration * control
// period, within the limits), rolls each out as a unicycle for sim_time, drops trajectories that
// enter a non-traversable cell (when the robot already stands on one, grazing an obstacle, the
// kInscribed cells within the inscribed radius of it are allowed so that it can get out), and keeps
// the lowest
//   goal_weight * distance(end, goal) + heading_weight * |heading error at the end|
//   + clearance_weight * (highest cell cost on the trajectory) / 252 - velocity_weight * v.
// The goal is a point ahead on the global path (selectLookahead); v is capped so that the robot can
// stop within goal_tolerance of it, and within goal_tolerance the command brakes to zero. Deterministic.
#pragma once

#include <vector>

#include "splam_mm/core/planning/costmap.h"

namespace splam_mm {
namespace core {

struct DwaConfig {
  double max_v = 0.5, min_v = 0.0;  // `local_planner/max_vel_x`, `min_vel_x` (m/s)
  double max_w = 1.0;               // `local_planner/max_vel_theta` (rad/s)
  double acc_v = 0.5, acc_w = 1.5;  // `local_planner/acc_lim_x`, `acc_lim_theta` (m/s^2, rad/s^2)
  double control_period = 0.1;      // s between commands (the window's width)
  double sim_time = 2.0, sim_step = 0.1;  // s
  int v_samples = 7, w_samples = 21;
  double goal_weight = 1.0;         // per m
  double heading_weight = 0.3;      // per rad
  double clearance_weight = 0.5;    // per unit of normalized cost
  double velocity_weight = 0.2;     // per m/s
  double goal_tolerance = 0.1;      // m: within it `arrived`, braking to zero
  CostmapConfig costmap;            // traversability (robot radius, unknown space)
  Status validate() const;
};

struct DwaCommand {
  double v = 0.0, w = 0.0;          // m/s, rad/s (zero on failure)
  bool arrived = false;
  double score = 0.0;
  std::vector<Pose2D> trajectory;   // the chosen roll-out
};

/** One command. kInvalidArgument for a bad config/costmap or non-finite inputs, kNotFound when no
 *  sampled velocity is admissible (all trajectories collide): the command is then zero. */
Status computeDwaCommand(const Costmap& costmap, const Pose2D& robot, double v, double w, const Pose2D& goal,
                         const DwaConfig& config, DwaCommand* command);

/** The pose `distance` metres along `path` after its pose nearest to `robot` (the last if shorter). */
Pose2D selectLookahead(const std::vector<Pose2D>& path, const Pose2D& robot, double distance);

/** Unicycle motion for `dt` at (v, w), exact arc. */
Pose2D integrateUnicycle(const Pose2D& pose, double v, double w, double dt);

}  // namespace core
}  // namespace splam_mm
