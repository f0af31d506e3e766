// splam_mm/Slam: a watchdog of the RGB-D inputs. The three topics meet in a message_filters
// synchronizer, which stays silent when one of them is missing (camera_info not published or
// remapped wrong) or when their stamps never agree: every 5 s of wall time without a synchronized
// frame, say which topics arrived (a warning every 5 s at most, none while paused). And the
// pairing of a due scan with the RGB-D frame of its own time (pending_scan_).
#include "slam_nodelet.h"

#include <cmath>

#include <boost/bind/bind.hpp>
#include <boost/function.hpp>

namespace splam_mm {
namespace nodelets {

void SlamNodelet::startRgbdWatchdog(ros::NodeHandle& nh) {
  rgb_sub_.registerCallback([this](const sensor_msgs::Image::ConstPtr&) { ++rgb_count_; });
  depth_sub_.registerCallback([this](const sensor_msgs::Image::ConstPtr&) { ++depth_count_; });
  info_sub_.registerCallback([this](const sensor_msgs::CameraInfo::ConstPtr&) { ++info_count_; });
  using Synced = boost::function<void(const sensor_msgs::Image::ConstPtr&, const sensor_msgs::Image::ConstPtr&,
                                      const sensor_msgs::CameraInfo::ConstPtr&)>;
  const Synced count = [this](const sensor_msgs::Image::ConstPtr&, const sensor_msgs::Image::ConstPtr&,
                              const sensor_msgs::CameraInfo::ConstPtr&) { ++synced_count_; };
  using boost::placeholders::_1;
  using boost::placeholders::_2;
  using boost::placeholders::_3;
  rgbd_sync_->registerCallback(boost::bind(count, _1, _2, _3));
  rgbd_watchdog_ = nh.createWallTimer(ros::WallDuration(5.0), &SlamNodelet::checkRgbd, this);
}

void SlamNodelet::checkRgbd(const ros::WallTimerEvent&) {
  const uint64_t rgb = rgb_count_.exchange(0), depth = depth_count_.exchange(0), info = info_count_.exchange(0);
  const uint64_t synced = synced_count_.exchange(0);
  if (synced > 0 || paused_ || closed_) return;
  const unsigned long long r = rgb, d = depth, i = info;
  if (rgb == 0 && depth == 0 && info == 0) {
    NODELET_WARN("splam_mm/Slam: no RGB-D data in 5 s on %s, %s, %s (subscribe_rgbd is true)",
                 rgb_sub_.getTopic().c_str(), depth_sub_.getTopic().c_str(), info_sub_.getTopic().c_str());
    return;
  }
  NODELET_WARN("splam_mm/Slam: no synchronized RGB-D frame in 5 s: received %llu on %s, %llu on %s, %llu on %s "
               "(each must be published, with close stamps)",
               r, rgb_sub_.getTopic().c_str(), d, depth_sub_.getTopic().c_str(), i, info_sub_.getTopic().c_str());
}

bool SlamNodelet::offerToPendingScan(std::unique_ptr<core::Frame>* rgbd, std::unique_ptr<core::Frame>* ready,
                                     ros::Time* stamp) {
  if (!pending_scan_) return false;
  const double gap = (*rgbd)->stamp - pending_stamp_.toSec();
  if (std::abs(gap) > rgbd_tolerance_) return false;
  if (std::abs(gap) < pending_gap_) {  // closer: its images and camera; odometry and scan stay the scan's
    pending_scan_->rgb = std::move((*rgbd)->rgb);
    pending_scan_->depth = std::move((*rgbd)->depth);
    pending_scan_->camera = (*rgbd)->camera;
    pending_gap_ = std::abs(gap);
    rgbd->reset();
  }
  if (gap < -1e-6) return false;  // a frame nearer the scan's time may still come
  *ready = std::move(pending_scan_);
  *stamp = pending_stamp_;
  return true;
}

void SlamNodelet::postLatePendingScan(double stamp) {
  std::unique_ptr<core::Frame> late;
  ros::Time late_stamp;
  {
    std::lock_guard<std::mutex> lock(rgbd_mutex_);
    if (!pending_scan_ || stamp - pending_stamp_.toSec() <= rgbd_tolerance_) return;
    late = std::move(pending_scan_);
    late_stamp = pending_stamp_;
  }
  if (late->scan.empty() && late->rgb.empty()) {
    NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: frame skipped: a scan with no valid range and no RGB-D frame within "
                               "rgbd_tolerance of it");
    return;
  }
  post(std::move(late), late_stamp);
}

}  // namespace nodelets
}  // namespace splam_mm
