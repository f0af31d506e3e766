// splam_mm/Slam: the SPLAM-MM engine as a nodelet (thin: conversions, the core, publication).
//
// Threading (written down, as DESIGN.md §3 asks):
//  - subscriber callbacks (the manager's pool) only convert a scan and look up tf, then leave the
//    frame in a one-slot mailbox: a frame arriving while the engine is busy replaces the waiting
//    one (frames are dropped, never queued without bound);
//  - one worker thread of this nodelet runs Engine::process (ICP, optimization, SQLite I/O) and
//    publishes the iteration's outputs;
//  - a timer republishes tf map -> odom at tf_rate from the latest correction;
//  - with ~sim_ack (the simulator's lockstep clock), `sim_ack` carries the current time whenever the
//    nodelet is idle: at the end of each input callback, after each iteration, and every 2 ms from a
//    thread of its own (for inputs that do not reach a callback, e.g. camera frames of a laser-only
//    SLAM; not a timer: other nodelets' callbacks waiting on simulated time can hold every thread of
//    the manager's pool, and the clock must not wait on them); the simulator waits for it, so no
//    frame is replaced in the mailbox (frames_dropped in `info`);
//  - the 3D outputs (cloud_map, octomap_occupied, save_octomap) have their own map thread, woken
//    after each iteration and building only while subscribed (slam_map_outputs.h);
//  - service callbacks take the engine lock, so they wait at most for the iteration in progress;
//  - the global map above global_map/optimize_max_nodes (slam_nodelet_global.cpp): a thread of its
//    own, at a lower CPU priority, woken at the start and at the end of each iteration (the worker's
//    idle time), takes a snapshot of the global map under the engine lock (61-124 ms at 24k nodes),
//    releases it, optimizes the snapshot (seconds) and stores the result; `get_map` takes a snapshot
//    under the lock and combines it with that result outside the lock. Shutdown joins the thread,
//    waiting for an optimization in progress;
//  - planning hooks (slam_nodelet_planning.cpp): `upcoming_nodes` callbacks only store the list,
//    which the worker hands to the engine (Heuristic 2) before its next iteration;
//  - the 2D grid (slam_nodelet_grid.cpp): the worker assembles it after an iteration while `map`,
//    `map_metadata` or `grid_map` has subscribers, and on request: a new subscriber's connection and
//    a `static_map` call only raise a flag in the mailbox; the `static_map` callback returns the
//    cached grid when it is from the current map, otherwise waits for the worker's answer.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include <message_filters/subscriber.h>
#include <message_filters/sync_policies/approximate_time.h>
#include <message_filters/synchronizer.h>
#include <nav_msgs/GetMap.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <splam_mm/GetMap.h>
#include <splam_mm/LabelNode.h>
#include <splam_mm/NewSession.h>
#include <splam_mm/SaveDatabase.h>
#include <splam_mm/PlannedPath.h>
#include <splam_mm/SetPaused.h>
#include <splam_mm/TemporaryLink.h>

#include "splam_mm/core/engine.h"
#include "splam_mm/core/memory/sqlite_store.h"
#include "slam_map_outputs.h"

namespace splam_mm {
namespace nodelets {

class SlamNodelet : public nodelet::Nodelet {
 public:
  ~SlamNodelet() override;

