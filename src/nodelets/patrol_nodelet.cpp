// splam_mm/Patrol (issue 7, DESIGN.md §1 "Patrol"): thin adapter of the core PatrolSequencer.
// Waypoints (node ids or labels) by service (set_waypoints / get_waypoints; optionally persisted in
// the ~waypoints parameter, read at start-up), sent one by one to the TopologicalPlanner's set_goal;
// after REACHED or FAILED (or CANCELED, counted as a failure) the next, after the last the first.
// set_waypoints checks every waypoint against the Slam nodelet's global map (get_map, WM + LTM)
// and refuses an unknown id or label before anything changes; a new list resets the counters;
// start: false stops the patrol and cancels the planner's goal (cancel_goal); an empty list with
// start: false only stops. label_waypoint labels the robot's current node (the Slam nodelet's
// label_current_node) and appends it, so a user can teleoperate once and then patrol; its replies,
// errors included, carry the true waypoint count (node_id 0 when nothing was labeled).
// Out: `patrol_status` (PatrolStatus, latched).
// Parameters: ~waypoints (list of ids or labels; not checked: the map may not be loaded yet),
// ~autostart (false), ~dwell_time (1 s at each waypoint), ~retry_delay (2 s after a refused goal).
// Threading: the `status` callback only records terminal states; one worker thread sends the goals
// (set_goal waits for the planner); the service callbacks take the lock for short updates and call
// get_map / cancel_goal / label_current_node without it. The services are served by this
// nodelet's own spinner thread, never by the manager's pool: a pool thread waiting for
// label_current_node or get_map could hold the very thread the Slam nodelet's queue needs.
#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <map>
#include <mutex>

#include <nodelet/nodelet.h>
#include <pluginlib/class_list_macros.hpp>

#include <splam_mm/CancelGoal.h>
#include <splam_mm/GetMap.h>
#include <splam_mm/GetWaypoints.h>
#include <splam_mm/LabelNode.h>
#include <splam_mm/LabelWaypoint.h>
#include <splam_mm/PatrolStatus.h>
#include <splam_mm/PlannerStatus.h>
#include <splam_mm/SetGoal.h>
#include <splam_mm/SetWaypoints.h>

