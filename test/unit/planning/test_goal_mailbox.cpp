// GoalMailbox: the newest request wins; a cancel also drops a goal the control loop has not taken.
#include <gtest/gtest.h>

#include "splam_mm/core/planning/goal_mailbox.h"

namespace splam_mm {
namespace core {
namespace {

TEST(GoalMailbox, EmptyMailboxAsksForNothing) {
  GoalMailbox<int> box;
  const auto t = box.take();
  EXPECT_FALSE(t.has_goal);
  EXPECT_FALSE(t.cancel);
}

TEST(GoalMailbox, GoalThenCancelInOnePeriodStops) {
  // the TopologicalPlanner sent a new sub-goal and canceled it before the next control step:
  // the robot must stop, not start the canceled goal
  GoalMailbox<int> box;
  box.post(7);
  box.cancel();
  const auto t = box.take();
  EXPECT_FALSE(t.has_goal);
  EXPECT_TRUE(t.cancel);
}

TEST(GoalMailbox, CancelThenGoalStartsTheGoal) {
  // actionlib's SimpleActionServer calls the preempt callback of the running goal, then the goal
  // callback of its replacement
  GoalMailbox<int> box;
  box.cancel();
  box.post(8);
  const auto t = box.take();
  EXPECT_TRUE(t.has_goal);
  EXPECT_FALSE(t.cancel);
  EXPECT_EQ(t.goal, 8);
}

TEST(GoalMailbox, NewestGoalWinsAndTakeEmptiesTheMailbox) {
  GoalMailbox<int> box;
  box.post(1);
  box.post(2);
  box.cancel();
  box.post(3);
  const auto t = box.take();
  EXPECT_TRUE(t.has_goal);
  EXPECT_EQ(t.goal, 3);
  const auto again = box.take();
  EXPECT_FALSE(again.has_goal);
  EXPECT_FALSE(again.cancel);
}

}  // namespace
}  // namespace core
}  // namespace splam_mm
