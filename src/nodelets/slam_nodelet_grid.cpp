// splam_mm/Slam's 2D map in the standard interface of map_server: `map` (nav_msgs/OccupancyGrid,
// latched), `map_metadata` (nav_msgs/MapMetaData, latched) and the service `static_map`
// (nav_msgs/GetMap), so map_saver, AMCL users and move_base-style clients work unchanged; `grid_map`
// is the same message under its former name (deprecated, kept for existing configurations).
// The grid is the local map's scans at their optimized poses (Engine::occupancyGrid, 0.05 m by
// default, `grid/resolution`), in the map frame.
//
// Threading (see slam_nodelet.h): only the worker thread assembles the grid (engine lock held),
// after an iteration while someone subscribes, or when asked: a new subscriber's connection and a
// `static_map` call only raise grid_request_ in the mailbox. The `static_map` callback answers from
// the cache when the grid is from the current map version, otherwise waits (grid_cv_) for the
// worker, at most kStaticMapTimeout.
#include "slam_nodelet.h"

#include <algorithm>
#include <chrono>

#include <nav_msgs/MapMetaData.h>

#include "splam_mm/bridge/map_conversions.h"

namespace splam_mm {
namespace nodelets {
namespace {

constexpr double kStaticMapTimeout = 30.0;  // s (wall): an iteration in progress plus the assembly

}  // namespace

void SlamNodelet::setupGrid(ros::NodeHandle& nh) {
  const ros::SubscriberStatusCallback connected = [this](const ros::SingleSubscriberPublisher&) { requestGrid(); };
  const ros::SubscriberStatusCallback none;
  map_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, connected, none, ros::VoidConstPtr(), true);
  metadata_pub_ = nh.advertise<nav_msgs::MapMetaData>("map_metadata", 1, connected, none, ros::VoidConstPtr(), true);
  grid_alias_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("grid_map", 1, connected, none, ros::VoidConstPtr(), true);
  static_map_srv_ = nh.advertiseService("static_map", &SlamNodelet::staticMap, this);
}

bool SlamNodelet::gridSubscribed() const {
  return map_pub_.getNumSubscribers() > 0 || metadata_pub_.getNumSubscribers() > 0 ||
         grid_alias_pub_.getNumSubscribers() > 0;
}

void SlamNodelet::requestGrid() {
  {
    std::lock_guard<std::mutex> lock(mailbox_mutex_);
    grid_request_ = true;
  }
  mailbox_cv_.notify_one();
}

void SlamNodelet::serveGrid() {
  const uint64_t version = map_version_;
  nav_msgs::OccupancyGrid::Ptr grid;
  uint64_t ticket = 0;
  {
    std::lock_guard<std::mutex> lock(grid_mutex_);
    ticket = grid_tickets_;
    if (grid_ && grid_version_ == version) grid = grid_;
  }
  std::string error;
  if (!grid) {
    core::OccupancyGrid g;
    core::Status s;
    {
      std::lock_guard<std::mutex> lock(engine_mutex_);
      s = engine_ ? engine_->occupancyGrid(false, &g)
                  : core::Status(core::StatusCode::kInternal, "the SLAM engine is not running");
    }
    if (s.ok()) {
      grid.reset(new nav_msgs::OccupancyGrid(bridge::toGridMsg(g, map_frame_, map_stamp_)));
    } else {
      error = s.message();
      NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: grid: %s", error.c_str());
    }
  }
  bool publish_now = false;
  {
    std::lock_guard<std::mutex> lock(grid_mutex_);
    if (grid) {
      grid_ = grid;
      grid_version_ = version;
    }
    grid_error_ = error;
    grid_served_ = std::max(grid_served_, ticket);
    publish_now = grid && published_version_ != version && gridSubscribed();
    if (publish_now) published_version_ = version;
  }
  grid_cv_.notify_all();
  if (!publish_now) return;
  map_pub_.publish(grid);
  grid_alias_pub_.publish(grid);
  metadata_pub_.publish(grid->info);
}

bool SlamNodelet::staticMap(nav_msgs::GetMap::Request&, nav_msgs::GetMap::Response& res) {
  std::unique_lock<std::mutex> lock(grid_mutex_);
  if (!(grid_ && grid_version_ == map_version_)) {
    const uint64_t ticket = ++grid_tickets_;
    requestGrid();  // mailbox_mutex_ after grid_mutex_: the worker never holds both
    const bool answered = grid_cv_.wait_for(lock, std::chrono::duration<double>(kStaticMapTimeout),
                                            [&] { return grid_served_ >= ticket || stop_; });
    if (!answered || stop_) {
      NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: static_map: %s",
                            stop_ ? "the nodelet is stopping" : "the worker did not assemble the grid in time");
      return false;
    }
    if (!grid_error_.empty() || !grid_) {
      NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: static_map: no grid: %s", grid_error_.c_str());
      return false;
    }
  }
  res.map = *grid_;
  return true;
}

}  // namespace nodelets
}  // namespace splam_mm
