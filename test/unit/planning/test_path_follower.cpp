#include <gtest/gtest.h>

#include <cmath>

#include "splam_mm/core/planning/path_follower.h"

using namespace splam_mm::core;

namespace {

// A straight path of 11 nodes, ids 1..11 at x = 0..10 m (y = 0, facing +x).
std::vector<NodeId> pathIds() {
  std::vector<NodeId> ids;
  for (NodeId i = 1; i <= 11; ++i) ids.push_back(i);
  return ids;
}
std::vector<Pose2D> pathPoses() {
  std::vector<Pose2D> poses;
  for (int i = 0; i <= 10; ++i) poses.emplace_back(i, 0, 0);
  return poses;
}

PathFollowerConfig testConfig() {
  PathFollowerConfig c;  // D = 0.5, R = 4
  c.stuck_iterations = 3;
  return c;
}

// Local map: the path nodes `first..last` (ids) at their planned poses.
FollowerInput localMap(double robot_x, NodeId first, NodeId last) {
  FollowerInput in;
  in.robot = Pose2D(robot_x, 0, 0);
  for (NodeId id = first; id <= last; ++id) in.local_poses[id] = Pose2D(id - 1.0, 0, 0);
  return in;
}

std::vector<NodeId> ids(const std::vector<PathNode>& nodes) {
  std::vector<NodeId> out;
  for (const PathNode& n : nodes) out.push_back(n.id);
  return out;
}

}  // namespace

TEST(PathFollower, TargetIsTheFarthestContiguousLocalNodeAndUpcomingStopsAtR) {
  PathFollower f;  // F = 10: no re-targeting here
  ASSERT_TRUE(f.setPath(pathIds(), pathPoses()).ok());
  EXPECT_EQ(f.state(), PlanState::kAccepted);
  FollowerOutput out = f.update(localMap(0.0, 1, 7));
  EXPECT_EQ(out.state, PlanState::kExecuting);
  ASSERT_TRUE(out.has_target);
  EXPECT_EQ(out.target_id, 7);  // x = 6, beyond R but in the local map
  EXPECT_DOUBLE_EQ(out.target_pose.x, 6.0);
  EXPECT_TRUE(out.target_changed);
  EXPECT_EQ(ids(out.upcoming), (std::vector<NodeId>{1, 2, 3, 4, 5}));  // x <= 4
  // At x = 2.1 the last reached node is 3 (x = 2); upcoming 3..7 (x <= 6.1).
  out = f.update(localMap(2.1, 1, 9));
  EXPECT_EQ(f.lastReachedIndex(), 2u);
  EXPECT_EQ(ids(out.upcoming), (std::vector<NodeId>{3, 4, 5, 6, 7}));
  EXPECT_EQ(out.target_id, 9);
  // A hole in the local map (node 6 still in LTM): the target stops before it.
  FollowerInput in = localMap(2.1, 1, 9);
  in.local_poses.erase(6);
  out = f.update(in);
  EXPECT_EQ(out.target_id, 5);
  EXPECT_TRUE(out.target_changed);
  // The target's optimized pose moved: re-sent.
  in.local_poses[5] = Pose2D(4.0, 0.2, 0);
  out = f.update(in);
  EXPECT_EQ(out.target_id, 5);
  EXPECT_TRUE(out.target_changed);
  EXPECT_DOUBLE_EQ(out.target_pose.y, 0.2);
  out = f.update(in);
  EXPECT_FALSE(out.target_changed);
}

TEST(PathFollower, NextNodeNotInTheLocalMapIsTargetedAtItsPlannedPose) {
  PathFollower f;
  std::vector<Pose2D> planned = pathPoses();
  planned[1] = Pose2D(1.0, 0.3, 0.1);  // node 2 as planned (global map), not in the local map
  ASSERT_TRUE(f.setPath(pathIds(), planned).ok());
  const FollowerOutput out = f.update(localMap(0.0, 1, 1));  // only node 1 (the robot's) is local
  ASSERT_TRUE(out.has_target);
  EXPECT_EQ(out.target_id, 2);
  EXPECT_DOUBLE_EQ(out.target_pose.y, 0.3);
  EXPECT_EQ(out.state, PlanState::kExecuting);
}

