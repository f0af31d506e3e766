#include "topological_planner_nodelet.h"

#include <chrono>
#include <cmath>
#include <ctime>

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Path.h>
#include <pluginlib/class_list_macros.hpp>
#include <tf2/exceptions.h>

#include <splam_mm/GetMap.h>
#include <splam_mm/PlannedPath.h>
#include <splam_mm/TemporaryLink.h>

#include "splam_mm/bridge/graph_conversions.h"
#include "splam_mm/bridge/msg_conversions.h"
#include "splam_mm/bridge/planning_params.h"

namespace splam_mm {
namespace nodelets {
namespace {

using WallClock = std::chrono::steady_clock;
double secondsSince(WallClock::time_point t) { return std::chrono::duration<double>(WallClock::now() - t).count(); }

double threadCpuSeconds() {  // CPU time of the calling thread: the search's cost apart from the machine's load
  timespec ts{};
  return clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0 ? ts.tv_sec + 1e-9 * ts.tv_nsec : std::nan("");
}

geometry_msgs::PoseStamped poseStamped(const core::Pose2D& p, const std::string& frame, const ros::Time& stamp) {
  geometry_msgs::PoseStamped s;
  s.header.frame_id = frame;
  s.header.stamp = stamp;
  s.pose.position.x = p.x;
  s.pose.position.y = p.y;
  s.pose.orientation.z = std::sin(p.theta / 2);
  s.pose.orientation.w = std::cos(p.theta / 2);
  return s;
}

uint8_t toMsgState(core::PlanState s) {
  switch (s) {
    case core::PlanState::kAccepted: return PlannerStatus::ACCEPTED;
    case core::PlanState::kExecuting: return PlannerStatus::EXECUTING;
    case core::PlanState::kReached: return PlannerStatus::REACHED;
    case core::PlanState::kFailed: return PlannerStatus::FAILED;
    case core::PlanState::kCanceled: return PlannerStatus::CANCELED;
    default: return PlannerStatus::IDLE;
  }
}

}  // namespace

TopologicalPlannerNodelet::~TopologicalPlannerNodelet() {
  if (service_spinner_) service_spinner_->stop();
  stop_ = true;
  cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void TopologicalPlannerNodelet::onInit() {
  ros::NodeHandle& nh = getNodeHandle();
  ros::NodeHandle& pnh = getPrivateNodeHandle();
  const bridge::RosParamSource params(pnh);
  bridge::TopologicalPlannerNodeletParams p;
  bridge::readTopologicalNodeletParams(params, &p);
  map_frame_ = p.map_frame;
  base_frame_ = p.base_frame;
  set_goal_timeout_ = p.set_goal_timeout;
  use_move_base_ = p.use_move_base;
  update_period_ = p.update_period;
  core::Status s = bridge::readTopologicalConfig(params, &planner_config_, &follower_config_);
  if (s.ok()) s = params.status();
  if (!s.ok()) {
    NODELET_ERROR("splam_mm/TopologicalPlanner: %s; the nodelet stays idle", s.message().c_str());
    return;
  }
  planner_.reset(new core::TopologicalPlanner(planner_config_));
  follower_.reset(new core::PathFollower(follower_config_));
  status_.distance_to_goal = std::nan("");
  tf_buffer_.reset(new tf2_ros::Buffer());
  tf_listener_.reset(new tf2_ros::TransformListener(*tf_buffer_));
  path_pub_ = nh.advertise<nav_msgs::Path>("global_path", 1, true);
  planned_pub_ = nh.advertise<PlannedPath>("planned_path", 1, true);
  upcoming_pub_ = nh.advertise<PlannedPath>("upcoming_nodes", 1, true);
  status_pub_ = nh.advertise<PlannerStatus>("status", 10, true);
  target_pub_ = nh.advertise<geometry_msgs::PoseStamped>("planner_target", 1, true);
  get_map_client_ = nh.serviceClient<GetMap>("get_map");
  temporary_link_client_ = nh.serviceClient<TemporaryLink>("temporary_link");
  status_.header.stamp = ros::Time::now();
  status_.header.frame_id = map_frame_;
  status_.state = PlannerStatus::IDLE;
  status_pub_.publish(status_);  // latched: `status` answers before the first goal
  worker_ = std::thread([this] { work(); });
  local_sub_ = nh.subscribe("local_graph", 2, &TopologicalPlannerNodelet::onLocalGraph, this);
  ros::NodeHandle service_nh(nh);
  service_nh.setCallbackQueue(&service_queue_);
  set_goal_srv_ = service_nh.advertiseService("set_goal", &TopologicalPlannerNodelet::setGoal, this);
  cancel_srv_ = service_nh.advertiseService("cancel_goal", &TopologicalPlannerNodelet::cancelGoal, this);
  service_spinner_.reset(new ros::AsyncSpinner(1, &service_queue_));
  service_spinner_->start();
  NODELET_INFO("splam_mm/TopologicalPlanner: D = %.2f m, F = %d, R = %.1f m", follower_config_.goal_radius,
               follower_config_.stuck_iterations, follower_config_.radius);
}

void TopologicalPlannerNodelet::onLocalGraph(const MapGraph::ConstPtr& msg) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    local_ = msg;
  }
  cv_.notify_all();
}

bool TopologicalPlannerNodelet::setGoal(SetGoal::Request& req, SetGoal::Response& res) {
  GoalRequest request;
  request.goal.id = req.id;
  request.goal.label = req.label;
  std::unique_lock<std::mutex> lock(mutex_);
  if (!planner_) return res.status = 1, res.message = "the planner is not configured", true;
  if (request_) return res.status = 1, res.message = "another set_goal is being planned", true;
  request_ = &request;
  cv_.notify_all();
  const bool answered = cv_.wait_for(lock, std::chrono::duration<double>(set_goal_timeout_),
                                     [&] { return request.done || stop_; });
  if (!answered || !request.done) {
    if (request_ == &request) request_ = nullptr;
    // the worker may still be planning it: it checks request_ before writing back
    res.status = static_cast<int32_t>(core::StatusCode::kInternal);
    res.message = "planning did not finish within set_goal_timeout";
    res.planner = status_;
    return true;
  }
  res = request.response;
  return true;
}

bool TopologicalPlannerNodelet::cancelGoal(CancelGoal::Request&, CancelGoal::Response& res) {
  std::lock_guard<std::mutex> lock(mutex_);
  const bool active = status_.state == PlannerStatus::ACCEPTED || status_.state == PlannerStatus::EXECUTING;
  cancel_ = active;
  res.status = active ? 0 : 1;
  res.message = active ? "canceled" : "no active goal";
  cv_.notify_all();
  return true;
}

void TopologicalPlannerNodelet::work() {
  // The action client waits for a valid ROS time (the simulator's /clock) in its constructor: it is
  // built here, not in onInit, where that wait held the manager's loader thread, so that a
  // Simulator loaded into the same manager after this nodelet never started its clock (a deadlock).
  while (!stop_ && !ros::Time::isValid()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  if (stop_) return;
  if (use_move_base_) move_base_.reset(new MoveBaseClient(getNodeHandle(), "move_base", false));
  while (!stop_) {
    MapGraph::ConstPtr local;
    GoalRequest* request = nullptr;  // owned by the waiting service call: touched under mutex_ only
    core::TopologicalGoal goal;
    bool cancel = false;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      // woken by a new local map, a goal or a cancel; otherwise every update_period (the SLAM
      // engine makes no node while the robot stands still, but the follower must go on counting)
      cv_.wait_for(lock, std::chrono::duration<double>(update_period_),
                   [this] { return stop_ || local_ || request_ || cancel_; });
      if (stop_) return;
      request = request_;
      if (request) goal = request->goal;
      cancel = cancel_;
      cancel_ = false;
      local.swap(local_);
    }
    if (request) plan(goal, request);
    if (cancel) follower_->cancel();
    if (local) last_local_ = local;
    // A new goal or a cancel acts at once, on the last local map. A timeout steps the follower
    // only once update_period of ROS time has passed: a simulated clock held by its lockstep
    // (the SLAM stalled) gives the robot no time to progress in, and counting wall seconds there
    // failed a goal as stuck 1.4 simulated seconds after it was set (issue 16).
    const ros::Time now = ros::Time::now();
    const bool due = local || request || cancel || now < last_follow_ ||
                     (now - last_follow_).toSec() >= 0.9 * update_period_;
    if (last_local_ && due) {
      follow(*last_local_);
      last_follow_ = now;
    }
  }
}

bool TopologicalPlannerNodelet::fetchGlobalMap(core::GraphSnapshot* graph, std::map<core::NodeId, core::Pose2D>* poses,
                                               core::NodeId* root, std::string* why) {
  GetMap srv;
  srv.request.global_map = true;
  srv.request.optimized = true;
  if (!get_map_client_.call(srv)) {
    *why = "get_map (Slam nodelet) did not answer";
    return false;
  }
  if (srv.response.status != 0) {
    *why = "get_map: " + srv.response.message;
    return false;
  }
  size_t dropped = 0;
  *graph = bridge::fromMsg(srv.response.graph, &dropped);
  if (dropped) NODELET_WARN("splam_mm/TopologicalPlanner: %zu links of the global map were not finite", dropped);
  for (const GraphNode& n : srv.response.graph.nodes) (*poses)[n.id] = core::Pose2D(n.pose.x, n.pose.y, n.pose.theta);
  *root = srv.response.graph.root_id;
  return true;
}

void TopologicalPlannerNodelet::plan(const core::TopologicalGoal& goal, GoalRequest* request) {
  SetGoal::Response res;
  PlannerStatus st;
  st.goal_label = goal.label;
  st.goal_id = goal.id;
  const auto t0 = WallClock::now();
  core::GraphSnapshot graph;
  std::map<core::NodeId, core::Pose2D> poses;
  core::NodeId root = core::kNoNode;
  std::string why;
  core::TopologicalPath path;
  core::Status s;
  double planning_cpu = std::nan("");
  if (!fetchGlobalMap(&graph, &poses, &root, &why)) {
    s = core::Status(core::StatusCode::kNotFound, why);
  } else if (graph.nodes.empty() || root == core::kNoNode) {
    s = core::Status(core::StatusCode::kInvalidArgument, "the map is empty: map some places first");
  }
  st.map_time = secondsSince(t0);
  st.global_map_size = static_cast<int32_t>(graph.nodes.size());
  if (s.ok()) {
    core::Pose2D robot;
    const double heading = robotPose(&robot) ? robot.theta : std::nan("");
    const auto t1 = WallClock::now();
    const double cpu0 = threadCpuSeconds();
    s = planner_->plan(graph, poses, root, goal, &path, heading);
    st.planning_time = secondsSince(t1);
    planning_cpu = threadCpuSeconds() - cpu0;
    if (s.ok()) s = follower_->setPath(path.ids, path.poses);
  }
  st.header.stamp = ros::Time::now();
  st.header.frame_id = map_frame_;
  st.distance_to_goal = std::nan("");
  if (s.ok()) {
    st.state = PlannerStatus::ACCEPTED;
    st.goal_id = path.ids.back();
    st.path_length = static_cast<int32_t>(path.ids.size());
    publishPath(path);
    NODELET_INFO("splam_mm/TopologicalPlanner: goal %ld: %zu nodes, %zu reversed links, planned in %.1f ms (%.1f ms "
                 "CPU) over %zu nodes", static_cast<long>(st.goal_id), path.ids.size(), path.reverse_links,
                 st.planning_time * 1e3, planning_cpu * 1e3, graph.nodes.size());
  } else {
    st.state = PlannerStatus::FAILED;
    st.reason = s.message();
    follower_->cancel();  // the previous goal (if any) ends: the next update stops the robot
    NODELET_WARN("splam_mm/TopologicalPlanner: goal refused: %s", s.message().c_str());
  }
  res.status = s.ok() ? 0 : static_cast<int32_t>(s.code());
  res.message = s.ok() ? "path of " + std::to_string(path.ids.size()) + " nodes" : s.message();
  std::lock_guard<std::mutex> lock(mutex_);
  st.goal_seq = status_.goal_seq + 1;
  status_ = st;
  status_pub_.publish(status_);
  res.planner = status_;
  if (request_ == request) {
    request->response = res;
    request->done = true;
    request_ = nullptr;
  }
  cv_.notify_all();
}

void TopologicalPlannerNodelet::follow(const MapGraph& local) {
  bool plan_failed = false;  // a refused goal: stop the previous one, keep the refusal as the status
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (status_.goal_seq == 0 || published_terminal_seq_ == status_.goal_seq) return;
    plan_failed = status_.state == PlannerStatus::FAILED;
  }
  core::FollowerInput in;
  if (!robotPose(&in.robot)) in.robot = core::Pose2D(std::nan(""), std::nan(""), std::nan(""));
  in.current_node = local.root_id;
  for (const GraphNode& n : local.nodes) in.local_poses[n.id] = core::Pose2D(n.pose.x, n.pose.y, n.pose.theta);
  in.local_links = bridge::fromMsg(local).links;
  if (move_base_ && metric_active_ && !abort_reported_ &&
      move_base_->getState() == actionlib::SimpleClientGoalState::ABORTED) {
    in.target_failed = sent_target_;  // the MetricPlanner gave up on it (once per sent goal)
    abort_reported_ = true;
  }
  const core::FollowerOutput out = follower_->update(in);
  applyTemporaryLink(out.temporary);
  publishUpcoming(out.upcoming, in.robot);
  const bool terminal = out.state == core::PlanState::kReached || out.state == core::PlanState::kFailed ||
                        out.state == core::PlanState::kCanceled;
  if (terminal || !out.has_target) {
    stopMetric();
  } else {
    sendTarget(out);
  }
  std::lock_guard<std::mutex> lock(mutex_);
  if (plan_failed) {
    published_terminal_seq_ = status_.goal_seq;
    return;
  }
  status_.header.stamp = ros::Time::now();
  status_.state = toMsgState(out.state);
  status_.reason = out.reason;
  status_.target_id = out.has_target ? out.target_id : 0;
  status_.target_pose.x = out.target_pose.x;
  status_.target_pose.y = out.target_pose.y;
  status_.target_pose.theta = out.target_pose.theta;
  status_.upcoming_ids.clear();
  for (const core::PathNode& n : out.upcoming) status_.upcoming_ids.push_back(n.id);
  status_.last_reached_index = static_cast<int32_t>(follower_->lastReachedIndex());
  auto goal = in.local_poses.find(status_.goal_id);
  status_.distance_to_goal = goal != in.local_poses.end() && in.robot.isFinite()
                                 ? core::translationDistance(goal->second, in.robot) : std::nan("");
  if (terminal) published_terminal_seq_ = status_.goal_seq;
  status_pub_.publish(status_);
}

