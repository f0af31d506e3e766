#include "slam_nodelet.h"

#include <pluginlib/class_list_macros.hpp>

#include <boost/bind/bind.hpp>

#include <chrono>
#include <cmath>
#include <limits>
#include <cstdio>

#include <nav_msgs/OccupancyGrid.h>
#include <splam_mm/Info.h>
#include <std_msgs/Time.h>
#include <splam_mm/MapGraph.h>
#include <tf2/exceptions.h>

#include "splam_mm/bridge/graph_conversions.h"
#include "splam_mm/bridge/msg_conversions.h"
#include "splam_mm/bridge/params.h"

namespace splam_mm {
namespace nodelets {
namespace {

/** STM or WM for each node in RAM (the rest is in LTM). */
std::map<core::NodeId, bridge::MemoryPlace> placesOf(const core::Memory& m) {
  std::map<core::NodeId, bridge::MemoryPlace> place;
  for (const auto& kv : m.nodes()) {
    place[kv.first] = m.inStm(kv.first) ? bridge::MemoryPlace::kStm : bridge::MemoryPlace::kWm;
  }
  return place;
}

}  // namespace

SlamNodelet::~SlamNodelet() {
  stopGlobalOptimizer();
  stop_ = true;
  mailbox_cv_.notify_all();
  grid_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
  if (sim_ack_thread_.joinable()) sim_ack_thread_.join();
  {
    std::lock_guard<std::mutex> lock(engine_mutex_);
    storeGlobalResult();
  }
  maps_.reset();
}

void SlamNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  const bridge::RosParamSource params(pnh);
  bridge::SlamNodeletParams p;
  bridge::readSlamNodeletParams(params, &p);
  map_frame_ = p.map_frame;
  odom_frame_ = p.odom_frame;
  base_frame_ = p.base_frame;
  tf_rate_ = p.tf_rate;
  tf_tolerance_ = p.tf_tolerance;
  database_path_ = p.database_path;
  delete_database_on_start_ = p.delete_database_on_start;
  subscribe_scan_ = p.subscribe_scan;
  subscribe_rgbd_ = p.subscribe_rgbd;
  approx_sync_ = p.approx_sync;
  rgbd_tolerance_ = p.rgbd_tolerance;
  sim_ack_ = p.sim_ack;
  config_.use_vision = subscribe_rgbd_;  // vision/enabled may still turn it off
  config_.use_laser = subscribe_scan_;
  core::Status s = bridge::readEngineConfig(params, &config_);
  if (s.ok()) s = bridge::validate(p);
  if (s.ok()) s = params.status();
  if (!s.ok()) {
    NODELET_ERROR("splam_mm/Slam: %s; the nodelet stays idle", s.message().c_str());
    return;
  }
  maps_.reset(new SlamMapOutputs(map_frame_, &engine_mutex_, &engine_));
  const core::Status ms = maps_->readParams(pnh);
  if (!ms.ok()) {
    NODELET_ERROR("splam_mm/Slam: %s; the nodelet stays idle", ms.message().c_str());
    return;
  }
  if (!openEngine()) return;
  tf_buffer_.reset(new tf2_ros::Buffer());
  tf_listener_.reset(new tf2_ros::TransformListener(*tf_buffer_));
  graph_pub_ = nh.advertise<MapGraph>("local_graph", 1, true);
  markers_pub_ = nh.advertise<visualization_msgs::MarkerArray>("graph_markers", 1, true);
  info_pub_ = nh.advertise<Info>("info", 10);
  get_map_srv_ = nh.advertiseService("get_map", &SlamNodelet::getMap, this);
  new_session_srv_ = nh.advertiseService("new_session", &SlamNodelet::newSession, this);
  label_srv_ = nh.advertiseService("label_current_node", &SlamNodelet::labelNode, this);
  pause_srv_ = nh.advertiseService("set_paused", &SlamNodelet::setPaused, this);
  save_srv_ = nh.advertiseService("save_database", &SlamNodelet::saveDatabase, this);
  maps_->start(nh);
  setupPlanning(nh);
  setupGrid(nh);
  if (sim_ack_) {
    sim_ack_pub_ = nh.advertise<std_msgs::Time>("sim_ack", 10);
    sim_ack_thread_ = std::thread([this] {
      while (!stop_) {
        ackIfIdle();
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    });
  }
  worker_ = std::thread([this] { work(); });
  startGlobalOptimizer();
  tf_timer_ = nh.createTimer(ros::Duration(1.0 / std::max(1.0, tf_rate_)), &SlamNodelet::publishTf, this);
  if (subscribe_scan_) scan_sub_ = nh.subscribe("scan", 5, &SlamNodelet::onScan, this);
  if (subscribe_rgbd_) subscribeRgbd(nh);
  NODELET_INFO("splam_mm/Slam: database %s, T = %.3f s, A = %.3f s", database_path_.c_str(),
               config_.memory.time_limit, config_.acquisition_period);
}

bool SlamNodelet::openEngine() {
  if (delete_database_on_start_) {
    for (const char* suffix : {"", "-wal", "-shm"}) std::remove((database_path_ + suffix).c_str());
  }
  core::Status s;
  store_.reset(core::SqliteStore::open(database_path_, core::SqliteStoreOptions(), &s).release());
  if (!store_) {
    NODELET_ERROR("splam_mm/Slam: %s; the nodelet stays idle", s.toString().c_str());
    return false;
  }
  engine_.reset(new core::Engine(config_, store_));
  if (!(s = engine_->init(ros::Time::now().toSec())).ok()) {
    NODELET_ERROR("splam_mm/Slam: %s; the nodelet stays idle", s.toString().c_str());
    engine_.reset();
    return false;
  }
  return true;
}

void SlamNodelet::subscribeRgbd(ros::NodeHandle& nh) {
  rgb_sub_.subscribe(nh, "rgb/image", 5);
  depth_sub_.subscribe(nh, "depth/image", 5);
  info_sub_.subscribe(nh, "rgb/camera_info", 5);
  rgbd_sync_.reset(new message_filters::Synchronizer<RgbdPolicy>(RgbdPolicy(10), rgb_sub_, depth_sub_, info_sub_));
  if (!approx_sync_) rgbd_sync_->setMaxIntervalDuration(ros::Duration(0.0));
  using boost::placeholders::_1;
  using boost::placeholders::_2;
  using boost::placeholders::_3;
  rgbd_sync_->registerCallback(boost::bind(&SlamNodelet::onRgbd, this, _1, _2, _3));
  startRgbdWatchdog(nh);
}

bool SlamNodelet::lookupOdom(const ros::Time& stamp, core::Pose2D* odom) {
  try {
    *odom = bridge::fromTransform(
        tf_buffer_->lookupTransform(odom_frame_, base_frame_, stamp, ros::Duration(tf_tolerance_)).transform);
    return true;
  } catch (const tf2::TransformException& e) {
    NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: frame skipped, no odometry tf at its time: %s", e.what());
    return false;
  }
}

void SlamNodelet::onRgbd(const sensor_msgs::Image::ConstPtr& rgb, const sensor_msgs::Image::ConstPtr& depth,
                         const sensor_msgs::CameraInfo::ConstPtr& info) {
  const AckOnExit ack{this};
  if (paused_ || closed_) return;
  std::unique_ptr<core::Frame> f(new core::Frame());
  f->stamp = rgb->header.stamp.toSec();
  core::Status s = bridge::fromMsg(*rgb, &f->rgb);
  if (s.ok() && !(s = bridge::depthFromMsg(*depth, &f->depth)).ok()) f->depth = core::DepthImage();
  if (!s.ok()) NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: RGB-D: %s", s.message().c_str());
  if (f->rgb.empty()) return;
  try {
    const auto cam = tf_buffer_->lookupTransform(base_frame_, rgb->header.frame_id, rgb->header.stamp,
                                                 ros::Duration(tf_tolerance_));
    if (!bridge::fromMsg(*info, bridge::rigidFromTransform(cam.transform), &f->camera).ok()) {
      NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: camera_info unusable: depth ignored");
      f->depth = core::DepthImage();
    }
  } catch (const tf2::TransformException& e) {
    NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: no tf for the camera: %s", e.what());
    return;
  }
  if (subscribe_scan_) {  // a scan takes it: the one waiting for it, or the next
    std::unique_ptr<core::Frame> ready;
    ros::Time ready_stamp;
    {
      std::lock_guard<std::mutex> lock(rgbd_mutex_);
      if (!offerToPendingScan(&f, &ready, &ready_stamp) && f) latest_rgbd_ = std::move(f);
    }
    if (ready) post(std::move(ready), ready_stamp);
    return;
  }
  const double stamp = f->stamp;
  if (stamp >= last_accepted_stamp_ && stamp - last_accepted_stamp_ < config_.acquisition_period - 1e-9) return;
  if (!lookupOdom(rgb->header.stamp, &f->odom)) return;
  post(std::move(f), rgb->header.stamp);
}

void SlamNodelet::onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
  const AckOnExit ack{this};
  if (paused_ || closed_) return;
  const double stamp = msg->header.stamp.toSec();
  if (subscribe_rgbd_) postLatePendingScan(stamp);
  if (stamp >= last_accepted_stamp_ && stamp - last_accepted_stamp_ < config_.acquisition_period - 1e-9) return;
  geometry_msgs::TransformStamped laser;
  std::unique_ptr<core::Frame> f(new core::Frame());
  if (!lookupOdom(msg->header.stamp, &f->odom)) return;
  try {
    const std::string& id = msg->header.frame_id;  // old bags write "/laser": tf2 wants "laser"
    laser = tf_buffer_->lookupTransform(base_frame_, !id.empty() && id[0] == '/' ? id.substr(1) : id,
                                        msg->header.stamp, ros::Duration(tf_tolerance_));
  } catch (const tf2::TransformException& e) {
    NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: scan skipped, no tf for the laser: %s", e.what());
    return;
  }
  f->stamp = stamp;
  size_t invalid = 0;
  f->scan = bridge::fromMsg(*msg, bridge::fromTransform(laser.transform), &invalid);
  if (f->scan.empty() && !subscribe_rgbd_) {  // nothing to map: an odometry-only node would be noise
    NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: frame skipped, scan with no valid range (%zu of %zu invalid)",
                          invalid, msg->ranges.size());
    return;
  }
  if (f->scan.empty()) {
    NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: scan with no valid range (%zu invalid), images only", invalid);
  }
  if (subscribe_rgbd_) {  // the RGB-D frame of this scan's time: already here, or to wait for
    std::unique_ptr<core::Frame> ready, earlier;
    ros::Time ready_stamp, earlier_stamp;
    {
      std::lock_guard<std::mutex> lock(rgbd_mutex_);
      earlier = std::move(pending_scan_);  // still waiting (acquisition_period < rgbd_tolerance): it goes first
      earlier_stamp = pending_stamp_;
      pending_scan_ = std::move(f);
      pending_stamp_ = msg->header.stamp;
      pending_gap_ = std::numeric_limits<double>::infinity();
      last_accepted_stamp_ = stamp;  // later scans within the acquisition period are skipped
      if (latest_rgbd_) offerToPendingScan(&latest_rgbd_, &ready, &ready_stamp);
    }
    if (earlier && !(earlier->scan.empty() && earlier->rgb.empty())) post(std::move(earlier), earlier_stamp);
    if (ready) post(std::move(ready), ready_stamp);
    return;
  }
  post(std::move(f), msg->header.stamp);
}