TEST(PathFollower, LaterNodeAtTheRobotsPlaceCountsAsReached) {
  PathFollower f;
  std::vector<Pose2D> planned = pathPoses();
  planned[1] = Pose2D(0.15, 0.0, 0.0);  // node 2 mapped 0.15 m from node 1 (another pass)
  ASSERT_TRUE(f.setPath(pathIds(), planned).ok());
  FollowerInput in = localMap(0.0, 1, 11);
  in.local_poses[2] = planned[1];
  const FollowerOutput out = f.update(in);  // the robot exactly at node 1, node 2 within D / 2
  EXPECT_EQ(f.lastReachedIndex(), 1u);
  ASSERT_TRUE(out.has_target);
  EXPECT_NE(out.target_id, 2);
}

TEST(PathFollower, LastReachedNodeNotInTheLocalMapDoesNotStopTheRobot) {
  PathFollower f(testConfig());
  ASSERT_TRUE(f.setPath(pathIds(), pathPoses()).ok());
  FollowerOutput out = f.update(localMap(0.0, 2, 7));  // node 1 (the robot's) still in LTM
  EXPECT_EQ(out.state, PlanState::kExecuting);
  ASSERT_TRUE(out.has_target);
  EXPECT_EQ(out.target_id, 7);  // the farthest contiguous local node after it
  EXPECT_EQ(ids(out.upcoming), (std::vector<NodeId>{1, 2, 3, 4, 5}));  // node 1 to be retrieved
}

TEST(PathFollower, ReachedWithinD) {
  PathFollower f(testConfig());
  ASSERT_TRUE(f.setPath(pathIds(), pathPoses()).ok());
  EXPECT_EQ(f.update(localMap(9.4, 5, 11)).state, PlanState::kExecuting);  // 0.6 m from the goal
  FollowerOutput out = f.update(localMap(9.6, 5, 11));
  EXPECT_EQ(out.state, PlanState::kReached);
  EXPECT_FALSE(out.has_target);
  EXPECT_EQ(f.update(localMap(9.6, 5, 11)).state, PlanState::kReached);  // stays there
}

