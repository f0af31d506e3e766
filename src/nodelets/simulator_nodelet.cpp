// splam_mm/Simulator: the built-in robot and world (DESIGN.md §6) as a nodelet. Thin: the core
// Simulator does the work; this converts and publishes.
//
// Threading: the simulation runs in its own std::thread (not a ros::Timer: with /use_sim_time the
// simulator is the source of /clock, so it must pace itself on the wall clock). Every access to the
// core Simulator holds mutex_: the sim thread for a step (and a render, ~15 ms at 640x480), the
// subscriber and service callbacks (run by the manager's thread pool) for the short calls they make.
// Publishing happens from the sim thread after the lock is released. Lockstep waits on a condition
// variable signalled by the ack callback, which runs on a callback queue and thread of its own, not
// the manager's pool: a callback of another nodelet that waits on simulated time (the Slam's tf
// lookup at a scan's stamp) held the pool thread this nodelet's queue was queued on, so the ack
// waited behind it while the clock waited for the ack (lt16: 10 s lockstep stalls, seen with gdb).
//
// Clock (~clock_mode): "real" (sim time follows the wall clock), "scaled" (~speed x real time; more
// than 1 s behind, a throttled "cannot keep up" warning and the pace restarts from now), "lockstep"
// (after each camera frame falling on a ~lockstep_period boundary (0: every frame) the simulator
// waits until a std_msgs/Time on `sim_ack` carries a stamp >= that frame's stamp: the consumer, e.g.
// the SLAM engine, publishes the stamp of the last frame it has finished with, processed or skipped;
// ~lockstep_timeout wall seconds (0: forever) then it goes on; ~speed is a ceiling: sim time runs at
// most ~speed x wall time (the same per-step deadlines as "scaled", a lag of more than
// kLockstepSlack is dropped silently: being slower than the ceiling is expected); every 60 s of wall
// time an INFO line gives the achieved factor and the time spent waiting for acks).
// With /use_sim_time true the simulator publishes /clock and stamps with sim time (starting at
// ~start_time s); otherwise stamps are wall time and only "real" is possible.
// `collisions` (std_msgs/UInt32, latched): the number of collisions so far (static and with people),
// published on each new one; `collisions_people` (std_msgs/UInt32, latched): those with people.
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Time.h>
#include <std_msgs/UInt32.h>
#include <geometry_msgs/Twist.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <splam_mm/SimResetOdometry.h>
#include <splam_mm/SimSetDoor.h>
#include <splam_mm/SimTeleport.h>

#include "splam_mm/bridge/sim_conversions.h"
#include "splam_mm/core/sim/world_loader.h"

namespace splam_mm {
namespace nodelets {

namespace sim = core::sim;
using WallClock = std::chrono::steady_clock;
/** Lockstep: wall time the pace may lag behind ~speed and still be caught up (beyond: dropped). */
constexpr std::chrono::milliseconds kLockstepSlack(100);
constexpr double kRateReportPeriod = 60.0;  // s of wall time between the lockstep factor's INFO lines

double seconds(WallClock::duration d) { return std::chrono::duration<double>(d).count(); }

class SimulatorNodelet : public nodelet::Nodelet {
 public:
  ~SimulatorNodelet() override {
    running_ = false;
    ack_cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    if (ack_spinner_) ack_spinner_->stop();
    ack_sub_.shutdown();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    if (!configure(pnh)) return;  // errors logged; the nodelet stays loaded but idle
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
    truth_pub_ = nh.advertise<nav_msgs::Odometry>("ground_truth", 10);
    collisions_pub_ = nh.advertise<std_msgs::UInt32>("collisions", 1, true);
    person_collisions_pub_ = nh.advertise<std_msgs::UInt32>("collisions_people", 1, true);
    std_msgs::UInt32 none;
    collisions_pub_.publish(none);
    person_collisions_pub_.publish(none);
    scan_pub_ = nh.advertise<sensor_msgs::LaserScan>("scan", 5);
    rgb_pub_ = nh.advertise<sensor_msgs::Image>("rgb/image", 2);
    depth_pub_ = nh.advertise<sensor_msgs::Image>("depth/image", 2);
    info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("rgb/camera_info", 2);
    if (sim_time_) clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    cmd_sub_ = nh.subscribe("cmd_vel", 10, &SimulatorNodelet::onCmdVel, this);
    ros::SubscribeOptions ack = ros::SubscribeOptions::create<std_msgs::Time>(
        "sim_ack", 10, boost::bind(&SimulatorNodelet::onAck, this, boost::placeholders::_1), ros::VoidPtr(),
        &ack_queue_);
    ack_sub_ = nh.subscribe(ack);
    ack_spinner_ = std::make_unique<ros::AsyncSpinner>(1, &ack_queue_);
    ack_spinner_->start();
    teleport_srv_ = nh.advertiseService("teleport", &SimulatorNodelet::onTeleport, this);
    reset_srv_ = nh.advertiseService("reset_odometry", &SimulatorNodelet::onResetOdometry, this);
    door_srv_ = nh.advertiseService("set_door", &SimulatorNodelet::onSetDoor, this);
    tf_ = std::make_unique<tf2_ros::TransformBroadcaster>();
    static_tf_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
    publishStaticTransforms();
    running_ = true;
    thread_ = std::thread(&SimulatorNodelet::loop, this);
  }