 private:
  void onInit() override;
  bool openEngine();
  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg);
  void onRgbd(const sensor_msgs::Image::ConstPtr& rgb, const sensor_msgs::Image::ConstPtr& depth,
              const sensor_msgs::CameraInfo::ConstPtr& info);
  bool lookupOdom(const ros::Time& stamp, core::Pose2D* odom);
  void post(std::unique_ptr<core::Frame> frame, const ros::Time& stamp);
  /** The RGB-D frame `rgbd` offered to the pending scan (rgbd_mutex_ held): joined if within
   *  rgbd_tolerance and closer than what it has; true when the scan is complete (images at or after
   *  its stamp) and goes to *ready. */
  /** Posts the pending scan as it is once a scan `stamp` (s) is more than rgbd_tolerance later. */
  void postLatePendingScan(double stamp);
  bool offerToPendingScan(std::unique_ptr<core::Frame>* rgbd, std::unique_ptr<core::Frame>* ready, ros::Time* stamp);
  void ackIfIdle();  // any thread: sim_ack = now while no frame waits and the engine is not busy
  struct AckOnExit {  // an input callback acknowledges on every return path
    SlamNodelet* self;
    ~AckOnExit() { self->ackIfIdle(); }
  };
  void subscribeRgbd(ros::NodeHandle& nh);
  void startRgbdWatchdog(ros::NodeHandle& nh);  // slam_nodelet_inputs.cpp
  void checkRgbd(const ros::WallTimerEvent&);
  void work();
  void iterate(std::unique_ptr<core::Frame> frame, const ros::Time& stamp);
  void publishOutputs(const core::EngineStatistics& st, const ros::Time& stamp);
  void publishTf(const ros::TimerEvent&);
  bool getMap(GetMap::Request& req, GetMap::Response& res);
  bool newSession(NewSession::Request& req, NewSession::Response& res);
  bool labelNode(LabelNode::Request& req, LabelNode::Response& res);
  bool setPaused(SetPaused::Request& req, SetPaused::Response& res);
  bool saveDatabase(SaveDatabase::Request& req, SaveDatabase::Response& res);
  // Planning hooks (slam_nodelet_planning.cpp).
  void setupPlanning(ros::NodeHandle& nh);
  void onUpcoming(const PlannedPath::ConstPtr& msg);
  void applyPlannedPath();  // worker thread, engine lock held
  bool temporaryLink(TemporaryLink::Request& req, TemporaryLink::Response& res);
  // The 2D grid: map, map_metadata, grid_map, static_map (slam_nodelet_grid.cpp).
  void setupGrid(ros::NodeHandle& nh);
  bool gridSubscribed() const;
  void requestGrid();                     // any thread: cheap
  void serveGrid();                       // worker thread: assemble if stale, publish if new
  bool staticMap(nav_msgs::GetMap::Request& req, nav_msgs::GetMap::Response& res);
  // The background global-map optimization (slam_nodelet_global.cpp).
  struct GlobalCache {  // one optimization's result
    std::map<core::NodeId, core::Pose2D> poses;  // map frame of its snapshot
    std::set<core::LinkKey> rejected;            // by its safety check: left out of the next warm start
    std::vector<core::LinkKey> kept;             // sorted: trusted by the next warm start
    core::NodeId newest = core::kNoNode;         // its snapshot's newest node
    core::NodeId checked_through = core::kNoNode;  // carried from the database's GlobalCheckRecord
    size_t nodes = 0, checked_links = 0;
    bool whole_graph = false;                    // its optimization covered every node (a warm guess for LM)
    int runs = 0;
    std::chrono::steady_clock::time_point done;
    double snapshot_ms = 0.0, optimize_s = 0.0;  // wall: under the engine lock, then outside it
  };
  void startGlobalOptimizer();
  void stopGlobalOptimizer();
  void noteIteration(size_t global_nodes);  // worker thread, after an iteration that made a node
  void optimizeGlobalLoop();                // the thread's body
  bool globalOptimizationDue(std::chrono::steady_clock::time_point now) const;  // global_mutex_ held
  void runGlobalOptimization();
  bool usesStoredCheck() const;
  /** The warm start of the next run: `previous` (may be null), else the database's record. */
  core::GlobalWarmStart warmStart(const core::GlobalMapSnapshot& snap, const GlobalCache* previous);
  /** Before the engine closes: the latest background result becomes the LTM nodes' stored map
   *  poses (Engine::storeGlobalMapPoses), the next session's first guess. Engine lock held. */
  void storeGlobalResult();
  /** get_map's global map: called with the engine lock held, releases it. */
  core::Status serveGlobalMap(bool optimized, std::unique_lock<std::mutex>* engine_lock, core::GraphSnapshot* graph,
                              std::map<core::NodeId, core::Pose2D>* poses, std::string* note);

  // bridge::SlamNodeletParams (defaults and meaning there), copied in onInit.
  std::string map_frame_, odom_frame_, base_frame_;
  std::string database_path_;
  double tf_rate_ = 0.0, tf_tolerance_ = 0.0;
  bool delete_database_on_start_ = false;
  bool subscribe_scan_ = false, subscribe_rgbd_ = false, approx_sync_ = false;
  double rgbd_tolerance_ = 0.0;
  bool sim_ack_ = false;
  core::EngineConfig config_;

  std::shared_ptr<core::SqliteStore> store_;
  std::unique_ptr<core::Engine> engine_;
  std::mutex engine_mutex_;  // engine_ and store_

  std::mutex mailbox_mutex_;
  std::condition_variable mailbox_cv_;
  std::unique_ptr<core::Frame> mailbox_;
  ros::Time mailbox_stamp_;
  double last_accepted_stamp_ = -1e300;
  bool busy_ = false;                       // under mailbox_mutex_: the worker holds a frame
  std::atomic<uint64_t> frames_dropped_{0};  // replaced in the mailbox before the worker took them
  ros::Publisher sim_ack_pub_;
  std::thread sim_ack_thread_;
  std::mutex ack_mutex_;
  ros::Time last_ack_;  // under ack_mutex_
  std::atomic<bool> stop_{false}, paused_{false}, closed_{false};
  std::thread worker_;