TEST(PathFollower, TemporaryLinkLifeCycle) {
  PathFollower f(testConfig());
  ASSERT_TRUE(f.setPath(pathIds(), pathPoses()).ok());
  FollowerInput in = localMap(0.2, 1, 11);
  in.current_node = 100;
  in.local_poses[100] = Pose2D(0.2, 0.3, 0);
  in.local_links.emplace_back(99, 100, LinkType::kNeighbor, Pose2D());
  // No real link ties node 100 to the path: temporary link to the closest path node, 1.
  FollowerOutput out = f.update(in);
  EXPECT_FALSE(out.temporary.remove);
  ASSERT_TRUE(out.temporary.add);
  EXPECT_EQ(out.temporary.link.from, 100);
  EXPECT_EQ(out.temporary.link.to, 1);
  EXPECT_EQ(out.temporary.link.type, LinkType::kTemporary);
  EXPECT_NEAR(out.temporary.link.transform.x, -0.2, 1e-12);  // node 1 seen from node 100
  EXPECT_NEAR(out.temporary.link.transform.y, -0.3, 1e-12);
  // The link is now in the local map: nothing to do.
  in.local_links.push_back(out.temporary.link);
  out = f.update(in);
  EXPECT_FALSE(out.temporary.add || out.temporary.remove);
  // A new current node 101 near node 2: the temporary link moves.
  in.robot = Pose2D(1.2, 0, 0);
  in.current_node = 101;
  in.local_poses[101] = Pose2D(1.2, 0.3, 0);
  out = f.update(in);
  ASSERT_TRUE(out.temporary.remove);
  EXPECT_EQ(out.temporary.remove_from, 100);
  EXPECT_EQ(out.temporary.remove_to, 1);
  ASSERT_TRUE(out.temporary.add);
  EXPECT_EQ(out.temporary.link.from, 101);
  EXPECT_EQ(out.temporary.link.to, 2);
  in.local_links.push_back(out.temporary.link);
  // A proximity link from 101 to path node 3 appears: the temporary link goes.
  in.local_links.emplace_back(101, 3, LinkType::kProximity, Pose2D(0.8, -0.3, 0));
  out = f.update(in);
  EXPECT_FALSE(out.temporary.add);
  ASSERT_TRUE(out.temporary.remove);
  EXPECT_EQ(out.temporary.remove_from, 101);
  EXPECT_EQ(out.temporary.remove_to, 2);
  // Untied again at node 102: added; then the goal is reached: removed.
  in.robot = Pose2D(9.0, 0, 0);
  in.current_node = 102;
  in.local_poses[102] = Pose2D(9.0, 0.3, 0);
  out = f.update(in);
  ASSERT_TRUE(out.temporary.add);
  EXPECT_EQ(out.temporary.link.to, 10);
  in.robot = Pose2D(9.8, 0, 0);
  out = f.update(in);
  EXPECT_EQ(out.state, PlanState::kReached);
  ASSERT_TRUE(out.temporary.remove);
  EXPECT_EQ(out.temporary.remove_from, 102);
  EXPECT_EQ(out.temporary.remove_to, 10);
  EXPECT_FALSE(f.update(in).temporary.remove);  // once
}

TEST(PathFollower, RetargetsAfterFIterationsWithoutProgressThenFails) {
  PathFollower f(testConfig());  // F = 3
  ASSERT_TRUE(f.setPath(pathIds(), pathPoses()).ok());
  const FollowerInput in = localMap(0.0, 1, 7);  // the robot never moves
  // Target 7 (the farthest in the local map), then the upcoming nodes within R = 4 m (5, 4, 3, 2;
  // 6 is 5 m away) each get F = 3 iterations (the switch happens in the third); when 2 is given up
  // no upcoming node is left.
  const std::vector<NodeId> expected = {7, 7, 5, 5, 5, 4, 4, 4, 3, 3, 3, 2, 2, 2};
  for (size_t i = 0; i < expected.size(); ++i) {
    const FollowerOutput out = f.update(in);
    ASSERT_EQ(out.state, PlanState::kExecuting) << i;
    EXPECT_EQ(out.target_id, expected[i]) << i;
  }
  const FollowerOutput out = f.update(in);
  EXPECT_EQ(out.state, PlanState::kFailed);
  EXPECT_NE(out.reason.find("none of the upcoming"), std::string::npos) << out.reason;
  EXPECT_EQ(f.update(in).state, PlanState::kFailed);
}

TEST(PathFollower, ProgressKeepsTheTargetAndAdvancingForgetsUnreachableMarks) {
  PathFollower f(testConfig());
  ASSERT_TRUE(f.setPath(pathIds(), pathPoses()).ok());
  for (int i = 0; i < 10; ++i) {  // 0.15 m closer each time: progress
    const FollowerOutput out = f.update(localMap(0.15 * i, 1, 7));
    EXPECT_EQ(out.target_id, 7);
    EXPECT_EQ(f.stuckCount(), i == 0 ? 1 : 0);
  }
  PathFollower g(testConfig());
  ASSERT_TRUE(g.setPath(pathIds(), pathPoses()).ok());
  for (int i = 0; i < 3; ++i) g.update(localMap(0.0, 1, 7));
  EXPECT_EQ(g.update(localMap(0.0, 1, 7)).target_id, 5);  // 7 marked unreachable, 6 beyond R
  const FollowerOutput out = g.update(localMap(1.1, 1, 7));  // reached node 2: marks forgotten
  EXPECT_EQ(g.lastReachedIndex(), 1u);
  EXPECT_EQ(out.target_id, 7);
}

