#!/usr/bin/python3
"""rostest checker of the planning stack in the simulator (see sim_patrol.test).

The simulator drives its scripted route `corridor` (main corridor west -> east, x 3 -> 25) while the
Slam nodelet maps it; the checker labels four waypoints on the way with the Patrol nodelet's
label_waypoint (wp1 at the start ... wp4 at the end). Then the patrol is given [wp1] only: the
planners drive the robot from wp4 back to wp1, along the corridor in the opposite direction to the
mapping (the camera faces away from what it saw: only laser proximity links keep it localized).
Asserted: the planner reports REACHED and the robot's ground-truth position at that moment is
within D of wp1's ground-truth position (the ground truth at the stamp of wp1's node); the
MetricPlanner's move_base action sent feedback during the drive (base_position in the map frame,
moving along with the robot).
Also the services' contract (issue 15): the planner's latched `status` is IDLE before any goal;
label_waypoint errors (empty label, a label another node has) change nothing and report the true
waypoint count with node_id 0; set_waypoints with an unknown label or id is refused with a message
naming it and leaves the list as it was; a new list resets the counters; start false stops the
patrol and cancels the planner's goal (CANCELED, the robot stops).
"""
import bisect
import math
import sys
import threading
import time
import unittest

import genpy.dynamic
import rospy
import rostest
from nav_msgs.msg import Odometry
from splam_mm.msg import Info, PatrolStatus, PlannerStatus, Waypoint
from splam_mm.srv import CancelGoal, GetWaypoints, LabelWaypoint, SetGoal, SetWaypoints

D = 0.5
LABEL_X = [(3.3, "wp1"), (10.0, "wp2"), (17.0, "wp3")]  # wp4: where the route ends (x 25)


