// splam_sim_eval: the whole SLAM pipeline (laser + RGB-D) on the built-in simulator, offline and
// deterministic (lockstep: the simulator waits for the engine), over several sessions: each new
// session teleports the robot back near the start ("carried to its charger"), resets odometry and
// starts a new map. Scores loop closures against true revisits and the optimized trajectory
// against ground truth.
//
//   splam_sim_eval [--route NAME] [--sessions N] [--seed N] [--time-limit S] [--width W --height H]
//                  [--pitch RAD] [--feature-width PX] [--sift-contrast C] [--detector SIFT|ORB|GFTT_ORB|AKAZE]
//                  [--max-features N] [--binary-index linear|lsh|hierarchical] [--threshold H]
//                  [--min-inliers I] [--estimation 3d3d|pnp] [--pnp-error PX] [--rebuild-wait] [--laser-only]
//                  [--graph-reduction]
//                  [--neighbor-map-nodes K] [--db OUT.db [--overwrite]] [--json] [--memory-every N]
//                  [--global-every N] [--heap-trim-period S] [--transfer-rule proportional|reference]
//                  [--no-proximity-retrieval] [--cold-global-start]
// --pitch: the camera mount's pitch (default CameraConfig's); --feature-width: features/max_width
// (default FeatureConfig's; 0 = features on the full image); --neighbor-map-nodes: icp/neighbor_map_nodes.
// --memory-every N: a "memory:" line (RSS, malloc's heap in use / held, WM / LTM sizes) every N nodes
// and at the end of each session. --global-every N: the Slam nodelet's background global-map
// optimization (snapshot + optimizeGlobalMap on a thread of its own) every N nodes (sim_eval_global.h).
// --heap-trim-period S: EngineConfig::heap_trim_period (0: malloc's free memory is never released).
// --transfer-rule: memory/transfer_rule; --no-proximity-retrieval: proximity/retrieve_from_ltm false;
// --cold-global-start: global_map/warm_start false.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <stdexcept>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli_usage.h"
#include "splam_mm/core/engine.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "splam_mm/core/sim/route.h"
#include "splam_mm/core/sim/simulator.h"
#include "splam_mm/core/sim/world_loader.h"
#include "splam_mm/core/vision/registration.h"
#include "output_database.h"
#include "process_memory.h"
#include "sim_eval_global.h"
#include "sim_eval_stats.h"

using namespace splam_mm::core;
using namespace splam_mm::core::sim_eval;

