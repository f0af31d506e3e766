// Path follower of the topological planner (issue 7, DESIGN.md §1 "Planning on top"): a pure state
// machine the TPP nodelet steps once per SLAM iteration with the local map. It decides
//  - the MPP target: the farthest path node after the last reached node such that it and every
//    path node between them are in the local map (the grid covers them); the last reached node
//    itself may still be in LTM;
//    when the node after the last reached one is not in the local map, that next node at its
//    planned pose (the robot moves on while it comes back from LTM);
//  - the upcoming nodes for Heuristic 2: from the last reached node to the farthest path node within
//    R of the robot (contiguous, stops at the first one beyond R);
//  - the temporary link: between the current node and the closest path node when no real link
//    (anything but kTemporary) ties the current node to a path node; removed when a real link
//    appears, when the path ends (reached, failed, canceled) or when it moves to another node;
//  - re-targeting: after F iterations without progress (the last reached node did not advance and
//    the distance to the target did not shrink by progress_distance), or at once when the metrical
//    planner reports that it gave up on the target (FollowerInput::target_failed), the target is
//    marked unreachable and the next farthest upcoming node (within R) in the local map is tried;
//    with none left the path fails. Marks are forgotten when the last reached node advances;
//  - success: the robot within D of the goal node.
// "Last reached node" = the path node nearest the robot among those from the last reached one to
// the farthest within R (or among all the remaining ones when the last reached node is farther than
// R from the robot), or the farthest of them within D / 2 of the robot (nodes of several passes at
// one place); it never moves backwards.
#pragma once

#include <map>
#include <set>
#include <string>
#include <vector>

#include "splam_mm/core/common/status.h"
#include "splam_mm/core/memory/link.h"
#include "splam_mm/core/memory/policies.h"

namespace splam_mm {
namespace core {

struct PathFollowerConfig {
  /** D (`planner/goal_radius`, m). */
  double goal_radius = 0.5;
  /** F (`planner/stuck_iterations`). */
  int stuck_iterations = 10;
  /** R (`proximity/radius`, m): upcoming nodes are those within R of the robot. */
  double radius = 4.0;
  /** `planner/progress_distance` (m): a shrink of the distance to the target counted as progress. */
  double progress_distance = 0.1;
  /** `planner/temporary_link_variance` (m^2 and rad^2): the temporary link's information is 1/this. */
  double temporary_link_variance = 1.0;
  Status validate() const;
};

enum class PlanState { kIdle, kAccepted, kExecuting, kReached, kFailed, kCanceled };
const char* planStateName(PlanState state);

/** The local map as the follower needs it, in the map frame of the robot pose. */
struct FollowerInput {
  Pose2D robot;                        // robot pose (map frame)
  NodeId current_node = kNoNode;       // the newest node (where a temporary link starts)
  std::map<NodeId, Pose2D> local_poses;  // optimized poses of the local-map nodes
  std::vector<Link> local_links;       // local-map links, each once
  NodeId target_failed = kNoNode;      // the metrical planner gave up on this target (last sent)
};

struct TemporaryLinkChange {
  bool remove = false;      // remove the link (remove_from, remove_to)
  NodeId remove_from = kNoNode, remove_to = kNoNode;
  bool add = false;         // add `link` (type kTemporary)
  Link link;
};

struct FollowerOutput {
  PlanState state = PlanState::kIdle;
  std::string reason;                // why it failed, or why this step has no target
  bool has_target = false;           // false: MPP must stop (zero velocity)
  NodeId target_id = kNoNode;
  Pose2D target_pose;                // local-map pose if known, else the planned one
  bool target_changed = false;       // new target id or its pose moved (re-send to MPP)
  std::vector<PathNode> upcoming;    // Heuristic 2 (Memory::setPlannedPath with `robot`)
  TemporaryLinkChange temporary;
};

class PathFollower {
 public:
  explicit PathFollower(const PathFollowerConfig& config = {});

  /** A new path (ids and poses from TopologicalPlanner). kInvalidArgument for an empty or
   *  inconsistent path (state stays as it was); otherwise the state becomes kAccepted. */
  Status setPath(const std::vector<NodeId>& ids, const std::vector<Pose2D>& poses);
  /** One iteration. A non-finite robot pose counts as an iteration without progress and gives no
   *  target. After a terminal state, returns it again (with the removal of the temporary link once). */
  FollowerOutput update(const FollowerInput& in);
  /** Cancels the path: kCanceled (the next update removes the temporary link). */
  void cancel();

  PlanState state() const { return state_; }
  const std::string& reason() const { return reason_; }
  size_t lastReachedIndex() const { return reached_; }
  int stuckCount() const { return stuck_; }

 private:
  Pose2D poseOf(size_t i, const FollowerInput& in) const;
  bool inLocalMap(size_t i, const FollowerInput& in) const;
  size_t farthestWithinRadius(const FollowerInput& in) const;
  void advanceReached(const FollowerInput& in, size_t window_end);
  bool chooseTarget(const FollowerInput& in, size_t window_end, FollowerOutput* out);
  void updateProgress(const FollowerInput& in, bool advanced, FollowerOutput* out);
  TemporaryLinkChange temporaryLink(const FollowerInput& in, size_t window_end);
  TemporaryLinkChange removeTemporary();
  FollowerOutput finish(PlanState state, const std::string& reason);

  PathFollowerConfig config_;
  std::vector<NodeId> ids_;
  std::vector<Pose2D> poses_;
  PlanState state_ = PlanState::kIdle;
  std::string reason_;
  size_t reached_ = 0;
  size_t target_ = 0;
  bool has_target_ = false;
  Pose2D sent_target_pose_;
  double best_distance_ = 0.0;
  int stuck_ = 0;
  std::set<size_t> unreachable_;
  bool has_temporary_ = false;
  NodeId temporary_from_ = kNoNode, temporary_to_ = kNoNode;
};

}  // namespace core
}  // namespace splam_mm
