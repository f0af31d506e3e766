// splam_sim_eval: the whole SLAM pipeline (laser + RGB-D) on the built-in simulator, offline and
// deterministic (lockstep: the simulator waits for the engine), over several sessions: each new
// session teleports the robot back near the start ("carried to its charger"), resets odometry and
// starts a new map. Scores loop closures against true revisits and the optimized trajectory
// against ground truth.
//
//   splam_sim_eval [--route NAME] [--sessions N] [--seed N] [--time-limit S] [--width W --height H]
//                  [--pitch RAD] [--feature-width PX] [--sift-contrast C] [--threshold H]
//                  [--min-inliers I] [--estimation 3d3d|pnp] [--pnp-error PX] [--rebuild-wait] [--laser-only] [--db OUT.db] [--json]
// --pitch: the camera mount's pitch (default CameraConfig's); --feature-width: features/max_width
// (default FeatureConfig's; 0 = features on the full image).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <map>
#include <string>
#include <vector>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "splam_mm/core/sim/route.h"
#include "splam_mm/core/sim/simulator.h"
#include "splam_mm/core/sim/world_loader.h"
#include "splam_mm/core/vision/registration.h"

using namespace splam_mm::core;

namespace {

struct Options {
  std::string world = std::string(SPLAM_SOURCE_DIR) + "/config/worlds/office.yaml";
  std::string route = "short", db = "/tmp/splam_sim_eval.db", out;
  int sessions = 2, width = 640, height = 480, feature_width = FeatureConfig().max_width;
  double pitch = sim::CameraConfig().pitch;
  uint32_t seed = 1;
  double time_limit = 0.2, revisit_radius = 1.0;
  double sift_contrast = FeatureConfig().sift_contrast_threshold;
  double threshold = LoopClosureConfig().threshold;
  int min_inliers = RegistrationConfig().min_inliers;
  EstimationType estimation = RegistrationConfig().estimation;
  bool rebuild_wait = false;
  double pnp_error = RegistrationConfig().pnp_reprojection_error;
  bool laser_only = false, json = false;
};

bool parse(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--laser-only") { o->laser_only = true; continue; }
    if (a == "--json") { o->json = true; continue; }
    if (a == "--rebuild-wait") { o->rebuild_wait = true; continue; }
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
    else if (a == "--threshold") o->threshold = std::stod(v);
    else if (a == "--min-inliers") o->min_inliers = std::stoi(v);
    else if (a == "--pnp-error") o->pnp_error = std::stod(v);
    else if (a == "--estimation") { if (!parseEstimationType(v, &o->estimation).ok()) return false; }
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

/** Why true revisits were refused: sums over the refused proposals whose hypothesis was a true
 *  revisit, of each node's words, words with 3D points and the pair's unique common words. */
struct RefusalStats {
  int count = 0;
  double words[2] = {0, 0}, points[2] = {0, 0}, common = 0, common3d = 0;
};

void describeRefusal(const Engine& engine, NodeId a, NodeId b, RefusalStats* st) {
  const Node* na = engine.memory().node(a);
  const Node* nb = engine.memory().node(b);
  if (!na || !nb) return;
  ++st->count;
  int k = 0;
  for (const Node* n : {na, nb}) {
    st->words[k] += n->words.size();
    for (const VisualWord& w : n->words) st->points[k] += w.has_point;
    ++k;
  }
  st->common += uniqueWordCorrespondences(na->words, nb->words, false).size();
  st->common3d += uniqueWordCorrespondences(na->words, nb->words, true).size();
}

struct Truth {
  Pose2D pose;
  int session = 0;
  double stamp = 0.0;  // s, simulated time of the node's frame
};

/** Where true revisits are lost: at each node that is a true revisit (see main), whether the
 *  highest hypothesis was a true place and its value (compared with H). */
struct RevisitStats {
  int revisits = 0, at_true_place = 0, proposed = 0, closed = 0;
  std::vector<double> values;  // highest_value when the highest hypothesis is a true place
};

/** Both estimations on the same proposals (highest hypothesis >= H): accepted, and of those true
 *  (planar transform within 0.5 m and 10 deg of the ground truth). */
struct EstimationStats {
  int proposals = 0, accepted[2] = {0, 0}, correct[2] = {0, 0};
};

void compareEstimations(const Engine& engine, NodeId old_id, NodeId new_id, const Pose2D& old_truth,
                        const Pose2D& new_truth, EstimationStats* st) {
  const Node* a = engine.memory().node(old_id);
  const Node* b = engine.memory().node(new_id);
  if (!a || !b) return;
  ++st->proposals;
  const Pose2D rel = old_truth.inverse() * new_truth;  // new in old's frame, as the link
  for (int k = 0; k < 2; ++k) {
    RegistrationConfig rc = engine.config().registration;
    rc.estimation = k == 0 ? EstimationType::k3d3d : EstimationType::kPnp;
    RegistrationResult r;
    if (!registerWords(a->words, b->words, &a->data.camera, &b->data.camera, rc, &r).ok() || !r.accepted) continue;
    ++st->accepted[k];
    const Pose2D err = rel.inverse() * r.transform.toPose2D();
    st->correct[k] += err.norm() <= 0.5 && std::abs(err.theta) <= 10.0 * M_PI / 180.0;
  }
}

bool isRevisit(const std::map<NodeId, Truth>& truth, NodeId id, const Truth& t, double radius) {
  for (const auto& e : truth) {
    if (e.first >= id) break;
    const bool far_in_graph = e.second.session != t.session || id - e.first > 30;
    if (far_in_graph && translationDistance(e.second.pose, t.pose) <= radius &&
        angleDistance(e.second.pose, t.pose) <= M_PI / 4) {
      return true;
    }
  }
  return false;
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

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    if (!parse(argc, argv, &o)) throw std::invalid_argument("usage");
  } catch (const std::exception&) {
    std::fprintf(stderr, "usage: splam_sim_eval [--route NAME] [--sessions N] [--seed N] [--time-limit S] "
                         "[--width W --height H] [--pitch RAD] [--feature-width PX] [--sift-contrast C] [--threshold H] [--min-inliers I] [--estimation 3d3d|pnp] [--pnp-error PX] [--rebuild-wait] [--laser-only] [--world FILE] [--db OUT.db] [--out DIR] [--json]\n");
    return 2;
  }
  sim::World world;
  Status s = sim::loadWorldFile(o.world, &world);
  if (s.ok() && !world.routes.count(o.route)) s = Status(StatusCode::kNotFound, "no route '" + o.route + "'");
  sim::SimulatorConfig sc;
  sc.seed = o.seed;
  sc.camera.width = o.width;
  sc.camera.height = o.height;
  sc.camera.pitch = o.pitch;
  sim::Simulator simulator;
  if (s.ok()) s = simulator.init(world, sc);
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((o.db + suffix).c_str());
  std::shared_ptr<SqliteStore> store;
  if (s.ok()) store.reset(SqliteStore::open(o.db, SqliteStoreOptions(), &s).release());
  EngineConfig cfg;
  cfg.memory.time_limit = o.time_limit;
  cfg.use_vision = !o.laser_only;
  cfg.features.max_width = o.feature_width;
  cfg.features.sift_contrast_threshold = o.sift_contrast;
  cfg.loop_closure.threshold = o.threshold;
  cfg.registration.min_inliers = o.min_inliers;
  cfg.registration.estimation = o.estimation;
  cfg.registration.pnp_reprojection_error = o.pnp_error;
  cfg.loop_closure.vocabulary.rebuild_wait = o.rebuild_wait;
  Engine engine(cfg, store);
  if (s.ok()) s = engine.init(0.0);
  if (!s.ok()) return std::fprintf(stderr, "splam_sim_eval: %s\n", s.toString().c_str()), 1;

  std::map<NodeId, Truth> truth;
  std::map<NodeId, NodeId> closures;  // node -> matched node
  std::map<NodeId, Pose2D> closure_links;  // the accepted link's transform
  std::vector<double> times, feature_times, lc_times, words_per_node, points_per_node;
  size_t wm_max = 0, proximity = 0;
  std::map<std::string, int> rejections;
  RefusalStats refusals;
  RevisitStats revisit_stats;
  EstimationStats estimation_stats;
  double best_value = 0.0;
  sim::LaserScanData scan;
  for (int session = 0; session < o.sessions; ++session) {
    if (session > 0) {  // carried back to the charger: a new session starts near the first one's start
      simulator.teleport(world.start_pose * Pose2D(0.3, 0.2, 0.1));
      simulator.resetOdometry();
      engine.newSession(simulator.time());
    }
    sim::RouteFollower route(world.routes.at(o.route), sim::RouteConfig());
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
      if (!e.camera || !have_scan || simulator.time() - last < cfg.acquisition_period) continue;
      last = simulator.time();
      const EngineStatistics st = engine.process(makeFrame(simulator, scan, cfg.use_vision));
      if (!st.processed) continue;
      truth[st.node_id] = {simulator.groundTruth(), session, last};
      if (st.highest_value >= o.threshold && truth.count(st.highest_hypothesis)) {
        compareEstimations(engine, st.highest_hypothesis, st.node_id, truth.at(st.highest_hypothesis).pose,
                           simulator.groundTruth(), &estimation_stats);
      }
      if (isRevisit(truth, st.node_id, truth[st.node_id], o.revisit_radius)) {
        ++revisit_stats.revisits;
        auto h = truth.find(st.highest_hypothesis);
        if (h != truth.end() && translationDistance(h->second.pose, simulator.groundTruth()) <= o.revisit_radius &&
            angleDistance(h->second.pose, simulator.groundTruth()) <= M_PI / 4) {
          ++revisit_stats.at_true_place;
          revisit_stats.values.push_back(st.highest_value);
        }
        revisit_stats.proposed += st.highest_value >= o.threshold;
        revisit_stats.closed += st.loop_closure_id != kNoNode;
      }
      times.push_back(st.time_ms.at("total"));
      if (st.time_ms.count("features")) feature_times.push_back(st.time_ms.at("features"));
      if (st.time_ms.count("loop_closure")) lc_times.push_back(st.time_ms.at("loop_closure"));
      if (const Node* n = engine.memory().node(st.node_id)) {
        words_per_node.push_back(n->words.size());
        int with_point = 0;
        for (const VisualWord& w : n->words) with_point += w.has_point;
        points_per_node.push_back(with_point);
      }
      wm_max = std::max(wm_max, st.wm_size);
      proximity += st.proximity_links;
      if (st.loop_closure_id != kNoNode) {
        closures[st.node_id] = st.loop_closure_id;
        const Node* n = engine.memory().node(st.node_id);
        if (n && n->links.count(st.loop_closure_id)) {
          closure_links[st.node_id] = n->links.at(st.loop_closure_id).transform;  // match in new's frame
        }
      }
      if (!st.loop_rejection.empty()) {
        // Was the refused hypothesis a true revisit (within revisit_radius and 45 deg)?
        auto h = truth.find(st.highest_hypothesis);
        const bool same_place = h != truth.end() &&
                                translationDistance(h->second.pose, simulator.groundTruth()) <= o.revisit_radius &&
                                angleDistance(h->second.pose, simulator.groundTruth()) <= M_PI / 4;
        ++rejections[(same_place ? "true place: " : "other place: ") + st.loop_rejection.substr(0, 48)];
        if (same_place) describeRefusal(engine, st.node_id, st.highest_hypothesis, &refusals);
      }
      best_value = std::max(best_value, st.highest_value);
    }
  }
  // A true revisit (for recall): an earlier node (another session, or 30+ nodes back) within the
  // radius, facing within 45 deg (the camera looks forward).
  auto near = [&](const Truth& a, const Truth& b) {
    return translationDistance(a.pose, b.pose) <= o.revisit_radius && angleDistance(a.pose, b.pose) <= M_PI / 4;
  };
  size_t revisits = 0, true_closures = 0, revisits_closed = 0;
  for (const auto& kv : truth) {
    bool revisit = false;
    for (const auto& earlier : truth) {
      if (earlier.first >= kv.first) break;
      const bool far_in_graph = earlier.second.session != kv.second.session || kv.first - earlier.first > 30;
      if (far_in_graph && near(kv.second, earlier.second)) { revisit = true; break; }
    }
    revisits += revisit;
    // A closure is true when its transform agrees with the ground-truth relative pose.
    auto c = closures.find(kv.first);
    auto l = closure_links.find(kv.first);
    bool correct = false;
    if (c != closures.end() && l != closure_links.end() && truth.count(c->second)) {
      const Pose2D rel = kv.second.pose.inverse() * truth.at(c->second).pose;
      const Pose2D err = rel.inverse() * l->second;
      correct = err.norm() <= 0.5 && std::abs(err.theta) <= 10.0 * M_PI / 180.0;
    }
    if (correct) {
      ++true_closures;
      revisits_closed += revisit;
    }
  }
  GraphSnapshot graph;
  std::map<NodeId, Pose2D> poses;
  engine.globalMap(&graph, &poses);
  std::vector<Pose2D> est, gt;
  std::set<int> sessions_in_map;
  for (const auto& kv : poses) {
    if (!truth.count(kv.first)) continue;
    est.push_back(kv.second);
    gt.push_back(truth.at(kv.first).pose);
    sessions_in_map.insert(truth.at(kv.first).session);
  }
  if (!o.out.empty()) writeOutputs(o.out, truth, poses, closures);
  auto quantile = [](std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, size_t(q * (v.size() - 1) + 0.5))];
  };
  const double med = quantile(times, 0.5), p99 = quantile(times, 0.99);
  const double feat_med = quantile(feature_times, 0.5), feat_p99 = quantile(feature_times, 0.99);
  const double precision = closures.empty() ? 1.0 : double(true_closures) / closures.size();
  const double recall = revisits ? double(revisits_closed) / revisits : 0.0;
  const double ate = absoluteTrajectoryError(est, gt);
  std::printf("sessions %d, nodes %zu, collisions %d; loop closures %zu (%zu true), true revisits %zu, "
              "closed %zu; proximity links %zu\n", o.sessions, truth.size(), simulator.collisions(),
              closures.size(), true_closures, revisits, revisits_closed, proximity);
  std::printf("precision %.3f, recall %.3f; final map: %zu nodes from %zu session(s), ATE %.3f m\n", precision,
              recall, est.size(), sessions_in_map.size(), ate);
  std::printf("iteration time median %.1f ms, p99 %.1f ms (T = %.0f ms), WM max %zu; features median %.1f ms, "
              "p99 %.1f ms\n", med, p99, o.time_limit * 1000, wm_max, feat_med, feat_p99);
  std::printf("loop closure (likelihood, Bayes filter, registration, ICP) median %.1f ms, p99 %.1f ms; words per "
              "node median %.0f, with a 3D point %.0f\n", quantile(lc_times, 0.5), quantile(lc_times, 0.99),
              quantile(words_per_node, 0.5), quantile(points_per_node, 0.5));
  std::printf("highest hypothesis value seen %.3f; refused proposals:", best_value);
  for (const auto& kv : rejections) std::printf(" [%s] x%d", kv.first.c_str(), kv.second);
  std::printf("\n");
  if (refusals.count > 0) {
    std::printf("refused true-place proposals: %d; per node pair (mean): words %.1f and %.1f, with 3D points %.1f "
                "and %.1f, unique common words %.1f, of which with 3D points in both %.1f\n", refusals.count,
                refusals.words[0] / refusals.count, refusals.words[1] / refusals.count,
                refusals.points[0] / refusals.count, refusals.points[1] / refusals.count,
                refusals.common / refusals.count, refusals.common3d / refusals.count);
  }
  std::printf("at true revisits: %d nodes, highest hypothesis a true place at %d (value median %.3f, p90 %.3f), "
              "value >= H %d, closure accepted %d\n", revisit_stats.revisits, revisit_stats.at_true_place,
              quantile(revisit_stats.values, 0.5), quantile(revisit_stats.values, 0.9), revisit_stats.proposed,
              revisit_stats.closed);
  std::printf("same proposals, registration alone (no ICP): %d proposals; 3d3d accepts %d (%d true), pnp %d (%d true)\n",
              estimation_stats.proposals, estimation_stats.accepted[0], estimation_stats.correct[0],
              estimation_stats.accepted[1], estimation_stats.correct[1]);
  if (o.json) {
    std::printf("{\"nodes\": %zu, \"loop_closures\": %zu, \"true_loop_closures\": %zu, \"true_revisits\": %zu, "
                "\"precision\": %.4f, \"recall\": %.4f, \"proximity_links\": %zu, \"sessions_joined\": %zu, "
                "\"ate_m\": %.4f, \"time_ms_median\": %.2f, \"time_ms_p99\": %.2f, \"wm_size_max\": %zu, "
                "\"features_ms_median\": %.2f}\n",
                truth.size(), closures.size(), true_closures, revisits, precision, recall, proximity,
                sessions_in_map.size(), ate, med, p99, wm_max, feat_med);
  }
  return 0;
}
