#include "splam_mm/bridge/planning_params.h"

#include "splam_mm/bridge/params.h"

namespace splam_mm {
namespace bridge {

core::Status readTopologicalConfig(const ParamSource& nh, core::TopologicalPlannerConfig* p,
                                   core::PathFollowerConfig* f) {
  readParam(nh, "planner/reverse_penalty", &p->reverse_penalty);
  readParam(nh, "planner/distance_weight", &p->distance_weight);
  readParam(nh, "planner/min_segment_length", &p->min_segment_length);
  readParam(nh, "planner/goal_radius", &f->goal_radius);
  readParam(nh, "planner/stuck_iterations", &f->stuck_iterations);
  readParam(nh, "planner/progress_distance", &f->progress_distance);
  readParam(nh, "planner/temporary_link_variance", &f->temporary_link_variance);
  readParam(nh, "proximity/radius", &f->radius);
  const core::Status s = p->validate();
  return s.ok() ? f->validate() : s;
}

namespace {

void readCostmap(const ParamSource& nh, core::CostmapConfig* c) {
  readParam(nh, "costmap/robot_radius", &c->robot_radius);
  readParam(nh, "costmap/footprint_padding", &c->footprint_padding);
  readParam(nh, "costmap/inflation_radius", &c->inflation_radius);
  readParam(nh, "costmap/cost_scaling", &c->cost_scaling);
  readParam(nh, "costmap/allow_unknown", &c->allow_unknown);
  readParam(nh, "costmap/unknown_cost", &c->unknown_cost);
}

void readDwa(const ParamSource& nh, core::DwaConfig* d) {
  readParam(nh, "local_planner/max_vel_x", &d->max_v);
  readParam(nh, "local_planner/min_vel_x", &d->min_v);
  readParam(nh, "local_planner/max_vel_theta", &d->max_w);
  readParam(nh, "local_planner/acc_lim_x", &d->acc_v);
  readParam(nh, "local_planner/acc_lim_theta", &d->acc_w);
  readParam(nh, "local_planner/control_period", &d->control_period);
  readParam(nh, "local_planner/sim_time", &d->sim_time);
  readParam(nh, "local_planner/sim_step", &d->sim_step);
  readParam(nh, "local_planner/v_samples", &d->v_samples);
  readParam(nh, "local_planner/w_samples", &d->w_samples);
  readParam(nh, "local_planner/goal_weight", &d->goal_weight);
  readParam(nh, "local_planner/heading_weight", &d->heading_weight);
  readParam(nh, "local_planner/clearance_weight", &d->clearance_weight);
  readParam(nh, "local_planner/velocity_weight", &d->velocity_weight);
  readParam(nh, "local_planner/goal_tolerance", &d->goal_tolerance);
}

void readController(const ParamSource& nh, core::MetricControllerConfig* c) {
  readParam(nh, "controller/lookahead", &c->lookahead);
  readParam(nh, "controller/goal_tolerance", &c->goal_tolerance);
  readParam(nh, "controller/replan_period", &c->replan_period);
  readParam(nh, "controller/stuck_time", &c->stuck_time);
  readParam(nh, "controller/progress_distance", &c->progress_distance);
  readParam(nh, "controller/blocked_time", &c->blocked_time);
  readParam(nh, "recovery/rotate_time", &c->rotate_time);
  readParam(nh, "recovery/rotate_speed", &c->rotate_speed);
  readParam(nh, "recovery/backup_distance", &c->backup_distance);
  readParam(nh, "recovery/backup_speed", &c->backup_speed);
  readParam(nh, "recovery/max_recoveries", &c->max_recoveries);
}

}  // namespace

core::Status readMetricConfig(const ParamSource& nh, core::MetricControllerConfig* c,
                              core::LocalCostmapConfig* local) {
  core::CostmapConfig costmap;
  readCostmap(nh, &costmap);
  c->global_planner.costmap = c->local_planner.costmap = local->costmap = costmap;
  readParam(nh, "global_planner/cost_weight", &c->global_planner.cost_weight);
  readParam(nh, "global_planner/goal_tolerance", &c->global_planner.goal_tolerance);
  readDwa(nh, &c->local_planner);
  readController(nh, c);
  readParam(nh, "local_costmap/width", &local->width);
  readParam(nh, "local_costmap/height", &local->height);
  readParam(nh, "local_costmap/resolution", &local->resolution);
  readParam(nh, "local_costmap/obstacle_range", &local->obstacle_range);
  readParam(nh, "local_costmap/raytrace_range", &local->raytrace_range);
  readParam(nh, "local_costmap/clearing_height", &local->clearing_height);
  const core::Status s = c->validate();
  return s.ok() ? local->validate() : s;
}

void readTopologicalNodeletParams(const ParamSource& nh, TopologicalPlannerNodeletParams* p) {
  readParam(nh, "map_frame", &p->map_frame);
  readParam(nh, "base_frame", &p->base_frame);
  readParam(nh, "set_goal_timeout", &p->set_goal_timeout);
  readParam(nh, "use_move_base", &p->use_move_base);
  readParam(nh, "update_period", &p->update_period);
}

void readMetricNodeletParams(const ParamSource& nh, MetricPlannerNodeletParams* p) {
  readParam(nh, "map_frame", &p->map_frame);
  readParam(nh, "odom_frame", &p->odom_frame);
  readParam(nh, "base_frame", &p->base_frame);
  readParam(nh, "camera_frame", &p->camera_frame);
  readParam(nh, "stale_timeout", &p->stale_timeout);
  readParam(nh, "feedback_period", &p->feedback_period);
}

void readObstacleDetectionNodeletParams(const ParamSource& nh, ObstacleDetectionNodeletParams* p) {
  readParam(nh, "base_frame", &p->base_frame);
  readParam(nh, "obstacles/period", &p->period);
}

void readPatrolNodeletParams(const ParamSource& nh, PatrolNodeletParams* p) {
  readParam(nh, "retry_delay", &p->retry_delay);
  readParam(nh, "dwell_time", &p->dwell_time);
  readParam(nh, "waypoints", &p->waypoints);
  readParam(nh, "autostart", &p->autostart);
}

core::Status readGroundSegmentationConfig(const ParamSource& nh, core::GroundSegmentationConfig* c) {
  readParam(nh, "obstacles/ground_max_angle", &c->ground_max_angle);
  readParam(nh, "obstacles/max_height", &c->max_height);
  readParam(nh, "obstacles/max_ground_height", &c->max_ground_height);
  readParam(nh, "obstacles/min_obstacle_height", &c->min_obstacle_height);
  readParam(nh, "obstacles/normal_radius", &c->normal_radius);
  readParam(nh, "obstacles/min_neighbors", &c->min_neighbors);
  readParam(nh, "obstacles/decimation", &c->decimation);
  readParam(nh, "obstacles/max_depth", &c->max_depth);
  readParam(nh, "obstacles/normal_step", &c->normal_step);
  readParam(nh, "obstacles/max_depth_jump", &c->max_depth_jump);
  return c->validate();
}

}  // namespace bridge
}  // namespace splam_mm