void SlamNodelet::post(std::unique_ptr<core::Frame> f, const ros::Time& stamp) {
  last_accepted_stamp_ = f->stamp;
  {
    std::lock_guard<std::mutex> lock(mailbox_mutex_);
    if (mailbox_) {
      ++frames_dropped_;
      NODELET_WARN_THROTTLE(10.0, "splam_mm/Slam: the engine is behind: a frame was dropped (%llu so far); "
                                  "in simulation, clock_mode lockstep avoids this",
                            static_cast<unsigned long long>(frames_dropped_.load()));
    }
    mailbox_ = std::move(f);  // replaces a frame the worker has not taken yet
    mailbox_stamp_ = stamp;
  }
  mailbox_cv_.notify_one();
}

void SlamNodelet::ackIfIdle() {
  if (!sim_ack_) return;
  {
    std::lock_guard<std::mutex> lock(mailbox_mutex_);
    if (mailbox_ || busy_) return;
  }
  std_msgs::Time msg;
  msg.data = ros::Time::now();
  {
    std::lock_guard<std::mutex> lock(ack_mutex_);
    if (msg.data == last_ack_) return;  // nothing new since the last acknowledgement
    last_ack_ = msg.data;
  }
  sim_ack_pub_.publish(msg);
}

void SlamNodelet::work() {
  while (!stop_) {
    std::unique_ptr<core::Frame> frame;
    ros::Time stamp;
    bool grid_wanted = false;
    {
      std::unique_lock<std::mutex> lock(mailbox_mutex_);
      mailbox_cv_.wait(lock, [this] { return stop_ || mailbox_ || grid_request_; });
      if (stop_) return;
      frame = std::move(mailbox_);
      stamp = mailbox_stamp_;
      grid_wanted = grid_request_;
      grid_request_ = false;
      busy_ = frame != nullptr;
    }
    if (frame) iterate(std::move(frame), stamp);
    if (grid_wanted) serveGrid();
    {
      std::lock_guard<std::mutex> lock(mailbox_mutex_);
      busy_ = false;
    }
    ackIfIdle();
  }
}