  bool configure(ros::NodeHandle& pnh) {
    std::string world_file = pnh.param<std::string>("world", "");
    if (world_file.empty()) {
      NODELET_ERROR("Simulator: parameter ~world (a world file, e.g. config/worlds/office.yaml) is required");
      return false;
    }
    sim::World world;
    core::Status s = sim::loadWorldFile(world_file, &world);
    sim::SimulatorConfig config;
    if (s.ok()) s = bridge::readSimulatorConfig(pnh, &config);
    std::vector<std::string> warnings;
    if (s.ok()) s = sim_.init(world, config, &warnings);
    for (const auto& w : warnings) NODELET_WARN("Simulator: %s", w.c_str());
    if (!s.ok()) {
      NODELET_ERROR("Simulator: %s", s.toString().c_str());
      return false;
    }
    pnh.param<std::string>("odom_frame", odom_frame_, "odom");
    pnh.param<std::string>("base_frame", base_frame_, "base_link");
    pnh.param<std::string>("laser_frame", laser_frame_, "laser");
    pnh.param<std::string>("camera_frame", camera_frame_, "camera_rgb_optical_frame");
    pnh.param<std::string>("camera_link_frame", camera_link_frame_, "camera_link");
    pnh.param<std::string>("world_frame", world_frame_, "world");
    pnh.param("odom_rate", odom_rate_, 50.0);
    pnh.param("speed", speed_, 1.0);
    pnh.param("start_time", start_time_, 1.0);
    pnh.param("lockstep_period", lockstep_period_, 0.0);
    pnh.param("lockstep_timeout", lockstep_timeout_, 0.0);
    const std::string mode = pnh.param<std::string>("clock_mode", "real");
    ros::param::param("/use_sim_time", sim_time_, false);
    lockstep_ = mode == "lockstep";
    if (mode != "real" && mode != "scaled" && mode != "lockstep") {
      NODELET_ERROR("Simulator: ~clock_mode '%s' unknown (real, scaled, lockstep)", mode.c_str());
      return false;
    }
    if (mode == "real") speed_ = 1.0;
    if (!(speed_ > 0.0 && speed_ <= 1000.0) || !(odom_rate_ > 0.0 && odom_rate_ <= config.physics_rate)) {
      NODELET_ERROR("Simulator: ~speed must be in (0, 1000], ~odom_rate in (0, physics_rate]");
      return false;
    }
    if (!sim_time_ && mode != "real") {
      NODELET_ERROR("Simulator: ~clock_mode '%s' needs /use_sim_time true; running in real time", mode.c_str());
      lockstep_ = false;
      speed_ = 1.0;
    }
    if (!resume(pnh)) return false;
    const std::string route = pnh.param<std::string>("route", "");
    if (!route.empty()) {
      sim::RouteConfig rc;
      s = bridge::readRouteConfig(pnh, &rc);
      auto it = world.routes.find(route);
      if (!s.ok() || it == world.routes.end()) {
        NODELET_ERROR("Simulator: ~route '%s': %s", route.c_str(), s.ok() ? "no such route in the world file" : s.toString().c_str());
        return false;
      }
      route_ = sim::RouteFollower(it->second, rc);
      NODELET_INFO("Simulator: driving route '%s' (%zu poses); cmd_vel is ignored meanwhile", route.c_str(), it->second.size());
    }
    NODELET_INFO("Simulator: world '%s', clock %s x%.1f%s", world.name.c_str(), mode.c_str(), speed_,
                 sim_time_ ? ", publishing /clock" : "");
    return true;
  }

