// The metrical path planner's control loop (issue 7, DESIGN.md §1 "Planning on top"), ROS-free:
// the MetricPlanner nodelet calls step() every control period with the inflated local costmap and
// the robot pose; the global costmap comes from the SLAM grid (setGlobalCostmap).
//  - global plan: A* (planGridPath) on the global costmap merged with the local costmap's
//    observations (a person in the way is planned around); if that fails, on the global costmap
//    alone; if that fails too, the goal fails (zero command). Re-planned when the goal or the global
//    costmap changes and every replan_period;
//  - local control: DWA on the local window merged with the global costmap, towards the point
//    `lookahead` metres along the global path (the goal itself at the end);
//  - recovery when stuck (no progress_distance closer to the goal within stuck_time, or no
//    admissible DWA command for blocked_time): rotate in place for rotate_time, then back up
//    backup_distance (when the cells behind are free); after max_recoveries the goal fails;
//  - success within goal_tolerance of the goal position; non-finite inputs give a zero command.
#pragma once

#include <string>
#include <vector>

#include "splam_mm/core/planning/dwa.h"
#include "splam_mm/core/planning/grid_planner.h"

namespace splam_mm {
namespace core {

struct MetricControllerConfig {
  GridPlannerConfig global_planner;
  DwaConfig local_planner;
  /** `controller/lookahead` (m) along the global path for the DWA goal. */
  double lookahead = 1.0;
  /** `controller/goal_tolerance` (m): goal reached. */
  double goal_tolerance = 0.2;
  /** `controller/replan_period` (s). */
  double replan_period = 2.0;
  /** `controller/stuck_time` (s) and `controller/progress_distance` (m). */
  double stuck_time = 8.0, progress_distance = 0.2;
  /** `controller/blocked_time` (s) without an admissible DWA command before a recovery. */
  double blocked_time = 1.5;
  /** `recovery/rotate_time` (s) at `recovery/rotate_speed` (rad/s). */
  double rotate_time = 3.0, rotate_speed = 0.8;
  /** `recovery/backup_distance` (m) at `recovery/backup_speed` (m/s). */
  double backup_distance = 0.3, backup_speed = 0.15;
  /** `recovery/max_recoveries` before the goal fails. */
  int max_recoveries = 3;
  Status validate() const;
};

enum class MetricState { kIdle, kDriving, kRotating, kBackingUp, kSucceeded, kFailed };
const char* metricStateName(MetricState state);

struct MetricCommand {
  double v = 0.0, w = 0.0;       // m/s, rad/s (zero unless driving or recovering)
  MetricState state = MetricState::kIdle;
  std::string reason;            // why it failed, or why this command is zero
  bool replanned = false;        // the global path was re-planned in this step
};

/** Cells of `into` take the combination with `from` at their centres: unknown in one gives the
 *  other, otherwise the higher cost. Cells of `into` outside `from` are unchanged. */
void mergeCostmap(const Costmap& from, Costmap* into);

class MetricController {
 public:
  explicit MetricController(const MetricControllerConfig& config = {});
  /** kInvalidArgument for a bad config (then every step fails). */
  Status init();
  /** The global costmap (map frame); the path is re-planned at the next step. */
  void setGlobalCostmap(const Costmap& costmap);
  bool hasGlobalCostmap() const { return global_.width > 0; }
  /** A new goal (map frame). kInvalidArgument for a non-finite pose (the current goal stays). */
  Status setGoal(const Pose2D& goal);
  void cancel();
  /** One control step at time `now` (s) with the robot's pose and velocity (m/s, rad/s) and the
   *  inflated local costmap in the same frame. */
  MetricCommand step(const Costmap& local, const Pose2D& robot, double v, double w, double now);

  MetricState state() const { return state_; }
  const GridPath& path() const { return path_; }
  const Pose2D& goal() const { return goal_; }
  int recoveries() const { return recoveries_; }

 private:
  MetricCommand fail(const std::string& reason);
  bool replan(const Costmap& local, const Pose2D& robot, double now, std::string* why);
  MetricCommand recover(const Costmap& local, const Pose2D& robot, double now);
  MetricCommand startRecovery(const Pose2D& robot, double now, const std::string& why);

  MetricControllerConfig config_;
  Status config_status_;
  Costmap global_;
  bool global_changed_ = false;
  Pose2D goal_;
  MetricState state_ = MetricState::kIdle;
  std::string reason_;
  GridPath path_;
  bool need_plan_ = false;
  double last_plan_ = -1e300;
  double progress_ref_distance_ = 0.0, progress_ref_time_ = 0.0;
  double blocked_since_ = -1.0;
  double recovery_start_ = 0.0;
  Pose2D recovery_pose_;
  int recoveries_ = 0;
};

}  // namespace core
}  // namespace splam_mm
