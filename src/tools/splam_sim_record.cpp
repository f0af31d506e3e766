// splam_sim_record: drives the simulator offline along a scripted route of a world file and records
// the run as a TUM RGB-D style folder plus a CARMEN log, so other SLAM systems can run on exactly
// the same data. Deterministic for a seed.
//
// Usage: splam_sim_record (--out DIR | --bag OUT.bag | both) [--world FILE] [--route NAME] [--seed N]
//                         [--max-time S] [--camera-rate HZ] [--width W --height H] [--reset-at S]
//                         [--sessions N]
// --sessions N drives the route N times; before each later one the robot is carried back near the
// world's start pose and a new session begins (odometry reset, new exposure and people), as
// splam_sim_eval's sessions: a recording for appearance loop closure across sessions.
// --bag writes the same run as a rosbag (bridge::SimBagWriter: /scan, /rgb/image, /depth/image,
// /rgb/camera_info, /odom, /tf, /tf_static, /ground_truth; stamps 1 s + simulation time), for
// `roslaunch splam_mm replay.launch bag:=OUT.bag rgbd:=true`.
// Output (DIR/):
//   rgb/<t>.png, depth/<t>.png   colour (8-bit) and registered depth (16-bit, TUM scale: 5000 per m)
//   rgb.txt, depth.txt           "timestamp filename" lists (TUM)
//   associations.txt             "t rgb/<t>.png t depth/<t>.png"
//   groundtruth.txt              "t tx ty tz qx qy qz qw": camera optical frame in the world (TUM)
//   groundtruth_base.txt         the same for base_link
//   odometry.txt                 base_link in the odom frame (noisy wheel odometry), TUM format
//   carmen.log                   PARAM lines, ODOM and FLASER lines (laser 10 Hz; no-return beams
//                                are written as range_max), laser poses from odometry
//   README.txt                   intrinsics, mounts, units
// Timestamps are simulation seconds since the start.
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli_usage.h"
#include "splam_mm/bridge/sim_bag_writer.h"
#include "splam_mm/core/sim/route.h"
#include "splam_mm/core/sim/simulator.h"
#include "splam_mm/core/sim/world_loader.h"

using namespace splam_mm::core;

namespace {

struct Options {
  std::string world, route = "mapping", out, bag;
  double max_time = 3600.0, reset_at = -1.0;
  int sessions = 1;
  sim::SimulatorConfig config;
};

std::string defaultWorld() {
  std::string f = __FILE__;  // <repo>/src/tools/splam_sim_record.cpp
  return f.substr(0, f.rfind("/src/tools/")) + "/config/worlds/office.yaml";
}

bool parseArgs(int argc, char** argv, Options* o) {
  o->world = defaultWorld();
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--world") o->world = v;
    else if (a == "--route") o->route = v;
    else if (a == "--out") o->out = v;
    else if (a == "--bag") o->bag = v;
    else if (a == "--seed") o->config.seed = static_cast<uint32_t>(std::strtoul(v.c_str(), nullptr, 10));
    else if (a == "--max-time") o->max_time = std::atof(v.c_str());
    else if (a == "--camera-rate") o->config.camera.rate = std::atof(v.c_str());
    else if (a == "--width") o->config.camera.width = std::atoi(v.c_str());
    else if (a == "--height") o->config.camera.height = std::atoi(v.c_str());
    else if (a == "--reset-at") o->reset_at = std::atof(v.c_str());
    else if (a == "--sessions") o->sessions = std::atoi(v.c_str());
    else return false;
  }
  return !(o->out.empty() && o->bag.empty()) && (argc % 2 == 1) && o->sessions >= 1;
}

void writePose(FILE* f, double t, const Rigid3& p) {
  const Eigen::Quaterniond& q = p.rotation();
  std::fprintf(f, "%.6f %.6f %.6f %.6f %.6f %.6f %.6f %.6f\n", t, p.translation().x(), p.translation().y(),
               p.translation().z(), q.x(), q.y(), q.z(), q.w());
}