TEST(PathFollower, CancelAndBadInput) {
  PathFollower f(testConfig());
  EXPECT_EQ(f.setPath({}, {}).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(f.setPath({1, 2}, {Pose2D()}).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(f.setPath({1}, {Pose2D(std::nan(""), 0, 0)}).code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(f.state(), PlanState::kIdle);
  EXPECT_EQ(f.update(localMap(0, 1, 3)).state, PlanState::kIdle);
  ASSERT_TRUE(f.setPath(pathIds(), pathPoses()).ok());
  FollowerInput nan_pose = localMap(0, 1, 7);
  nan_pose.robot.x = std::nan("");
  FollowerOutput out = f.update(nan_pose);
  EXPECT_EQ(out.state, PlanState::kExecuting);
  EXPECT_FALSE(out.has_target);
  EXPECT_FALSE(out.reason.empty());
  f.update(nan_pose);
  EXPECT_EQ(f.update(nan_pose).state, PlanState::kFailed);  // F = 3 iterations without a pose
  ASSERT_TRUE(f.setPath(pathIds(), pathPoses()).ok());
  FollowerInput in = localMap(0.2, 1, 7);
  in.current_node = 100;
  in.local_poses[100] = Pose2D(0.2, 0.3, 0);
  EXPECT_TRUE(f.update(in).temporary.add);
  f.cancel();
  out = f.update(in);
  EXPECT_EQ(out.state, PlanState::kCanceled);
  EXPECT_TRUE(out.temporary.remove);
  PathFollowerConfig bad;
  bad.stuck_iterations = 0;
  EXPECT_FALSE(bad.validate().ok());
  EXPECT_EQ(PathFollower(bad).setPath(pathIds(), pathPoses()).code(), StatusCode::kInvalidArgument);
  EXPECT_STREQ(planStateName(PlanState::kReached), "reached");
}

TEST(PathFollower, MetricPlannerFailureRetargetsAtOnce) {
  PathFollower f(testConfig());  // F = 3
  ASSERT_TRUE(f.setPath(pathIds(), pathPoses()).ok());
  FollowerInput in = localMap(0.0, 1, 7);
  EXPECT_EQ(f.update(in).target_id, 7);
  in.target_failed = 6;  // a report about another target changes nothing
  EXPECT_EQ(f.update(in).target_id, 7);
  // The robot stands still; each report of a failure on the current target moves on at once:
  // 7, then the upcoming nodes 5, 4, 3, 2, then the path fails.
  for (NodeId t : {7, 5, 4, 3}) {
    in.target_failed = t;
    const FollowerOutput out = f.update(in);
    ASSERT_EQ(out.state, PlanState::kExecuting) << t;
    EXPECT_EQ(out.target_id, t == 7 ? 5 : t - 1) << t;
    EXPECT_TRUE(out.target_changed);
  }
  in.target_failed = 2;
  const FollowerOutput out = f.update(in);
  EXPECT_EQ(out.state, PlanState::kFailed);
  EXPECT_NE(out.reason.find("none of the upcoming"), std::string::npos) << out.reason;
  // The local map re-optimized (the target's pose moved a little): an abort still counts.
  PathFollower g(testConfig());
  ASSERT_TRUE(g.setPath(pathIds(), pathPoses()).ok());
  FollowerInput moved = localMap(0.0, 1, 7);
  EXPECT_EQ(g.update(moved).target_id, 7);
  moved.local_poses[7] = Pose2D(6.05, 0.02, 0.0);
  moved.target_failed = 7;
  EXPECT_EQ(g.update(moved).target_id, 5);
}