namespace {

struct Options {
  std::string world = std::string(SPLAM_SOURCE_DIR) + "/config/worlds/office.yaml";
  std::string route = "short", db = "/tmp/splam_sim_eval.db", out;
  int sessions = 2, width = 640, height = 480, feature_width = FeatureConfig().max_width;
  double pitch = sim::CameraConfig().pitch;
  uint32_t seed = 1;
  double time_limit = 0.2, revisit_radius = 1.0;
  double sift_contrast = FeatureConfig().sift_contrast_threshold;
  DetectorType detector = FeatureConfig().detector;
  int max_features = FeatureConfig().max_features;
  BinaryIndexType binary_index = VocabularyConfig().binary_index;
  double threshold = LoopClosureConfig().threshold;
  int min_inliers = RegistrationConfig().min_inliers;
  int neighbor_map_nodes = EngineConfig().neighbor_map_nodes;
  EstimationType estimation = RegistrationConfig().estimation;
  bool rebuild_wait = false;
  double pnp_error = RegistrationConfig().pnp_reprojection_error;
  bool laser_only = false, json = false;
  bool graph_reduction = MemoryConfig().graph_reduction;  // --graph-reduction: memory/graph_reduction on
  bool overwrite = false;  // --overwrite: replace an existing splam_mm database at --db
  int global_every = 0;    // --global-every N: background global-map optimization every N nodes (0: none)
  double heap_trim_period = EngineConfig().heap_trim_period;
  int memory_every = 0;    // --memory-every N: a memory line every N nodes and per session (0: none)
  TransferRule transfer_rule = MemoryConfig().transfer_rule;
  bool proximity_retrieval = EngineConfig().proximity_retrieval;
  bool warm_start = GlobalMapConfig().warm_start;  // --cold-global-start: global_map/warm_start false
};

bool parse(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--laser-only") { o->laser_only = true; continue; }
    if (a == "--json") { o->json = true; continue; }
    if (a == "--overwrite") { o->overwrite = true; continue; }
    if (a == "--rebuild-wait") { o->rebuild_wait = true; continue; }
    if (a == "--graph-reduction") { o->graph_reduction = true; continue; }
    if (a == "--no-proximity-retrieval") { o->proximity_retrieval = false; continue; }
    if (a == "--cold-global-start") { o->warm_start = false; continue; }
    if (i + 1 >= argc) return false;
    const std::string v = argv[++i];
    if (a == "--route") o->route = v;
    else if (a == "--world") o->world = v;
    else if (a == "--db") o->db = v;
    else if (a == "--out") o->out = v;
    else if (a == "--sessions") o->sessions = std::stoi(v);
    else if (a == "--seed") o->seed = static_cast<uint32_t>(std::stoul(v));
    else if (a == "--time-limit") o->time_limit = std::stod(v);
    else if (a == "--width") o->width = std::stoi(v);
    else if (a == "--height") o->height = std::stoi(v);
    else if (a == "--pitch") o->pitch = std::stod(v);
    else if (a == "--feature-width") o->feature_width = std::stoi(v);
    else if (a == "--sift-contrast") o->sift_contrast = std::stod(v);
    else if (a == "--max-features") o->max_features = std::stoi(v);
    else if (a == "--binary-index") { if (!parseBinaryIndexType(v, &o->binary_index).ok()) return false; }
    else if (a == "--detector") { if (!parseDetectorType(v, &o->detector).ok()) return false; }
    else if (a == "--threshold") o->threshold = std::stod(v);
    else if (a == "--min-inliers") o->min_inliers = std::stoi(v);
    else if (a == "--neighbor-map-nodes") o->neighbor_map_nodes = std::stoi(v);
    else if (a == "--memory-every") o->memory_every = std::stoi(v);
    else if (a == "--global-every") o->global_every = std::stoi(v);
    else if (a == "--heap-trim-period") o->heap_trim_period = std::stod(v);
    else if (a == "--pnp-error") o->pnp_error = std::stod(v);
    else if (a == "--estimation") { if (!parseEstimationType(v, &o->estimation).ok()) return false; }
    else if (a == "--transfer-rule") { if (!parseTransferRule(v, &o->transfer_rule).ok()) return false; }
    else return false;
  }
  return o->sessions >= 1;
}

