// splam_mm/IcpOdometry: odometry from scan-to-scan ICP (core::IcpOdometry) for robots and bags
// without wheel odometry. Subscribes `scan`; publishes tf odom -> base_link and nav_msgs/Odometry
// `odom`. Threading: ICP of two scans takes about a millisecond, so it runs in the scan callback
// (one callback at a time: the subscription's queue serializes it).
#include <memory>
#include <mutex>
#include <string>

#include <nav_msgs/Odometry.h>
#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2/exceptions.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "splam_mm/bridge/msg_conversions.h"
#include "splam_mm/core/laser/icp_odometry.h"

namespace splam_mm {
namespace nodelets {

class IcpOdometryNodelet : public nodelet::Nodelet {
 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    ros::NodeHandle& pnh = getPrivateNodeHandle();
    pnh.param("odom_frame", odom_frame_, odom_frame_);
    pnh.param("base_frame", base_frame_, base_frame_);
    pnh.param("laser_frame_is_base", laser_frame_is_base_, laser_frame_is_base_);
    core::IcpConfig icp;
    pnh.param("icp/correspondence_ratio", icp.correspondence_ratio, icp.correspondence_ratio);
    pnh.param("icp/max_correspondence_distance", icp.max_correspondence_distance,
              icp.max_correspondence_distance);
    const core::Status s = icp.validate();
    if (!s.ok()) {
      NODELET_ERROR("splam_mm/IcpOdometry: %s; the nodelet stays idle", s.message().c_str());
      return;
    }
    odometry_.reset(new core::IcpOdometry(icp));
    tf_buffer_.reset(new tf2_ros::Buffer());
    tf_listener_.reset(new tf2_ros::TransformListener(*tf_buffer_));
    odom_pub_ = nh.advertise<nav_msgs::Odometry>("odom", 10);
    scan_sub_ = nh.subscribe("scan", 10, &IcpOdometryNodelet::onScan, this);
  }

  bool laserPose(const sensor_msgs::LaserScan& msg, core::Pose2D* pose) {
    std::string id = msg.header.frame_id;
    if (!id.empty() && id[0] == '/') id.erase(0, 1);  // old bags write "/laser"
    if (laser_frame_is_base_ || id == base_frame_) return true;
    try {
      *pose = bridge::fromTransform(
          tf_buffer_->lookupTransform(base_frame_, id, msg.header.stamp, ros::Duration(0.1))
              .transform);
      return true;
    } catch (const tf2::TransformException& e) {
      NODELET_WARN_THROTTLE(5.0, "splam_mm/IcpOdometry: no tf %s -> %s (%s); set laser_frame_is_base "
                                 "if the laser is the base", base_frame_.c_str(), msg.header.frame_id.c_str(),
                            e.what());
      return false;
    }
  }

  void onScan(const sensor_msgs::LaserScan::ConstPtr& msg) {
    core::Pose2D laser;
    if (!laserPose(*msg, &laser)) return;
    const core::LaserScan2D scan = bridge::fromMsg(*msg, laser);
    bool lost = false;
    const core::Pose2D pose = odometry_->update(scan, msg->header.stamp.toSec(), &lost);
    if (lost) NODELET_WARN_THROTTLE(5.0, "splam_mm/IcpOdometry: ICP not accepted, constant-velocity guess kept");
    geometry_msgs::TransformStamped t;
    t.header.stamp = msg->header.stamp;
    t.header.frame_id = odom_frame_;
    t.child_frame_id = base_frame_;
    t.transform = bridge::toTransform(pose);
    tf_broadcaster_.sendTransform(t);
    nav_msgs::Odometry odom;
    odom.header = t.header;
    odom.child_frame_id = base_frame_;
    odom.pose.pose.position.x = pose.x;
    odom.pose.pose.position.y = pose.y;
    odom.pose.pose.orientation = t.transform.rotation;
    odom_pub_.publish(odom);
  }

  std::string odom_frame_ = "odom", base_frame_ = "base_link";
  bool laser_frame_is_base_ = false;
  std::unique_ptr<core::IcpOdometry> odometry_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Publisher odom_pub_;
  ros::Subscriber scan_sub_;
};

}  // namespace nodelets
}  // namespace splam_mm

PLUGINLIB_EXPORT_CLASS(splam_mm::nodelets::IcpOdometryNodelet, nodelet::Nodelet)
