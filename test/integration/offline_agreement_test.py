#!/usr/bin/python3
"""rostest checker (see offline_agreement.test): the offline outputs of a recorded database agree
with the map the robot used.

Records a small database with splam_replay (a real ACES segment, seeded odometry noise), whose
--trajectory and --grid are the live engine's global map and grid at the end of the run. Every
offline output must be in the run's map frame: splam_export's --g2o vertices and --grid, and the
get_map answer of a Slam node opened on (a copy of) the database and scripts/report's plotted
poses (map_poses.csv) equal the live global map and grid; report --stored draws the stored map
poses (nodes.map_x, map_y, map_theta), which the live global map's optimization moves by a few
decimetres at most."""
import math
import os
import shutil
import sqlite3
import subprocess
import tempfile
import time
import unittest

import rospkg
import rospy
import rostest
from splam_mm.srv import GetMap

FRAMES = 0  # the whole log (~390 nodes, a few s): its loops make the end map differ from chained links
EXACT = (1e-5, 1e-5)  # m, rad: the same poses, through text files of 6 decimals
# m, rad: the global map's own optimization (its back end, root the newest node) moves the stored
# poses of the last local map this little (measured on this log: 0.22 m, 0.012 rad); a reopened
# database anchored elsewhere was off by metres and tenths of a radian.
REFINED = (0.5, 0.05)


def run(cmd, timeout=240):
    done = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, timeout=timeout)
    out = done.stdout.decode(errors="replace")
    if done.returncode != 0:
        raise AssertionError("%s failed (%d):\n%s" % (" ".join(cmd), done.returncode, out))
    return out


def angle(a):
    return math.atan2(math.sin(a), math.cos(a))


def read_g2o(path):
    poses = {}
    with open(path) as f:
        for line in f:
            t = line.split()
            if t and t[0] == "VERTEX_SE2":
                poses[int(t[1])] = (float(t[2]), float(t[3]), float(t[4]))
    return poses


def read_origin(prefix):
    with open(prefix + ".yaml") as f:
        for line in f:
            k, _, v = line.partition(":")
            if k.strip() == "origin":
                return [float(x) for x in v.strip().strip("[]").split(",")]
    raise AssertionError("no origin in %s.yaml" % prefix)


