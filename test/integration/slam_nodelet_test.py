#!/usr/bin/python3
"""rostest checker of the Slam nodelet (see slam_nodelet.test): plays a real CARMEN segment."""
import gzip
import math
import threading
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import OccupancyGrid
from sensor_msgs.msg import LaserScan
from tf2_msgs.msg import TFMessage
from splam_mm.msg import Info
from splam_mm.srv import GetMap, LabelNode, NewSession, SetPaused

FRAMES = 60


def read_carmen(path, count):
    """(odom x y theta, ranges) of the first FLASER lines (180 beams from -90 deg)."""
    out = []
    with gzip.open(path, "rt") as f:
        for line in f:
            t = line.split()
            if not t or t[0] != "FLASER":
                continue
            n = int(t[1])
            ranges = [float(r) for r in t[2:2 + n]]
            odom = tuple(float(v) for v in t[2 + n + 3:2 + n + 6])
            out.append((odom, ranges))
            if len(out) == count:
                break
    return out


def transform(parent, child, x, y, theta, stamp):
    t = TransformStamped()
    t.header.stamp = stamp
    t.header.frame_id = parent
    t.child_frame_id = child
    t.transform.translation.x, t.transform.translation.y = x, y
    t.transform.rotation.z, t.transform.rotation.w = math.sin(theta / 2), math.cos(theta / 2)
    return t


class SlamNodelet(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.tf_map_odom = []
        self.grids = []
        self.infos = []
        rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=50)
        rospy.Subscriber("grid_map", OccupancyGrid, lambda m: self.keep(self.grids, m), queue_size=2)
        rospy.Subscriber("info", Info, lambda m: self.keep(self.infos, m), queue_size=100)
        self.tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=10)
        self.static_pub = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
        self.scan_pub = rospy.Publisher("scan", LaserScan, queue_size=10)

    def keep(self, where, msg):
        with self.lock:
            where.append(msg)

    def on_tf(self, msg):
        for t in msg.transforms:
            if t.header.frame_id == "map" and t.child_frame_id == "odom":
                self.keep(self.tf_map_odom, t)

    def play(self, frames):
        self.static_pub.publish(TFMessage([transform("base_link", "laser", 0, 0, 0, rospy.Time.now())]))
        for (x, y, th), ranges in frames:
            stamp = rospy.Time.now()
            self.tf_pub.publish(TFMessage([transform("odom", "base_link", x, y, th, stamp)]))
            time.sleep(0.02)
            scan = LaserScan()
            scan.header.stamp = stamp
            scan.header.frame_id = "laser"
            scan.angle_min = -math.pi / 2
            scan.angle_increment = math.pi / len(ranges)
            scan.angle_max = scan.angle_min + scan.angle_increment * (len(ranges) - 1)
            scan.range_min, scan.range_max = 0.02, 40.0
            scan.ranges = [r if r < 40.0 else float("inf") for r in ranges]
            self.scan_pub.publish(scan)
            time.sleep(0.15)

    def wait(self, cond, timeout):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            with self.lock:
                if cond():
                    return True
            time.sleep(0.1)
        return False

    def test_mapping_and_services(self):
        frames = read_carmen(rospy.get_param("~carmen_log"), FRAMES)
        self.assertEqual(len(frames), FRAMES)
        for name in ("get_map", "label_current_node", "new_session", "set_paused"):
            rospy.wait_for_service(name, timeout=30)
        time.sleep(1.0)  # let the nodelet's subscriptions connect
        self.play(frames)
        self.assertTrue(self.wait(lambda: len(self.infos) >= FRAMES // 2, 30),
                        "only %d iterations reported" % len(self.infos))
        self.assertTrue(self.wait(lambda: self.tf_map_odom, 10), "no tf map->odom")
        self.assertTrue(self.wait(lambda: self.grids and 100 in self.grids[-1].data, 10),
                        "no grid_map with occupied cells")
        self.assertEqual(self.grids[-1].header.frame_id, "map")
        self.assertAlmostEqual(self.grids[-1].info.resolution, 0.05, places=6)

        local = rospy.ServiceProxy("get_map", GetMap)(False, True)
        self.assertEqual(local.status, 0, local.message)
        self.assertGreaterEqual(len(local.graph.nodes), FRAMES // 2)
        self.assertGreaterEqual(len(local.graph.links), len(local.graph.nodes) - 1)
        glob = rospy.ServiceProxy("get_map", GetMap)(True, True)
        self.assertEqual(glob.status, 0, glob.message)
        self.assertEqual(len(glob.graph.nodes), len(local.graph.nodes))  # nothing in LTM yet

        label = rospy.ServiceProxy("label_current_node", LabelNode)
        first = label("charger")
        self.assertEqual(first.status, 0, first.message)
        self.assertGreater(first.node_id, 0)
        session = rospy.ServiceProxy("new_session", NewSession)()
        self.assertEqual(session.status, 0, session.message)
        self.assertEqual(session.map_id, 2)
        paused = rospy.ServiceProxy("set_paused", SetPaused)(True)
        self.assertEqual(paused.status, 0)
        count = len(self.infos)
        self.play(frames[:10])
        time.sleep(1.0)
        self.assertEqual(len(self.infos), count, "frames were processed while paused")


if __name__ == "__main__":
    rospy.init_node("slam_nodelet_test")
    rostest.rosrun("splam_mm", "slam_nodelet", SlamNodelet)
