// splam_replay's command line: the options, their parsing, and the engine configuration they give.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <cstdio>
#include <string>
#include <vector>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/geometry/trajectory.h"

namespace splam_mm {
namespace tools {

struct ReplayOptions {
  std::string bag, carmen, mines, db = "splam_replay.db", scan_topic = "/scan";
  std::string trajectory, odom_trajectory, grid, noisy_log;
  bool overwrite = false;  // --overwrite: replace an existing splam_mm database at --db
  bool odom_noise = false, laser_only = false, json = false, link_errors = false, odom_fusion = true;
  bool proximity_retrieval = true;  // --no-proximity-retrieval: proximity/retrieve_from_ltm false
  /** --no-heading-drift (diagnostic): the --odom-noise model without its systematic heading drift. */
  bool heading_drift = true;
  /** The engine's odometry covariance from the --odom-noise model: 0 none (--no-odom-model: the
   *  engine's constant variances), 1 translation only (--odom-model-translation, the default with
   *  --odom-noise), 2 translation and rotation (--odom-model), 3 translation and the rotation's
   *  random part only, without the systematic heading drift (--odom-model-random-rotation). */
  int odom_model = 1;
  /** --noise-per-scan: the --odom-noise model stepped once per laser frame, as before the CARMEN ODOM
   *  lines were read (default: once per odometry message, ODOM lines and laser lines in file order). */
  bool noise_per_scan = false;
  /** Set by the replay from the input, not an option: sqrt(sum d_step^2 / sum d_frame^2) over the
   *  clean odometry, d_step the distance of each noise step and d_frame that between consecutive
   *  frames (1 when the noise steps once per frame). The random part of the noise over a frame has
   *  this share of model * d_frame, and the engine's odometry covariance is scaled by it. */
  double odom_step_ratio = 1.0;
  int toro_principal_clamp = -1;  // --toro-principal-clamp 1 / --toro-axis-clamp 0; -1 = the default
  /** --carmen-profile / --no-carmen-profile: the CARMEN proximity profile (L 2.0 m, C 0.5, 3.0 m
   *  initial matching distance, 2.5 m correction limit, information scale 0.3); -1 = default (on
   *  with --carmen). */
  int carmen_profile = -1;
  uint32_t seed = 1;
  double time_limit = 0.2;
  /** Engine parameters given on the command line: unset keeps the EngineConfig default; a given
   *  value always reaches the config, whose validate() refuses it when out of range. */
  std::optional<double> period, max_link_chi2, close_radius, proximity_ratio;
  std::optional<double> proximity_icp_distance, proximity_max_translation;
  std::optional<int> correlative_mode, neighbor_map_nodes;
  std::optional<int> global_optimize_max_nodes, optimizer_iterations, toro_refine;
  int worst_links = 0, rpe_pairs = -1;
  std::optional<int> toro_iterations, toro_first_iteration;
  std::optional<double> toro_refine_rate;
  std::string toro_init;
  std::optional<double> correlative_window, correlative_rotation, proximity_info_scale, icp_info_scale;
  std::optional<double> verify_constraint;
  std::optional<double> neighbor_translation_sigma, neighbor_rotation_sigma;
  std::string backend;
  size_t max_frames = 0;
};

constexpr const char kReplayUsage[] =
    "usage: splam_replay (--bag BAG | --carmen LOG | --mines LOG) [--odom-noise] [--seed N]\n"
    "       [--laser-only] [--time-limit S] [--period S] [--db OUT.db [--overwrite]] [--scan-topic T]\n"
    "       [--backend toro|exact] [--max-link-chi2 X] [--global-optimize-max-nodes N]\n"
    "       [--trajectory FILE] [--odom-trajectory FILE] [--grid PREFIX] [--max-frames N] [--json]\n"
    "       [--link-errors] [--odom-model | --odom-model-translation | --no-odom-model] [--no-odom-fusion]\n"
    "       [--carmen-profile | --no-carmen-profile] [--neighbor-translation-sigma M]\n"
    "       [--neighbor-rotation-sigma RAD]\n"
    "       [--close-radius M] [--proximity-ratio R] [--proximity-icp-distance M] [--no-proximity-retrieval]\n"
    "       [--proximity-max-translation M] [--correlative 0|1|2] [--correlative-window M]\n"
    "       [--correlative-rotation RAD] [--proximity-info-scale X] [--icp-info-scale X]\n"
    "       [--verify-constraint X]\n"
    "       [--neighbor-map-nodes K] [--optimizer-iterations N] [--toro-refine N]\n"
    "       [--toro-iterations N] [--toro-init given|tree|chordal_rotations|chordal]\n"
    "       [--toro-first-iteration N] [--toro-refine-rate C] [--toro-principal-clamp | --toro-axis-clamp]\n"
    "       [--worst-links N] [--rpe-pairs N] [--odom-model-random-rotation] [--no-heading-drift]\n"
    "       [--noise-per-scan] [--write-noisy-log FILE]\n";

/** Prints "splam_replay: WHY" (when given) and the usage on stderr; returns 2. */
inline int replayUsage(const char* why) {
  if (why) std::fprintf(stderr, "splam_replay: %s\n", why);
  std::fputs(kReplayUsage, stderr);
  return 2;
}

/** A seed in [0, 2^32 - 1]; throws std::invalid_argument otherwise (std::stoul wrapped -1). */
inline uint32_t parseSeed(const std::string& v) {
  size_t used = 0;
  const long long x = std::stoll(v, &used);
  if (used != v.size() || x < 0 || x > static_cast<long long>(std::numeric_limits<uint32_t>::max())) {
    throw std::invalid_argument("--seed must be an integer in [0, 4294967295]");
  }
  return static_cast<uint32_t>(x);
}

/** False on an unknown option or a missing value; throws std::exception on a bad number. */
inline bool parseReplayFlag(const std::string& a, ReplayOptions* o) {
  if (a == "--odom-noise") o->odom_noise = true;
  else if (a == "--overwrite") o->overwrite = true;
  else if (a == "--laser-only") o->laser_only = true;
  else if (a == "--no-proximity-retrieval") o->proximity_retrieval = false;
  else if (a == "--noise-per-scan") o->noise_per_scan = true;
  else if (a == "--json") o->json = true;
  else if (a == "--link-errors") o->link_errors = true;
  else if (a == "--odom-model") o->odom_model = 2;
  else if (a == "--odom-model-translation") o->odom_model = 1;
  else if (a == "--odom-model-random-rotation") o->odom_model = 3;
  else if (a == "--no-heading-drift") o->heading_drift = false;
  else if (a == "--no-odom-model") o->odom_model = 0;
  else if (a == "--no-odom-fusion") o->odom_fusion = false;
  else if (a == "--carmen-profile") o->carmen_profile = 1;
  else if (a == "--no-carmen-profile") o->carmen_profile = 0;
  else if (a == "--toro-axis-clamp") o->toro_principal_clamp = 0;
  else if (a == "--toro-principal-clamp") o->toro_principal_clamp = 1;
  else return false;
  return true;
}

inline bool parseReplayValue(const std::string& a, const std::string& v, ReplayOptions* o) {
  if (a == "--bag") o->bag = v;
  else if (a == "--carmen") o->carmen = v;
  else if (a == "--mines") o->mines = v;
  else if (a == "--db") o->db = v;
  else if (a == "--scan-topic") o->scan_topic = v;
  else if (a == "--trajectory") o->trajectory = v;
  else if (a == "--odom-trajectory") o->odom_trajectory = v;
  else if (a == "--grid") o->grid = v;
  else if (a == "--write-noisy-log") o->noisy_log = v;
  else if (a == "--backend") o->backend = v;
  else if (a == "--seed") o->seed = parseSeed(v);
  else if (a == "--max-frames") o->max_frames = std::stoul(v);
  else if (a == "--correlative") o->correlative_mode = std::stoi(v);
  else if (a == "--neighbor-map-nodes") o->neighbor_map_nodes = std::stoi(v);
  else if (a == "--optimizer-iterations") o->optimizer_iterations = std::stoi(v);
  else if (a == "--toro-refine") o->toro_refine = std::stoi(v);
  else if (a == "--toro-iterations") o->toro_iterations = std::stoi(v);
  else if (a == "--toro-first-iteration") o->toro_first_iteration = std::stoi(v);
  else if (a == "--toro-refine-rate") o->toro_refine_rate = std::stod(v);
  else if (a == "--toro-init") o->toro_init = v;
  else if (a == "--worst-links") o->worst_links = std::stoi(v);
  else if (a == "--rpe-pairs") o->rpe_pairs = std::stoi(v);
  else if (a == "--time-limit") o->time_limit = std::stod(v);
  else if (a == "--global-optimize-max-nodes") o->global_optimize_max_nodes = std::stoi(v);
  else if (a == "--period") o->period = std::stod(v);
  else if (a == "--max-link-chi2") o->max_link_chi2 = std::stod(v);
  else if (a == "--close-radius") o->close_radius = std::stod(v);
  else if (a == "--proximity-ratio") o->proximity_ratio = std::stod(v);
  else if (a == "--proximity-icp-distance") o->proximity_icp_distance = std::stod(v);
  else if (a == "--proximity-max-translation") o->proximity_max_translation = std::stod(v);
  else if (a == "--correlative-window") o->correlative_window = std::stod(v);
  else if (a == "--correlative-rotation") o->correlative_rotation = std::stod(v);
  else if (a == "--verify-constraint") o->verify_constraint = std::stod(v);
  else if (a == "--proximity-info-scale") o->proximity_info_scale = std::stod(v);
  else if (a == "--icp-info-scale") o->icp_info_scale = std::stod(v);
  else if (a == "--neighbor-translation-sigma") o->neighbor_translation_sigma = std::stod(v);
  else if (a == "--neighbor-rotation-sigma") o->neighbor_rotation_sigma = std::stod(v);
  else return false;
  return true;
}

inline bool parseReplayOptions(int argc, char** argv, ReplayOptions* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (parseReplayFlag(a, o)) continue;
    if (i + 1 >= argc || !parseReplayValue(a, argv[i + 1], o)) return false;
    ++i;
  }
  return (!o->bag.empty()) + (!o->carmen.empty()) + (!o->mines.empty()) == 1;
}

// The engine's odometry covariance from the noise model the replay applies: per-frame sigmas, the
// systematic errors added to them as if they were random, small floors. Translation only (the
// default): the rotation keeps the engine's constant variance, since the model's systematic heading
// drift (0.3 deg/m), fused into every neighbor link as if it were random, bends the map between
// loop closures (aces: fewer proximity links, ATE 0.65-1.27 m; measured in the git history of docs/carmen_replay_history.md).
// rotation 2 adds the rotation with the drift as if random, 3 the rotation's random part only.
// step_ratio (ReplayOptions::odom_step_ratio) scales the random parts: a noise stepped per odometry
// message over a frame of several messages adds up to less than model * d_frame.
inline void setOdometryModel(const core::OdometryNoiseModel& m, int rotation, core::EngineConfig* cfg,
                             double step_ratio = 1.0) {
  cfg->odometry_linear_variance = 1e-6;
  cfg->odometry_linear_sigma_per_m = m.translation_sigma_ratio * step_ratio + std::abs(m.distance_scale_error);
  if (rotation < 2) return;
  cfg->odometry_angular_variance = 1e-7;
  cfg->odometry_angular_sigma_per_rad = m.rotation_sigma_ratio * step_ratio;
  cfg->odometry_angular_sigma_per_m =
      m.rotation_sigma_per_meter * step_ratio + (rotation == 2 ? std::abs(m.heading_drift_per_meter) : 0.0);
}

/** ReplayOptions::odom_step_ratio of a clean odometry stream: frames[k] the odometry of frame k,
 *  before[k] the odometry messages between frame k - 1 and frame k (empty: the noise steps per frame).
 *  Capped at 1: a stream whose steps add up to more than the frames' (freiburg-079: 1.057, jumps
 *  at the scans) keeps the per-frame model. */
inline double odometryStepRatio(const std::vector<core::Pose2D>& frames,
                                const std::vector<std::vector<core::Pose2D>>& before) {
  double steps = 0.0, whole = 0.0;
  for (size_t k = 1; k < frames.size(); ++k) {
    const double d = (frames[k - 1].inverse() * frames[k]).norm();
    whole += d * d;
    core::Pose2D last = frames[k - 1];
    if (k < before.size()) {
      for (const core::Pose2D& p : before[k]) {
        const double s = (last.inverse() * p).norm();
        steps += s * s;
        last = p;
      }
    }
    const double s = (last.inverse() * frames[k]).norm();
    steps += s * s;
  }
  return whole > 0.0 ? std::min(1.0, std::sqrt(steps / whole)) : 1.0;
}

/** The noisy odometry of a frame whose clean odometry is `odom`: the noise stepped over the odometry
 *  messages logged before it (`before`, unless per_scan), then over the frame's own. */
inline core::Pose2D noisyFrameOdometry(core::OdometryNoise* noise, const std::vector<core::Pose2D>& before,
                                       const core::Pose2D& odom, bool per_scan) {
  if (!per_scan) {
    for (const core::Pose2D& p : before) noise->apply(p);
  }
  return noise->apply(odom);
}

/** The noise model --odom-noise applies (the default; --no-heading-drift: without the drift). */
inline core::OdometryNoiseModel replayNoiseModel(const ReplayOptions& o) {
  core::OdometryNoiseModel m;
  if (!o.heading_drift) m.heading_drift_per_meter = 0.0;
  return m;
}

/** Copies a given option into the config field (an unset one keeps the field's default). */
template <typename T, typename F>
inline void applyGiven(const std::optional<T>& given, F* field) {
  if (given) *field = static_cast<F>(*given);
}

/** --carmen's proximity profile for the logs' long-range SICK lasers and ~1 m node spacing. */
inline void applyCarmenProfile(core::ProximityConfig* p) {
  p->close_radius = 2.0;
  p->icp.correspondence_ratio = 0.5;
  p->icp.initial_correspondence_distance = 3.0;
  p->icp.max_translation = 2.5;
  p->icp.information_scale = 0.3;  // mean chi2 of the proximity links 4-11 instead of 13-63 (git history of README.md)
}

/** The engine configuration of the options (laser only: these formats carry no images). Errors:
 *  an unknown --backend or --toro-init value (kInvalidArgument naming its choices); the ranges are
 *  the config's validate()'s. */
inline core::Status replayEngineConfig(const ReplayOptions& o, core::EngineConfig* cfg) {
  cfg->memory.time_limit = o.time_limit;
  applyGiven(o.period, &cfg->acquisition_period);
  applyGiven(o.max_link_chi2, &cfg->optimizer.max_link_chi2);
  cfg->fuse_odometry_with_icp = o.odom_fusion;
  cfg->proximity_retrieval = o.proximity_retrieval;
  applyGiven(o.icp_info_scale, &cfg->icp.information_scale);
  applyGiven(o.neighbor_map_nodes, &cfg->neighbor_map_nodes);
  applyGiven(o.neighbor_translation_sigma, &cfg->neighbor_translation_sigma);
  applyGiven(o.neighbor_rotation_sigma, &cfg->neighbor_rotation_sigma);
  core::ProximityConfig& p = cfg->proximity;
  p.icp = cfg->icp;
  if (o.carmen_profile == 1 || (o.carmen_profile < 0 && !o.carmen.empty())) applyCarmenProfile(&p);
  applyGiven(o.close_radius, &p.close_radius);
  applyGiven(o.proximity_ratio, &p.icp.correspondence_ratio);
  applyGiven(o.proximity_icp_distance, &p.icp.initial_correspondence_distance);
  applyGiven(o.proximity_max_translation, &p.icp.max_translation);
  applyGiven(o.proximity_info_scale, &p.icp.information_scale);
  applyGiven(o.correlative_mode, &p.correlative.mode);
  applyGiven(o.correlative_window, &p.correlative.window_translation);
  applyGiven(o.correlative_rotation, &p.correlative.window_rotation);
  applyGiven(o.verify_constraint, &p.verify_max_translation_constraint);
  if (o.odom_noise && o.odom_model != 0) setOdometryModel(replayNoiseModel(o), o.odom_model, cfg, o.odom_step_ratio);
  if (!o.backend.empty() && !core::parseBackend(o.backend, &cfg->optimizer.backend)) {
    return core::Status(core::StatusCode::kInvalidArgument, "--backend must be toro or exact (got '" + o.backend + "')");
  }
  applyGiven(o.global_optimize_max_nodes, &cfg->global_map.optimize_max_nodes);
  applyGiven(o.optimizer_iterations, &cfg->optimizer.iterations);
  applyGiven(o.toro_refine, &cfg->optimizer.toro_refine_iterations);
  applyGiven(o.toro_iterations, &cfg->optimizer.toro_iterations);
  applyGiven(o.toro_first_iteration, &cfg->optimizer.toro_first_iteration);
  applyGiven(o.toro_refine_rate, &cfg->optimizer.toro_refine_rate);
  if (!o.toro_init.empty() && !core::parseTreeInitialization(o.toro_init, &cfg->optimizer.toro_init)) {
    return core::Status(core::StatusCode::kInvalidArgument,
                        "--toro-init must be given, tree, chordal_rotations or chordal (got '" + o.toro_init + "')");
  }
  if (o.toro_principal_clamp >= 0) cfg->optimizer.toro_principal_clamp = o.toro_principal_clamp == 1;
  cfg->use_vision = false;
  return core::Status::Ok();
}

}  // namespace tools
}  // namespace splam_mm
