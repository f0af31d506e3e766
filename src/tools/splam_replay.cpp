// splam_replay: runs the SLAM engine without a ROS master on recorded data.
//
//   splam_replay (--bag BAG | --carmen LOG | --mines LOG) [options]   (replay_options.h lists them)
//
// --link-errors prints every link type's error against ground truth; with --odom-noise the engine's
// odometry translation covariance comes from the noise model (setOdometryModel; --odom-model adds
// the rotation, --no-odom-model keeps the engine's constant variances); --carmen applies the CARMEN
// proximity profile unless --no-carmen-profile; the proximity options set L, the proximity ICP's C,
// initial matching distance, correction limit and information scale, and the correlative search
// (docs/evaluation.md, "Offline replay of the CARMEN logs").
//
// The ground truth of a CARMEN log is its own (corrected) poses when --odom-noise is used. The
// default noise model is documented in docs/evaluation.md (OdometryNoiseModel); it is stepped once per
// odometry message (the log's ODOM lines and its laser lines, in file order; --noise-per-scan: once
// per laser line), and the engine's odometry covariance is scaled by the random share over a frame
// (odometryStepRatio). --write-noisy-log FILE (with --carmen) writes the laser lines with the
// odometry the engine was given, so another SLAM can run on exactly the same input.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/LaserScan.h>

#include "cli_usage.h"
#include "splam_mm/core/common/input_file.h"
#include "splam_mm/core/engine.h"
#include "splam_mm/core/laser/carmen_log.h"
#include "splam_mm/core/laser/icp_odometry.h"
#include "splam_mm/core/laser/scan_filter.h"
#include "splam_mm/core/laser/mines_log.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "replay_link_errors.h"
#include "output_database.h"
#include "replay_options.h"
#include "replay_rpe_pairs.h"
#include "sample_stats.h"

using namespace splam_mm::core;

