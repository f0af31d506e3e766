#!/usr/bin/python3
"""rostest checker of sim_load_order.test: with the Simulator loaded last into sim_manager, the
whole job still starts.

In order, each within a wall-clock timeout: /clock advances (the Simulator was loaded: no onInit
before it held the manager's loader); the Slam nodelet's local map (get_map) has a node (it
receives /scan and the odometry tf); the TopologicalPlanner's latched `status` is IDLE; the
Patrol's label_waypoint labels that node (status 0, a node id > 0, one waypoint).
"""
import sys
import threading
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Clock
from splam_mm.msg import PlannerStatus
from splam_mm.srv import GetMap, LabelWaypoint


class SimLoadOrder(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.clocks = []
        rospy.Subscriber("/clock", Clock, self.on_clock, queue_size=10)

    def on_clock(self, m):
        with self.lock:
            if len(self.clocks) < 2 or m.clock.to_sec() > self.clocks[-1]:
                self.clocks.append(m.clock.to_sec())

    def wait(self, cond, timeout, what):
        end = time.time() + timeout
        while time.time() < end and not rospy.is_shutdown():
            if cond():
                return
            time.sleep(0.1)
        self.fail("timed out (%.0f s wall) waiting for %s" % (timeout, what))

    def local_map_nodes(self):
        try:
            r = rospy.ServiceProxy("get_map", GetMap)(global_map=False, optimized=False)
        except (rospy.ServiceException, rospy.ROSException):
            return 0
        return len(r.graph.nodes) if r.status == 0 else 0

    def test_simulator_loaded_last(self):
        def advancing():
            with self.lock:
                return len(self.clocks) >= 2 and self.clocks[-1] > self.clocks[0]
        self.wait(advancing, 60, "/clock to advance (the Simulator's load)")
        rospy.wait_for_service("get_map", timeout=30)
        self.wait(lambda: self.local_map_nodes() > 0, 60, "a node in the Slam nodelet's local map (get_map)")
        status = rospy.wait_for_message("status", PlannerStatus, timeout=30)
        self.assertEqual(status.state, PlannerStatus.IDLE)
        rospy.wait_for_service("label_waypoint", timeout=30)
        r = rospy.ServiceProxy("label_waypoint", LabelWaypoint)(label="start")
        self.assertEqual(r.status, 0, r.message)
        self.assertGreater(r.node_id, 0)
        self.assertEqual(r.waypoint_count, 1)


if __name__ == "__main__":
    rospy.init_node("sim_load_order_test")
    rostest.rosrun("splam_mm", "sim_load_order_test", SimLoadOrder, sys.argv)
