#include "splam_mm/bridge/params.h"

namespace splam_mm {
namespace bridge {

void readParam(const ros::NodeHandle& nh, const std::string& name, float* value) {
  double v = *value;
  nh.param(name, v, v);
  *value = static_cast<float>(v);
}

namespace {

void readMemory(const ParamSource& src, core::MemoryConfig* m) {
  readParam(src, "memory/stm_size", &m->stm_size);
  readParam(src, "memory/time_limit", &m->time_limit);
  readParam(src, "memory/max_retrieved", &m->max_retrieved);
  readParam(src, "memory/path_immunization_ratio", &m->path_immunization_ratio);
  readParam(src, "memory/similarity_threshold", &m->similarity_threshold);
  readParam(src, "memory/graph_reduction", &m->graph_reduction);
  readParam(src, "memory/min_translation", &m->min_translation);
  readParam(src, "memory/min_rotation", &m->min_rotation);
}

void readLaser(const ParamSource& src, core::EngineConfig* c) {
  readParam(src, "laser/enabled", &c->use_laser);
  readParam(src, "icp/correspondence_ratio", &c->icp.correspondence_ratio);
  readParam(src, "icp/max_correspondence_distance", &c->icp.max_correspondence_distance);
  readParam(src, "icp/initial_correspondence_distance", &c->icp.initial_correspondence_distance);
  readParam(src, "icp/iterations", &c->icp.max_iterations);
  readParam(src, "icp/information_scale", &c->icp.information_scale);
  readParam(src, "icp/neighbor_map_nodes", &c->neighbor_map_nodes);
  readParam(src, "icp/neighbor_translation_sigma", &c->neighbor_translation_sigma);
  readParam(src, "icp/neighbor_rotation_sigma", &c->neighbor_rotation_sigma);
  readParam(src, "proximity/radius", &c->proximity.radius);
  readParam(src, "proximity/close_radius", &c->proximity.close_radius);
  c->proximity.icp = c->icp;  // proximity/icp/* override a few for the proximity links
  readParam(src, "proximity/icp/correspondence_ratio", &c->proximity.icp.correspondence_ratio);
  readParam(src, "proximity/icp/initial_correspondence_distance", &c->proximity.icp.initial_correspondence_distance);
  readParam(src, "proximity/icp/max_translation", &c->proximity.icp.max_translation);
  readParam(src, "proximity/icp/information_scale", &c->proximity.icp.information_scale);
  core::CorrelativeConfig& k = c->proximity.correlative;
  readParam(src, "proximity/correlative/mode", &k.mode);
  readParam(src, "proximity/correlative/window_translation", &k.window_translation);
  readParam(src, "proximity/correlative/window_rotation", &k.window_rotation);
  readParam(src, "proximity/correlative/resolution", &k.resolution);
  readParam(src, "proximity/correlative/angular_step", &k.angular_step);
  readParam(src, "proximity/correlative/sigma", &k.sigma);
  readParam(src, "proximity/correlative/max_points", &k.max_points);
  readParam(src, "proximity/correlative/min_score", &k.min_score);
  readParam(src, "proximity/correlative/ambiguity_radius", &k.ambiguity_radius);
  readParam(src, "proximity/correlative/max_ambiguity", &k.max_ambiguity);
  readParam(src, "proximity/correlative/icp_initial_distance", &c->proximity.correlative_icp_initial_distance);
  readParam(src, "proximity/correlative/max_searches", &c->proximity.correlative_max_searches);
  readParam(src, "proximity/verify/max_translation_constraint", &c->proximity.verify_max_translation_constraint);
  readParam(src, "proximity/verify/window_translation", &c->proximity.verify_window_translation);
  readParam(src, "proximity/verify/window_rotation", &c->proximity.verify_window_rotation);
  c->memory.proximity_radius = c->proximity.radius;  // R is also Heuristic 2's radius
  readParam(src, "grid/resolution", &c->grid.resolution);
}

core::Status readBackend(const ParamSource& src, const std::string& name, core::OptimizerBackend* backend) {
  std::string text = core::backendName(*backend);
  readParam(src, name, &text);
  if (!core::parseBackend(text, backend)) {
    return core::Status(core::StatusCode::kInvalidArgument,
                        "parameter " + name + " must be toro or exact, not '" + text + "'");
  }
  return core::Status::Ok();
}

core::Status readTreeInitialization(const ParamSource& src, const std::string& name, core::TreeInitialization* init) {
  std::string text = core::treeInitializationName(*init);
  readParam(src, name, &text);
  if (!core::parseTreeInitialization(text, init)) {
    return core::Status(core::StatusCode::kInvalidArgument, "parameter " + name +
                        " must be given, tree, chordal_rotations or chordal, not '" + text + "'");
  }
  return core::Status::Ok();
}

core::Status readVisionAndOptimizer(const ParamSource& src, core::EngineConfig* c) {
  readParam(src, "vision/enabled", &c->use_vision);
  std::string detector = core::detectorTypeName(c->features.detector);
  readParam(src, "features/detector", &detector);
  core::Status s = core::parseDetectorType(detector, &c->features.detector);
  if (!s.ok()) return s;
  readParam(src, "features/max_features", &c->features.max_features);
  readParam(src, "features/max_width", &c->features.max_width);
  readParam(src, "features/sift_contrast_threshold", &c->features.sift_contrast_threshold);
  readParam(src, "features/sift_edge_threshold", &c->features.sift_edge_threshold);
  std::string index = core::floatIndexTypeName(c->loop_closure.vocabulary.float_index);
  readParam(src, "vocabulary/float_index", &index);
  if (!(s = core::parseFloatIndexType(index, &c->loop_closure.vocabulary.float_index)).ok()) return s;
  readParam(src, "vocabulary/nndr_ratio", &c->loop_closure.vocabulary.nndr_ratio);
  readParam(src, "vocabulary/background_rebuild", &c->loop_closure.vocabulary.background_rebuild);
  readParam(src, "vocabulary/rebuild_swap_after", &c->loop_closure.vocabulary.rebuild_swap_after);
  readParam(src, "vocabulary/rebuild_wait", &c->loop_closure.vocabulary.rebuild_wait);
  readParam(src, "loop_closure/threshold", &c->loop_closure.threshold);
  readParam(src, "loop_closure/icp_refinement", &c->refine_loop_closures);
  readParam(src, "registration/min_inliers", &c->registration.min_inliers);
  std::string estimation = core::estimationTypeName(c->registration.estimation);
  readParam(src, "registration/estimation", &estimation);
  if (!(s = core::parseEstimationType(estimation, &c->registration.estimation)).ok()) return s;
  readParam(src, "registration/pnp_reprojection_error", &c->registration.pnp_reprojection_error);
  if (!(s = readBackend(src, "optimizer/backend", &c->optimizer.backend)).ok()) return s;
  readParam(src, "optimizer/iterations", &c->optimizer.iterations);
  readParam(src, "optimizer/toro_iterations", &c->optimizer.toro_iterations);
  readParam(src, "optimizer/max_link_chi2", &c->optimizer.max_link_chi2);
  readParam(src, "optimizer/epsilon", &c->optimizer.epsilon);
  readParam(src, "optimizer/toro_constant_step", &c->optimizer.toro_constant_step);
  if (!(s = readTreeInitialization(src, "optimizer/toro_init", &c->optimizer.toro_init)).ok()) return s;
  readParam(src, "optimizer/toro_first_iteration", &c->optimizer.toro_first_iteration);
  readParam(src, "optimizer/toro_refine_iterations", &c->optimizer.toro_refine_iterations);
  readParam(src, "optimizer/toro_refine_rate", &c->optimizer.toro_refine_rate);
  readParam(src, "optimizer/toro_recompute_preconditioner",
            &c->optimizer.toro_recompute_preconditioner);
  readParam(src, "optimizer/toro_principal_clamp", &c->optimizer.toro_principal_clamp);
  readParam(src, "optimizer/robust_phi", &c->optimizer.robust_phi);
  readParam(src, "optimizer/rejection_fraction", &c->optimizer.rejection_fraction);
  readParam(src, "optimizer/max_rejection_rounds", &c->optimizer.max_rejection_rounds);
  readParam(src, "global_map/optimize_max_nodes", &c->global_map.optimize_max_nodes);
  if (!(s = readBackend(src, "global_map/backend", &c->global_map.backend)).ok()) return s;
  return core::Status::Ok();
}

}  // namespace

core::Status readEngineConfig(const ParamSource& src, core::EngineConfig* c) {
  readParam(src, "acquisition_period", &c->acquisition_period);
  readParam(src, "odometry/linear_variance", &c->odometry_linear_variance);
  readParam(src, "odometry/angular_variance", &c->odometry_angular_variance);
  readParam(src, "odometry/linear_sigma_per_m", &c->odometry_linear_sigma_per_m);
  readParam(src, "odometry/angular_sigma_per_rad", &c->odometry_angular_sigma_per_rad);
  readParam(src, "odometry/angular_sigma_per_m", &c->odometry_angular_sigma_per_m);
  readParam(src, "odometry/fuse_with_icp", &c->fuse_odometry_with_icp);
  readMemory(src, &c->memory);
  readLaser(src, c);
  core::Status s = readVisionAndOptimizer(src, c);
  if (!s.ok()) return s;
  return c->validate();
}

core::Status readEngineConfig(const ros::NodeHandle& src, core::EngineConfig* c) {
  return readEngineConfig(RosParamSource(src), c);
}

void readSlamNodeletParams(const ParamSource& src, SlamNodeletParams* p) {
  readParam(src, "map_frame", &p->map_frame);
  readParam(src, "odom_frame", &p->odom_frame);
  readParam(src, "base_frame", &p->base_frame);
  readParam(src, "tf_rate", &p->tf_rate);
  readParam(src, "tf_tolerance", &p->tf_tolerance);
  readParam(src, "database_path", &p->database_path);
  readParam(src, "delete_database_on_start", &p->delete_database_on_start);
  readParam(src, "subscribe_scan", &p->subscribe_scan);
  readParam(src, "subscribe_rgbd", &p->subscribe_rgbd);
  readParam(src, "approx_sync", &p->approx_sync);
  readParam(src, "rgbd_tolerance", &p->rgbd_tolerance);
}

core::Status readMapOutputParams(const ParamSource& src, MapOutputParams* p) {
  readParam(src, "map_3d_period", &p->map_3d_period);
  readParam(src, "octomap/path", &p->octomap_path);
  if (!(p->map_3d_period >= 0.0)) {
    return core::Status(core::StatusCode::kInvalidArgument, "parameter map_3d_period must be >= 0 (s)");
  }
  return readCloudMapConfig(src, &p->cloud);
}

core::Status readCloudMapConfig(const ParamSource& src, core::CloudMapConfig* c) {
  readParam(src, "cloud/decimation", &c->decimation);
  readParam(src, "cloud/max_depth", &c->max_depth);
  readParam(src, "cloud/voxel_size", &c->voxel_size);
  readParam(src, "octomap/resolution", &c->octomap_resolution);
  return c->validate();
}

}  // namespace bridge
}  // namespace splam_mm