class Recorder {
 public:
  Recorder(const std::string& dir, const sim::Simulator& s) : dir_(dir), sim_(s) {}
  bool open() {
    ::mkdir(dir_.c_str(), 0755);
    ::mkdir((dir_ + "/rgb").c_str(), 0755);
    ::mkdir((dir_ + "/depth").c_str(), 0755);
    for (auto* f : {&rgb_, &depth_, &assoc_, &truth_, &truth_base_, &odom_, &carmen_}) *f = nullptr;
    rgb_ = std::fopen((dir_ + "/rgb.txt").c_str(), "w");
    depth_ = std::fopen((dir_ + "/depth.txt").c_str(), "w");
    assoc_ = std::fopen((dir_ + "/associations.txt").c_str(), "w");
    truth_ = std::fopen((dir_ + "/groundtruth.txt").c_str(), "w");
    truth_base_ = std::fopen((dir_ + "/groundtruth_base.txt").c_str(), "w");
    odom_ = std::fopen((dir_ + "/odometry.txt").c_str(), "w");
    carmen_ = std::fopen((dir_ + "/carmen.log").c_str(), "w");
    for (FILE* f : {rgb_, depth_, assoc_, truth_, truth_base_, odom_, carmen_}) {
      if (!f) return false;
    }
    std::fprintf(rgb_, "# color images\n# file: '%s'\n# timestamp filename\n", sim_.world().name.c_str());
    std::fprintf(depth_, "# depth maps (16-bit PNG, 5000 per metre)\n# file: '%s'\n# timestamp filename\n", sim_.world().name.c_str());
    std::fprintf(truth_, "# ground truth trajectory of the camera optical frame in the world\n# timestamp tx ty tz qx qy qz qw\n");
    std::fprintf(truth_base_, "# ground truth trajectory of base_link in the world\n# timestamp tx ty tz qx qy qz qw\n");
    std::fprintf(odom_, "# wheel odometry: base_link in the odom frame (resets start new sessions)\n# timestamp tx ty tz qx qy qz qw\n");
    const sim::LaserConfig& l = sim_.config().laser;
    std::fprintf(carmen_, "# splam_mm simulator, world '%s'\n# FLASER n r1..rn x y th odom_x odom_y odom_th ts host logger_ts\n", sim_.world().name.c_str());
    std::fprintf(carmen_, "PARAM robot_front_laser_fov %.4f nohost 0\nPARAM robot_front_laser_start_angle %.6f nohost 0\n"
                 "PARAM robot_front_laser_resolution %.6f nohost 0\nPARAM robot_front_laser_max %.3f nohost 0\n"
                 "PARAM robot_frontlaser_offset %.3f nohost 0\n",
                 l.fov_deg, l.angleMin(), l.angleIncrement(), l.range_max, l.x);
    return true;
  }
  ~Recorder() {
    for (FILE* f : {rgb_, depth_, assoc_, truth_, truth_base_, odom_, carmen_}) {
      if (f) std::fclose(f);
    }
  }

  void odometry(double t) {  // the methods do nothing unless open() succeeded (--bag only)
    if (!carmen_) return;
    const Pose2D& o = sim_.odometry();
    double v = 0, w = 0;
    sim_.odometryVelocity(&v, &w);
    std::fprintf(carmen_, "ODOM %.6f %.6f %.6f %.6f %.6f 0 %.6f sim %.6f\n", o.x, o.y, o.theta, v, w, t, t);
    writePose(odom_, t, Rigid3::fromPose2D(o));
    writePose(truth_base_, t, Rigid3::fromPose2D(sim_.groundTruth()));
  }

