#include "splam_mm/bridge/planning_params.h"

#include "splam_mm/bridge/params.h"

namespace splam_mm {
namespace bridge {

core::Status readTopologicalConfig(const ParamSource& src, core::TopologicalPlannerConfig* p,
                                   core::PathFollowerConfig* f) {
  readParam(src, "planner/reverse_penalty", &p->reverse_penalty);
  readParam(src, "planner/distance_weight", &p->distance_weight);
  readParam(src, "planner/min_segment_length", &p->min_segment_length);
  readParam(src, "planner/goal_radius", &f->goal_radius);
  readParam(src, "planner/stuck_iterations", &f->stuck_iterations);
  readParam(src, "planner/progress_distance", &f->progress_distance);
  readParam(src, "planner/temporary_link_variance", &f->temporary_link_variance);
  readParam(src, "proximity/radius", &f->radius);
  const core::Status s = p->validate();
  return s.ok() ? f->validate() : s;
}

namespace {

void readCostmap(const ParamSource& src, core::CostmapConfig* c) {
  readParam(src, "costmap/robot_radius", &c->robot_radius);
  readParam(src, "costmap/inflation_radius", &c->inflation_radius);
  readParam(src, "costmap/cost_scaling", &c->cost_scaling);
  readParam(src, "costmap/allow_unknown", &c->allow_unknown);
  readParam(src, "costmap/unknown_cost", &c->unknown_cost);
}

void readDwa(const ParamSource& src, core::DwaConfig* d) {
  readParam(src, "local_planner/max_vel_x", &d->max_v);
  readParam(src, "local_planner/min_vel_x", &d->min_v);
  readParam(src, "local_planner/max_vel_theta", &d->max_w);
  readParam(src, "local_planner/acc_lim_x", &d->acc_v);
  readParam(src, "local_planner/acc_lim_theta", &d->acc_w);
  readParam(src, "local_planner/control_period", &d->control_period);
  readParam(src, "local_planner/sim_time", &d->sim_time);
  readParam(src, "local_planner/sim_step", &d->sim_step);
  readParam(src, "local_planner/v_samples", &d->v_samples);
  readParam(src, "local_planner/w_samples", &d->w_samples);
  readParam(src, "local_planner/goal_weight", &d->goal_weight);
  readParam(src, "local_planner/heading_weight", &d->heading_weight);
  readParam(src, "local_planner/clearance_weight", &d->clearance_weight);
  readParam(src, "local_planner/velocity_weight", &d->velocity_weight);
  readParam(src, "local_planner/goal_tolerance", &d->goal_tolerance);
}

void readController(const ParamSource& src, core::MetricControllerConfig* c) {
  readParam(src, "controller/lookahead", &c->lookahead);
  readParam(src, "controller/goal_tolerance", &c->goal_tolerance);
  readParam(src, "controller/replan_period", &c->replan_period);
  readParam(src, "controller/stuck_time", &c->stuck_time);
  readParam(src, "controller/progress_distance", &c->progress_distance);
  readParam(src, "controller/blocked_time", &c->blocked_time);
  readParam(src, "recovery/rotate_time", &c->rotate_time);
  readParam(src, "recovery/rotate_speed", &c->rotate_speed);
  readParam(src, "recovery/backup_distance", &c->backup_distance);
  readParam(src, "recovery/backup_speed", &c->backup_speed);
  readParam(src, "recovery/max_recoveries", &c->max_recoveries);
}

}  // namespace

core::Status readMetricConfig(const ParamSource& src, core::MetricControllerConfig* c,
                              core::LocalCostmapConfig* local) {
  core::CostmapConfig costmap;
  readCostmap(src, &costmap);
  c->global_planner.costmap = c->local_planner.costmap = local->costmap = costmap;
  readParam(src, "global_planner/cost_weight", &c->global_planner.cost_weight);
  readParam(src, "global_planner/goal_tolerance", &c->global_planner.goal_tolerance);
  readDwa(src, &c->local_planner);
  readController(src, c);
  readParam(src, "local_costmap/width", &local->width);
  readParam(src, "local_costmap/height", &local->height);
  readParam(src, "local_costmap/resolution", &local->resolution);
  readParam(src, "local_costmap/obstacle_range", &local->obstacle_range);
  readParam(src, "local_costmap/raytrace_range", &local->raytrace_range);
  readParam(src, "local_costmap/clearing_height", &local->clearing_height);
  const core::Status s = c->validate();
  return s.ok() ? local->validate() : s;
}

void readTopologicalNodeletParams(const ParamSource& src, TopologicalPlannerNodeletParams* p) {
  readParam(src, "map_frame", &p->map_frame);
  readParam(src, "base_frame", &p->base_frame);
  readParam(src, "set_goal_timeout", &p->set_goal_timeout);
  readParam(src, "use_move_base", &p->use_move_base);
  readParam(src, "update_period", &p->update_period);
}

void readMetricNodeletParams(const ParamSource& src, MetricPlannerNodeletParams* p) {
  readParam(src, "map_frame", &p->map_frame);
  readParam(src, "odom_frame", &p->odom_frame);
  readParam(src, "base_frame", &p->base_frame);
  readParam(src, "camera_frame", &p->camera_frame);
  readParam(src, "stale_timeout", &p->stale_timeout);
}

void readObstacleDetectionNodeletParams(const ParamSource& src, ObstacleDetectionNodeletParams* p) {
  readParam(src, "base_frame", &p->base_frame);
}

void readPatrolNodeletParams(const ParamSource& src, PatrolNodeletParams* p) {
  readParam(src, "retry_delay", &p->retry_delay);
  readParam(src, "dwell_time", &p->dwell_time);
  readParam(src, "waypoints", &p->waypoints);
  readParam(src, "autostart", &p->autostart);
}

core::Status readGroundSegmentationConfig(const ParamSource& src, core::GroundSegmentationConfig* c) {
  readParam(src, "obstacles/ground_max_angle", &c->ground_max_angle);
  readParam(src, "obstacles/max_height", &c->max_height);
  readParam(src, "obstacles/max_ground_height", &c->max_ground_height);
  readParam(src, "obstacles/min_obstacle_height", &c->min_obstacle_height);
  readParam(src, "obstacles/normal_radius", &c->normal_radius);
  readParam(src, "obstacles/min_neighbors", &c->min_neighbors);
  readParam(src, "obstacles/decimation", &c->decimation);
  readParam(src, "obstacles/max_depth", &c->max_depth);
  readParam(src, "obstacles/normal_step", &c->normal_step);
  readParam(src, "obstacles/max_depth_jump", &c->max_depth_jump);
  return c->validate();
}

}  // namespace bridge
}  // namespace splam_mm
