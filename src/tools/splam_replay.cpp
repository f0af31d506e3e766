// splam_replay: runs the SLAM engine without a ROS master on recorded data.
//
//   splam_replay (--bag BAG | --carmen LOG | --mines LOG) [--odom-noise] [--seed N] [--laser-only]
//                [--time-limit SECONDS] [--period SECONDS] [--db OUT.db] [--scan-topic T]
//                [--trajectory FILE] [--odom-trajectory FILE] [--grid PREFIX] [--max-frames N] [--json]
//                [--link-errors] [--odom-model] [--no-odom-fusion] [--close-radius M] [--proximity-ratio R]
//                [--proximity-icp-distance M] [--proximity-max-translation M]
//
// --link-errors prints every link type's error against ground truth; --odom-model sets the engine's
// odometry covariance from the --odom-noise model (setOdometryModel); the proximity options set L
// and the proximity ICP's C, initial matching distance and correction limit (README, "Offline replay").
//
// The ground truth of a CARMEN log is its own (corrected) poses when --odom-noise is used. The
// default noise model is documented in the README (OdometryNoiseModel).
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <string>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/laser/carmen_log.h"
#include "splam_mm/core/laser/icp_odometry.h"
#include "splam_mm/core/laser/mines_log.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "replay_link_errors.h"

using namespace splam_mm::core;

namespace {

struct Options {
  std::string bag, carmen, mines, db = "splam_replay.db", scan_topic = "/scan";
  std::string trajectory, odom_trajectory, grid;
  bool odom_noise = false, laser_only = false, json = false, link_errors = false, odom_model = false,
       odom_fusion = true;
  uint32_t seed = 1;
  double time_limit = 0.2, period = -1, max_link_chi2 = -1, close_radius = -1, proximity_ratio = -1;
  double proximity_icp_distance = -1, proximity_max_translation = -1;
  std::string backend;
  size_t max_frames = 0;
};

struct Input {
  std::vector<Frame> frames;
  std::vector<Pose2D> truth;  // per frame; empty when there is none
};

int usage(const char* why) {
  if (why) std::fprintf(stderr, "splam_replay: %s\n", why);
  std::fprintf(stderr,
               "usage: splam_replay (--bag BAG | --carmen LOG | --mines LOG) [--odom-noise] [--seed N]\n"
               "       [--laser-only] [--time-limit S] [--period S] [--db OUT.db] [--scan-topic T]\n"
               "       [--backend toro|exact] [--max-link-chi2 X]\n"
               "       [--trajectory FILE] [--odom-trajectory FILE] [--grid PREFIX] [--max-frames N] [--json]\n"
               "       [--link-errors] [--odom-model] [--no-odom-fusion] [--close-radius M] [--proximity-ratio R]\n"
               "       [--proximity-icp-distance M] [--proximity-max-translation M]\n");
  return 2;
}

bool parse(int argc, char** argv, Options* o) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool has_value = i + 1 < argc;
    auto value = [&]() { return std::string(argv[++i]); };
    if (a == "--odom-noise") o->odom_noise = true;
    else if (a == "--laser-only") o->laser_only = true;
    else if (a == "--json") o->json = true;
    else if (a == "--link-errors") o->link_errors = true;
    else if (a == "--odom-model") o->odom_model = true;
    else if (a == "--no-odom-fusion") o->odom_fusion = false;
    else if (!has_value) return false;
    else if (a == "--bag") o->bag = value();
    else if (a == "--carmen") o->carmen = value();
    else if (a == "--mines") o->mines = value();
    else if (a == "--db") o->db = value();
    else if (a == "--scan-topic") o->scan_topic = value();
    else if (a == "--trajectory") o->trajectory = value();
    else if (a == "--odom-trajectory") o->odom_trajectory = value();
    else if (a == "--grid") o->grid = value();
    else if (a == "--seed") o->seed = static_cast<uint32_t>(std::stoul(value()));
    else if (a == "--time-limit") o->time_limit = std::stod(value());
    else if (a == "--period") o->period = std::stod(value());
    else if (a == "--max-link-chi2") o->max_link_chi2 = std::stod(value());
    else if (a == "--close-radius") o->close_radius = std::stod(value());
    else if (a == "--proximity-ratio") o->proximity_ratio = std::stod(value());
    else if (a == "--proximity-icp-distance") o->proximity_icp_distance = std::stod(value());
    else if (a == "--proximity-max-translation") o->proximity_max_translation = std::stod(value());
    else if (a == "--backend") o->backend = value();
    else if (a == "--max-frames") o->max_frames = std::stoul(value());
    else return false;
  }
  return (!o->bag.empty()) + (!o->carmen.empty()) + (!o->mines.empty()) == 1;
}