  void scan(double t, const sim::LaserScanData& s) {
    if (!carmen_) return;
    const sim::LaserConfig& l = sim_.config().laser;
    const Pose2D& o = sim_.odometry();
    const Pose2D lp = sim::sensorPose(o, l.x, l.y, l.yaw);
    std::fprintf(carmen_, "FLASER %zu", s.ranges.size());
    for (float r : s.ranges) std::fprintf(carmen_, " %.3f", std::isfinite(r) ? r : s.range_max);
    std::fprintf(carmen_, " %.6f %.6f %.6f %.6f %.6f %.6f %.6f sim %.6f\n", lp.x, lp.y, lp.theta, o.x, o.y, o.theta, t, t);
  }

  bool frame(double t, const sim::RgbdImage& img) {
    ++frames_;
    if (!carmen_) return true;
    char name[64];
    std::snprintf(name, sizeof(name), "%.6f.png", t);
    cv::Mat rgb(img.height, img.width, CV_8UC3, const_cast<uint8_t*>(img.rgb.data())), bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::Mat mm(img.height, img.width, CV_16UC1, const_cast<uint16_t*>(img.depth_mm.data())), tum;
    mm.convertTo(tum, CV_16UC1, 5.0);  // TUM: 5000 per metre
    if (!cv::imwrite(dir_ + "/rgb/" + name, bgr) || !cv::imwrite(dir_ + "/depth/" + name, tum)) return false;
    std::fprintf(rgb_, "%.6f rgb/%s\n", t, name);
    std::fprintf(depth_, "%.6f depth/%s\n", t, name);
    std::fprintf(assoc_, "%.6f rgb/%s %.6f depth/%s\n", t, name, t, name);
    writePose(truth_, t, Rigid3::fromPose2D(sim_.groundTruth()) * sim_.cameraModel().local_transform);
    return true;
  }

  void readme() {
    if (!carmen_) return;
    FILE* f = std::fopen((dir_ + "/README.txt").c_str(), "w");
    if (!f) return;
    const CameraModel m = sim_.cameraModel();
    const sim::SimulatorConfig& c = sim_.config();
    std::fprintf(f, "splam_mm simulated run: world '%s', seed %u, %d frames, %d collisions, %d sessions\n"
                 "camera: %dx%d fx %.4f fy %.4f cx %.4f cy %.4f (no distortion), depth PNG scale 5000 per metre,\n"
                 "  range %.2f..%.2f m (0 = none); camera_link at (%.3f, %.3f, %.3f) m, yaw %.4f rad, pitch %.4f rad (down)\n"
                 "  in base_link (the optical frame: z forward, x right, y down)\n"
                 "laser: %d beams over %.1f deg, %.2f..%.2f m, %.1f Hz, at (%.3f, %.3f, %.3f) m in base_link\n"
                 "frames: world (ground truth), odom (odometry; reset at new sessions), base_link, REP-103 units\n",
                 sim_.world().name.c_str(), c.seed, frames_, sim_.collisions(), sim_.session() + 1, m.width, m.height,
                 m.fx, m.fy, m.cx, m.cy, c.camera.depth_min, c.camera.depth_max, c.camera.x, c.camera.y, c.camera.z,
                 c.camera.yaw, c.camera.pitch, c.laser.beams, c.laser.fov_deg, c.laser.range_min, c.laser.range_max, c.laser.rate,
                 c.laser.x, c.laser.y, c.laser.z);
    std::fclose(f);
  }
  int frames() const { return frames_; }

 private:
  std::string dir_;
  const sim::Simulator& sim_;
  FILE *rgb_ = nullptr, *depth_ = nullptr, *assoc_ = nullptr, *truth_ = nullptr, *truth_base_ = nullptr,
       *odom_ = nullptr, *carmen_ = nullptr;
  int frames_ = 0;
};


const char kUsage[] =
    "usage: splam_sim_record (--out DIR | --bag OUT.bag | both) [--world FILE] [--route NAME] "
    "[--seed N] [--max-time S] [--camera-rate HZ] [--width W --height H] [--reset-at S] [--sessions N]\n";

