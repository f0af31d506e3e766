// splam_mm/Patrol (issue 7, DESIGN.md §1 "Patrol"): thin adapter of the core PatrolSequencer.
// Waypoints (node ids or labels) by service (set_waypoints / get_waypoints; optionally persisted in
// the ~waypoints parameter, read at start-up), sent one by one to the TopologicalPlanner's set_goal;
// after REACHED or FAILED (or CANCELED, counted as a failure) the next, after the last the first.
// label_waypoint labels the robot's current node (the Slam nodelet's label_current_node) and
// appends it, so a user can teleoperate once and then patrol. Out: `patrol_status` (PatrolStatus).
// Parameters: ~waypoints (list of ids or labels), ~autostart (false), ~dwell_time (1 s at each
// waypoint), ~retry_delay (2 s after a refused goal).
// Threading: the `status` callback only records terminal states; one worker thread sends the goals
// (set_goal waits for the planner); the service callbacks take the lock for short updates, and
// label_waypoint calls label_current_node (which waits at most for one SLAM iteration). The
// services are served by this nodelet's own spinner thread, never by the manager's pool: a pool
// thread waiting for label_current_node could hold the very thread the Slam nodelet's queue needs.
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <map>
#include <mutex>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <splam_mm/GetWaypoints.h>
#include <splam_mm/LabelNode.h>
#include <splam_mm/LabelWaypoint.h>
#include <splam_mm/PatrolStatus.h>
#include <splam_mm/PlannerStatus.h>
#include <splam_mm/SetGoal.h>
#include <splam_mm/SetWaypoints.h>

#include "splam_mm/bridge/planning_params.h"
#include "splam_mm/core/planning/patrol.h"
#include "worker_thread.h"

namespace splam_mm {
namespace nodelets {
namespace {

Waypoint toMsg(const core::PatrolWaypoint& w) {
  Waypoint m;
  m.id = w.id;
  m.label = w.id != core::kNoNode ? "" : w.label;
  return m;
}

}  // namespace

class PatrolNodelet : public nodelet::Nodelet {
 public:
  ~PatrolNodelet() override {
    if (service_spinner_) service_spinner_->stop();
    worker_.stop();
  }

 private:
  void onInit() override {
    ros::NodeHandle& nh = getNodeHandle();
    pnh_ = getPrivateNodeHandle();
    bridge::PatrolNodeletParams p;
    bridge::readPatrolNodeletParams(bridge::RosParamSource(pnh_), &p);
    retry_delay_ = p.retry_delay;
    dwell_time_ = p.dwell_time;
    std::vector<core::PatrolWaypoint> waypoints;
    for (const std::string& s : p.waypoints) {
      core::PatrolWaypoint w;
      if (core::parseWaypoint(s, &w).ok()) waypoints.push_back(w);
      else NODELET_WARN("splam_mm/Patrol: ~waypoints: empty entry skipped");
    }
    if (!waypoints.empty()) patrol_.setWaypoints(waypoints);
    if (p.autostart && !patrol_.start().ok()) {
      NODELET_WARN("splam_mm/Patrol: ~autostart without waypoints: waiting for set_waypoints");
    }
    status_pub_ = nh.advertise<PatrolStatus>("patrol_status", 10, true);
    set_goal_ = nh.serviceClient<SetGoal>("set_goal");
    label_ = nh.serviceClient<LabelNode>("label_current_node");
    planner_sub_ = nh.subscribe("status", 20, &PatrolNodelet::onPlannerStatus, this);
    ros::NodeHandle service_nh(nh);
    service_nh.setCallbackQueue(&service_queue_);
    set_srv_ = service_nh.advertiseService("set_waypoints", &PatrolNodelet::setWaypoints, this);
    get_srv_ = service_nh.advertiseService("get_waypoints", &PatrolNodelet::getWaypoints, this);
    label_srv_ = service_nh.advertiseService("label_waypoint", &PatrolNodelet::labelWaypoint, this);
    service_spinner_.reset(new ros::AsyncSpinner(1, &service_queue_));
    service_spinner_->start();
    worker_.start([this] { work(); });
    publishStatus();
  }

  void onPlannerStatus(const PlannerStatus::ConstPtr& msg) {
    const bool terminal = msg->state == PlannerStatus::REACHED || msg->state == PlannerStatus::FAILED ||
                          msg->state == PlannerStatus::CANCELED;
    if (!terminal) return;
    std::lock_guard<std::mutex> lock(mutex_);
    ended_[msg->goal_seq] = *msg;
    while (ended_.size() > 50) ended_.erase(ended_.begin());
    worker_.notify();
  }

