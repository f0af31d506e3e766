#!/usr/bin/python3
"""rostest checker of sim_lockstep.test (clock_mode lockstep, ceiling x4, the Slam's sim_ack).

Over 30 s of simulated driving along the corridor route: the simulated clock never runs faster
than 4 x the wall clock (+5%: the sampling of both clocks); the Slam nodelet's `info` reports
frames_dropped 0 in every iteration (the simulator waited for it instead of the mailbox replacing
a frame); and the iterations cover the drive: at least one per 1.25 s of simulated time
(acquisition_period A = 1 s), with no gap longer than 2 s between two of them.
"""
import sys
import threading
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock
from splam_mm.msg import Info

SPEED, WINDOW = 4.0, 30.0


class SimLockstep(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.clock = []  # (wall, sim)
        self.infos = []
        rospy.Subscriber("/clock", Clock, self.on_clock, queue_size=100)
        rospy.Subscriber("info", Info, self.on_info, queue_size=100)

    def on_clock(self, m):
        with self.lock:
            self.clock.append((time.time(), m.clock.to_sec()))

    def on_info(self, m):
        with self.lock:
            self.infos.append((m.header.stamp.to_sec(), m.frames_dropped))

    def test_lockstep(self):
        end = time.time() + 150
        while time.time() < end:
            with self.lock:
                if len(self.infos) >= 2 and self.infos[-1][0] - self.infos[0][0] >= WINDOW:
                    break
            time.sleep(0.2)
        with self.lock:
            clock, infos = list(self.clock), list(self.infos)
        self.assertGreaterEqual(len(infos), 2, "no SLAM iterations")
        span = infos[-1][0] - infos[0][0]
        self.assertGreaterEqual(span, WINDOW, "only %.1f s simulated in 150 s wall" % span)
        # The ceiling, over windows of >= 5 s wall (the clock messages arrive in bursts, and a late
        # delivery at a window's start shortens its wall time: over 2 s a 0.1 s delay read as x4.23).
        k, fastest = 0, 0.0
        for j in range(len(clock)):
            while k + 1 < j and clock[j][0] - clock[k + 1][0] >= 5.0:
                k += 1
            if clock[j][0] - clock[k][0] >= 5.0:
                fastest = max(fastest, (clock[j][1] - clock[k][1]) / (clock[j][0] - clock[k][0]))
        self.assertGreater(fastest, 0.0, "no 5 s window of /clock")
        self.assertLessEqual(fastest, SPEED * 1.05, "sim clock at x%.2f over 5 s wall (ceiling x%g)" % (fastest, SPEED))
        self.assertEqual(max(d for _, d in infos), 0, "frames dropped in lockstep")
        stamps = [t for t, _ in infos]
        self.assertGreaterEqual(len(stamps), span / 1.25, "%d iterations over %.1f s simulated" % (len(stamps), span))
        gaps = [b - a for a, b in zip(stamps, stamps[1:])]
        self.assertLess(max(gaps), 2.0, "a %.2f s gap between iterations" % max(gaps))


if __name__ == "__main__":
    rospy.init_node("sim_lockstep_test")
    rostest.rosrun("splam_mm", "sim_lockstep", SimLockstep, sys.argv)