class RawFeedback(object):
    """move_base/feedback (move_base_msgs/MoveBaseActionFeedback) without the move_base_msgs Python
    package: the class is generated from the definition the publisher sends in its connection header."""

    def __init__(self):
        self.lock = threading.Lock()
        self.cls = None
        self.positions = []  # (frame_id, x, y)
        rospy.Subscriber("move_base/feedback", rospy.AnyMsg, self.on_raw, queue_size=100)

    def on_raw(self, raw):
        if self.cls is None:
            h = raw._connection_header
            self.cls = genpy.dynamic.generate_dynamic(h["type"], h["message_definition"])[h["type"]]
        m = self.cls().deserialize(raw._buff)
        p = m.feedback.base_position
        with self.lock:
            self.positions.append((p.header.frame_id, p.pose.position.x, p.pose.position.y))

    def count(self):
        with self.lock:
            return len(self.positions)

    def since(self, n):
        with self.lock:
            return list(self.positions[n:])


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
        self.feedback = RawFeedback()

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
        self.wait(lambda: len(self.planner) > 0, 30, "the planner's latched status")
        with self.lock:
            first = self.planner[0]
        self.assertEqual(first.state, PlannerStatus.IDLE, "before any goal")
        self.assertEqual(first.goal_seq, 0)
        self.wait(lambda: len(self.node_stamp) > 0, 60, "the first SLAM node")
        waypoints = {}
        for x, name in LABEL_X:
            self.wait(lambda: self.latest() and self.latest()[0] >= x, 120, "x >= %.1f" % x)
            waypoints[name] = self.label(label, name)
            if name == "wp1":
                self.label_errors(label, waypoints["wp1"][0])
        # the route ends at x 25: wait until the robot has stopped there
        self.wait(lambda: self.latest()[0] > 24.6 and abs(self.latest()[2]) < 0.01, 120, "the end of the route")
        time.sleep(1.5)  # one more SLAM node at rest
        waypoints["wp4"] = self.label(label, "wp4")
        start = self.latest()
        set_wp = rospy.ServiceProxy("set_waypoints", SetWaypoints)
        feedback_before = self.feedback.count()
        r = set_wp([Waypoint(0, "wp1")], True, False)
        self.assertEqual(r.status, 0, r.message)
        self.wait(lambda: self.patrol is not None and self.patrol.successes + self.patrol.failures >= 1, 240,
                  "the patrol's first result")
        self.check_feedback(self.feedback.since(feedback_before))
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
        self.unknown_waypoints(set_wp, waypoints["wp1"][0])
        self.stop_cancels(set_wp)
        self.bad_input(set_wp)

    def label_errors(self, label, wp1_id):
        """Refused labels change nothing; the reply says so (node_id 0, the true waypoint count)."""
        get_wp = rospy.ServiceProxy("get_waypoints", GetWaypoints)
        count = len(get_wp().waypoints)
        self.assertEqual(count, 1)  # wp1
        r = label("")
        self.assertNotEqual(r.status, 0)
        self.assertEqual((r.node_id, r.waypoint_count), (0, count), r.message)
        # "wp1" again, once the robot's current node is a newer one: the label is taken
        self.wait(lambda: max(self.node_stamp) > wp1_id, 20, "a node after wp1's")
        r = label("wp1")
        self.assertNotEqual(r.status, 0, "a second node labeled wp1")
        self.assertIn(str(wp1_id), r.message)
        self.assertEqual((r.node_id, r.waypoint_count), (0, count), r.message)
        self.assertEqual(len(get_wp().waypoints), count)

    def check_feedback(self, positions):
        """MoveBase feedback while the TopologicalPlanner's action goals were active: in the map frame,
        following the robot (the drive back from wp4 to wp1 is about 21 m)."""
        self.assertGreater(len(positions), 10, "move_base feedback messages during the drive")
        self.assertTrue(all(f == "map" for f, _, _ in positions), set(f for f, _, _ in positions))
        xs = [x for _, x, _ in positions]
        rospy.loginfo("move_base feedback: %d messages, x from %.2f to %.2f", len(positions), xs[0], xs[-1])
        self.assertGreater(xs[0] - xs[-1], 10.0)  # westwards along the corridor

    def unknown_waypoints(self, set_wp, wp1_id):
        """Unknown labels and ids are refused before anything changes; a new list resets the counters."""
        get_wp = rospy.ServiceProxy("get_waypoints", GetWaypoints)
        before = get_wp()
        self.assertTrue(before.active)
        with self.lock:
            counted = self.patrol.successes + self.patrol.failures
        self.assertGreater(counted, 0)
        for wp, name in ((Waypoint(0, "no_such_label"), "no_such_label"), (Waypoint(987654, ""), "987654")):
            r = set_wp([Waypoint(0, "wp2"), wp], True, False)
            self.assertNotEqual(r.status, 0, "set_waypoints with %s accepted: %s" % (name, r.message))
            self.assertIn(name, r.message)
            after = get_wp()
            self.assertEqual([(w.id, w.label) for w in after.waypoints], [(w.id, w.label) for w in before.waypoints])
            self.assertEqual(after.active, before.active)
        r = set_wp([Waypoint(0, "wp3"), Waypoint(wp1_id, "")], False, False)
        self.assertEqual(r.status, 0, r.message)  # known label and id: accepted, not started
        self.wait(lambda: self.patrol.current_index == -1 and not self.patrol.active, 10, "the stopped patrol's status")
        with self.lock:
            p = self.patrol
        self.assertEqual((p.cycles, p.successes, p.failures, p.last_result), (0, 0, 0, ""))

    def stop_cancels(self, set_wp):
        """start false while a goal runs: the patrol stops, the planner's goal is CANCELED, the robot stops."""
        r = set_wp([Waypoint(0, "wp3")], True, False)
        self.assertEqual(r.status, 0, r.message)
        self.wait(lambda: self.last_planner().goal_label == "wp3" and self.last_planner().state == PlannerStatus.EXECUTING
                  and abs(self.latest()[2]) > 0.05, 60, "the robot driving to wp3")
        seq = self.last_planner().goal_seq
        r = set_wp([Waypoint(0, "wp3")], False, False)
        self.assertEqual(r.status, 0, r.message)
        self.assertIn("canceled", r.message)
        self.wait(lambda: self.last_planner().goal_seq == seq and self.last_planner().state == PlannerStatus.CANCELED,
                  10, "the planner's CANCELED")
        self.wait(lambda: abs(self.latest()[2]) < 0.01, 10, "the robot to stop")
        self.assertFalse(rospy.ServiceProxy("get_waypoints", GetWaypoints)().active)
        self.wait(lambda: not self.patrol.active, 10, "the patrol status: inactive")
        time.sleep(2.0)  # no new goal is sent by the stopped patrol
        self.assertEqual(self.last_planner().goal_seq, seq)

    def last_planner(self):
        with self.lock:
            return self.planner[-1]

    def bad_input(self, set_wp):
        """Unknown goals and an empty waypoint list: a status with a reason, nothing crashes."""
        self.assertNotEqual(set_wp([], True, False).status, 0)  # empty list refused, patrol unchanged
        self.assertEqual(set_wp([], False, False).status, 0)    # empty list, start false: stop only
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
