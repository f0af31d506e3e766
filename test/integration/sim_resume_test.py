#!/usr/bin/python3
"""rostest checker of the Simulator nodelet resumed (see simulator_resume.test): the clock goes on
from ~start_time (1 s) + ~resume_time (500 s), the robot starts at ~start_pose with odometry at 0,
and the next reset_odometry begins session ~resume_session + 1 = 4."""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from nav_msgs.msg import Odometry
from splam_mm.srv import SimResetOdometry


class SimulatorResume(unittest.TestCase):
    def setUp(self):
        self.first = {}
        self.lock = threading.Lock()
        for name in ("ground_truth", "odom"):
            rospy.Subscriber(name, Odometry, self.keep, callback_args=name, queue_size=5)

    def keep(self, msg, name):
        with self.lock:
            self.first.setdefault(name, msg)

    def test_resumed_clock_pose_and_session(self):
        end = time.time() + 60.0
        while time.time() < end:
            with self.lock:
                if len(self.first) == 2:
                    break
            time.sleep(0.1)
        with self.lock:
            self.assertEqual(sorted(self.first), ["ground_truth", "odom"], "no ground truth or odometry")
            truth, odom = self.first["ground_truth"], self.first["odom"]
        self.assertGreaterEqual(truth.header.stamp.to_sec(), 501.0 - 1e-6)
        self.assertLess(truth.header.stamp.to_sec(), 520.0)
        p, q = truth.pose.pose.position, truth.pose.pose.orientation
        self.assertAlmostEqual(p.x, 2.4, delta=0.01)
        self.assertAlmostEqual(p.y, 18.3, delta=0.01)
        self.assertAlmostEqual(2.0 * math.atan2(q.z, q.w), 0.1, delta=0.01)
        o = odom.pose.pose.position
        self.assertLess(math.hypot(o.x, o.y), 0.01)  # odometry from 0 at the start pose
        rospy.wait_for_service("reset_odometry", timeout=30.0)
        res = rospy.ServiceProxy("reset_odometry", SimResetOdometry)()
        self.assertEqual(res.status, 0)
        self.assertEqual(res.session, 4)


if __name__ == "__main__":
    rospy.init_node("sim_resume_test")
    rostest.rosrun("splam_mm", "simulator_resume", SimulatorResume, sys.argv)