  /** ~resume_time (s of simulated time already run), ~resume_session (sessions already begun) and
   *  ~start_pose ([x, y, theta] in the world frame, default the world's start_pose): a run that
   *  continues after a shutdown (scripts/long_term restarts the job for each session). */
  bool resume(ros::NodeHandle& pnh) {
    const double t = pnh.param("resume_time", 0.0);
    const int session = pnh.param("resume_session", 0);
    std::vector<double> pose;
    pnh.param("start_pose", pose, std::vector<double>());
    if (t == 0.0 && session == 0 && pose.empty()) return true;
    if (!pose.empty() && pose.size() != 3) {
      NODELET_ERROR("Simulator: ~start_pose must be [x, y, theta] (m, m, rad), got %zu values", pose.size());
      return false;
    }
    const core::Pose2D p = pose.empty() ? sim_.world().start_pose : core::Pose2D(pose[0], pose[1], pose[2]);
    const core::Status s = sim_.resume(t, session, p);
    if (!s.ok()) {
      NODELET_ERROR("Simulator: ~resume_time %g / ~resume_session %d / ~start_pose: %s", t, session, s.message().c_str());
      return false;
    }
    NODELET_INFO("Simulator: resumed at t = %.2f s, session %d, pose (%.2f, %.2f, %.2f)", t, session, p.x, p.y, p.theta);
    return true;
  }

  ros::Time stamp(double t) const {
    return sim_time_ ? ros::Time(start_time_ + t) : wall_origin_ + ros::Duration(t);
  }

  void publishStaticTransforms() {
    const sim::SimulatorConfig& c = sim_.config();
    const core::Rigid3 laser = core::Rigid3::fromRpy(c.laser.x, c.laser.y, c.laser.z, 0, 0, c.laser.yaw);
    const ros::Time t = sim_time_ ? ros::Time(start_time_) : ros::Time::now();
    // base_link -> camera_link (the mount, pitched) -> optical frame (z forward, x right, y down).
    static_tf_->sendTransform({bridge::toTransformMsg(laser, t, base_frame_, laser_frame_),
                              bridge::toTransformMsg(c.camera.mount(), t, base_frame_, camera_link_frame_),
                              bridge::toTransformMsg(sim::CameraConfig::opticalInLink(), t, camera_link_frame_, camera_frame_)});
  }

  void loop() {
    wall_origin_ = ros::Time::now();
    const double dt = 1.0 / sim_.config().physics_rate;
    const auto step_wall = std::chrono::duration_cast<WallClock::duration>(std::chrono::duration<double>(dt / speed_));
    auto next = WallClock::now();
    RateWindow window{next, 0.0, 0.0};
    double last_lockstep = -1e9;
    sim::RgbdImage image;
    sim::LaserScanData scan;
    while (running_ && ros::ok()) {
      sim::StepEvents e;
      bool odom_due = false;
      double t = 0.0;
      {
        std::lock_guard<std::mutex> lock(mutex_);
        driveRoute();
        e = sim_.step();
        t = sim_.time();
        odom_due = reset_pending_ || static_cast<int64_t>(sim_.tick() * odom_rate_ / sim_.config().physics_rate) !=
                                         static_cast<int64_t>((sim_.tick() - 1) * odom_rate_ / sim_.config().physics_rate);
        reset_pending_ = false;
        if (e.scan) sim_.scan(&scan);
        if (e.camera) sim_.renderCamera(&image);
        if (odom_due) publishOdometry(t);
      }
      if (sim_time_) {
        rosgraph_msgs::Clock clock;
        clock.clock = stamp(t);
        clock_pub_.publish(clock);
      }
      if (e.scan) scan_pub_.publish(bridge::toScanMsg(scan, sim_.config().laser.rate, stamp(t), laser_frame_));
      if (e.camera) publishImages(image, t);
      if (lockstep_ && e.camera && t - last_lockstep >= lockstep_period_ - 1e-9) {
        last_lockstep = t;
        const auto before = WallClock::now();
        waitForAck(stamp(t));
        window.ack_waits += seconds(WallClock::now() - before);
      }
      pace(step_wall, &next);
      if (lockstep_) reportRate(t, &window);
    }
  }