void TopologicalPlannerNodelet::applyTemporaryLink(const core::TemporaryLinkChange& change) {
  TemporaryLink srv;
  if (change.remove) {
    srv.request.from_id = change.remove_from;
    srv.request.to_id = change.remove_to;
    srv.request.remove = true;
    if (!temporary_link_client_.call(srv) || srv.response.status != 0) {
      NODELET_DEBUG("splam_mm/TopologicalPlanner: temporary link not removed: %s", srv.response.message.c_str());
    }
  }
  if (change.add) {
    srv.request.from_id = change.link.from;
    srv.request.to_id = change.link.to;
    srv.request.remove = false;
    if (!temporary_link_client_.call(srv) || srv.response.status != 0) {
      NODELET_WARN_THROTTLE(10.0, "splam_mm/TopologicalPlanner: temporary link not added: %s",
                            srv.response.message.c_str());
    }
  }
}

void TopologicalPlannerNodelet::sendTarget(const core::FollowerOutput& out) {
  const geometry_msgs::PoseStamped target = poseStamped(out.target_pose, map_frame_, ros::Time::now());
  target_pub_.publish(target);
  if (!move_base_) return;
  if (!move_base_->isServerConnected()) {
    NODELET_WARN_THROTTLE(10.0, "splam_mm/TopologicalPlanner: no move_base action server (MetricPlanner) yet");
    return;
  }
  const actionlib::SimpleClientGoalState gs = move_base_->getState();
  const bool running = metric_active_ && (gs == actionlib::SimpleClientGoalState::ACTIVE ||
                                          gs == actionlib::SimpleClientGoalState::PENDING ||
                                          gs == actionlib::SimpleClientGoalState::SUCCEEDED);
  if (running && !out.target_changed && sent_target_ == out.target_id) return;
  move_base_msgs::MoveBaseGoal goal;
  goal.target_pose = target;
  move_base_->sendGoal(goal);
  metric_active_ = true;
  abort_reported_ = false;
  sent_target_ = out.target_id;
}