void SlamNodelet::iterate(std::unique_ptr<core::Frame> frame, const ros::Time& stamp) {
  core::EngineStatistics st;
  size_t global_nodes = 0;
  {
    std::lock_guard<std::mutex> lock(engine_mutex_);
    if (!engine_) return;
    applyPlannedPath();
    st = engine_->process(*frame);
    global_nodes = engine_->memory().totalNodes();
  }
  for (const std::string& w : st.warnings) NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: %s", w.c_str());
  if (!st.store_status.ok()) {
    NODELET_ERROR_THROTTLE(5.0, "splam_mm/Slam: database: %s (nodes stay in memory)",
                           st.store_status.message().c_str());
  }
  if (!st.processed) return;
  {
    std::lock_guard<std::mutex> lock(correction_mutex_);
    map_to_odom_ = st.map_to_odom;
  }
  map_stamp_ = stamp;
  ++map_version_;
  noteIteration(global_nodes);
  publishOutputs(st, stamp);
  maps_->onIteration();
}

void SlamNodelet::publishOutputs(const core::EngineStatistics& st, const ros::Time& stamp) {
  Info info;
  info.header.stamp = stamp;
  info.header.frame_id = map_frame_;
  info.iteration = st.iteration;
  info.node_id = st.node_id;
  info.stm_size = static_cast<int32_t>(st.stm_size);
  info.wm_size = static_cast<int32_t>(st.wm_size);
  info.ltm_size = static_cast<int32_t>(st.ltm_size);
  info.local_map_size = static_cast<int32_t>(st.local_map_size);
  info.loop_closure_id = st.loop_closure_id;
  info.highest_hypothesis = st.highest_hypothesis;
  info.highest_value = st.highest_value;
  info.loop_rejection = st.loop_rejection;
  info.proximity_links = st.proximity_links;
  info.rejected_links = st.rejected_links;
  info.retrieved = st.retrieved;
  info.transferred = st.transferred;
  info.time_total = st.time_ms.count("total") ? st.time_ms.at("total") / 1000.0 : 0.0;
  info.time_limit = config_.memory.time_limit;
  for (const auto& kv : st.time_ms) {
    info.time_names.push_back(kv.first);
    info.time_values.push_back(kv.second / 1000.0);
  }
  info.map_to_odom.x = st.map_to_odom.x;
  info.map_to_odom.y = st.map_to_odom.y;
  info.map_to_odom.theta = st.map_to_odom.theta;
  info.map_3d_builds = maps_->builds();
  info.frames_dropped = static_cast<int64_t>(frames_dropped_.load());
  info_pub_.publish(info);
  // Lazy: the grid and the graph are assembled only while someone listens (latched for late ones).
  if (gridSubscribed()) serveGrid();
  const bool want_markers = markers_pub_.getNumSubscribers() > 0;
  if (graph_pub_.getNumSubscribers() == 0 && !want_markers) return;
  std::lock_guard<std::mutex> lock(engine_mutex_);
  if (!engine_) return;
  const core::Memory& m = engine_->memory();
  const std::map<core::NodeId, bridge::MemoryPlace> place = placesOf(m);
  const core::GraphSnapshot local = m.localMap();
  if (graph_pub_.getNumSubscribers() > 0) {
    MapGraph msg = bridge::toMsg(local, engine_->poses(), place, st.node_id, map_frame_);
    msg.header.stamp = stamp;
    graph_pub_.publish(msg);
  }
  if (want_markers) markers_pub_.publish(bridge::toMarkers(local, engine_->poses(), place, map_frame_));
}

