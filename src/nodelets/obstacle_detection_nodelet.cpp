// splam_mm/ObstacleDetection (issue 7, DESIGN.md §1): depth image -> ground segmentation (core:
// ground = normals within Z of the z axis, obstacles = other points below U) -> `obstacles` and
// `ground` clouds (sensor_msgs/PointCloud2, x y z float32, in ~base_frame) for the MetricPlanner's
// local costmap. In: `depth/image` (16UC1 mm or 32FC1 m), `rgb/camera_info` (the depth's intrinsics,
// registered), tf base_frame -> camera optical frame.
// Threading: the depth callback only leaves the image in a one-slot mailbox (a newer one replaces
// it; with ~obstacles/period, images closer than that to the last one kept are skipped); a worker thread of this nodelet runs the segmentation (normals on the organized depth grid) and publishes.
#include <ros/ros.h>

#include <cmath>
#include <mutex>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "splam_mm/bridge/msg_conversions.h"
#include "splam_mm/bridge/planning_params.h"
#include "worker_thread.h"

namespace splam_mm {
namespace nodelets {

class ObstacleDetectionNodelet : public nodelet::Nodelet {
 public:
  ~ObstacleDetectionNodelet() override { worker_.stop(); }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    const bridge::RosParamSource params(pnh);
    bridge::ObstacleDetectionNodeletParams p;
    bridge::readObstacleDetectionNodeletParams(params, &p);
    base_frame_ = p.base_frame;
    period_ = p.period;
    core::Status s = bridge::readGroundSegmentationConfig(params, &config_);
    if (s.ok() && !(std::isfinite(period_) && period_ >= 0.0)) {
      s = core::Status(core::StatusCode::kInvalidArgument, "parameter ~obstacles/period must be a finite number >= 0 (s)");
    }
    if (s.ok()) s = params.status();
    if (!s.ok()) {
      NODELET_ERROR("splam_mm/ObstacleDetection: %s; the nodelet stays idle", s.message().c_str());
      return;
    }
    tf_buffer_.reset(new tf2_ros::Buffer());
    tf_listener_.reset(new tf2_ros::TransformListener(*tf_buffer_));
    obstacles_pub_ = nh.advertise<sensor_msgs::PointCloud2>("obstacles", 2);
    ground_pub_ = nh.advertise<sensor_msgs::PointCloud2>("ground", 2);
    worker_.start([this] { work(); });
    info_sub_ = nh.subscribe<sensor_msgs::CameraInfo>("rgb/camera_info", 1, [this](const sensor_msgs::CameraInfo::ConstPtr& m) {
      std::lock_guard<std::mutex> lock(mutex_);
      info_ = m;
    });
    depth_sub_ = nh.subscribe<sensor_msgs::Image>("depth/image", 1, [this](const sensor_msgs::Image::ConstPtr& m) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        const double t = m->header.stamp.toSec();
        if (t >= last_stamp_ && t - last_stamp_ < period_ - 1e-9) return;  // ~obstacles/period
        last_stamp_ = t;
        depth_ = m;
      }
      worker_.notify();
    });
  }

  void work() {
    while (!worker_.stopping()) {
      sensor_msgs::Image::ConstPtr depth;
      sensor_msgs::CameraInfo::ConstPtr info;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        worker_.cv().wait(lock, [this] { return worker_.stopping() || depth_; });
        if (worker_.stopping()) return;
        depth.swap(depth_);
        info = info_;
      }
      if (!info) {
        NODELET_WARN_THROTTLE(10.0, "splam_mm/ObstacleDetection: no camera_info yet");
        continue;
      }
      process(*depth, *info);
    }
  }

  void process(const sensor_msgs::Image& depth_msg, const sensor_msgs::CameraInfo& info) {
    core::DepthImage depth;
    core::CameraModel camera;
    core::Status s = bridge::depthFromMsg(depth_msg, &depth);
    try {
      const std::string& id = depth_msg.header.frame_id;
      const auto t = tf_buffer_->lookupTransform(base_frame_, !id.empty() && id[0] == '/' ? id.substr(1) : id,
                                                 depth_msg.header.stamp, ros::Duration(0.1));
      if (s.ok()) s = bridge::fromMsg(info, bridge::rigidFromTransform(t.transform), &camera);
    } catch (const tf2::TransformException& e) {
      NODELET_WARN_THROTTLE(10.0, "splam_mm/ObstacleDetection: no tf for the camera: %s", e.what());
      return;
    }
    core::GroundSegmentation seg;
    if (s.ok()) s = core::segmentDepthImage(depth, camera, config_, &seg);
    if (!s.ok()) {
      NODELET_WARN_THROTTLE(10.0, "splam_mm/ObstacleDetection: %s", s.message().c_str());
      return;
    }
    obstacles_pub_.publish(toCloud(seg.obstacles, depth_msg.header.stamp));
    ground_pub_.publish(toCloud(seg.ground, depth_msg.header.stamp));
  }

  sensor_msgs::PointCloud2 toCloud(const std::vector<Eigen::Vector3f>& points, const ros::Time& stamp) const {
    sensor_msgs::PointCloud2 cloud;
    cloud.header.stamp = stamp;
    cloud.header.frame_id = base_frame_;
    sensor_msgs::PointCloud2Modifier modifier(cloud);
    modifier.setPointCloud2FieldsByString(1, "xyz");
    modifier.resize(points.size());
    sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
    for (const Eigen::Vector3f& p : points) {
      *x = p.x();
      *y = p.y();
      *z = p.z();
      ++x, ++y, ++z;
    }
    return cloud;
  }

  std::string base_frame_;  // bridge::ObstacleDetectionNodeletParams
  double period_ = 0.0;     // s, ~obstacles/period
  double last_stamp_ = -1e300;  // under mutex_: the last image kept
  core::GroundSegmentationConfig config_;
  std::mutex mutex_;
  sensor_msgs::Image::ConstPtr depth_;
  sensor_msgs::CameraInfo::ConstPtr info_;
  WorkerThread worker_{mutex_};
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Publisher obstacles_pub_, ground_pub_;
  ros::Subscriber info_sub_, depth_sub_;
};

}  // namespace nodelets
}  // namespace splam_mm

PLUGINLIB_EXPORT_CLASS(splam_mm::nodelets::ObstacleDetectionNodelet, nodelet::Nodelet)