  /** Sleeps until the step's wall deadline (*next + step): sim time at most ~speed x wall time. A lag
   *  is caught up to 1 s ("scaled", then a warning) or kLockstepSlack (lockstep, silently); beyond,
   *  the deadlines restart from now. */
  void pace(WallClock::duration step, WallClock::time_point* next) {
    *next += step;
    const auto now = WallClock::now();
    if (lockstep_) {
      if (now - *next > kLockstepSlack) *next = now;
    } else if (now - *next > std::chrono::seconds(1)) {
      NODELET_WARN_THROTTLE(10.0, "Simulator: cannot keep up with x%.1f real time", speed_);
      *next = now;
    }
    std::this_thread::sleep_until(*next);
  }

  struct RateWindow {
    WallClock::time_point since;
    double sim_since = 0.0;  // s of sim time at `since`
    double ack_waits = 0.0;  // s of wall time waiting for sim_ack since then
  };

  /** Lockstep: every kRateReportPeriod s of wall time (at the first step after it), the achieved sim
   *  time / wall time factor over that window and the wall time spent waiting for sim_ack in it. */
  void reportRate(double t, RateWindow* w) {
    const auto now = WallClock::now();
    const double wall = seconds(now - w->since);
    if (wall < kRateReportPeriod) return;
    NODELET_INFO("Simulator: sim time x%.2f real time over the last %.0f s (lockstep waits %.1f s)",
                 (t - w->sim_since) / wall, wall, w->ack_waits);
    *w = RateWindow{now, t, 0.0};
  }

  void driveRoute() {
    if (route_.done()) return;
    double v = 0.0, w = 0.0;
    if (!route_.command(sim_.groundTruth(), &v, &w)) NODELET_INFO("Simulator: route finished");
    sim_.setCommand(v, w);
  }

  void publishOdometry(double t) {
    const ros::Time ts = stamp(t);
    double v = 0.0, w = 0.0;
    sim_.odometryVelocity(&v, &w);
    const nav_msgs::Odometry odom = bridge::toOdometryMsg(sim_.odometry(), v, w, ts, odom_frame_, base_frame_);
    odom_pub_.publish(odom);
    geometry_msgs::TransformStamped tf;
    tf.header = odom.header;
    tf.child_frame_id = base_frame_;
    tf.transform.translation.x = odom.pose.pose.position.x;
    tf.transform.translation.y = odom.pose.pose.position.y;
    tf.transform.rotation = odom.pose.pose.orientation;
    tf_->sendTransform(tf);
    truth_pub_.publish(bridge::toOdometryMsg(sim_.groundTruth(), sim_.trueLinearVelocity(),
                                             sim_.trueAngularVelocity(), ts, world_frame_, base_frame_));
    publishCollisions();
  }

  void publishCollisions() {
    std_msgs::UInt32 count;
    if (sim_.collisions() != collisions_) {
      collisions_ = sim_.collisions();
      NODELET_WARN_THROTTLE(2.0, "Simulator: collision (%d so far, %d with people)", collisions_,
                            sim_.personCollisions());
      count.data = static_cast<uint32_t>(collisions_);
      collisions_pub_.publish(count);
    }
    if (sim_.personCollisions() != person_collisions_) {
      person_collisions_ = sim_.personCollisions();
      count.data = static_cast<uint32_t>(person_collisions_);
      person_collisions_pub_.publish(count);
    }
  }

