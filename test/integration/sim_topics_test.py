#!/usr/bin/python3
"""rostest checker of the Simulator nodelet (see simulator.test)."""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import Pose2D, Twist
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image, LaserScan
from tf2_msgs.msg import TFMessage
from splam_mm.srv import SimResetOdometry, SimSetDoor, SimTeleport


class SimulatorTopics(unittest.TestCase):
    def setUp(self):
        self.msgs = {}
        self.lock = threading.Lock()
        for name, cls in (("scan", LaserScan), ("rgb/image", Image), ("depth/image", Image),
                          ("rgb/camera_info", CameraInfo), ("odom", Odometry),
                          ("ground_truth", Odometry), ("/tf", TFMessage), ("/tf_static", TFMessage)):
            rospy.Subscriber(name, cls, self.keep, callback_args=name, queue_size=5)

    def keep(self, msg, name):
        with self.lock:
            self.msgs.setdefault(name, []).append(msg)

    def wait_for(self, names, timeout=30.0):
        end = time.time() + timeout
        while time.time() < end:
            with self.lock:
                if all(n in self.msgs for n in names):
                    return True
            time.sleep(0.1)
        return False

    def last(self, name):
        with self.lock:
            return self.msgs[name][-1]

    def test_topics_and_motion(self):
        names = ["scan", "rgb/image", "depth/image", "rgb/camera_info", "odom", "ground_truth",
                 "/tf", "/tf_static"]
        self.assertTrue(self.wait_for(names), "missing: %s" % [n for n in names if n not in self.msgs])
        scan = self.last("scan")
        self.assertEqual(len(scan.ranges), 683)
        self.assertEqual(scan.header.frame_id, "laser")
        self.assertAlmostEqual(scan.angle_max - scan.angle_min, math.radians(240), places=4)
        rgb, depth, info = self.last("rgb/image"), self.last("depth/image"), self.last("rgb/camera_info")
        self.assertEqual((rgb.width, rgb.height, rgb.encoding), (320, 240, "rgb8"))
        self.assertEqual((depth.width, depth.height, depth.encoding), (320, 240, "16UC1"))
        self.assertEqual(info.width, 320)
        self.assertGreater(info.K[0], 0.0)
        self.assertEqual(rgb.header.frame_id, info.header.frame_id)
        tf = [t for m in self.msgs["/tf"] for t in m.transforms]
        self.assertTrue(any(t.header.frame_id == "odom" and t.child_frame_id == "base_link" for t in tf))
        static = {t.child_frame_id: t for m in self.msgs["/tf_static"] for t in m.transforms}
        self.assertIn("laser", static)
        # base_link -> camera_link (the mount, pitched down 0.2 rad) -> camera_rgb_optical_frame
        self.assertEqual(static["camera_link"].header.frame_id, "base_link")
        self.assertAlmostEqual(2.0 * math.asin(static["camera_link"].transform.rotation.y), 0.2, places=6)
        self.assertEqual(static["camera_rgb_optical_frame"].header.frame_id, "camera_link")
        self.assertGreater(rospy.Time.now().to_sec(), 1.0)  # /clock runs

        # cmd_vel moves the robot forward along the corridor (world x).
        start = self.last("ground_truth").pose.pose.position.x
        odom_start = self.last("odom").pose.pose.position.x
        pub = rospy.Publisher("cmd_vel", Twist, queue_size=1)
        cmd = Twist()
        cmd.linear.x = 0.5
        end = time.time() + 4.0
        while time.time() < end:
            pub.publish(cmd)
            time.sleep(0.05)
        moved = self.last("ground_truth").pose.pose.position.x - start
        self.assertGreater(moved, 0.5)
        self.assertGreater(self.last("odom").pose.pose.position.x - odom_start, 0.5)
        # A NaN command is ignored (the robot keeps its last good command until the timeout).
        cmd.linear.x = float("nan")
        pub.publish(cmd)

    def test_services(self):
        for s in ("teleport", "reset_odometry", "set_door"):
            rospy.wait_for_service(s, timeout=30.0)
        door = rospy.ServiceProxy("set_door", SimSetDoor)
        self.assertEqual(door("S0", False).status, 0)
        self.assertNotEqual(door("no_such_door", True).status, 0)
        teleport = rospy.ServiceProxy("teleport", SimTeleport)
        self.assertNotEqual(teleport(Pose2D(-50.0, 0.0, 0.0), False).status, 0)
        self.assertEqual(teleport(Pose2D(10.0, 18.0, 0.0), False).status, 0)
        reset = rospy.ServiceProxy("reset_odometry", SimResetOdometry)
        r = reset()
        self.assertEqual(r.status, 0)
        self.assertGreaterEqual(r.session, 1)
        # The next ground truth and odometry after the teleport and the reset (a busy machine may
        # take seconds to deliver them).
        def after_reset():
            with self.lock:
                if "ground_truth" not in self.msgs or "odom" not in self.msgs:
                    return False
                truth = self.msgs["ground_truth"][-1].pose.pose.position
                odom = self.msgs["odom"][-1].pose.pose.position
            return abs(truth.x - 10.0) <= 0.3 and abs(odom.x) <= 0.3
        end = time.time() + 30.0
        while time.time() < end and not after_reset():
            time.sleep(0.1)
        truth = self.last("ground_truth").pose.pose.position
        self.assertAlmostEqual(truth.x, 10.0, delta=0.3)
        self.assertAlmostEqual(self.last("odom").pose.pose.position.x, 0.0, delta=0.3)


if __name__ == "__main__":
    rospy.init_node("sim_topics_test")
    rostest.rosrun("splam_mm", "sim_topics_test", SimulatorTopics, sys.argv)
