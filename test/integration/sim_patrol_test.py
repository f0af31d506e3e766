#!/usr/bin/python3
"""rostest checker of the planning stack in the simulator (see sim_patrol.test).

The simulator drives its scripted route `corridor` (main corridor west -> east, x 3 -> 25) while the
Slam nodelet maps it; the checker labels four waypoints on the way with the Patrol nodelet's
label_waypoint (wp1 at the start ... wp4 at the end). Then the patrol is given [wp1] only: the
planners drive the robot from wp4 back to wp1, along the corridor in the opposite direction to the
mapping (the camera faces away from what it saw: only laser proximity links keep it localized).
Asserted: the planner reports REACHED and the robot's ground-truth position at that moment is
within D of wp1's ground-truth position (the ground truth at the stamp of wp1's node).
"""
import bisect
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from nav_msgs.msg import Odometry
from splam_mm.msg import Info, PatrolStatus, PlannerStatus, Waypoint
from splam_mm.srv import CancelGoal, LabelWaypoint, SetGoal, SetWaypoints

D = 0.5
LABEL_X = [(3.3, "wp1"), (10.0, "wp2"), (17.0, "wp3")]  # wp4: where the route ends (x 25)


class SimPatrol(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.truth_t, self.truth = [], []
        self.node_stamp = {}
        self.planner = []
        self.patrol = None
        rospy.Subscriber("ground_truth", Odometry, self.on_truth, queue_size=100)
        rospy.Subscriber("info", Info, self.on_info, queue_size=100)
        rospy.Subscriber("status", PlannerStatus, self.on_status, queue_size=100)
        rospy.Subscriber("patrol_status", PatrolStatus, self.on_patrol, queue_size=100)

    def on_truth(self, m):
        p = m.pose.pose.position
        with self.lock:
            self.truth_t.append(m.header.stamp.to_sec())
            self.truth.append((p.x, p.y, m.twist.twist.linear.x))

    def on_info(self, m):
        with self.lock:
            self.node_stamp[m.node_id] = m.header.stamp.to_sec()

    def on_status(self, m):
        with self.lock:
            self.planner.append(m)

    def on_patrol(self, m):
        with self.lock:
            self.patrol = m

    def truth_at(self, t):
        with self.lock:
            i = min(bisect.bisect_left(self.truth_t, t), len(self.truth_t) - 1)
            return self.truth[i]

    def latest(self):
        with self.lock:
            return self.truth[-1] if self.truth else None

    def wait(self, cond, timeout, what):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            if cond():
                return
            time.sleep(0.05)
        self.fail("timed out (%.0f s wall) waiting for %s" % (timeout, what))

    def label(self, proxy, name):
        r = proxy(name)
        self.assertEqual(r.status, 0, r.message)
        self.wait(lambda: r.node_id in self.node_stamp, 10, "the info of node %d" % r.node_id)
        x, y, _ = self.truth_at(self.node_stamp[r.node_id])
        rospy.loginfo("labeled %s: node %d, true position (%.2f, %.2f)", name, r.node_id, x, y)
        return r.node_id, (x, y)

    def test_return_to_wp1(self):
        rospy.wait_for_service("label_waypoint", timeout=60)
        rospy.wait_for_service("set_waypoints", timeout=60)
        label = rospy.ServiceProxy("label_waypoint", LabelWaypoint)
        self.wait(lambda: len(self.node_stamp) > 0, 60, "the first SLAM node")
        waypoints = {}
        for x, name in LABEL_X:
            self.wait(lambda: self.latest() and self.latest()[0] >= x, 120, "x >= %.1f" % x)
            waypoints[name] = self.label(label, name)
        # the route ends at x 25: wait until the robot has stopped there
        self.wait(lambda: self.latest()[0] > 24.6 and abs(self.latest()[2]) < 0.01, 120, "the end of the route")
        time.sleep(1.5)  # one more SLAM node at rest
        waypoints["wp4"] = self.label(label, "wp4")
        start = self.latest()
        set_wp = rospy.ServiceProxy("set_waypoints", SetWaypoints)
        r = set_wp([Waypoint(0, "wp1")], True, False)
        self.assertEqual(r.status, 0, r.message)
        self.wait(lambda: self.patrol is not None and self.patrol.successes + self.patrol.failures >= 1, 240,
                  "the patrol's first result")
        with self.lock:
            ends = [m for m in self.planner if m.state in (PlannerStatus.REACHED, PlannerStatus.FAILED)]
        self.assertTrue(ends, "no terminal planner status")
        end = ends[-1]
        self.assertEqual(end.state, PlannerStatus.REACHED, "planner: %s" % end.reason)
        self.assertEqual(end.goal_label, "wp1")
        self.assertEqual(end.goal_id, waypoints["wp1"][0])
        x, y, _ = self.truth_at(end.header.stamp.to_sec())
        wx, wy = waypoints["wp1"][1]
        err = math.hypot(x - wx, y - wy)
        rospy.loginfo("from (%.2f, %.2f) back to wp1: true distance to wp1 at REACHED %.3f m (D = %.1f m)",
                      start[0], start[1], err, D)
        self.assertLessEqual(err, D)
        self.assertGreaterEqual(self.patrol.successes, 1)
        self.assertEqual(self.patrol.failures, 0)
        self.bad_input(set_wp)

    def bad_input(self, set_wp):
        """Unknown goals and an empty waypoint list: a status with a reason, nothing crashes."""
        self.assertNotEqual(set_wp([], True, False).status, 0)  # empty list refused, patrol unchanged
        set_wp([Waypoint(0, "wp1")], False, False)               # stop patrolling
        set_goal = rospy.ServiceProxy("set_goal", SetGoal)
        for req in ((0, "no_such_label"), (987654, ""), (0, "")):
            r = set_goal(*req)
            self.assertNotEqual(r.status, 0, "set_goal%s accepted" % (req,))
            self.assertEqual(r.planner.state, PlannerStatus.FAILED)
            self.assertTrue(r.planner.reason)
        self.assertEqual(rospy.ServiceProxy("cancel_goal", CancelGoal)().status, 1)  # nothing to cancel
        r = set_goal(0, "wp3")  # still planning after bad requests
        self.assertEqual(r.status, 0, r.message)
        self.assertEqual(rospy.ServiceProxy("cancel_goal", CancelGoal)().status, 0)


if __name__ == "__main__":
    rospy.init_node("sim_patrol_test")
    rostest.rosrun("splam_mm", "sim_patrol_test", SimPatrol, sys.argv)