void SlamNodelet::publishTf(const ros::TimerEvent&) {
  geometry_msgs::TransformStamped t;
  {
    std::lock_guard<std::mutex> lock(correction_mutex_);
    t.transform = bridge::toTransform(map_to_odom_);
  }
  // Stamped slightly ahead, as map -> odom changes slowly (the convention of gmapping/amcl).
  t.header.stamp = ros::Time::now() + ros::Duration(1.0 / std::max(1.0, tf_rate_));
  if (t.header.stamp <= last_tf_stamp_) return;  // simulated clocks advance in steps: no repeats
  last_tf_stamp_ = t.header.stamp;
  t.header.frame_id = map_frame_;
  t.child_frame_id = odom_frame_;
  tf_broadcaster_.sendTransform(t);
}

bool SlamNodelet::getMap(GetMap::Request& req, GetMap::Response& res) {
  std::unique_lock<std::mutex> lock(engine_mutex_);
  if (!engine_) {
    res.status = 1;
    res.message = "the SLAM engine is not running";
    return true;
  }
  const core::Memory& m = engine_->memory();
  const std::map<core::NodeId, bridge::MemoryPlace> place = placesOf(m);
  const core::NodeId newest = m.previousInSession();
  core::GraphSnapshot graph;
  std::map<core::NodeId, core::Pose2D> poses;
  core::Status s;
  std::string note;
  if (req.global_map) {
    s = serveGlobalMap(req.optimized, &lock, &graph, &poses, &note);  // releases the lock
  } else {
    graph = m.localMap();
    poses = engine_->poses();
    lock.unlock();
  }
  if (!req.optimized) poses.clear();
  res.status = s.ok() ? 0 : static_cast<int32_t>(s.code());
  res.message = s.ok() ? std::to_string(graph.nodes.size()) + " nodes" + (note.empty() ? "" : "; " + note)
                       : s.message();
  res.graph = bridge::toMsg(graph, poses, place, newest, map_frame_);
  res.graph.header.stamp = ros::Time::now();
  return true;
}

