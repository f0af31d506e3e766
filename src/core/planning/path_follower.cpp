#include "splam_mm/core/planning/path_follower.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace splam_mm {
namespace core {

Status PathFollowerConfig::validate() const {
  if (!(goal_radius > 0.0 && std::isfinite(goal_radius))) {
    return Status(StatusCode::kInvalidArgument, "planner/goal_radius must be > 0");
  }
  if (stuck_iterations < 1) return Status(StatusCode::kInvalidArgument, "planner/stuck_iterations must be >= 1");
  if (!(radius > 0.0 && std::isfinite(radius))) {
    return Status(StatusCode::kInvalidArgument, "proximity/radius must be > 0");
  }
  if (!(progress_distance >= 0.0 && std::isfinite(progress_distance))) {
    return Status(StatusCode::kInvalidArgument, "planner/progress_distance must be >= 0");
  }
  if (!(temporary_link_variance > 0.0 && std::isfinite(temporary_link_variance))) {
    return Status(StatusCode::kInvalidArgument, "planner/temporary_link_variance must be > 0");
  }
  return Status::Ok();
}

const char* planStateName(PlanState state) {
  switch (state) {
    case PlanState::kIdle: return "idle";
    case PlanState::kAccepted: return "accepted";
    case PlanState::kExecuting: return "executing";
    case PlanState::kReached: return "reached";
    case PlanState::kFailed: return "failed";
    case PlanState::kCanceled: return "canceled";
  }
  return "unknown";
}

PathFollower::PathFollower(const PathFollowerConfig& config) : config_(config) {}

Status PathFollower::setPath(const std::vector<NodeId>& ids, const std::vector<Pose2D>& poses) {
  Status st = config_.validate();
  if (!st.ok()) return st;
  if (ids.empty() || ids.size() != poses.size()) {
    return Status(StatusCode::kInvalidArgument, "a path needs as many poses as node ids, at least one");
  }
  for (size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] == kNoNode || !poses[i].isFinite()) {
      return Status(StatusCode::kInvalidArgument, "path node " + std::to_string(i) + " has no id or a non-finite pose");
    }
  }
  ids_ = ids;
  poses_ = poses;
  state_ = PlanState::kAccepted;
  reason_.clear();
  reached_ = target_ = 0;
  has_target_ = false;
  best_distance_ = 0.0;
  stuck_ = 0;
  unreachable_.clear();
  return Status::Ok();  // a temporary link of a previous path stays known until the next update
}

void PathFollower::cancel() {
  if (state_ == PlanState::kAccepted || state_ == PlanState::kExecuting) {
    state_ = PlanState::kCanceled;
    reason_ = "canceled";
    has_target_ = false;
  }
}

Pose2D PathFollower::poseOf(size_t i, const FollowerInput& in) const {
  auto it = in.local_poses.find(ids_[i]);
  return it != in.local_poses.end() && it->second.isFinite() ? it->second : poses_[i];
}

bool PathFollower::inLocalMap(size_t i, const FollowerInput& in) const {
  return in.local_poses.count(ids_[i]) > 0;
}

size_t PathFollower::farthestWithinRadius(const FollowerInput& in) const {
  size_t end = reached_;
  while (end + 1 < ids_.size() && translationDistance(poseOf(end + 1, in), in.robot) <= config_.radius) ++end;
  return end;
}

void PathFollower::advanceReached(const FollowerInput& in, size_t window_end) {
  size_t best = reached_;
  double best_d = translationDistance(poseOf(reached_, in), in.robot);
  // Lost track of the path (the last reached node beyond R, e.g. after a large correction): the
  // nearest of all the remaining path nodes.
  const size_t end = best_d > config_.radius ? ids_.size() - 1 : window_end;
  for (size_t i = reached_ + 1; i <= end; ++i) {
    const double d = translationDistance(poseOf(i, in), in.robot);
    // nearer, or where the robot is (within D / 2): a later node mapped at the same place (another
    // pass) counts as reached, else the metric planner, already there, would have nowhere to go
    if (d < best_d || d <= 0.5 * config_.goal_radius) {
      best_d = d;
      best = i;
    }
  }
  reached_ = best;
}

// False when every candidate is marked unreachable (the path fails).
bool PathFollower::chooseTarget(const FollowerInput& in, size_t window_end, FollowerOutput* out) {
  // The last reached node itself may be in LTM (reached at its planned pose): the robot does not
  // wait for it (standing still, the engine makes no node and retrieves nothing) but goes on.
  size_t last = reached_;
  while (last + 1 < ids_.size() && inLocalMap(last + 1, in)) ++last;
  // The next path node is not in the local map (still in LTM: Heuristic 2 brings it back): head for
  // its planned pose instead of the last reached node, where the robot would stand still and the
  // engine, making no node without motion, would retrieve nothing.
  if (last == reached_ && reached_ + 1 < ids_.size()) last = reached_ + 1;
  // Once a target was given up, the others tried are the upcoming nodes (within R).
  if (!unreachable_.empty()) last = std::min(last, std::max(window_end, reached_));
  const size_t first = last > reached_ ? reached_ + 1 : reached_;
  for (size_t j = last + 1; j-- > first;) {
    if (unreachable_.count(j)) continue;
    const Pose2D pose = poseOf(j, in);
    out->has_target = true;
    out->target_id = ids_[j];
    out->target_pose = pose;
    out->target_changed = !has_target_ || j != target_ || translationDistance(pose, sent_target_pose_) > 1e-3 ||
                          angleDistance(pose, sent_target_pose_) > 1e-3;
    if (!has_target_ || j != target_) best_distance_ = translationDistance(pose, in.robot);
    has_target_ = true;
    target_ = j;
    sent_target_pose_ = pose;
    return true;
  }
  return false;
}

