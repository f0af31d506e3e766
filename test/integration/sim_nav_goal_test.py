#!/usr/bin/python3
"""rostest checker of sim.launch (see sim_nav_goal.test).

Before any goal: the TopologicalPlanner's latched `status` arrives, IDLE with goal_seq 0 (a late
subscriber gets it too), and the MetricPlanner's `robot_footprint` marker arrives in base_link,
frame-locked, a disc whose diameter is twice the costmap's robot_radius parameter.
Then a geometry_msgs/PoseStamped on move_base_simple/goal (what rviz's "2D Nav Goal" sends), 2 m ahead
of the start pose in the map frame, must bring the simulated robot there: the map frame is the start
pose (the simulator's odometry starts at zero and map -> odom at identity), so the target in the
world is the ground-truth start pose composed with (2, 0). Asserted with the ground truth: within
0.3 m of it once the robot has stopped (the local planner's goal tolerance is 0.1 m; the rest is
odometry drift over 2 m).
"""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
from splam_mm.msg import PlannerStatus
from visualization_msgs.msg import Marker

AHEAD = 2.0  # m
TOLERANCE = 0.3  # m


class SimNavGoal(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.truth = []
        self.cmds = 0
        self.max_cmd = (0.0, 0.0)
        rospy.Subscriber("ground_truth", Odometry, self.on_truth, queue_size=100)
        rospy.Subscriber("cmd_vel", Twist, self.on_cmd, queue_size=100)

    def on_cmd(self, m):
        with self.lock:
            self.cmds += 1
            self.max_cmd = (max(self.max_cmd[0], abs(m.linear.x)), max(self.max_cmd[1], abs(m.angular.z)))

    def on_truth(self, m):
        p, q = m.pose.pose.position, m.pose.pose.orientation
        with self.lock:
            self.truth.append((p.x, p.y, 2.0 * math.atan2(q.z, q.w), m.twist.twist.linear.x))

    def latest(self):
        with self.lock:
            return self.truth[-1] if self.truth else None

    def wait(self, cond, timeout, what):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            if cond():
                return
            time.sleep(0.05)
        self.fail("timed out (%.0f s wall) waiting for %s (robot at %s, %d cmd_vel, max |v| |w| %s)" % (timeout, what, self.latest(), self.cmds, self.max_cmd))

    def test_idle_footprint_and_nav_goal(self):
        status = rospy.wait_for_message("status", PlannerStatus, timeout=60)
        self.assertEqual(status.state, PlannerStatus.IDLE)
        self.assertEqual(status.goal_seq, 0)

        marker = rospy.wait_for_message("robot_footprint", Marker, timeout=30)
        radius = rospy.get_param("metric_planner/costmap/robot_radius")
        while marker.type != Marker.CYLINDER:  # the disc and the heading arrow share the topic
            marker = rospy.wait_for_message("robot_footprint", Marker, timeout=30)
        self.assertEqual(marker.header.frame_id, "base_link")
        self.assertTrue(marker.frame_locked)
        self.assertAlmostEqual(marker.scale.x, 2.0 * radius, places=6)
        self.assertAlmostEqual(marker.scale.y, 2.0 * radius, places=6)

        self.wait(lambda: self.latest() is not None, 30, "the ground truth")
        x0, y0, th0, _ = self.latest()
        goal_pub = rospy.Publisher("move_base_simple/goal", PoseStamped, queue_size=1, latch=True)
        self.wait(lambda: goal_pub.get_num_connections() > 0, 30, "the MetricPlanner's move_base_simple/goal")
        goal = PoseStamped()
        goal.header.frame_id = "map"
        goal.header.stamp = rospy.Time.now()
        goal.pose.position.x = AHEAD
        goal.pose.orientation.w = 1.0
        goal_pub.publish(goal)
        tx, ty = x0 + AHEAD * math.cos(th0), y0 + AHEAD * math.sin(th0)
        self.wait(lambda: math.hypot(self.latest()[0] - x0, self.latest()[1] - y0) > 0.5, 60, "the robot to move")
        self.wait(lambda: abs(self.latest()[3]) < 0.01 and math.hypot(self.latest()[0] - tx, self.latest()[1] - ty) < 1.0,
                  60, "the robot to stop near the goal")
        time.sleep(1.0)
        x, y, _, _ = self.latest()
        err = math.hypot(x - tx, y - ty)
        rospy.loginfo("nav goal %.1f m ahead: true distance to it at rest %.3f m", AHEAD, err)
        self.assertLess(err, TOLERANCE)


if __name__ == "__main__":
    rospy.init_node("sim_nav_goal_test")
    rostest.rosrun("splam_mm", "sim_nav_goal_test", SimNavGoal, sys.argv)