#include "splam_mm/bridge/graph_conversions.h"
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
    cancel_goal_ = nh.serviceClient<CancelGoal>("cancel_goal");
    get_map_ = nh.serviceClient<GetMap>("get_map");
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
        const uint64_t generation = generation_;
        lock.unlock();
        sendGoal(w, generation);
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

  /** Sends `w` (the current waypoint of list `generation`) to the planner. */
  void sendGoal(const core::PatrolWaypoint& w, uint64_t generation) {
    SetGoal srv;
    srv.request.id = w.id;
    srv.request.label = w.label;
    const bool called = set_goal_.call(srv);
    const bool accepted = called && srv.response.status == 0;
    std::unique_lock<std::mutex> lock(mutex_);
    if (generation != generation_ || !patrol_.active()) {
      // set_waypoints replaced the list or stopped the patrol while set_goal was planning: a goal
      // accepted for a stopped patrol is canceled (a new list's first waypoint replaces it anyway)
      const bool orphan = accepted && !patrol_.active();
      lock.unlock();
      if (orphan) cancelPlannerGoal();
      return;
    }
    if (accepted) {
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

  /** Cancels the planner's goal; returns what happened, for a service reply. */
  std::string cancelPlannerGoal() {
    CancelGoal srv;
    if (!cancel_goal_.call(srv)) return "cancel_goal (TopologicalPlanner) did not answer";
    return srv.response.status == 0 ? "planner goal canceled" : "planner: " + srv.response.message;
  }

  /** Every waypoint must name a node of the global map (WM + LTM). */
  core::Status checkExist(const std::vector<core::PatrolWaypoint>& waypoints) {
    GetMap srv;
    srv.request.global_map = true;
    srv.request.optimized = false;
    if (!get_map_.call(srv)) {
      return core::Status(core::StatusCode::kInternal, "cannot check the waypoints: get_map (Slam nodelet) did not answer");
    }
    if (srv.response.status != 0) {
      return core::Status(core::StatusCode::kInternal, "cannot check the waypoints: get_map: " + srv.response.message);
    }
    return core::checkWaypoints(waypoints, bridge::fromMsg(srv.response.graph));
  }

  /** set_waypoints' changes, once the list is known to be valid (or empty with start false: stop
   *  only). Returns whether the patrol was active before. */
  bool apply(const std::vector<core::PatrolWaypoint>& waypoints, const SetWaypoints::Request& req) {
    std::vector<std::string> stored;
    for (const core::PatrolWaypoint& w : waypoints) stored.push_back(w.toString());
    std::lock_guard<std::mutex> lock(mutex_);
    const bool was_active = patrol_.active();
    if (!waypoints.empty()) {
      patrol_.setWaypoints(waypoints);  // checked by the caller: cannot fail
      last_result_.clear();
      if (req.persist) pnh_.setParam("waypoints", stored);
    }
    if (req.start) patrol_.start();
    else patrol_.stop();
    goal_seq_ = 0;  // the goal in flight (if any) is replaced by the first waypoint, or canceled
    ++generation_;
    status_dirty_ = true;
    worker_.notify();
    return was_active;
  }

  bool setWaypoints(SetWaypoints::Request& req, SetWaypoints::Response& res) {
    std::vector<core::PatrolWaypoint> waypoints;
    for (const Waypoint& m : req.waypoints) {
      core::PatrolWaypoint w;
      w.id = m.id;
      w.label = m.label;
      waypoints.push_back(w);
    }
    core::Status s;
    if (waypoints.empty() && req.start) s = core::Status(core::StatusCode::kInvalidArgument, "the waypoint list is empty");
    if (s.ok() && !waypoints.empty()) s = checkExist(waypoints);
    if (!s.ok()) {
      res.status = static_cast<int32_t>(s.code());
      res.message = s.message() + "; the patrol is unchanged";
      NODELET_WARN("splam_mm/Patrol: set_waypoints refused: %s", res.message.c_str());
      return true;
    }
    const bool was_active = apply(waypoints, req);
    size_t count = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      count = patrol_.waypoints().size();
    }
    res.status = 0;
    res.message = std::to_string(count) + " waypoints" + (waypoints.empty() ? " kept" : "") +
                  (req.start ? ", patrolling" : ", not patrolling");
    if (!req.start && was_active) res.message += "; " + cancelPlannerGoal();
    return true;
  }

  bool getWaypoints(GetWaypoints::Request&, GetWaypoints::Response& res) {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const core::PatrolWaypoint& w : patrol_.waypoints()) res.waypoints.push_back(toMsg(w));
    res.active = patrol_.active();
    return true;
  }

  int32_t waypointCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int32_t>(patrol_.waypoints().size());
  }

  /** Every reply carries the true state: node_id is the node labeled (0 when none was) and
   *  waypoint_count the number of waypoints after the call. */
  bool labelWaypoint(LabelWaypoint::Request& req, LabelWaypoint::Response& res) {
    res.node_id = 0;
    res.waypoint_count = waypointCount();
    if (req.label.empty()) {
      res.status = static_cast<int32_t>(core::StatusCode::kInvalidArgument);
      res.message = "a waypoint label cannot be empty";
      return true;
    }
    LabelNode srv;
    srv.request.label = req.label;
    if (!label_.call(srv)) {
      res.status = static_cast<int32_t>(core::StatusCode::kInternal);
      res.message = "label_current_node (Slam nodelet) did not answer";
      return true;
    }
    res.status = srv.response.status;
    res.message = srv.response.message;
    std::lock_guard<std::mutex> lock(mutex_);
    if (srv.response.status == 0) {
      core::PatrolWaypoint w;
      w.label = req.label;
      patrol_.append(w);
      res.node_id = srv.response.node_id;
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
  uint64_t generation_ = 0;  // + 1 with each set_waypoints that changes the list or the state
  std::map<uint32_t, PlannerStatus> ended_;
  std::string last_result_;
  bool status_dirty_ = false;
  WorkerThread worker_{mutex_};
  ros::Publisher status_pub_;
  ros::ServiceClient set_goal_, label_, cancel_goal_, get_map_;
  ros::Subscriber planner_sub_;
  ros::CallbackQueue service_queue_;
  std::unique_ptr<ros::AsyncSpinner> service_spinner_;
  ros::ServiceServer set_srv_, get_srv_, label_srv_;
};

}  // namespace nodelets
}  // namespace splam_mm

PLUGINLIB_EXPORT_CLASS(splam_mm::nodelets::PatrolNodelet, nodelet::Nodelet)
