// Planning hooks of splam_mm/Slam (issue 7): the topological planner's upcoming path nodes
// (Heuristic 2: the engine immunizes those within R and retrieves the missing ones, at most M per
// iteration) and its temporary link. The global map for the planner is the existing get_map service.
// Threading: onUpcoming (manager pool) only stores the list; the worker applies it before its next
// iteration (applyPlannedPath, engine lock held); the temporary_link service takes the engine lock.
#include <cmath>

#include "slam_nodelet.h"

namespace splam_mm {
namespace nodelets {

void SlamNodelet::setupPlanning(ros::NodeHandle& nh) {
  upcoming_sub_ = nh.subscribe("upcoming_nodes", 2, &SlamNodelet::onUpcoming, this);
  temporary_link_srv_ = nh.advertiseService("temporary_link", &SlamNodelet::temporaryLink, this);
}

void SlamNodelet::onUpcoming(const PlannedPath::ConstPtr& msg) {
  if (msg->ids.size() != msg->poses.size()) {
    NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: upcoming_nodes with %zu ids and %zu poses ignored",
                          msg->ids.size(), msg->poses.size());
    return;
  }
  std::vector<core::PathNode> upcoming;
  for (size_t i = 0; i < msg->ids.size(); ++i) {
    core::PathNode n;
    n.id = msg->ids[i];
    n.pose = core::Pose2D(msg->poses[i].x, msg->poses[i].y, msg->poses[i].theta);
    if (n.id <= 0 || !n.pose.isFinite()) {
      NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: upcoming node %zu (id %ld) has a bad id or pose: skipped", i,
                            static_cast<long>(n.id));
      continue;
    }
    upcoming.push_back(n);
  }
  const core::Pose2D robot(msg->robot.x, msg->robot.y, msg->robot.theta);
  if (!robot.isFinite() && !upcoming.empty()) {
    NODELET_WARN_THROTTLE(5.0, "splam_mm/Slam: upcoming_nodes with a non-finite robot pose ignored");
    return;
  }
  std::lock_guard<std::mutex> lock(upcoming_mutex_);
  upcoming_ = std::move(upcoming);
  upcoming_robot_ = robot.isFinite() ? robot : core::Pose2D();
  upcoming_pending_ = true;
}

void SlamNodelet::applyPlannedPath() {
  std::lock_guard<std::mutex> lock(upcoming_mutex_);
  if (!upcoming_pending_) return;
  upcoming_pending_ = false;
  engine_->setPlannedPath(upcoming_, upcoming_robot_);
}

bool SlamNodelet::temporaryLink(TemporaryLink::Request& req, TemporaryLink::Response& res) {
  std::lock_guard<std::mutex> lock(engine_mutex_);
  if (!engine_) return res.status = 1, res.message = "the SLAM engine is not running", true;
  if (req.remove) {
    const bool removed = engine_->removeTemporaryLink(req.from_id, req.to_id);
    res.status = removed ? 0 : static_cast<int32_t>(core::StatusCode::kNotFound);
    res.message = removed ? "temporary link removed" : "no temporary link between these nodes";
    return true;
  }
  const core::Status s = engine_->addTemporaryLink(req.from_id, req.to_id);
  res.status = s.ok() ? 0 : static_cast<int32_t>(s.code());
  res.message = s.ok() ? "temporary link added" : s.message();
  return true;
}

}  // namespace nodelets
}  // namespace splam_mm
