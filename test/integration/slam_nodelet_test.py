#!/usr/bin/python3
"""rostest checker of the Slam nodelet (see slam_nodelet.test).

Writes a bag from a real CARMEN segment (ACES) at test time, then plays it in three parts with
`rosbag play --clock` (simulated time): part 1 with nobody subscribed to the 3D outputs (they must
not be built) nor to the grid (static_map must assemble it on request, then `map` arrive latched),
part 2 with cloud_map and octomap_occupied subscribed, part 3 while paused; then, resumed, bad scans
(all NaN, a laser frame without tf) must be skipped where a good one is not."""
import gzip
import math
import os
import re
import shutil
import subprocess
import tempfile
import threading
import time
import unittest

import rosbag
import rospy
import rostest
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import MapMetaData, OccupancyGrid
from nav_msgs.srv import GetMap as GetGridMap
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan, PointCloud2
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray
from splam_mm.msg import Info
from splam_mm.srv import GetMap, LabelNode, NewSession, SaveOctoMap, SetPaused

PART1, PART2, PART3 = 40, 20, 20  # frames of each playback
FRAMES = PART1 + PART2 + PART3
T0, LEAD, DT = 1000.0, 1.0, 0.2  # s: bag start (static tf), first scan after it, scan period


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


def scan_msg(ranges, stamp):
    scan = LaserScan()
    scan.header.stamp = stamp
    scan.header.frame_id = "laser"
    scan.angle_min = -math.pi / 2
    scan.angle_increment = math.pi / len(ranges)
    scan.angle_max = scan.angle_min + scan.angle_increment * (len(ranges) - 1)
    scan.range_min, scan.range_max = 0.02, 40.0
    scan.ranges = [r if r < 40.0 else float("inf") for r in ranges]
    return scan


def write_bag(path, frames):
    """scan + tf odom->base_link per frame, a latched tf_static base_link->laser at T0."""
    start = rospy.Time.from_sec(T0)
    static = TFMessage([transform("base_link", "laser", 0, 0, 0, start)])
    latched = {"topic": "/tf_static", "type": TFMessage._type, "md5sum": TFMessage._md5sum,
               "message_definition": TFMessage._full_text, "latching": "1"}
    with rosbag.Bag(path, "w") as bag:
        bag.write("/tf_static", static, start, connection_header=latched)
        for i, ((x, y, th), ranges) in enumerate(frames):
            stamp = rospy.Time.from_sec(T0 + LEAD + DT * i)
            bag.write("/tf", TFMessage([transform("odom", "base_link", x, y, th, stamp)]), stamp)
            bag.write("/scan", scan_msg(ranges, stamp), stamp + rospy.Duration(0.01))