  void work() {
    while (!worker_.stopping()) {
      std::unique_lock<std::mutex> lock(mutex_);
      worker_.cv().wait_for(lock, std::chrono::milliseconds(200));
      if (worker_.stopping()) return;
      if (status_dirty_) {
        status_dirty_ = false;
        lock.unlock();
        publishStatus();
        continue;
      }
      if (!patrol_.active()) continue;
      if (goal_seq_ == 0) {
        const core::PatrolWaypoint w = patrol_.current();
        lock.unlock();
        sendGoal(w);
        continue;
      }
      auto it = ended_.find(goal_seq_);
      if (it == ended_.end()) continue;
      const bool reached = it->second.state == PlannerStatus::REACHED;
      last_result_ = reached ? "reached" : "failed: " + it->second.reason;
      NODELET_INFO("splam_mm/Patrol: waypoint %s %s", patrol_.current().toString().c_str(), last_result_.c_str());
      patrol_.onResult(reached);
      goal_seq_ = 0;
      lock.unlock();
      publishStatus();
      if (dwell_time_ > 0.0) ros::Duration(dwell_time_).sleep();  // at the waypoint
    }
  }

  void sendGoal(const core::PatrolWaypoint& w) {
    SetGoal srv;
    srv.request.id = w.id;
    srv.request.label = w.label;
    const bool called = set_goal_.call(srv);
    std::unique_lock<std::mutex> lock(mutex_);
    if (!patrol_.active()) return;
    if (called && srv.response.status == 0) {
      goal_seq_ = srv.response.planner.goal_seq;
      lock.unlock();
      publishStatus();
      return;
    }
    last_result_ = "failed: " + (called ? srv.response.message : std::string("set_goal did not answer"));
    NODELET_WARN("splam_mm/Patrol: waypoint %s %s", w.toString().c_str(), last_result_.c_str());
    if (called) patrol_.onResult(false);  // a planner that is not there yet is not a failed waypoint
    lock.unlock();
    publishStatus();
    ros::Duration(retry_delay_).sleep();
  }

  bool setWaypoints(SetWaypoints::Request& req, SetWaypoints::Response& res) {
    std::vector<core::PatrolWaypoint> waypoints;
    std::vector<std::string> stored;
    for (const Waypoint& m : req.waypoints) {
      core::PatrolWaypoint w;
      w.id = m.id;
      w.label = m.label;
      waypoints.push_back(w);
      stored.push_back(w.toString());
    }
    std::lock_guard<std::mutex> lock(mutex_);
    core::Status s = patrol_.setWaypoints(waypoints);
    if (s.ok() && req.start) s = patrol_.start();
    if (s.ok() && !req.start) patrol_.stop();
    if (s.ok() && req.persist) pnh_.setParam("waypoints", stored);
    goal_seq_ = 0;  // the goal in flight (if any) is replaced by the first waypoint
    res.status = s.ok() ? 0 : static_cast<int32_t>(s.code());
    res.message = s.ok() ? std::to_string(waypoints.size()) + " waypoints" + (req.start ? ", patrolling" : "") : s.message();
    worker_.notify();
    status_dirty_ = true;
    return true;
  }

  bool getWaypoints(GetWaypoints::Request&, GetWaypoints::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const core::PatrolWaypoint& w : patrol_.waypoints()) res.waypoints.push_back(toMsg(w));
    res.active = patrol_.active();
    return true;
  }

  bool labelWaypoint(LabelWaypoint::Request& req, LabelWaypoint::Response& res) {
    LabelNode srv;
    srv.request.label = req.label;
    if (req.label.empty()) return res.status = 1, res.message = "a waypoint label cannot be empty", true;
    if (!label_.call(srv)) return res.status = 1, res.message = "label_current_node (Slam nodelet) did not answer", true;
    res.status = srv.response.status;
    res.message = srv.response.message;
    res.node_id = srv.response.node_id;
    std::lock_guard<std::mutex> lock(mutex_);
    if (srv.response.status == 0) {
      core::PatrolWaypoint w;
      w.label = req.label;
      patrol_.append(w);
    }
    res.waypoint_count = static_cast<int32_t>(patrol_.waypoints().size());
    return true;
  }

  void publishStatus() {
    PatrolStatus st;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      st.header.stamp = ros::Time::now();
      st.active = patrol_.active();
      st.cycles = patrol_.counters().cycles;
      st.successes = patrol_.counters().successes;
      st.failures = patrol_.counters().failures;
      st.current_index = patrol_.currentIndex();
      if (st.current_index >= 0) st.current = toMsg(patrol_.current());
      st.last_result = last_result_;
    }
    status_pub_.publish(st);
  }

  ros::NodeHandle pnh_;
  double retry_delay_ = 0.0;  // s (ROS time) after a refused goal (bridge::PatrolNodeletParams)
  double dwell_time_ = 0.0;   // s (ROS time) spent at a waypoint before the next
  std::mutex mutex_;
  core::PatrolSequencer patrol_;
  uint32_t goal_seq_ = 0;  // planner goal in flight (0: none)
  std::map<uint32_t, PlannerStatus> ended_;
  std::string last_result_;
  bool status_dirty_ = false;
  WorkerThread worker_{mutex_};
  ros::Publisher status_pub_;
  ros::ServiceClient set_goal_, label_;
  ros::Subscriber planner_sub_;
  ros::CallbackQueue service_queue_;
  std::unique_ptr<ros::AsyncSpinner> service_spinner_;
  ros::ServiceServer set_srv_, get_srv_, label_srv_;
};

}  // namespace nodelets
}  // namespace splam_mm

PLUGINLIB_EXPORT_CLASS(splam_mm::nodelets::PatrolNodelet, nodelet::Nodelet)