bool SlamNodelet::newSession(NewSession::Request&, NewSession::Response& res) {
  std::lock_guard<std::mutex> lock(engine_mutex_);
  if (!engine_) return res.status = 1, res.message = "the SLAM engine is not running", true;
  res.map_id = engine_->newSession(ros::Time::now().toSec());
  ++map_version_;
  last_accepted_stamp_ = -1e300;
  {
    std::lock_guard<std::mutex> rgbd_lock(rgbd_mutex_);  // odometry was reset: their poses are the old session's
    pending_scan_.reset();
    latest_rgbd_.reset();
  }
  res.status = 0;
  res.message = "new session with map id " + std::to_string(res.map_id);
  return true;
}

bool SlamNodelet::labelNode(LabelNode::Request& req, LabelNode::Response& res) {
  std::lock_guard<std::mutex> lock(engine_mutex_);
  if (!engine_) return res.status = 1, res.message = "the SLAM engine is not running", true;
  const core::Status s = engine_->labelCurrentNode(req.label);
  res.node_id = engine_->memory().previousInSession();
  res.status = s.ok() ? 0 : static_cast<int32_t>(s.code());
  res.message = s.ok() ? "node " + std::to_string(res.node_id) + " labeled '" + req.label + "'" : s.message();
  return true;
}

bool SlamNodelet::setPaused(SetPaused::Request& req, SetPaused::Response& res) {
  paused_ = req.paused;
  res.status = 0;
  res.message = req.paused ? "paused" : "resumed";
  return true;
}

bool SlamNodelet::saveDatabase(SaveDatabase::Request& req, SaveDatabase::Response& res) {
  std::lock_guard<std::mutex> lock(engine_mutex_);
  if (!store_) return res.status = 1, res.message = "no database is open", true;
  const core::Status s = store_->checkpoint();
  res.status = s.ok() ? 0 : static_cast<int32_t>(s.code());
  res.message = s.ok() ? "database " + database_path_ + " written" : s.message();
  if (s.ok() && req.close) {
    closed_ = true;
    storeGlobalResult();
    engine_.reset();
    store_.reset();
    ++map_version_;
    res.message += " and closed";
  }
  return true;
}

}  // namespace nodelets
}  // namespace splam_mm

PLUGINLIB_EXPORT_CLASS(splam_mm::nodelets::SlamNodelet, nodelet::Nodelet)