Status loadCarmen(const Options& o, Input* in) {
  std::vector<CarmenScan> scans;
  Status s = readCarmenLog(o.carmen, &scans);
  if (!s.ok()) return s;
  for (const CarmenScan& c : scans) {
    Frame f;
    f.stamp = c.stamp;
    f.odom = c.odom;
    f.scan = toLaserScan(c);
    in->frames.push_back(std::move(f));
    in->truth.push_back(c.pose);
  }
  return Status::Ok();
}

Status loadMines(const Options& o, Input* in) {
  std::vector<MinesRecord> records;
  Status s = readMinesLog(o.mines, MinesKinematics(), &records);
  for (MinesRecord& r : records) {
    Frame f;
    f.stamp = r.stamp;
    f.odom = r.odom;
    f.scan = std::move(r.scan);
    in->frames.push_back(std::move(f));
  }
  return s;
}

Status loadBag(const Options& o, Input* in) {
  try {
    rosbag::Bag bag(o.bag, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{o.scan_topic}));
    IcpOdometry odometry;  // the bag has no odometry: ICP odometry
    for (const rosbag::MessageInstance& m : view) {
      sensor_msgs::LaserScan::ConstPtr msg = m.instantiate<sensor_msgs::LaserScan>();
      if (!msg) continue;
      Frame f;
      f.stamp = msg->header.stamp.toSec();
      f.scan.max_range = msg->range_max;
      for (size_t i = 0; i < msg->ranges.size(); ++i) {
        const float r = msg->ranges[i];
        if (!std::isfinite(r) || r < msg->range_min || r >= msg->range_max) continue;
        const double a = msg->angle_min + i * msg->angle_increment;
        f.scan.points.emplace_back(r * std::cos(a), r * std::sin(a));
      }
      f.odom = odometry.update(f.scan, f.stamp);
      in->frames.push_back(std::move(f));
    }
    if (in->frames.empty()) {
      return Status(StatusCode::kNotFound, "no sensor_msgs/LaserScan on " + o.scan_topic + " in " + o.bag);
    }
  } catch (const std::exception& e) {
    return Status(StatusCode::kIoError, std::string("cannot read bag: ") + e.what());
  }
  return Status::Ok();
}

// The engine's odometry covariance from the noise model the replay applies: per-frame sigmas, the
// systematic errors added to them as if they were random (an upper bound), small floors.
void setOdometryModel(const OdometryNoiseModel& m, EngineConfig* cfg) {
  cfg->odometry_linear_variance = 1e-6;
  cfg->odometry_angular_variance = 1e-7;
  cfg->odometry_linear_sigma_per_m = m.translation_sigma_ratio + std::abs(m.distance_scale_error);
  cfg->odometry_angular_sigma_per_rad = m.rotation_sigma_ratio;
  cfg->odometry_angular_sigma_per_m = m.rotation_sigma_per_meter + std::abs(m.heading_drift_per_meter);
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5))];
}