Frame makeFrame(sim::Simulator& simulator, const sim::LaserScanData& scan, bool with_camera) {
  Frame f;
  f.stamp = simulator.time();
  f.odom = simulator.odometry();
  const sim::LaserConfig& lc = simulator.config().laser;
  f.scan.laser_pose = Pose2D(lc.x, lc.y, lc.yaw);
  f.scan.max_range = scan.range_max;
  for (size_t i = 0; i < scan.ranges.size(); ++i) {
    const float r = scan.ranges[i];
    if (!std::isfinite(r) || r < scan.range_min || r >= scan.range_max) continue;
    const double a = scan.angle_min + i * scan.angle_increment;
    const Eigen::Vector2d p = f.scan.laser_pose.transformPoint(Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
    f.scan.points.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  }
  if (!with_camera) return f;
  sim::RgbdImage img;
  simulator.renderCamera(&img);
  f.rgb.width = f.depth.width = img.width;
  f.rgb.height = f.depth.height = img.height;
  f.rgb.channels = 3;
  f.rgb.data.resize(img.rgb.size());
  for (size_t k = 0; k + 2 < img.rgb.size(); k += 3) {  // RGB -> BGR
    f.rgb.data[k] = img.rgb[k + 2];
    f.rgb.data[k + 1] = img.rgb[k + 1];
    f.rgb.data[k + 2] = img.rgb[k];
  }
  f.depth.meters.resize(img.depth_mm.size());
  for (size_t k = 0; k < img.depth_mm.size(); ++k) f.depth.meters[k] = img.depth_mm[k] * 0.001f;
  f.camera = simulator.cameraModel();
  return f;
}

/** DIR/groundtruth.tum, DIR/optimized.tum (aligned on the ground truth; node stamps) and
 *  DIR/closures.txt (ground-truth x y of both ends of each accepted loop closure). */
void writeOutputs(const std::string& dir, const std::map<NodeId, Truth>& truth,
                  const std::map<NodeId, Pose2D>& poses, const std::map<NodeId, NodeId>& closures) {
  std::vector<Pose2D> est, gt;
  std::vector<StampedPose> est_tum, gt_tum;
  for (const auto& kv : truth) {
    gt_tum.push_back({kv.second.stamp, kv.second.pose});
    auto p = poses.find(kv.first);
    if (p == poses.end()) continue;
    est.push_back(p->second);
    gt.push_back(kv.second.pose);
  }
  const Pose2D align = alignRigid2D(est, gt);
  for (const auto& kv : poses) {
    if (truth.count(kv.first)) est_tum.push_back({truth.at(kv.first).stamp, align * kv.second});
  }
  writeTumFile(dir + "/groundtruth.tum", gt_tum);
  writeTumFile(dir + "/optimized.tum", est_tum);
  FILE* f = std::fopen((dir + "/closures.txt").c_str(), "w");
  if (!f) return;
  std::fprintf(f, "# node matched x y matched_x matched_y (ground truth, m)\n");
  for (const auto& kv : closures) {
    if (!truth.count(kv.first) || !truth.count(kv.second)) continue;
    const Pose2D& a = truth.at(kv.first).pose;
    const Pose2D& b = truth.at(kv.second).pose;
    std::fprintf(f, "%lld %lld %.3f %.3f %.3f %.3f\n", static_cast<long long>(kv.first),
                 static_cast<long long>(kv.second), a.x, a.y, b.x, b.y);
  }
  std::fclose(f);
}


const char kUsage[] =
    "usage: splam_sim_eval [--route NAME] [--sessions N] [--seed N] [--time-limit S] "
    "[--width W --height H] [--pitch RAD] [--feature-width PX] [--sift-contrast C] [--detector SIFT|ORB|GFTT_ORB|AKAZE] "
    "[--max-features N] [--binary-index linear|lsh|hierarchical] [--threshold H] [--min-inliers I] "
    "[--estimation 3d3d|pnp] [--pnp-error PX] [--rebuild-wait] [--laser-only] [--graph-reduction] "
    "[--neighbor-map-nodes K] [--world FILE] "
    "[--db OUT.db [--overwrite]] [--out DIR] "
    "[--json] [--memory-every N] [--global-every N] [--heap-trim-period S] "
    "[--transfer-rule proportional|reference] [--no-proximity-retrieval] [--cold-global-start]\n";

/** The "memory:" lines: sampled after every node, printed every N nodes with the peaks since the last line
 *  (WM size, malloc's heap in use) and at each session's end. */
struct MemoryLog {
  size_t wm_peak = 0, in_use_peak = 0;
  void sample(const Engine& engine) {
    wm_peak = std::max(wm_peak, engine.memory().wm().size());
    in_use_peak = std::max(in_use_peak, splam_mm::tools::processMemory().heap_in_use);
  }
  void print(const char* when, int session, const Engine& engine, size_t nodes) {
    const splam_mm::tools::ProcessMemory m = splam_mm::tools::processMemory();
    const Memory& mem = engine.memory();
    std::printf("memory: %s session %d nodes %zu wm %zu (peak %zu) ltm %zu rss_kib %ld heap_in_use_kib %zu "
                "(peak %zu) heap_held_kib %zu\n", when, session, nodes, mem.wm().size(), wm_peak, mem.ltmSize(),
                m.rss_kb, m.heap_in_use / 1024, in_use_peak / 1024, m.heap_held / 1024);
    std::fflush(stdout);
    wm_peak = in_use_peak = 0;
  }
};

/** The simulator, the long-term store and the engine of a run. */
struct Pipeline {
  sim::World world;
  sim::Simulator simulator;
  std::shared_ptr<SqliteStore> store;
  EngineConfig cfg;
  std::unique_ptr<Engine> engine;
  std::unique_ptr<splam_mm::tools::SimEvalGlobalOptimizer> global;  // --global-every
  MemoryLog memory_log;                                              // --memory-every
};

EngineConfig engineConfig(const Options& o) {
  EngineConfig cfg;
  cfg.memory.time_limit = o.time_limit;
  cfg.memory.graph_reduction = o.graph_reduction;
  cfg.use_vision = !o.laser_only;
  cfg.features.max_width = o.feature_width;
  cfg.features.sift_contrast_threshold = o.sift_contrast;
  cfg.features.detector = o.detector;
  cfg.features.max_features = o.max_features;
  cfg.loop_closure.vocabulary.binary_index = o.binary_index;
  cfg.loop_closure.threshold = o.threshold;
  cfg.registration.min_inliers = o.min_inliers;
  cfg.neighbor_map_nodes = o.neighbor_map_nodes;
  cfg.registration.estimation = o.estimation;
  cfg.registration.pnp_reprojection_error = o.pnp_error;
  cfg.loop_closure.vocabulary.rebuild_wait = o.rebuild_wait;
  cfg.heap_trim_period = o.heap_trim_period;
  cfg.memory.transfer_rule = o.transfer_rule;
  cfg.proximity_retrieval = o.proximity_retrieval;
  cfg.global_map.warm_start = o.warm_start;
  return cfg;
}

/** Loads the world, starts the simulator, opens a fresh store at o.db (output_database.h) and the engine. */
Status setup(const Options& o, Pipeline* p) {
  Status s = sim::loadWorldFile(o.world, &p->world);
  if (s.ok() && !p->world.routes.count(o.route)) s = Status(StatusCode::kNotFound, "no route '" + o.route + "'");
  sim::SimulatorConfig sc;
  sc.seed = o.seed;
  sc.camera.width = o.width;
  sc.camera.height = o.height;
  sc.camera.pitch = o.pitch;
  if (s.ok()) s = p->simulator.init(p->world, sc);
  p->cfg = engineConfig(o);
  if (s.ok()) s = p->cfg.validate();  // everything checked before the database is touched
  if (s.ok()) s = splam_mm::tools::prepareOutputDatabase("splam_sim_eval", o.db, o.overwrite, true);
  if (s.ok()) p->store.reset(SqliteStore::open(o.db, SqliteStoreOptions(), &s).release());
  p->engine.reset(new Engine(p->cfg, p->store));
  if (s.ok()) s = p->engine->init(0.0);
  if (s.ok() && o.global_every > 0) p->global.reset(new splam_mm::tools::SimEvalGlobalOptimizer(p->engine.get()));
  return s;
}

/** At a true revisit: was the highest hypothesis a true place, proposed (>= H), closed? */
void recordRevisit(const Options& o, const EngineStatistics& st, const Pose2D& now, RunStats* run) {
  RevisitStats& rs = run->revisit_stats;
  ++rs.revisits;
  auto h = run->truth.find(st.highest_hypothesis);
  if (h != run->truth.end() && samePlace(h->second.pose, now, o.revisit_radius)) {
    ++rs.at_true_place;
    rs.values.push_back(st.highest_value);
  }
  rs.proposed += st.highest_value >= o.threshold;
  rs.closed += st.loop_closure_id != kNoNode;
}

/** Module times, words per node, WM size, proximity links. */
void recordCosts(const Engine& engine, const EngineStatistics& st, RunStats* run) {
  run->times.push_back(st.time_ms.at("total"));
  if (st.time_ms.count("features")) run->feature_times.push_back(st.time_ms.at("features"));
  if (st.time_ms.count("loop_closure")) run->lc_times.push_back(st.time_ms.at("loop_closure"));
  for (const auto& kv : st.time_ms) run->stage_times[kv.first].push_back(kv.second);
  if (const Node* n = engine.memory().node(st.node_id)) {
    run->words_per_node.push_back(n->words.size());
    int with_point = 0;
    for (const VisualWord& w : n->words) with_point += w.has_point;
    run->points_per_node.push_back(with_point);
  }
  run->wm_max = std::max(run->wm_max, st.wm_size);
  run->proximity += st.proximity_links;
  run->retrieved += st.retrieved;
  run->transferred += st.transferred;
}

/** The accepted closure (and its link's transform), or why a proposal was refused. */
void recordClosure(const Options& o, const Engine& engine, const EngineStatistics& st, const Pose2D& now,
                   RunStats* run) {
  if (st.loop_closure_id != kNoNode) {
    run->closures[st.node_id] = st.loop_closure_id;
    const Node* n = engine.memory().node(st.node_id);
    if (n && n->links.count(st.loop_closure_id)) {
      run->closure_links[st.node_id] = n->links.at(st.loop_closure_id).transform;  // match in new's frame
    }
  }
  if (!st.loop_rejection.empty()) {
    // Was the refused hypothesis a true revisit (within revisit_radius and 45 deg)?
    auto h = run->truth.find(st.highest_hypothesis);
    const bool same_place = h != run->truth.end() && samePlace(h->second.pose, now, o.revisit_radius);
    ++run->rejections[(same_place ? "true place: " : "other place: ") + st.loop_rejection.substr(0, 48)];
    if (same_place) describeRefusal(engine, st.node_id, st.highest_hypothesis, &run->refusals);
  }
}

/** Everything about one new node (st.processed) made at simulated time `stamp`. */
void recordNode(const Options& o, const Pipeline& p, const EngineStatistics& st, int session, double stamp,
                RunStats* run) {
  const Pose2D now = p.simulator.groundTruth();
  run->truth[st.node_id] = {now, session, stamp};
  if (st.highest_value >= o.threshold && run->truth.count(st.highest_hypothesis)) {
    compareEstimations(*p.engine, st.highest_hypothesis, st.node_id, run->truth.at(st.highest_hypothesis).pose,
                       now, &run->estimation_stats);
  }
  if (isRevisit(run->truth, st.node_id, run->truth[st.node_id], o.revisit_radius)) recordRevisit(o, st, now, run);
  recordCosts(*p.engine, st, run);
  recordClosure(o, *p.engine, st, now, run);
  run->best_value = std::max(run->best_value, st.highest_value);
}

/** One session along the route, lockstep: a frame every acquisition period once a scan exists.
 *  Sessions after the first start near the first one's start (carried back to the charger). */
void runSession(const Options& o, int session, Pipeline* p, RunStats* run) {
  sim::Simulator& simulator = p->simulator;
  if (session > 0) {
    simulator.teleport(p->world.start_pose * Pose2D(0.3, 0.2, 0.1));
    simulator.resetOdometry();
    p->engine->newSession(simulator.time());
  }
  sim::RouteFollower route(p->world.routes.at(o.route), sim::RouteConfig());
  sim::LaserScanData scan;
  double last = -1e9;
  bool have_scan = false;
  while (true) {
    double v = 0, w = 0;
    if (!route.command(simulator.groundTruth(), &v, &w)) break;
    simulator.setCommand(v, w);
    const sim::StepEvents e = simulator.step();
    if (e.scan) {
      simulator.scan(&scan);
      have_scan = true;
    }
    if (!e.camera || !have_scan || simulator.time() - last < p->cfg.acquisition_period) continue;
    last = simulator.time();
    const EngineStatistics st = p->engine->process(makeFrame(simulator, scan, p->cfg.use_vision));
    if (!st.processed) continue;
    recordNode(o, *p, st, session, last, run);
    if (p->global && run->truth.size() % o.global_every == 0) p->global->runOnce();
    if (o.memory_every <= 0) continue;
    p->memory_log.sample(*p->engine);
    if (run->truth.size() % o.memory_every == 0) p->memory_log.print("during", session, *p->engine, run->truth.size());
  }
  if (o.memory_every > 0) p->memory_log.print("end", session, *p->engine, run->truth.size());
}

/** The closures' and revisits' scores and the final (global) map against the ground truth. */
Score score(const Options& o, const RunStats& run, const Engine& engine) {
  Score sc;
  scoreClosures(run, o.revisit_radius, &sc);
  GraphSnapshot graph;
  engine.globalMap(&graph, &sc.poses);
  std::set<int> sessions;
  for (const auto& kv : sc.poses) {
    if (!run.truth.count(kv.first)) continue;
    sc.est.push_back(kv.second);
    sc.gt.push_back(run.truth.at(kv.first).pose);
    sessions.insert(run.truth.at(kv.first).session);
  }
  sc.sessions_in_map = sessions.size();
  return sc;
}

/** Closures, precision / recall, ATE, times (the first four lines) and, with --json, one JSON line. */
void printSummary(const Options& o, const RunStats& run, const Score& sc, int collisions, bool json_line) {
  const double med = quantile(run.times, 0.5), p99 = quantile(run.times, 0.99);
  const double feat_med = quantile(run.feature_times, 0.5), feat_p99 = quantile(run.feature_times, 0.99);
  const double precision = run.closures.empty() ? 1.0 : double(sc.true_closures) / run.closures.size();
  const double recall = sc.revisits ? double(sc.revisits_closed) / sc.revisits : 0.0;
  const double ate = absoluteTrajectoryError(sc.est, sc.gt);
  if (json_line) {
    std::printf("{\"nodes\": %zu, \"loop_closures\": %zu, \"true_loop_closures\": %zu, \"true_revisits\": %zu, "
                "\"precision\": %.4f, \"recall\": %.4f, \"proximity_links\": %zu, \"sessions_joined\": %zu, "
                "\"ate_m\": %.4f, \"time_ms_median\": %.2f, \"time_ms_p99\": %.2f, \"wm_size_max\": %zu, "
                "\"features_ms_median\": %.2f}\n",
                run.truth.size(), run.closures.size(), sc.true_closures, sc.revisits, precision, recall,
                run.proximity, sc.sessions_in_map, ate, med, p99, run.wm_max, feat_med);
    return;
  }
  std::printf("sessions %d, nodes %zu, collisions %d; loop closures %zu (%zu true), true revisits %zu, "
              "closed %zu; proximity links %zu\n", o.sessions, run.truth.size(), collisions,
              run.closures.size(), sc.true_closures, sc.revisits, sc.revisits_closed, run.proximity);
  std::printf("precision %.3f, recall %.3f; final map: %zu nodes from %zu session(s), ATE %.3f m\n", precision,
              recall, sc.est.size(), sc.sessions_in_map, ate);
  std::printf("iteration time median %.1f ms, p99 %.1f ms (T = %.0f ms), WM max %zu; features median %.1f ms, "
              "p99 %.1f ms\n", med, p99, o.time_limit * 1000, run.wm_max, feat_med, feat_p99);
  const double over = static_cast<double>(std::count_if(run.times.begin(), run.times.end(),
                                                         [&](double t) { return t > 1000.0 * o.time_limit; }));
  const double n_it = std::max<double>(1.0, run.times.size());
  std::printf("iterations over T %.1f%%; per iteration %.2f nodes retrieved from LTM, %.2f transferred to it\n",
              100.0 * over / n_it, run.retrieved / n_it, run.transferred / n_it);
  std::printf("loop closure (likelihood, Bayes filter, registration, ICP) median %.1f ms, p99 %.1f ms; words per "
              "node median %.0f, with a 3D point %.0f\n", quantile(run.lc_times, 0.5), quantile(run.lc_times, 0.99),
              quantile(run.words_per_node, 0.5), quantile(run.points_per_node, 0.5));
  std::printf("stage times median / p99 (ms):");
  for (const auto& kv : run.stage_times) {
    std::printf(" %s %.1f / %.1f", kv.first.c_str(), quantile(kv.second, 0.5), quantile(kv.second, 0.99));
  }
  std::printf("\n");
}

/** Refused proposals, where true revisits were lost, and both estimations on the same proposals. */
void printDiagnostics(const RunStats& run) {
  std::printf("highest hypothesis value seen %.3f; refused proposals:", run.best_value);
  for (const auto& kv : run.rejections) std::printf(" [%s] x%d", kv.first.c_str(), kv.second);
  std::printf("\n");
  const RefusalStats& rf = run.refusals;
  if (rf.count > 0) {
    std::printf("refused true-place proposals: %d; per node pair (mean): words %.1f and %.1f, with 3D points %.1f "
                "and %.1f, unique common words %.1f, of which with 3D points in both %.1f\n", rf.count,
                rf.words[0] / rf.count, rf.words[1] / rf.count, rf.points[0] / rf.count, rf.points[1] / rf.count,
                rf.common / rf.count, rf.common3d / rf.count);
  }
  const RevisitStats& rs = run.revisit_stats;
  std::printf("at true revisits: %d nodes, highest hypothesis a true place at %d (value median %.3f, p90 %.3f), "
              "value >= H %d, closure accepted %d\n", rs.revisits, rs.at_true_place, quantile(rs.values, 0.5),
              quantile(rs.values, 0.9), rs.proposed, rs.closed);
  const EstimationStats& es = run.estimation_stats;
  std::printf("same proposals, registration alone (no ICP): %d proposals; 3d3d accepts %d (%d true), pnp %d (%d true)\n",
              es.proposals, es.accepted[0], es.correct[0], es.accepted[1], es.correct[1]);
}

}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  Options o;
  try {
    if (!parse(argc, argv, &o)) {
      return splam_mm::tools::usageError("splam_sim_eval", "unknown option, missing value or bad value", kUsage);
    }
  } catch (const std::exception&) {
    return splam_mm::tools::usageError("splam_sim_eval", "bad number in the options", kUsage);
  }
  Pipeline p;
  const Status s = setup(o, &p);
  if (!s.ok()) return std::fprintf(stderr, "splam_sim_eval: %s\n", s.toString().c_str()), 1;
  RunStats run;
  for (int session = 0; session < o.sessions; ++session) runSession(o, session, &p, &run);
  const Score sc = score(o, run, *p.engine);
  if (!o.out.empty()) writeOutputs(o.out, run.truth, sc.poses, run.closures);
  printSummary(o, run, sc, p.simulator.collisions(), false);
  printDiagnostics(run);
  if (o.json) printSummary(o, run, sc, p.simulator.collisions(), true);
  return 0;
}
