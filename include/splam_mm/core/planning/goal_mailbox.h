// GoalMailbox: the hand-over of goals and cancels from callbacks to a control loop that runs at its
// own rate (the MetricPlanner's control thread). Requests are ordered: the newest one wins. A cancel
// drops a goal posted before it that the loop has not taken yet, so "goal, then cancel" within one
// control period ends with the robot stopped, and "cancel, then goal" (actionlib preempts the old
// goal just before handing over the new one) starts the new goal. Not thread-safe by itself: the
// owner holds its mutex around every call.
#pragma once

namespace splam_mm {
namespace core {

template <typename Goal>
class GoalMailbox {
 public:
  struct Taken {
    bool has_goal = false;  // a goal posted after the last cancel: start it (it replaces the old one)
    bool cancel = false;    // a cancel came after every goal that was posted: stop
    Goal goal{};
  };

  void post(const Goal& goal) {
    goal_ = goal;
    has_goal_ = true;
    cancel_ = false;  // the new goal replaces whatever ran: no separate stop is needed
  }

  void cancel() {
    has_goal_ = false;  // a goal not yet taken is canceled with the one that runs
    cancel_ = true;
  }

  /** What the loop must do now; empties the mailbox. */
  Taken take() {
    Taken t;
    t.has_goal = has_goal_;
    t.cancel = cancel_;
    if (has_goal_) t.goal = goal_;
    has_goal_ = cancel_ = false;
    return t;
  }

 private:
  Goal goal_{};
  bool has_goal_ = false, cancel_ = false;
};

}  // namespace core
}  // namespace splam_mm
