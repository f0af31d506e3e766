// splam_mm/MetricPlanner (issue 7, DESIGN.md §1 "Planning on top"), move_base-like: thin adapter of
// the core MetricController (A* on the global costmap, DWA on the local one, recovery).
//
// In: `grid_map` (nav_msgs/OccupancyGrid from the Slam nodelet: the global costmap, inflated),
// `scan` (local costmap, marking and clearing), `obstacles` and `ground` (sensor_msgs/PointCloud2
// from ObstacleDetection), tf map -> odom -> base_link (sensor data is placed with the odometry at
// its stamp and the latest map -> odom, so points seen while turning are not smeared by the
// processing delay) and base_link -> ~camera_frame (the depth camera's position: its ground points
// clear along the line of sight); goals from the `move_base` action
// (move_base_msgs/MoveBaseAction) or `move_base_simple/goal` (geometry_msgs/PoseStamped, rviz).
// Out: `cmd_vel` (geometry_msgs/Twist), `metric_path` (nav_msgs/Path), `local_costmap`
// (nav_msgs/OccupancyGrid, the inflated local window at 1 Hz while subscribed), `robot_footprint`
// (visualization_msgs/Marker in ~base_frame, frame_locked: a disc of the costmap's robot_radius and
// a heading arrow, at 1 Hz while subscribed, for rviz), the action's feedback (base_position: the
// robot's pose in the map frame, every ~feedback_period s while an action goal is active) and result.
//
// Threading: callbacks only store the latest message; one control thread of this nodelet runs at
// 1 / local_planner/control_period (ROS time, so the simulator's clock paces it): costmap build,
// A*, DWA and the watchdog (zero cmd_vel while a goal is active and the scan or the robot pose is
// older than ~stale_timeout, or when planning fails).
#pragma once

#include <actionlib/server/simple_action_server.h>
#include <geometry_msgs/PoseStamped.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nodelet/nodelet.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>

#include "splam_mm/core/planning/goal_mailbox.h"
#include "splam_mm/core/planning/local_costmap.h"
#include "splam_mm/core/planning/metric_controller.h"

namespace splam_mm {
namespace nodelets {

class MetricPlannerNodelet : public nodelet::Nodelet {
 public:
  ~MetricPlannerNodelet() override;

 private:
  using Server = actionlib::SimpleActionServer<move_base_msgs::MoveBaseAction>;
  void onInit() override;
  void onGoal();
  void onPreempt();
  void onSimpleGoal(const geometry_msgs::PoseStamped::ConstPtr& msg);
  void loop();
  void controlStep();
  /** Applies the goals and cancels received since the last control step (the newest wins). */
  void takeRequests();
  /** The goal in the map frame; false (and the action goal aborted) when its frame is unknown. */
  bool goalInMap(const geometry_msgs::PoseStamped& g, core::Pose2D* goal);
  bool lookup(const std::string& target, const std::string& source, const ros::Time& t, core::Pose2D* pose);
  /** source in the map frame at `stamp` (odometry at stamp, latest map -> odom); the latest when
   *  the odometry at stamp is not (yet) there. */
  bool lookupAt(const std::string& source, const ros::Time& stamp, core::Pose2D* pose);
  /** The depth camera's position in the base frame (NaN while its tf is unknown). */
  Eigen::Vector3d cameraInBase();
  void updateCostmaps(const core::Pose2D& robot);
  void addClouds();
  void publish(double v, double w);
  void finish(const core::MetricCommand& c);
  void publishCostmap(const core::Costmap& c);
  void publishFeedback(const core::Pose2D& robot);
  void publishFootprint();

  // bridge::MetricPlannerNodeletParams (defaults and meaning there), copied in onInit.
  std::string map_frame_, odom_frame_, base_frame_;
  std::string camera_frame_;
  bool have_camera_ = false;
  Eigen::Vector3d camera_in_base_ = Eigen::Vector3d::Zero();
  double stale_timeout_ = 0.0;  // s
  double feedback_period_ = 0.0;  // s (ROS time) between two action feedbacks
  core::MetricControllerConfig config_;
  core::LocalCostmapConfig local_config_;
  core::MetricController controller_;  // control thread only
  core::LocalCostmap local_;           // control thread only

  std::mutex mutex_;  // the inputs below
  nav_msgs::OccupancyGrid::ConstPtr grid_;
  sensor_msgs::LaserScan::ConstPtr scan_;
  sensor_msgs::PointCloud2::ConstPtr obstacles_, ground_;
  struct PendingGoal {
    geometry_msgs::PoseStamped pose;
    bool from_action = false;  // the move_base action (else move_base_simple/goal)
  };
  core::GoalMailbox<PendingGoal> mailbox_;

  // control thread only
  ros::Time last_scan_stamp_;
  double v_ = 0.0, w_ = 0.0;
  bool active_ = false, from_action_ = false;
  core::MetricState last_state_ = core::MetricState::kIdle;

  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<Server> server_;
  ros::Publisher cmd_pub_, path_pub_, costmap_pub_, footprint_pub_;
  ros::Time last_costmap_pub_, last_feedback_, last_footprint_pub_;
  ros::Subscriber grid_sub_, scan_sub_, obstacles_sub_, ground_sub_, simple_goal_sub_;
};

}  // namespace nodelets
}  // namespace splam_mm