namespace {

using splam_mm::tools::ReplayOptions;
using Options = ReplayOptions;

struct Input {
  std::vector<Frame> frames;
  std::vector<Pose2D> truth;  // per frame; empty when there is none
  std::vector<std::vector<Pose2D>> odom_before;  // per frame: the log's odometry messages before it (CARMEN ODOM)
  std::vector<CarmenScan> carmen;  // per frame, the log's lines as read (--write-noisy-log)
};

Status loadCarmen(const Options& o, Input* in) {
  std::vector<CarmenScan> scans;
  Status s = readCarmenLog(o.carmen, &scans);
  if (!s.ok()) return s;
  for (CarmenScan& c : scans) {
    Frame f;
    f.stamp = c.stamp;
    f.odom = c.odom;
    f.scan = toLaserScan(c);
    in->frames.push_back(std::move(f));
    in->truth.push_back(c.pose);
    in->odom_before.push_back(std::move(c.odom_before));
    if (!o.noisy_log.empty()) in->carmen.push_back(std::move(c));
  }
  return Status::Ok();
}

/** --write-noisy-log: the CARMEN log's laser lines with the odometry this replay used (pose and
 *  odometry fields both; ranges and stamps unchanged; no ODOM lines), for running another SLAM on
 *  exactly the same input. */
Status writeNoisyLog(const Options& o, const Input& in) {
  if (o.noisy_log.empty()) return Status::Ok();
  std::vector<CarmenScan> out(in.carmen.begin(), in.carmen.begin() + std::min(in.carmen.size(), in.frames.size()));
  for (size_t k = 0; k < out.size(); ++k) {
    out[k].pose = out[k].odom = in.frames[k].odom;
    out[k].odom_before.clear();
  }
  const Status s = writeCarmenLog(o.noisy_log, out);
  if (s.ok()) std::fprintf(stderr, "splam_replay: wrote the input it used (%zu laser lines) to %s\n", out.size(), o.noisy_log.c_str());
  return s;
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
  const Status checked = checkInputFile(o.bag, "bag");
  if (!checked.ok()) return checked;
  try {
    rosbag::Bag bag(o.bag, rosbag::bagmode::Read);
    rosbag::View view(bag, rosbag::TopicQuery(std::vector<std::string>{o.scan_topic}));
    IcpOdometry odometry;  // the bag has no odometry: ICP odometry
    for (const rosbag::MessageInstance& m : view) {
      sensor_msgs::LaserScan::ConstPtr msg = m.instantiate<sensor_msgs::LaserScan>();
      if (!msg) continue;
      Frame f;
      f.stamp = msg->header.stamp.toSec();
      f.scan.max_range = clampLaserRange(msg->range_max);  // a driver may declare 1e21 m
      for (size_t i = 0; i < msg->ranges.size(); ++i) {
        const float r = msg->ranges[i];
        if (!std::isfinite(r) || r < msg->range_min || r >= f.scan.max_range) continue;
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

using splam_mm::tools::quantile;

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

namespace {

// Frame count limit, repeated stamps (acquisition period 0), and the odometry noise.
void prepareInput(Options* o, Input* in) {
  if (o->max_frames && in->frames.size() > o->max_frames) in->frames.resize(o->max_frames);
  if (in->odom_before.size() > in->frames.size()) in->odom_before.resize(in->frames.size());
  size_t repeated = 0;  // some logs print stamps with too few digits: they never increase
  for (size_t i = 1; i < in->frames.size(); ++i) repeated += in->frames[i].stamp <= in->frames[i - 1].stamp;
  if (!o->period && repeated * 2 > in->frames.size()) {
    std::fprintf(stderr, "splam_replay: %zu of %zu stamps do not increase; every frame is processed "
                         "(acquisition period 0)\n", repeated, in->frames.size());
    o->period = 0.0;
  }
  if (!o->odom_noise) in->truth.clear();  // corrected odometry is its own truth: nothing to score
  if (o->odom_noise) {
    std::vector<Pose2D> clean;
    for (const Frame& f : in->frames) clean.push_back(f.odom);
    size_t messages = 0;
    for (const auto& b : in->odom_before) messages += b.size();
    if (!o->noise_per_scan && messages > 0) {
      o->odom_step_ratio = splam_mm::tools::odometryStepRatio(clean, in->odom_before);
      std::fprintf(stderr, "splam_replay: odometry noise stepped per odometry message (%zu between the %zu frames); "
                           "random share over a frame %.3f\n", messages, in->frames.size(), o->odom_step_ratio);
    }
    OdometryNoise noise(splam_mm::tools::replayNoiseModel(*o), o->seed);
    const std::vector<Pose2D> none;
    for (size_t k = 0; k < in->frames.size(); ++k) {
      const std::vector<Pose2D>& before = k < in->odom_before.size() ? in->odom_before[k] : none;
      in->frames[k].odom = splam_mm::tools::noisyFrameOdometry(&noise, before, in->frames[k].odom, o->noise_per_scan);
    }
  }
}

struct RunStats {
  std::map<NodeId, size_t> frame_of;  // node -> frame index
  std::vector<double> times;          // ms per processed iteration
  size_t wm_max = 0, loops = 0, proximity = 0, correlative = 0, ambiguous = 0, rejected = 0, store_errors = 0;
  size_t refined = 0;
  std::set<int> store_error_kinds;  // StatusCode values already explained
};

RunStats run(Engine* engine, const Input& in) {
  RunStats r;
  const bool tty = isatty(2);
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t i = 0; i < in.frames.size(); ++i) {
    const EngineStatistics st = engine->process(in.frames[i]);
    progress(i + 1, in.frames.size(),
             std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), tty);
    if (!st.processed) continue;
    r.frame_of[st.node_id] = i;
    r.times.push_back(st.time_ms.at("total"));
    r.wm_max = std::max(r.wm_max, st.wm_size);
    r.loops += st.loop_closure_id != kNoNode;
    r.proximity += st.proximity_links;
    r.correlative += st.correlative_links;
    r.ambiguous += st.ambiguous_proximity;
    r.rejected += st.rejected_links;
    if (!st.store_status.ok()) {
      ++r.store_errors;  // why: once per kind of error, the rest only counted
      if (r.store_error_kinds.insert(static_cast<int>(st.store_status.code())).second) {
        std::fprintf(stderr, "splam_replay: storing iteration %lld failed: %s (further %s errors only counted)\n",
                     static_cast<long long>(st.iteration), st.store_status.toString().c_str(),
                     statusCodeName(st.store_status.code()));
      }
    }
    r.refined += st.neighbor_refined;
  }
  if (tty) std::fprintf(stderr, "\n");
  return r;
}

// Trajectories, link errors and grid of the final global map; returns the scored poses.
void writeOutputs(const Options& o, const Engine& engine, const Input& in, const RunStats& r,
                  std::vector<Pose2D>* est, std::vector<Pose2D>* odo, std::vector<Pose2D>* gt) {
  GraphSnapshot graph;
  std::map<NodeId, Pose2D> poses;
  Status s = engine.globalMap(&graph, &poses);
  if (!s.ok()) std::fprintf(stderr, "splam_replay: global map: %s\n", s.toString().c_str());
  std::vector<StampedPose> est_tum, odo_tum;
  std::vector<NodeId> ids;
  for (const auto& kv : r.frame_of) {
    auto p = poses.find(kv.first);
    if (p == poses.end()) continue;  // not in the newest node's map
    const Frame& f = in.frames[kv.second];
    ids.push_back(kv.first);
    est->push_back(p->second);
    odo->push_back(f.odom);
    est_tum.push_back({f.stamp, p->second});
    odo_tum.push_back({f.stamp, f.odom});
    if (!in.truth.empty()) gt->push_back(in.truth[kv.second]);
  }
  if (o.link_errors && !in.truth.empty()) {
    std::map<NodeId, Pose2D> truth_of, odom_of;
    for (const auto& kv : r.frame_of) {
      truth_of[kv.first] = in.truth[kv.second];
      odom_of[kv.first] = in.frames[kv.second].odom;
    }
    splam_mm::tools::printLinkErrors(graph, truth_of, odom_of, o.worst_links);
  }
  if (o.rpe_pairs >= 0 && !gt->empty()) splam_mm::tools::printRpePairs(graph, ids, *est, *gt, o.rpe_pairs);
  if (!o.trajectory.empty()) writeTumFile(o.trajectory, est_tum);
  if (!o.odom_trajectory.empty()) writeTumFile(o.odom_trajectory, odo_tum);
  if (!o.grid.empty()) {
    OccupancyGrid grid;
    s = engine.occupancyGrid(true, &grid);
    if (s.ok()) s = writeMapServerFiles(grid, o.grid);
    if (!s.ok()) std::fprintf(stderr, "splam_replay: grid: %s\n", s.toString().c_str());
  }
}

void printSummary(const Options& o, const Engine& engine, const Input& in, const RunStats& r,
                  const std::vector<Pose2D>& est, const std::vector<Pose2D>& odo, const std::vector<Pose2D>& gt) {
  const double med = quantile(r.times, 0.5), p99 = quantile(r.times, 0.99);
  std::printf("frames %zu, iterations %zu, nodes %zu (%zu in the final map), loop closures %zu, "
              "proximity links %zu (%zu by the correlative search, %zu ICPs refused as ambiguous), rejected links %zu, "
              "store errors %zu\n",
              in.frames.size(), r.times.size(), engine.memory().totalNodes(), est.size(), r.loops, r.proximity,
              r.correlative, r.ambiguous, r.rejected, r.store_errors);
  std::printf("neighbor links refined by ICP: %zu of %zu\n", r.refined, r.times.empty() ? 0 : r.times.size() - 1);
  std::printf("iteration time: median %.1f ms, p99 %.1f ms (T = %.0f ms); WM max %zu, LTM %zu\n", med, p99,
              o.time_limit * 1000, r.wm_max, engine.memory().ltmSize());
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
                "\"correlative_links\": %zu, \"ambiguous_proximity\": %zu, \"rejected_links\": %zu, "
                "\"time_ms_median\": %.2f, \"time_ms_p99\": %.2f, \"wm_size_max\": %zu, \"ltm_size\": %zu%s}\n",
                r.times.size(), engine.memory().totalNodes(), r.loops, r.proximity, r.correlative, r.ambiguous,
                r.rejected, med,
                p99, r.wm_max, engine.memory().ltmSize(), extra);
  }
}

int fail(const Status& s) {
  std::fprintf(stderr, "splam_replay: %s\n", s.toString().c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(splam_mm::tools::kReplayUsage);
  Options o;
  try {
    if (!splam_mm::tools::parseReplayOptions(argc, argv, &o)) {
      return splam_mm::tools::replayUsage("give exactly one of --bag, --carmen, --mines (and known options)");
    }
  } catch (const std::exception& e) {
    return splam_mm::tools::replayUsage((std::string("bad number in the options: ") + e.what()).c_str());
  }
  if (!o.noisy_log.empty() && o.carmen.empty()) return splam_mm::tools::replayUsage("--write-noisy-log needs --carmen");
  Input in;
  Status s = !o.carmen.empty() ? loadCarmen(o, &in) : !o.mines.empty() ? loadMines(o, &in) : loadBag(o, &in);
  if (!s.ok()) return fail(s);
  prepareInput(&o, &in);
  if (!(s = writeNoisyLog(o, in)).ok()) return fail(s);
  if (in.frames.empty()) return fail(Status(StatusCode::kNotFound, "the input has no laser frame: nothing to replay"));
  EngineConfig cfg;
  if (!(s = splam_mm::tools::replayEngineConfig(o, &cfg)).ok()) return splam_mm::tools::replayUsage(s.message().c_str());
  if (!(s = cfg.validate()).ok()) return fail(s);  // before the database is touched
  if (!(s = splam_mm::tools::prepareOutputDatabase("splam_replay", o.db, o.overwrite)).ok()) return fail(s);
  std::shared_ptr<SqliteStore> store(SqliteStore::open(o.db, SqliteStoreOptions(), &s).release());
  if (!store) return fail(s);
  Engine engine(cfg, store);
  if (!(s = engine.init(in.frames.empty() ? 0.0 : in.frames.front().stamp)).ok()) return fail(s);
  const RunStats r = run(&engine, in);
  std::vector<Pose2D> est, odo, gt;
  writeOutputs(o, engine, in, r, &est, &odo, &gt);
  printSummary(o, engine, in, r, est, odo, gt);
  return r.store_errors ? 1 : 0;
}