/** Prints a failed status on stderr; true when it failed. */
bool failed(const Status& s) {
  if (s.ok()) return false;
  std::fprintf(stderr, "%s\n", s.toString().c_str());
  return true;
}

/** Loads the world (which must have the route) and starts the simulator; warnings on stderr. */
Status setup(const Options& o, sim::World* world, sim::Simulator* simulator) {
  Status s = sim::loadWorldFile(o.world, world);
  if (s.ok() && !world->routes.count(o.route)) s = Status(StatusCode::kNotFound, o.world + ": no route '" + o.route + "'");
  std::vector<std::string> warnings;
  if (s.ok()) s = simulator->init(*world, o.config, &warnings);
  for (const auto& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  return s;
}

/** Drives the route until its end or --max-time, writing every sensor to both outputs (each does
 *  nothing unless opened). False when images cannot be written. */
bool record(const Options& o, sim::Simulator& simulator, sim::RouteFollower& route, Recorder& rec,
            splam_mm::bridge::SimBagWriter& bag) {
  sim::RgbdImage img;
  sim::LaserScanData scan;
  bool reset_done = false;
  while (simulator.time() < o.max_time) {
    double v = 0, w = 0;
    if (!route.command(simulator.groundTruth(), &v, &w)) break;
    simulator.setCommand(v, w);
    const sim::StepEvents e = simulator.step();
    const double t = simulator.time();
    if (!reset_done && o.reset_at >= 0.0 && t >= o.reset_at) {
      simulator.resetOdometry();
      reset_done = true;
    }
    if (simulator.tick() % 2 == 0) {  // 50 Hz
      rec.odometry(t);
      bag.odometry(t);
    }
    if (e.scan) {
      simulator.scan(&scan);
      rec.scan(t, scan);
      bag.scan(t, scan);
    }
    if (e.camera) {
      simulator.renderCamera(&img);
      bag.frame(t, img);
      if (!rec.frame(t, img)) return false;
    }
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (splam_mm::tools::helpRequested(argc, argv)) return splam_mm::tools::printHelp(kUsage);
  Options o;
  if (!parseArgs(argc, argv, &o)) {
    return splam_mm::tools::usageError("splam_sim_record", "unknown option, missing value, or neither --out nor --bag",
                                       kUsage);
  }
  sim::World world;
  sim::Simulator simulator;
  if (failed(setup(o, &world, &simulator))) return 1;
  Recorder rec(o.out, simulator);
  if (!o.out.empty() && !rec.open()) return std::fprintf(stderr, "cannot write into %s\n", o.out.c_str()), 1;
  splam_mm::bridge::SimBagWriter bag;
  if (!o.bag.empty() && failed(bag.open(o.bag, simulator))) return 1;
  sim::RouteFollower route(world.routes.at(o.route), sim::RouteConfig());
  for (int session = 0; session < o.sessions; ++session) {
    if (session > 0) {  // carried back to the start (as splam_sim_eval), then a new session
      route = sim::RouteFollower(world.routes.at(o.route), sim::RouteConfig());
      if (failed(simulator.teleport(world.start_pose * Pose2D(0.3, 0.2, 0.1)))) return 1;
      simulator.resetOdometry();
    }
    if (!record(o, simulator, route, rec, bag)) {
      std::fprintf(stderr, "cannot write images into %s\n", o.out.c_str());
      return 1;
    }
  }
  rec.readme();
  if (!o.bag.empty() && failed(bag.close())) return 1;
  std::printf("recorded %d frames, %.1f s of route '%s' (%s), %d collisions -> %s\n", rec.frames(), simulator.time(),
              o.route.c_str(), route.done() ? "completed" : "stopped at --max-time", simulator.collisions(),
              (o.out.empty() ? o.bag : o.out).c_str());
  return 0;
}
