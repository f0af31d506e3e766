#include "splam_mm/bridge/params.h"

#include <cmath>
#include <cstdio>

namespace splam_mm {
namespace bridge {
namespace {

ParamObserver& observer() {
  static ParamObserver o;
  return o;
}

}  // namespace

void setParamObserver(ParamObserver o) { observer() = std::move(o); }

namespace detail {
const ParamObserver& paramObserver() { return observer(); }
std::string paramText(bool v) { return v ? "true" : "false"; }
std::string paramText(int v) { return std::to_string(v); }
std::string paramText(double v) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.10g", v);
  return text;
}
std::string paramText(const std::string& v) { return v; }
}  // namespace detail

void readParam(const ros::NodeHandle& nh, const std::string& name, float* value) {
  readParam(RosParamSource(nh), name, value);
}

void readParam(const ParamSource& source, const std::string& name, float* value) {
  double v = *value;
  source.read(name, &v);
  *value = static_cast<float>(v);
  if (!observer()) return;
  char text[32];
  std::snprintf(text, sizeof(text), "%.7g", static_cast<double>(*value));  // a float's digits
  observer()(name, text);
}

namespace {

core::Status readMemory(const ParamSource& nh, core::MemoryConfig* m) {
  readParam(nh, "memory/stm_size", &m->stm_size);
  readParam(nh, "memory/time_limit", &m->time_limit);
  readParam(nh, "memory/max_retrieved", &m->max_retrieved);
  readParam(nh, "memory/path_immunization_ratio", &m->path_immunization_ratio);
  readParam(nh, "memory/similarity_threshold", &m->similarity_threshold);
  readParam(nh, "memory/graph_reduction", &m->graph_reduction);
  std::string rule = core::transferRuleName(m->transfer_rule);
  readParam(nh, "memory/transfer_rule", &rule);
  readParam(nh, "memory/min_translation", &m->min_translation);
  readParam(nh, "memory/min_rotation", &m->min_rotation);
  return core::parseTransferRule(rule, &m->transfer_rule);
}

void readLaser(const ParamSource& nh, core::EngineConfig* c) {
  readParam(nh, "laser/enabled", &c->use_laser);
  readParam(nh, "icp/correspondence_ratio", &c->icp.correspondence_ratio);
  readParam(nh, "icp/max_correspondence_distance", &c->icp.max_correspondence_distance);
  readParam(nh, "icp/initial_correspondence_distance", &c->icp.initial_correspondence_distance);
  readParam(nh, "icp/iterations", &c->icp.max_iterations);
  readParam(nh, "icp/information_scale", &c->icp.information_scale);
  readParam(nh, "icp/neighbor_map_nodes", &c->neighbor_map_nodes);
  readParam(nh, "laser/max_points", &c->scan_max_points);
  readParam(nh, "icp/neighbor_translation_sigma", &c->neighbor_translation_sigma);
  readParam(nh, "icp/neighbor_rotation_sigma", &c->neighbor_rotation_sigma);
  readParam(nh, "proximity/radius", &c->proximity.radius);
  readParam(nh, "proximity/close_radius", &c->proximity.close_radius);
  readParam(nh, "proximity/retrieve_from_ltm", &c->proximity_retrieval);
  c->proximity.icp = c->icp;  // proximity/icp/* override a few for the proximity links
  readParam(nh, "proximity/icp/correspondence_ratio", &c->proximity.icp.correspondence_ratio);
  readParam(nh, "proximity/icp/initial_correspondence_distance", &c->proximity.icp.initial_correspondence_distance);
  readParam(nh, "proximity/icp/max_translation", &c->proximity.icp.max_translation);
  readParam(nh, "proximity/icp/information_scale", &c->proximity.icp.information_scale);
  core::CorrelativeConfig& k = c->proximity.correlative;
  readParam(nh, "proximity/correlative/mode", &k.mode);
  readParam(nh, "proximity/correlative/window_translation", &k.window_translation);
  readParam(nh, "proximity/correlative/window_rotation", &k.window_rotation);
  readParam(nh, "proximity/correlative/resolution", &k.resolution);
  readParam(nh, "proximity/correlative/angular_step", &k.angular_step);
  readParam(nh, "proximity/correlative/sigma", &k.sigma);
  readParam(nh, "proximity/correlative/max_points", &k.max_points);
  readParam(nh, "proximity/correlative/min_score", &k.min_score);
  readParam(nh, "proximity/correlative/ambiguity_radius", &k.ambiguity_radius);
  readParam(nh, "proximity/correlative/max_ambiguity", &k.max_ambiguity);
  readParam(nh, "proximity/correlative/icp_initial_distance", &c->proximity.correlative_icp_initial_distance);
  readParam(nh, "proximity/correlative/max_searches", &c->proximity.correlative_max_searches);
  readParam(nh, "proximity/verify/max_translation_constraint", &c->proximity.verify_max_translation_constraint);
  readParam(nh, "proximity/verify/window_translation", &c->proximity.verify_window_translation);
  readParam(nh, "proximity/verify/window_rotation", &c->proximity.verify_window_rotation);
  c->memory.proximity_radius = c->proximity.radius;  // R is also Heuristic 2's radius
  readParam(nh, "grid/resolution", &c->grid.resolution);
}

core::Status readBackend(const ParamSource& nh, const std::string& name, core::OptimizerBackend* backend) {
  std::string text = core::backendName(*backend);
  readParam(nh, name, &text);
  if (!core::parseBackend(text, backend)) {
    return core::Status(core::StatusCode::kInvalidArgument,
                        "parameter " + name + " must be toro or exact, not '" + text + "'");
  }
  return core::Status::Ok();
}

core::Status readTreeInitialization(const ParamSource& nh, const std::string& name, core::TreeInitialization* init) {
  std::string text = core::treeInitializationName(*init);
  readParam(nh, name, &text);
  if (!core::parseTreeInitialization(text, init)) {
    return core::Status(core::StatusCode::kInvalidArgument, "parameter " + name +
                        " must be given, tree, chordal_rotations or chordal, not '" + text + "'");
  }
  return core::Status::Ok();
}

core::Status readVisionAndOptimizer(const ParamSource& nh, core::EngineConfig* c) {
  readParam(nh, "vision/enabled", &c->use_vision);
  std::string detector = core::detectorTypeName(c->features.detector);
  readParam(nh, "features/detector", &detector);
  core::Status s = core::parseDetectorType(detector, &c->features.detector);
  if (!s.ok()) return s;
  readParam(nh, "features/max_features", &c->features.max_features);
  readParam(nh, "features/max_width", &c->features.max_width);
  readParam(nh, "features/sift_contrast_threshold", &c->features.sift_contrast_threshold);
  readParam(nh, "features/sift_edge_threshold", &c->features.sift_edge_threshold);
  readParam(nh, "features/orb_fast_threshold", &c->features.orb_fast_threshold);
  readParam(nh, "features/orb_edge_threshold", &c->features.orb_edge_threshold);
  readParam(nh, "features/orb_patch_size", &c->features.orb_patch_size);
  readParam(nh, "features/orb_scale_factor", &c->features.orb_scale_factor);
  readParam(nh, "features/orb_levels", &c->features.orb_levels);
  readParam(nh, "features/upright", &c->features.upright);
  readParam(nh, "features/gftt_quality", &c->features.gftt_quality);
  readParam(nh, "features/gftt_min_distance", &c->features.gftt_min_distance);
  std::string index = core::floatIndexTypeName(c->loop_closure.vocabulary.float_index);
  readParam(nh, "vocabulary/float_index", &index);
  if (!(s = core::parseFloatIndexType(index, &c->loop_closure.vocabulary.float_index)).ok()) return s;
  std::string binary = core::binaryIndexTypeName(c->loop_closure.vocabulary.binary_index);
  readParam(nh, "vocabulary/binary_index", &binary);
  if (!(s = core::parseBinaryIndexType(binary, &c->loop_closure.vocabulary.binary_index)).ok()) return s;
  readParam(nh, "vocabulary/nndr_ratio", &c->loop_closure.vocabulary.nndr_ratio);
  readParam(nh, "vocabulary/background_rebuild", &c->loop_closure.vocabulary.background_rebuild);
  readParam(nh, "vocabulary/rebuild_swap_after", &c->loop_closure.vocabulary.rebuild_swap_after);
  readParam(nh, "vocabulary/rebuild_wait", &c->loop_closure.vocabulary.rebuild_wait);
  readParam(nh, "loop_closure/threshold", &c->loop_closure.threshold);
  readParam(nh, "loop_closure/icp_refinement", &c->refine_loop_closures);
  readParam(nh, "registration/min_inliers", &c->registration.min_inliers);
  std::string estimation = core::estimationTypeName(c->registration.estimation);
  readParam(nh, "registration/estimation", &estimation);
  if (!(s = core::parseEstimationType(estimation, &c->registration.estimation)).ok()) return s;
  readParam(nh, "registration/pnp_reprojection_error", &c->registration.pnp_reprojection_error);
  if (!(s = readBackend(nh, "optimizer/backend", &c->optimizer.backend)).ok()) return s;
  readParam(nh, "optimizer/iterations", &c->optimizer.iterations);
  readParam(nh, "optimizer/toro_iterations", &c->optimizer.toro_iterations);
  readParam(nh, "optimizer/max_link_chi2", &c->optimizer.max_link_chi2);
  readParam(nh, "optimizer/epsilon", &c->optimizer.epsilon);
  readParam(nh, "optimizer/toro_constant_step", &c->optimizer.toro_constant_step);
  if (!(s = readTreeInitialization(nh, "optimizer/toro_init", &c->optimizer.toro_init)).ok()) return s;
  readParam(nh, "optimizer/toro_first_iteration", &c->optimizer.toro_first_iteration);
  readParam(nh, "optimizer/toro_refine_iterations", &c->optimizer.toro_refine_iterations);
  readParam(nh, "optimizer/toro_refine_rate", &c->optimizer.toro_refine_rate);
  readParam(nh, "optimizer/toro_recompute_preconditioner",
            &c->optimizer.toro_recompute_preconditioner);
  readParam(nh, "optimizer/toro_principal_clamp", &c->optimizer.toro_principal_clamp);
  readParam(nh, "optimizer/robust_phi", &c->optimizer.robust_phi);
  readParam(nh, "optimizer/rejection_fraction", &c->optimizer.rejection_fraction);
  readParam(nh, "optimizer/max_rejection_rounds", &c->optimizer.max_rejection_rounds);
  readParam(nh, "global_map/optimize_max_nodes", &c->global_map.optimize_max_nodes);
  if (!(s = readBackend(nh, "global_map/backend", &c->global_map.backend)).ok()) return s;
  readParam(nh, "global_map/background_new_nodes", &c->global_map.background_new_nodes);
  readParam(nh, "global_map/background_period", &c->global_map.background_period);
  readParam(nh, "global_map/warm_start", &c->global_map.warm_start);
  return core::Status::Ok();
}

}  // namespace

core::Status readEngineConfig(const ParamSource& nh, core::EngineConfig* c) {
  readParam(nh, "acquisition_period", &c->acquisition_period);
  readParam(nh, "heap_trim_period", &c->heap_trim_period);
  readParam(nh, "odometry/linear_variance", &c->odometry_linear_variance);
  readParam(nh, "odometry/angular_variance", &c->odometry_angular_variance);
  readParam(nh, "odometry/linear_sigma_per_m", &c->odometry_linear_sigma_per_m);
  readParam(nh, "odometry/angular_sigma_per_rad", &c->odometry_angular_sigma_per_rad);
  readParam(nh, "odometry/angular_sigma_per_m", &c->odometry_angular_sigma_per_m);
  readParam(nh, "odometry/fuse_with_icp", &c->fuse_odometry_with_icp);
  core::Status s = readMemory(nh, &c->memory);
  if (!s.ok()) return s;
  readLaser(nh, c);
  s = readVisionAndOptimizer(nh, c);
  if (!s.ok()) return s;
  return c->validate();
}

void readSlamNodeletParams(const ParamSource& nh, SlamNodeletParams* p) {
  readParam(nh, "map_frame", &p->map_frame);
  readParam(nh, "odom_frame", &p->odom_frame);
  readParam(nh, "base_frame", &p->base_frame);
  readParam(nh, "tf_rate", &p->tf_rate);
  readParam(nh, "tf_tolerance", &p->tf_tolerance);
  readParam(nh, "database_path", &p->database_path);
  readParam(nh, "delete_database_on_start", &p->delete_database_on_start);
  readParam(nh, "subscribe_scan", &p->subscribe_scan);
  readParam(nh, "subscribe_rgbd", &p->subscribe_rgbd);
  readParam(nh, "approx_sync", &p->approx_sync);
  readParam(nh, "rgbd_tolerance", &p->rgbd_tolerance);
  readParam(nh, "sim_ack", &p->sim_ack);
}

core::Status validate(const SlamNodeletParams& p) {
  auto bad = [](const std::string& name, const std::string& what) {
    return core::Status(core::StatusCode::kInvalidArgument, "parameter ~" + name + " must be " + what);
  };
  if (!(std::isfinite(p.tf_rate) && p.tf_rate > 0.0)) return bad("tf_rate", "a finite number > 0 (Hz)");
  if (!(std::isfinite(p.tf_tolerance) && p.tf_tolerance >= 0.0)) return bad("tf_tolerance", "a finite number >= 0 (s)");
  if (!(std::isfinite(p.rgbd_tolerance) && p.rgbd_tolerance >= 0.0)) return bad("rgbd_tolerance", "a finite number >= 0 (s)");
  if (p.map_frame.empty() || p.odom_frame.empty() || p.base_frame.empty()) return bad("map_frame, odom_frame and base_frame", "non-empty");
  if (p.database_path.empty()) return bad("database_path", "a file path");
  return core::Status::Ok();
}

core::Status readMapOutputParams(const ParamSource& nh, MapOutputParams* p) {
  readParam(nh, "map_3d_period", &p->map_3d_period);
  readParam(nh, "octomap/path", &p->octomap_path);
  if (!(p->map_3d_period >= 0.0)) {
    return core::Status(core::StatusCode::kInvalidArgument, "parameter map_3d_period must be >= 0 (s)");
  }
  return readCloudMapConfig(nh, &p->cloud);
}

core::Status readCloudMapConfig(const ParamSource& nh, core::CloudMapConfig* c) {
  readParam(nh, "cloud/decimation", &c->decimation);
  readParam(nh, "cloud/max_depth", &c->max_depth);
  readParam(nh, "cloud/voxel_size", &c->voxel_size);
  readParam(nh, "octomap/resolution", &c->octomap_resolution);
  return c->validate();
}

}  // namespace bridge
}  // namespace splam_mm
