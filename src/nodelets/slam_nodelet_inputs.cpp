// splam_mm/Slam: a watchdog of the RGB-D inputs. The three topics meet in a message_filters
// synchronizer, which stays silent when one of them is missing (camera_info not published or
// remapped wrong) or when their stamps never agree: every 5 s of wall time without a synchronized
// frame, say which topics arrived (a warning every 5 s at most, none while paused).
#include "slam_nodelet.h"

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

}  // namespace nodelets
}  // namespace splam_mm