class OfflineAgreement(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="splam_offline_")
        self.db = os.path.join(self.dir, "run.db")
        self.node = None

    def tearDown(self):
        if self.node and self.node.poll() is None:
            self.node.terminate()
            self.node.wait(timeout=20)
        shutil.rmtree(self.dir, ignore_errors=True)

    def assertSamePoses(self, got, want, what, tolerance):
        self.assertEqual(sorted(got), sorted(want), "%s: not the same nodes" % what)
        dxy = max(math.hypot(got[k][0] - want[k][0], got[k][1] - want[k][1]) for k in want)
        dth = max(abs(angle(got[k][2] - want[k][2])) for k in want)
        print("%s: largest difference %.6f m, %.6f rad over %d nodes" % (what, dxy, dth, len(want)))
        self.assertLess(dxy, tolerance[0], what)
        self.assertLess(dth, tolerance[1], what)

    def test_outputs_agree_with_the_stored_map(self):
        log = rospy.get_param("~carmen_log")
        pkg = rospkg.RosPack().get_path("splam_mm")
        live_grid = os.path.join(self.dir, "live_grid")
        frames = ["--max-frames", str(FRAMES)] if FRAMES else []
        # T = 0: no transfer, so that the run (and the stored poses: the last local map) do not depend on
        # this machine's speed; test_engine's EngineReopen covers a database mostly in LTM.
        run(["rosrun", "splam_mm", "splam_replay", "--carmen", log, "--odom-noise", "--seed", "1"] + frames +
            ["--laser-only", "--time-limit", "0", "--db", self.db,
             "--trajectory", os.path.join(self.dir, "live.tum"), "--grid", live_grid])
        db = sqlite3.connect(self.db)
        rows = db.execute("SELECT id, stamp, map_x, map_y, map_theta FROM nodes").fetchall()
        db.close()
        self.assertGreater(len(rows), 50)
        self.assertTrue(all(r[2] is not None for r in rows), "a node without a stored map pose")
        stored = {r[0]: (r[2], r[3], r[4]) for r in rows}
        by_stamp = {round(r[1], 4): r[0] for r in rows}
        live = {}
        with open(os.path.join(self.dir, "live.tum")) as f:
            for line in f:
                t = line.split()
                live[by_stamp[round(float(t[0]), 4)]] = (
                    float(t[1]), float(t[2]), 2 * math.atan2(float(t[6]), float(t[7])))
        self.assertSamePoses(live, stored, "live global map vs stored map poses", REFINED)

        exported_grid = os.path.join(self.dir, "export_grid")
        run(["rosrun", "splam_mm", "splam_export", self.db, "--g2o", os.path.join(self.dir, "export.g2o"),
             "--grid", exported_grid])
        self.assertSamePoses(read_g2o(os.path.join(self.dir, "export.g2o")), live,
                             "splam_export --g2o vs the live global map", EXACT)
        res = 0.05  # m, the grid's resolution
        for a, b in zip(read_origin(exported_grid)[:2], read_origin(live_grid)[:2]):
            self.assertLess(abs(a - b), 0.5 * res, "splam_export --grid origin vs the live grid's")
        with open(exported_grid + ".pgm", "rb") as f, open(live_grid + ".pgm", "rb") as g:
            self.assertEqual(f.read(), g.read(), "splam_export --grid cells vs the live grid's")

        for flags, want, what in (([], live, "the live global map"), (["--stored"], stored, "the stored map poses")):
            report = os.path.join(self.dir, "report" + "".join(flags))
            run(["/usr/bin/python3", os.path.join(pkg, "scripts", "report"), self.db, "--out", report] + flags)
            plotted = {}
            with open(os.path.join(report, "map_poses.csv")) as f:
                next(f)
                for line in f:
                    t = line.split(",")
                    plotted[int(t[0])] = (float(t[2]), float(t[3]), float(t[4]))
            self.assertSamePoses(plotted, want, "scripts/report %s map_poses.csv vs %s" % (" ".join(flags), what),
                                 EXACT)

        reopened = os.path.join(self.dir, "reopened.db")
        shutil.copy(self.db, reopened)  # the Slam node starts a new session in it
        self.node = subprocess.Popen(["rosrun", "splam_mm", "slam_node", "__name:=slam_reopened",
                                      "_database_path:=" + reopened, "_subscribe_rgbd:=false"])
        rospy.wait_for_service("get_map", timeout=60)
        r = rospy.ServiceProxy("get_map", GetMap)(global_map=True, optimized=True)
        self.assertEqual(r.status, 0, r.message)
        served = {n.id: (n.pose.x, n.pose.y, n.pose.theta) for n in r.graph.nodes}
        self.assertSamePoses(served, live, "get_map of the reopened database vs the live global map", EXACT)
        self.node.terminate()
        self.node.wait(timeout=20)
        self.background_optimization(live)

    def background_optimization(self, live):
        """Above global_map/optimize_max_nodes (set to 100 here) the Slam node optimizes the global map
        on its own thread (at the start for a reopened database) and get_map serves that result
        re-anchored on the local map: the live global map (the same optimization of the same graph)
        moved by one rigid transform."""
        reopened = os.path.join(self.dir, "background.db")
        shutil.copy(self.db, reopened)
        self.node = subprocess.Popen(["rosrun", "splam_mm", "slam_node", "__name:=slam_background",
                                      "_database_path:=" + reopened, "_subscribe_rgbd:=false",
                                      "_global_map/optimize_max_nodes:=100"])
        rospy.wait_for_service("get_map", timeout=60)
        get_map = rospy.ServiceProxy("get_map", GetMap)
        deadline = time.time() + 60
        r = get_map(global_map=True, optimized=True)
        while "background optimization of" not in r.message and time.time() < deadline:
            time.sleep(0.5)
            r = get_map(global_map=True, optimized=True)
        self.assertEqual(r.status, 0, r.message)
        self.assertIn("background optimization of %d nodes" % len(live), r.message)
        self.assertIn("; 0 newer nodes as assembled", r.message)
        served = {n.id: (n.pose.x, n.pose.y, n.pose.theta) for n in r.graph.nodes}
        self.assertEqual(sorted(served), sorted(live))
        # The rigid transform (least squares on positions) from the live map onto the served one.
        ids = sorted(live)
        ax = sum(live[k][0] for k in ids) / len(ids)
        ay = sum(live[k][1] for k in ids) / len(ids)
        bx = sum(served[k][0] for k in ids) / len(ids)
        by = sum(served[k][1] for k in ids) / len(ids)
        dot = sum((live[k][0] - ax) * (served[k][0] - bx) + (live[k][1] - ay) * (served[k][1] - by) for k in ids)
        cross = sum((live[k][0] - ax) * (served[k][1] - by) - (live[k][1] - ay) * (served[k][0] - bx) for k in ids)
        th = math.atan2(cross, dot)
        c, s = math.cos(th), math.sin(th)
        moved = {k: (bx + c * (live[k][0] - ax) - s * (live[k][1] - ay), by + s * (live[k][0] - ax) + c * (live[k][1] - ay),
                     angle(live[k][2] + th)) for k in ids}
        print("background: live map moved by %.4f rad onto the served one" % th)
        self.assertSamePoses(served, moved, "get_map above optimize_max_nodes vs the live global map moved rigidly",
                             (1e-3, 1e-4))


if __name__ == "__main__":
    rospy.init_node("offline_agreement_test")
    rostest.rosrun("splam_mm", "offline_agreement", OfflineAgreement)