void PathFollower::updateProgress(const FollowerInput& in, bool advanced, FollowerOutput* out) {
  if (!out->has_target) {
    ++stuck_;
    return;
  }
  const double d = translationDistance(out->target_pose, in.robot);
  if (advanced || d < best_distance_ - config_.progress_distance) {
    stuck_ = 0;
    best_distance_ = std::min(best_distance_, d);
    return;
  }
  ++stuck_;
}

TemporaryLinkChange PathFollower::removeTemporary() {
  TemporaryLinkChange c;
  if (!has_temporary_) return c;
  c.remove = true;
  c.remove_from = temporary_from_;
  c.remove_to = temporary_to_;
  has_temporary_ = false;
  return c;
}

TemporaryLinkChange PathFollower::temporaryLink(const FollowerInput& in, size_t window_end) {
  TemporaryLinkChange none;
  auto cur = in.local_poses.find(in.current_node);
  if (in.current_node == kNoNode || cur == in.local_poses.end()) return none;
  const std::set<NodeId> window(ids_.begin() + reached_, ids_.begin() + window_end + 1);
  bool tied = window.count(in.current_node) > 0;
  for (const Link& l : in.local_links) {
    if (tied) break;
    if (l.type == LinkType::kTemporary) continue;
    tied = (l.from == in.current_node && window.count(l.to)) || (l.to == in.current_node && window.count(l.from));
  }
  if (tied) return removeTemporary();
  size_t closest = ids_.size();
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = reached_; i <= window_end; ++i) {
    if (!inLocalMap(i, in)) continue;
    const double d = translationDistance(poseOf(i, in), cur->second);
    if (d < best) {
      best = d;
      closest = i;
    }
  }
  if (closest == ids_.size()) return none;
  if (has_temporary_ && temporary_from_ == in.current_node && temporary_to_ == ids_[closest]) return none;
  TemporaryLinkChange c = removeTemporary();
  c.add = true;
  c.link = Link(in.current_node, ids_[closest], LinkType::kTemporary, cur->second.inverse() * poseOf(closest, in),
                Eigen::Matrix3d::Identity() / config_.temporary_link_variance);
  has_temporary_ = true;
  temporary_from_ = in.current_node;
  temporary_to_ = ids_[closest];
  return c;
}

FollowerOutput PathFollower::finish(PlanState state, const std::string& reason) {
  state_ = state;
  reason_ = reason;
  has_target_ = false;
  FollowerOutput out;
  out.state = state;
  out.reason = reason;
  out.temporary = removeTemporary();
  return out;
}

FollowerOutput PathFollower::update(const FollowerInput& in) {
  if (state_ != PlanState::kAccepted && state_ != PlanState::kExecuting) return finish(state_, reason_);
  state_ = PlanState::kExecuting;
  FollowerOutput out;
  out.state = state_;
  const std::string why_stuck = " within planner/stuck_iterations (" + std::to_string(config_.stuck_iterations) + ")";
  if (!in.robot.isFinite()) {
    has_target_ = false;
    if (++stuck_ >= config_.stuck_iterations) return finish(PlanState::kFailed, "no finite robot pose" + why_stuck);
    out.reason = "the robot pose is not finite";
    return out;
  }
  if (translationDistance(poseOf(ids_.size() - 1, in), in.robot) <= config_.goal_radius) {
    return finish(PlanState::kReached, "");
  }
  const size_t before = reached_;
  advanceReached(in, farthestWithinRadius(in));
  const bool advanced = reached_ > before;
  if (advanced) unreachable_.clear();
  const size_t window_end = farthestWithinRadius(in);
  for (size_t i = reached_; i <= window_end; ++i) out.upcoming.push_back({ids_[i], poseOf(i, in)});
  const NodeId previous_target = has_target_ ? ids_[target_] : kNoNode;
  if (!chooseTarget(in, window_end, &out)) {
    return finish(PlanState::kFailed, "none of the upcoming path nodes could be reached");
  }
  updateProgress(in, advanced, &out);
  // The metrical planner gave up on this very target (it already tried its recoveries): no need
  // to wait F iterations.
  const bool mpp_failed = out.has_target && in.target_failed != kNoNode && in.target_failed == previous_target &&
                          out.target_id == previous_target;  // the same target (its pose may have moved)
  if (stuck_ >= config_.stuck_iterations || mpp_failed) {
    if (!out.has_target) return finish(PlanState::kFailed, out.reason + why_stuck);
    unreachable_.insert(target_);
    stuck_ = 0;
    out = FollowerOutput{PlanState::kExecuting, "", false, kNoNode, Pose2D(), false, out.upcoming, {}};
    if (!chooseTarget(in, window_end, &out)) {
      return finish(PlanState::kFailed, "none of the upcoming path nodes could be reached" + why_stuck);
    }
  }
  out.temporary = temporaryLink(in, window_end);
  return out;
}

}  // namespace core
}  // namespace splam_mm