class SlamNodelet(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.tf_map_odom, self.grids, self.infos, self.clouds, self.octos = [], [], [], [], []
        self.metadata, self.aliases = [], []
        rospy.Subscriber("/tf", TFMessage, self.on_tf, queue_size=50)
        rospy.Subscriber("info", Info, lambda m: self.keep(self.infos, m), queue_size=100)
        self.dir = tempfile.mkdtemp(prefix="splam_rostest_")
        self.bag = os.path.join(self.dir, "aces.bag")

    def tearDown(self):
        shutil.rmtree(self.dir, ignore_errors=True)

    def keep(self, where, msg):
        with self.lock:
            where.append(msg)

    def on_tf(self, msg):
        for t in msg.transforms:
            if t.header.frame_id == "map" and t.child_frame_id == "odom":
                self.keep(self.tf_map_odom, t)

    def make_bag(self):
        frames = read_carmen(rospy.get_param("~carmen_log"), FRAMES)
        self.frames = frames
        self.assertEqual(len(frames), FRAMES, "the CARMEN log has too few FLASER lines")
        write_bag(self.bag, frames)
        with rosbag.Bag(self.bag) as bag:  # fail loudly if the bag is not what the test plays
            topics = bag.get_type_and_topic_info().topics
            self.assertEqual(topics["/scan"].message_count, FRAMES)
            self.assertEqual(topics["/tf"].message_count, FRAMES)
            self.assertEqual(topics["/tf_static"].message_count, 1)

    def play(self, start, duration=None):
        """rosbag play --clock from `start` s into the bag; blocks until played."""
        rosbag_exe = shutil.which("rosbag")
        self.assertIsNotNone(rosbag_exe, "rosbag is not installed")
        cmd = [rosbag_exe, "play", "--clock", "-q", "-d", "1", "-s", "%.2f" % start]
        if duration is not None:
            cmd += ["-u", "%.2f" % duration]
        done = subprocess.run(cmd + [self.bag], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=60)
        self.assertEqual(done.returncode, 0, "rosbag play failed: %s" % done.stdout.decode(errors="replace"))

    def check_background_global_map(self, glob):
        """Above global_map/optimize_max_nodes (20 in slam_nodelet.test, re-optimized every 10 new nodes)
        the global map is the background thread's latest optimization, newer nodes as assembled."""
        m = re.search(r"background optimization of (\d+) nodes, ([\d.]+) s old; (\d+) newer nodes as assembled",
                      glob.message)
        self.assertTrue(m, glob.message)
        optimized, newer = int(m.group(1)), int(m.group(3))
        print("get_map global: %s" % glob.message)
        self.assertGreater(optimized, 30, "not re-optimized as the map grew: " + glob.message)
        # Every node is from the optimization or newer than it (equality: no node was removed since).
        self.assertGreaterEqual(optimized + newer, len(glob.graph.nodes), glob.message)
        self.assertLess(newer, len(glob.graph.nodes), glob.message)
        self.assertTrue(all(math.isfinite(n.pose.x) and math.isfinite(n.pose.theta) for n in glob.graph.nodes))

    def wait(self, cond, timeout):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            with self.lock:
                if cond():
                    return True
            time.sleep(0.1)
        return False

    def settle(self):
        """Waits until no iteration was reported for 1.5 s (the bag is over: the map stays as it is)."""
        count, since = -1, time.time()
        end = time.time() + 20
        while time.time() < end and time.time() - since < 1.5:
            with self.lock:
                n = len(self.infos)
            if n != count:
                count, since = n, time.time()
            time.sleep(0.1)

    def assert_same_grid(self, a, b):
        self.assertEqual(a.header.frame_id, b.header.frame_id)
        self.assertEqual((a.info.width, a.info.height), (b.info.width, b.info.height))
        self.assertAlmostEqual(a.info.resolution, b.info.resolution, places=6)
        self.assertAlmostEqual(a.info.origin.position.x, b.info.origin.position.x, places=6)
        self.assertAlmostEqual(a.info.origin.position.y, b.info.origin.position.y, places=6)
        differ = sum(1 for u, v in zip(a.data, b.data) if u != v)
        self.assertEqual(differ, 0, "%d of %d cells differ" % (differ, len(a.data)))

    def check_grid_on_request(self):
        """Nobody subscribed to the grid yet: static_map assembles it; then `map` and `map_metadata`
        arrive latched (a subscriber that connects after the last iteration) with that grid."""
        self.settle()
        static = rospy.ServiceProxy("static_map", GetGridMap)().map
        self.assertEqual(static.header.frame_id, "map")
        self.assertAlmostEqual(static.info.resolution, 0.05, places=6)
        self.assertEqual(len(static.data), static.info.width * static.info.height)
        self.assertIn(100, list(static.data), "static_map: no occupied cell")
        self.assertIn(0, list(static.data), "static_map: no free cell")
        self.assertGreater(static.header.stamp.to_sec(), T0)  # the stamp of the last mapped scan
        rospy.Subscriber("map", OccupancyGrid, lambda m: self.keep(self.grids, m), queue_size=2)
        rospy.Subscriber("map_metadata", MapMetaData, lambda m: self.keep(self.metadata, m), queue_size=2)
        self.assertTrue(self.wait(lambda: self.grids and self.metadata, 30), "no latched map / map_metadata")
        self.assert_same_grid(self.grids[-1], static)
        meta = self.metadata[-1]
        self.assertEqual((meta.width, meta.height), (static.info.width, static.info.height))
        self.assertAlmostEqual(meta.resolution, 0.05, places=6)
        self.assertAlmostEqual(meta.origin.position.x, static.info.origin.position.x, places=6)

    def check_grid_matches_static_map(self):
        """After more mapping: the latest `map`, static_map and a late `grid_map` (the deprecated
        alias) are one grid."""
        self.settle()
        time.sleep(0.5)  # the last iteration's publication
        static = rospy.ServiceProxy("static_map", GetGridMap)().map
        with self.lock:
            latest = self.grids[-1]
        self.assert_same_grid(latest, static)
        self.assertGreater(len(self.grids), 1, "map was not republished after new iterations")
        rospy.Subscriber("grid_map", OccupancyGrid, lambda m: self.keep(self.aliases, m), queue_size=2)
        self.assertTrue(self.wait(lambda: self.aliases, 10), "no latched grid_map")
        self.assert_same_grid(self.aliases[-1], static)

    def check_3d_outputs(self):
        """Only now subscribed: built (lazily), in the map frame; the ACES log has no RGB-D: empty."""
        with self.lock:
            self.assertTrue(self.infos)
            self.assertEqual(max(i.map_3d_builds for i in self.infos), 0, "3D outputs built with no subscriber")
        rospy.Subscriber("cloud_map", PointCloud2, lambda m: self.keep(self.clouds, m), queue_size=2)
        rospy.Subscriber("octomap_occupied", MarkerArray, lambda m: self.keep(self.octos, m), queue_size=2)
        self.assertTrue(self.wait(lambda: self.clouds and self.octos, 15), "no cloud_map / octomap_occupied")
        cloud, octo = self.clouds[-1], self.octos[-1]
        self.assertEqual(cloud.header.frame_id, "map")
        self.assertEqual([f.name for f in cloud.fields], ["x", "y", "z", "rgb"])
        self.assertEqual((cloud.point_step, cloud.width, len(cloud.data)), (16, 0, 0))
        self.assertEqual(len(octo.markers), 17)  # OctoMap depths 0..16
        self.assertTrue(all(m.ns == "occupied_cells" and m.header.frame_id == "map" for m in octo.markers))
        save = rospy.ServiceProxy("save_octomap", SaveOctoMap)
        path = os.path.join(self.dir, "map.bt")
        res = save(path)
        self.assertEqual(res.status, 0, res.message)
        self.assertEqual((res.occupied_leaves, res.nodes), (0, 0))
        with open(path, "rb") as f:
            self.assertTrue(f.read(64).startswith(b"# Octomap OcTree binary file"))
        bad = save("/nonexistent_splam_dir/map.bt")
        self.assertNotEqual(bad.status, 0)
        self.assertIn("cannot write", bad.message)

    def check_bad_scans(self, frames):
        """Resumed, with a clock of our own (the bag is over): a scan of NaNs and a scan from a
        frame without tf are skipped; a good scan at the same time is processed (control)."""
        clock_pub = rospy.Publisher("/clock", Clock, queue_size=10)
        stop = threading.Event()

        def tick():
            t = T0 + LEAD + DT * FRAMES + 0.5
            while not stop.is_set():
                clock_pub.publish(Clock(rospy.Time.from_sec(t)))
                t += 0.01
                time.sleep(0.01)
        ticker = threading.Thread(target=tick)
        ticker.start()
        try:
            self.assertEqual(rospy.ServiceProxy("set_paused", SetPaused)(False).status, 0)
            scan_pub = rospy.Publisher("scan", LaserScan, queue_size=5)
            self.assertTrue(self.wait(lambda: scan_pub.get_num_connections() > 0, 10), "scan not subscribed")
            time.sleep(0.5)
            i = FRAMES - 2  # between the last two scans of the bag: tf known, odometry unlike any node's
            stamp = rospy.Time.from_sec(T0 + LEAD + DT * (i + 0.5))
            count = len(self.infos)
            scan_pub.publish(scan_msg([float("nan")] * len(frames[i][1]), stamp))
            no_tf = scan_msg(frames[i][1], stamp)
            no_tf.header.frame_id = "no_such_laser"
            scan_pub.publish(no_tf)
            time.sleep(2.0)
            self.assertEqual(len(self.infos), count, "a scan with no valid range or no tf was processed")
            scan_pub.publish(scan_msg(frames[i][1], stamp))
            self.assertTrue(self.wait(lambda: len(self.infos) > count, 10), "a good scan was not processed")
        finally:
            stop.set()
            ticker.join()

    def test_bag_mapping_and_services(self):
        self.make_bag()
        for name in ("get_map", "static_map", "label_current_node", "new_session", "set_paused", "save_octomap"):
            rospy.wait_for_service(name, timeout=30)
        self.play(0.0, LEAD + DT * (PART1 - 0.5))
        self.assertTrue(self.wait(lambda: len(self.infos) >= PART1 // 2, 20),
                        "only %d iterations reported" % len(self.infos))
        self.check_grid_on_request()
        self.check_3d_outputs()
        self.play(LEAD + DT * (PART1 - 0.5), DT * PART2)
        self.assertTrue(self.wait(lambda: len(self.infos) >= (PART1 + PART2) // 2, 20),
                        "only %d iterations reported" % len(self.infos))
        self.assertTrue(self.wait(lambda: self.infos[-1].map_3d_builds >= 1, 10), "3D outputs never built")
        self.assertTrue(self.wait(lambda: self.tf_map_odom, 10), "no tf map->odom")
        self.assertTrue(self.wait(lambda: self.grids and 100 in self.grids[-1].data, 10),
                        "no map with occupied cells")
        self.assertEqual(self.grids[-1].header.frame_id, "map")
        self.assertAlmostEqual(self.grids[-1].info.resolution, 0.05, places=6)
        self.check_grid_matches_static_map()
        self.assertGreater(self.tf_map_odom[-1].header.stamp.to_sec(), T0)  # simulated time of the bag

        local = rospy.ServiceProxy("get_map", GetMap)(global_map=False, optimized=True)
        self.assertEqual(local.status, 0, local.message)
        self.assertGreaterEqual(len(local.graph.nodes), (PART1 + PART2) // 2)
        self.assertGreaterEqual(len(local.graph.links), len(local.graph.nodes) - 1)
        glob = rospy.ServiceProxy("get_map", GetMap)(global_map=True, optimized=True)
        self.assertEqual(glob.status, 0, glob.message)
        self.assertEqual(len(glob.graph.nodes), len(local.graph.nodes))  # nothing in LTM yet
        self.check_background_global_map(glob)

        first = rospy.ServiceProxy("label_current_node", LabelNode)("charger")
        self.assertEqual(first.status, 0, first.message)
        self.assertGreater(first.node_id, 0)
        session = rospy.ServiceProxy("new_session", NewSession)()
        self.assertEqual(session.status, 0, session.message)
        self.assertEqual(session.map_id, 2)
        paused = rospy.ServiceProxy("set_paused", SetPaused)(True)
        self.assertEqual(paused.status, 0)
        time.sleep(1.0)  # an iteration in flight reports before the count
        count = len(self.infos)
        self.play(LEAD + DT * (PART1 + PART2 - 0.5))
        time.sleep(1.0)
        self.assertEqual(len(self.infos), count, "frames were processed while paused")
        self.check_bad_scans(self.frames)


if __name__ == "__main__":
    rospy.init_node("slam_nodelet_test")
    rostest.rosrun("splam_mm", "slam_nodelet", SlamNodelet)
