// splam_mm/TopologicalPlanner (issue 7, DESIGN.md §1 "Planning on top"): thin adapter of the core
// TopologicalPlanner (angular-cost Dijkstra over the global map) and PathFollower.
//
// In: `local_graph` (MapGraph, one per SLAM iteration), tf map -> base_link; services set_goal,
// cancel_goal. Uses: `get_map` (global map, optimized) and `temporary_link` of the Slam nodelet,
// the move_base action (MetricPlanner or any move_base) for the target poses.
// Out: `global_path` (nav_msgs/Path), `planned_path` (PlannedPath: all path node ids),
// `upcoming_nodes` (PlannedPath, Heuristic 2), `status` (PlannerStatus, latched; IDLE with goal_seq 0
// from the start, before any goal).
//
// Threading: callbacks only store (the latest local graph, the goal request); one worker thread of
// this nodelet fetches the global map, plans, steps the follower and calls the services. set_goal
// waits (at most ~set_goal_timeout s) for the worker's answer so that it can return the status; so
// that this wait never holds a thread of the manager's pool (where the Slam nodelet's get_map may be
// queued behind it: a deadlock), set_goal and cancel_goal are served by this nodelet's own spinner.
// The move_base action client is created by the worker (its constructor waits for a valid ROS time).
#pragma once

#include <actionlib/client/simple_action_client.h>
#include <move_base_msgs/MoveBaseAction.h>
#include <nodelet/nodelet.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>

#include <splam_mm/CancelGoal.h>
#include <splam_mm/MapGraph.h>
#include <splam_mm/PlannerStatus.h>
#include <splam_mm/SetGoal.h>

#include "splam_mm/core/planning/path_follower.h"
#include "splam_mm/core/planning/topological_planner.h"

namespace splam_mm {
namespace nodelets {

class TopologicalPlannerNodelet : public nodelet::Nodelet {
 public:
  ~TopologicalPlannerNodelet() override;

 private:
  using MoveBaseClient = actionlib::SimpleActionClient<move_base_msgs::MoveBaseAction>;
  struct GoalRequest {
    core::TopologicalGoal goal;
    bool done = false;
    SetGoal::Response response;
  };

  void onInit() override;
  void onLocalGraph(const MapGraph::ConstPtr& msg);
  bool setGoal(SetGoal::Request& req, SetGoal::Response& res);
  bool cancelGoal(CancelGoal::Request& req, CancelGoal::Response& res);
  void work();
  void plan(const core::TopologicalGoal& goal, GoalRequest* request);
  bool fetchGlobalMap(core::GraphSnapshot* graph, std::map<core::NodeId, core::Pose2D>* poses, core::NodeId* root,
                      std::string* why);
  void follow(const MapGraph& local);
  void applyTemporaryLink(const core::TemporaryLinkChange& change);
  void sendTarget(const core::FollowerOutput& out);
  void stopMetric();
  bool robotPose(core::Pose2D* pose);
  void publishPath(const core::TopologicalPath& path);
  void publishUpcoming(const std::vector<core::PathNode>& upcoming, const core::Pose2D& robot);

  // bridge::TopologicalPlannerNodeletParams (defaults and meaning there), copied in onInit.
  std::string map_frame_, base_frame_;
  double set_goal_timeout_ = 0.0;
  double update_period_ = 0.0;  // s (ROS time): the follower steps at least this often
  ros::Time last_follow_;       // ROS time of the follower's last step
  bool use_move_base_ = false;
  core::TopologicalPlannerConfig planner_config_;
  core::PathFollowerConfig follower_config_;
  std::unique_ptr<core::TopologicalPlanner> planner_;
  std::unique_ptr<core::PathFollower> follower_;  // worker thread only

  std::mutex mutex_;  // the fields below
  std::condition_variable cv_;
  MapGraph::ConstPtr local_;
  GoalRequest* request_ = nullptr;
  bool cancel_ = false;
  PlannerStatus status_;
  std::atomic<bool> stop_{false};
  std::thread worker_;

  // worker thread only
  MapGraph::ConstPtr last_local_;
  uint32_t published_terminal_seq_ = 0;  // goal_seq whose end was published
  bool metric_active_ = false;
  bool abort_reported_ = false;  // the MetricPlanner's abort of the sent goal went to the follower
  core::NodeId sent_target_ = core::kNoNode;

  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  std::unique_ptr<MoveBaseClient> move_base_;  // worker thread only
  ros::Publisher path_pub_, planned_pub_, upcoming_pub_, status_pub_, target_pub_;
  ros::Subscriber local_sub_;
  ros::CallbackQueue service_queue_;
  std::unique_ptr<ros::AsyncSpinner> service_spinner_;
  ros::ServiceServer set_goal_srv_, cancel_srv_;
  ros::ServiceClient get_map_client_, temporary_link_client_;
};

}  // namespace nodelets
}  // namespace splam_mm