  void publishImages(const sim::RgbdImage& image, double t) {
    const ros::Time ts = stamp(t);
    info_pub_.publish(bridge::toCameraInfo(sim_.cameraModel(), ts, camera_frame_));
    rgb_pub_.publish(bridge::toRgbMsg(image, ts, camera_frame_));
    depth_pub_.publish(bridge::toDepthMsg(image, ts, camera_frame_));
  }

  void waitForAck(const ros::Time& frame) {
    std::unique_lock<std::mutex> lock(ack_mutex_);
    const auto start = WallClock::now();
    while (running_ && ros::ok() && last_ack_ < frame) {
      ack_cv_.wait_for(lock, std::chrono::milliseconds(200));
      const double waited = std::chrono::duration<double>(WallClock::now() - start).count();
      if (lockstep_timeout_ > 0.0 && waited > lockstep_timeout_) {
        NODELET_WARN_THROTTLE(5.0, "Simulator: no sim_ack for frame %.3f after %.1f s; going on", frame.toSec(), waited);
        return;
      }
      if (waited > 5.0) NODELET_WARN_THROTTLE(10.0, "Simulator: lockstep: waiting for sim_ack >= %.3f", frame.toSec());
    }
  }

  void onAck(const std_msgs::Time::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(ack_mutex_);
    if (msg->data > last_ack_) last_ack_ = msg->data;
    ack_cv_.notify_all();
  }

  void onCmdVel(const geometry_msgs::Twist::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!route_.done()) {
      NODELET_INFO_THROTTLE(10.0, "Simulator: cmd_vel ignored while a scripted route runs");
      return;
    }
    const core::Status s = sim_.setCommand(msg->linear.x, msg->angular.z);
    if (!s.ok()) NODELET_WARN_THROTTLE(5.0, "Simulator: %s", s.message().c_str());
  }

  bool onTeleport(SimTeleport::Request& req, SimTeleport::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    const core::Status s = sim_.teleport(core::Pose2D(req.pose.x, req.pose.y, req.pose.theta));
    if (s.ok() && req.reset_odometry) {
      sim_.resetOdometry();
      reset_pending_ = true;
    }
    res.status = static_cast<int32_t>(s.code());
    res.message = s.ok() ? "teleported" : s.message();
    return true;
  }

  bool onResetOdometry(SimResetOdometry::Request&, SimResetOdometry::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    sim_.resetOdometry();
    reset_pending_ = true;
    res.status = 0;
    res.session = sim_.session();
    res.message = "odometry reset, session " + std::to_string(sim_.session());
    return true;
  }

  bool onSetDoor(SimSetDoor::Request& req, SimSetDoor::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    const core::Status s = sim_.setDoor(req.name, req.open);
    res.status = static_cast<int32_t>(s.code());
    res.message = s.ok() ? (req.open ? "opened " : "closed ") + req.name : s.message();
    return true;
  }

  sim::Simulator sim_;
  sim::RouteFollower route_;
  std::mutex mutex_;  // guards sim_, route_, reset_pending_
  bool reset_pending_ = false;
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::mutex ack_mutex_;
  std::condition_variable ack_cv_;
  ros::Time last_ack_;
  bool sim_time_ = false, lockstep_ = false;
  double speed_ = 1.0, odom_rate_ = 50.0, start_time_ = 1.0, lockstep_period_ = 0.0, lockstep_timeout_ = 0.0;
  ros::Time wall_origin_;
  int collisions_ = 0, person_collisions_ = 0;
  std::string odom_frame_, base_frame_, laser_frame_, camera_frame_, camera_link_frame_, world_frame_;
  ros::Publisher odom_pub_, truth_pub_, collisions_pub_, person_collisions_pub_, scan_pub_, rgb_pub_,
      depth_pub_, info_pub_, clock_pub_;
  ros::Subscriber cmd_sub_, ack_sub_;
  ros::CallbackQueue ack_queue_;                   // sim_ack only, served by ack_spinner_
  std::unique_ptr<ros::AsyncSpinner> ack_spinner_;
  ros::ServiceServer teleport_srv_, reset_srv_, door_srv_;
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_;
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> static_tf_;
};

}  // namespace nodelets
}  // namespace splam_mm

PLUGINLIB_EXPORT_CLASS(splam_mm::nodelets::SimulatorNodelet, nodelet::Nodelet)