  std::mutex correction_mutex_;
  core::Pose2D map_to_odom_;
  ros::Time last_tf_stamp_;  // timer thread only

  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Subscriber scan_sub_;
  using RgbdPolicy = message_filters::sync_policies::ApproximateTime<sensor_msgs::Image, sensor_msgs::Image,
                                                                     sensor_msgs::CameraInfo>;
  message_filters::Subscriber<sensor_msgs::Image> rgb_sub_, depth_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::Synchronizer<RgbdPolicy>> rgbd_sync_;
  std::mutex rgbd_mutex_;
  std::unique_ptr<core::Frame> latest_rgbd_;  // images + camera, waiting for a scan
  // A due scan waiting for the RGB-D frame of its own time (under rgbd_mutex_): the synchronizer
  // may deliver that frame after the scan (ApproximateTime holds a set until a later message
  // comes), so the pairing must not depend on which callback runs first. It is posted when a frame
  // at or after its stamp joins it, or as it is once a scan comes more than rgbd_tolerance later.
  std::unique_ptr<core::Frame> pending_scan_;
  ros::Time pending_stamp_;
  double pending_gap_ = 0.0;  // s, |stamp difference| of the images joined so far (inf: none)
  std::atomic<uint64_t> rgb_count_{0}, depth_count_{0}, info_count_{0}, synced_count_{0};  // since the last check
  ros::WallTimer rgbd_watchdog_;
  ros::Publisher graph_pub_, markers_pub_, info_pub_;
  ros::ServiceServer get_map_srv_, new_session_srv_, label_srv_, pause_srv_, save_srv_;
  ros::Timer tf_timer_;
  ros::Subscriber upcoming_sub_;
  ros::ServiceServer temporary_link_srv_;
  std::mutex upcoming_mutex_;
  bool upcoming_pending_ = false;
  std::vector<core::PathNode> upcoming_;  // map frame
  core::Pose2D upcoming_robot_;
  // The 2D grid (slam_nodelet_grid.cpp).
  ros::Publisher map_pub_, metadata_pub_, grid_alias_pub_;  // map, map_metadata, grid_map (deprecated)
  ros::ServiceServer static_map_srv_;
  bool grid_request_ = false;                // under mailbox_mutex_: the worker assembles the grid
  std::atomic<uint64_t> map_version_{1};     // bumped when the map changes (iteration, new session)
  ros::Time map_stamp_;                      // the last processed frame's stamp (worker thread)
  std::mutex grid_mutex_;                    // everything below
  std::condition_variable grid_cv_;
  nav_msgs::OccupancyGrid::Ptr grid_;        // the latest assembled grid, or null
  uint64_t grid_version_ = 0, published_version_ = 0;  // map_version_ of grid_ and of the last publication
  uint64_t grid_tickets_ = 0, grid_served_ = 0;        // static_map requests asked and answered
  std::string grid_error_;                   // why the last assembly failed ("" when it did not)
  // The background global-map optimization (slam_nodelet_global.cpp).
  std::thread global_thread_;
  std::mutex global_mutex_;                  // everything below
  std::condition_variable global_cv_;
  bool global_stop_ = false;
  std::atomic<bool> global_interrupt_{false};  // stops the optimization in progress (shutdown)
  bool global_wake_ = false;                 // an iteration ended since the thread last looked
  size_t global_nodes_ = 0;                  // the global map's size after the last iteration
  uint64_t nodes_added_ = 0;                 // iterations that made a node
  uint64_t optimized_at_ = 0;                // nodes_added_ when the last snapshot was taken
  bool optimized_once_ = false;
  std::chrono::steady_clock::time_point optimized_time_;  // when the last snapshot was taken
  std::shared_ptr<const GlobalCache> global_cache_;       // the latest result, null before the first
  // The database's GlobalCheckRecord (read at the start): the first run's warm start, from the
  // stored poses. Only the optimizer thread uses it after the start.
  core::GlobalCheckRecord stored_check_;
  bool have_stored_check_ = false;
  std::set<core::LinkKey> stored_rejected_;  // stored_check_.rejected, as the warm start's leave_out
  std::unique_ptr<SlamMapOutputs> maps_;  // after engine_ and engine_mutex_: destroyed first
};

}  // namespace nodelets
}  // namespace splam_mm