void progress(size_t i, size_t n, double elapsed_s, bool tty) {
  if (n == 0) return;
  const double rate = i / std::max(1e-6, elapsed_s);
  if (tty) {
    const int width = 30, done = static_cast<int>(width * i / n);
    std::fprintf(stderr, "\r[%s%s] %5.1f%%  %.1f it/s  ETA %.0f s ", std::string(done, '#').c_str(),
                 std::string(width - done, ' ').c_str(), 100.0 * i / n, rate, (n - i) / std::max(rate, 1e-6));
  } else if (i % 100 == 0 || i == n) {
    std::fprintf(stderr, "%zu/%zu frames (%.1f it/s)\n", i, n, rate);
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    if (!parse(argc, argv, &o)) return usage("give exactly one of --bag, --carmen, --mines");
  } catch (const std::exception&) {
    return usage("bad number in the options");
  }
  Input in;
  Status s = !o.carmen.empty() ? loadCarmen(o, &in) : !o.mines.empty() ? loadMines(o, &in) : loadBag(o, &in);
  if (!s.ok()) return std::fprintf(stderr, "splam_replay: %s\n", s.toString().c_str()), 1;
  if (o.max_frames && in.frames.size() > o.max_frames) in.frames.resize(o.max_frames);
  size_t repeated = 0;  // some logs print stamps with too few digits: they never increase
  for (size_t i = 1; i < in.frames.size(); ++i) repeated += in.frames[i].stamp <= in.frames[i - 1].stamp;
  if (o.period < 0 && repeated * 2 > in.frames.size()) {
    std::fprintf(stderr, "splam_replay: %zu of %zu stamps do not increase; every frame is processed "
                         "(acquisition period 0)\n", repeated, in.frames.size());
    o.period = 0.0;
  }
  if (!o.odom_noise) in.truth.clear();  // corrected odometry is its own truth: nothing to score
  if (o.odom_noise) {
    OdometryNoise noise(OdometryNoiseModel(), o.seed);
    for (Frame& f : in.frames) f.odom = noise.apply(f.odom);
  }
  EngineConfig cfg;
  cfg.memory.time_limit = o.time_limit;
  if (o.period >= 0) cfg.acquisition_period = o.period;
  if (o.max_link_chi2 >= 0) cfg.optimizer.max_link_chi2 = o.max_link_chi2;
  cfg.fuse_odometry_with_icp = o.odom_fusion;
  if (o.close_radius > 0) cfg.proximity.close_radius = o.close_radius;
  if (o.proximity_ratio >= 0) cfg.proximity.icp.correspondence_ratio = o.proximity_ratio;
  if (o.proximity_icp_distance > 0) cfg.proximity.icp.initial_correspondence_distance = o.proximity_icp_distance;
  if (o.proximity_max_translation >= 0) cfg.proximity.icp.max_translation = o.proximity_max_translation;
  if (o.odom_noise && o.odom_model) setOdometryModel(OdometryNoiseModel(), &cfg);
  if (!o.backend.empty() && !parseBackend(o.backend, &cfg.optimizer.backend)) return usage("--backend toro|exact");
  cfg.use_vision = false;  // these log formats carry no images (--laser-only is implied)
  (void)o.laser_only;
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((o.db + suffix).c_str());
  std::shared_ptr<SqliteStore> store(SqliteStore::open(o.db, SqliteStoreOptions(), &s).release());
  if (!store) return std::fprintf(stderr, "splam_replay: %s\n", s.toString().c_str()), 1;
  Engine engine(cfg, store);
  if (!(s = engine.init(in.frames.empty() ? 0.0 : in.frames.front().stamp)).ok()) {
    return std::fprintf(stderr, "splam_replay: %s\n", s.toString().c_str()), 1;
  }
  std::map<NodeId, size_t> frame_of;
  std::vector<double> times;
  size_t wm_max = 0, loops = 0, proximity = 0, rejected = 0, store_errors = 0, refined = 0;
  const bool tty = isatty(2);
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t i = 0; i < in.frames.size(); ++i) {
    const EngineStatistics st = engine.process(in.frames[i]);
    progress(i + 1, in.frames.size(),
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), tty);
    if (!st.processed) continue;
    frame_of[st.node_id] = i;
    times.push_back(st.time_ms.at("total"));
    wm_max = std::max(wm_max, st.wm_size);
    loops += st.loop_closure_id != kNoNode;
    proximity += st.proximity_links;
    rejected += st.rejected_links;
    store_errors += !st.store_status.ok();
    refined += st.neighbor_refined;
  }
  if (tty) std::fprintf(stderr, "\n");
  GraphSnapshot graph;
  std::map<NodeId, Pose2D> poses;
  if (!(s = engine.globalMap(&graph, &poses)).ok()) {
    std::fprintf(stderr, "splam_replay: global map: %s\n", s.toString().c_str());
  }
  std::vector<Pose2D> est, odo, gt;
  std::vector<StampedPose> est_tum, odo_tum;
  for (const auto& kv : frame_of) {
    auto p = poses.find(kv.first);
    if (p == poses.end()) continue;  // not in the newest node's map
    const Frame& f = in.frames[kv.second];
    est.push_back(p->second);
    odo.push_back(f.odom);
    est_tum.push_back({f.stamp, p->second});
    odo_tum.push_back({f.stamp, f.odom});
    if (!in.truth.empty()) gt.push_back(in.truth[kv.second]);
  }
  if (o.link_errors && !in.truth.empty()) {
    std::map<NodeId, Pose2D> truth_of, odom_of;
    for (const auto& kv : frame_of) {
      truth_of[kv.first] = in.truth[kv.second];
      odom_of[kv.first] = in.frames[kv.second].odom;
    }
    splam_mm::tools::printLinkErrors(graph, truth_of, odom_of);
  }
  if (!o.trajectory.empty()) writeTumFile(o.trajectory, est_tum);
  if (!o.odom_trajectory.empty()) writeTumFile(o.odom_trajectory, odo_tum);
  if (!o.grid.empty()) {
    OccupancyGrid grid;
    s = engine.occupancyGrid(true, &grid);
    if (s.ok()) s = writeMapServerFiles(grid, o.grid);
    if (!s.ok()) std::fprintf(stderr, "splam_replay: grid: %s\n", s.toString().c_str());
  }
  const double med = quantile(times, 0.5), p99 = quantile(times, 0.99);
  std::printf("frames %zu, iterations %zu, nodes %zu (%zu in the final map), loop closures %zu, "
              "proximity links %zu, rejected links %zu, store errors %zu\n",
              in.frames.size(), times.size(), engine.memory().totalNodes(), est.size(), loops, proximity,
              rejected, store_errors);
  std::printf("neighbor links refined by ICP: %zu of %zu\n", refined, times.empty() ? 0 : times.size() - 1);
  std::printf("iteration time: median %.1f ms, p99 %.1f ms (T = %.0f ms); WM max %zu, LTM %zu\n", med, p99,
              o.time_limit * 1000, wm_max, engine.memory().ltmSize());
  char extra[512] = "";
  if (!gt.empty()) {
    const RelativeError re = relativePoseError(est, gt), ro = relativePoseError(odo, gt);
    const double ate = absoluteTrajectoryError(est, gt), oate = absoluteTrajectoryError(odo, gt);
    std::printf("optimized: ATE %.3f m, RPE %.3f +- %.3f m, %.2f +- %.2f deg (%zu pairs)\n", ate, re.trans_mean,
                re.trans_std, re.rot_mean, re.rot_std, re.pairs);
    std::printf("odometry:  ATE %.3f m, RPE %.3f +- %.3f m, %.2f +- %.2f deg\n", oate, ro.trans_mean,
                ro.trans_std, ro.rot_mean, ro.rot_std);
    std::snprintf(extra, sizeof(extra),
                  ", \"ate_m\": %.4f, \"rpe_trans_m_mean\": %.4f, \"rpe_rot_deg_mean\": %.3f, "
                  "\"odom_ate_m\": %.4f, \"odom_rpe_trans_m_mean\": %.4f",
                  ate, re.trans_mean, re.rot_mean, oate, ro.trans_mean);
  }
  std::printf("database: %s\n", o.db.c_str());
  if (o.json) {
    std::printf("{\"iterations\": %zu, \"nodes\": %zu, \"loop_closures\": %zu, \"proximity_links\": %zu, "
                "\"rejected_links\": %zu, \"time_ms_median\": %.2f, \"time_ms_p99\": %.2f, \"wm_size_max\": %zu, "
                "\"ltm_size\": %zu%s}\n",
                times.size(), engine.memory().totalNodes(), loops, proximity, rejected, med, p99, wm_max,
                engine.memory().ltmSize(), extra);
  }
  return store_errors ? 1 : 0;
}