void TopologicalPlannerNodelet::stopMetric() {
  if (move_base_ && metric_active_) move_base_->cancelGoal();
  metric_active_ = false;
  sent_target_ = core::kNoNode;
}

bool TopologicalPlannerNodelet::robotPose(core::Pose2D* pose) {
  try {
    *pose = bridge::fromTransform(tf_buffer_->lookupTransform(map_frame_, base_frame_, ros::Time(0)).transform);
    return pose->isFinite();
  } catch (const tf2::TransformException& e) {
    NODELET_WARN_THROTTLE(10.0, "splam_mm/TopologicalPlanner: no robot pose (%s)", e.what());
    return false;
  }
}

void TopologicalPlannerNodelet::publishPath(const core::TopologicalPath& path) {
  nav_msgs::Path msg;
  PlannedPath ids;
  msg.header.stamp = ids.header.stamp = ros::Time::now();
  msg.header.frame_id = ids.header.frame_id = map_frame_;
  for (size_t i = 0; i < path.ids.size(); ++i) {
    msg.poses.push_back(poseStamped(path.poses[i], map_frame_, msg.header.stamp));
    ids.ids.push_back(path.ids[i]);
    geometry_msgs::Pose2D p;
    p.x = path.poses[i].x;
    p.y = path.poses[i].y;
    p.theta = path.poses[i].theta;
    ids.poses.push_back(p);
  }
  path_pub_.publish(msg);
  planned_pub_.publish(ids);
}

void TopologicalPlannerNodelet::publishUpcoming(const std::vector<core::PathNode>& upcoming, const core::Pose2D& robot) {
  PlannedPath msg;
  msg.header.stamp = ros::Time::now();
  msg.header.frame_id = map_frame_;
  msg.robot.x = robot.x;
  msg.robot.y = robot.y;
  msg.robot.theta = robot.theta;
  for (const core::PathNode& n : upcoming) {
    msg.ids.push_back(n.id);
    geometry_msgs::Pose2D p;
    p.x = n.pose.x;
    p.y = n.pose.y;
    p.theta = n.pose.theta;
    msg.poses.push_back(p);
  }
  upcoming_pub_.publish(msg);
}

}  // namespace nodelets
}  // namespace splam_mm

PLUGINLIB_EXPORT_CLASS(splam_mm::nodelets::TopologicalPlannerNodelet, nodelet::Nodelet)
