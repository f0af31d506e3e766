"""scripts/long_term's run: the ROS job, the recorder of every figure, the session loop.
Files in OUT are written as the run goes (an interrupted run keeps its figures)."""
import bisect
import csv
import json
import math
import os
import random
import signal
import socket
import subprocess
import threading
import time

from splam_workspace import free_port  # (scripts/splam_workspace.py)
from long_term_report import horn_ate  # (scripts/long_term_report.py)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
WORLD = os.path.join(ROOT, "config", "worlds", "office_long_term.yaml")
SESSION_DOORS = ["S0", "S3", "N0", "N3", "S4", "N4"]  # off the patrol; redrawn for each session
OBSTACLE_PERIOD = 0.2  # s: ObstacleDetection at 5 Hz (move_base's obstacle layers run at 5-10 Hz), not 15
ITER_FIELDS = ["wall", "sim", "session", "node_id", "time_total", "stm", "wm", "ltm", "local_map", "transferred",
               "retrieved", "loop_closure_id", "highest_hypothesis", "highest_value", "loop_rejection",
               "proximity_links", "frames_dropped"]
SAMPLE_FIELDS = ["wall", "sim", "session", "rss_mib", "db_bytes", "wal_bytes", "wm", "ltm"]
GOAL_FIELDS = ["wall", "sim", "session", "goal_seq", "label", "state", "reason", "true_distance", "planning_time",
               "map_time", "global_map_size"]


class CsvLog:
    def __init__(self, path, fields):
        self.f = open(path, "w", newline="")
        self.w = csv.DictWriter(self.f, fieldnames=fields)
        self.w.writeheader()
        self.n = 0

    def row(self, **kv):
        self.w.writerow(kv)
        self.n += 1
        if self.n % 20 == 0:
            self.f.flush()

    def close(self):
        self.f.close()


class Recorder:
    """Every subscription of the run; figures under self.lock."""

    def __init__(self, rospy, m, out, wall0):
        self.rospy, self.m, self.out, self.wall0 = rospy, m, out, wall0
        self.lock = threading.Lock()
        self.session = 1
        self.truth_t, self.truth_xy = [], []  # 5 Hz
        self.pose, self.yaw, self.sim = None, 0.0, 0.0
        self.n_truth, self.distance, self.last_xy = 0, 0.0, None
        self.node_stamp, self.node_session = {}, {}
        self.closures = []  # (node, match)
        self.last_info = None
        self.patrol = None
        self.accepted = {}
        self.coll_total, self.coll_people, self.people_seen = 0, 0, 0
        self.iters = CsvLog(os.path.join(out, "iterations.csv"), ITER_FIELDS)
        self.goals = CsvLog(os.path.join(out, "goals.csv"), GOAL_FIELDS)
        self.colls = CsvLog(os.path.join(out, "collisions.csv"), ["wall", "sim", "session", "kind", "x", "y"])
        self.truth_log = CsvLog(os.path.join(out, "truth.csv"), ["sim", "session", "x", "y", "yaw"])
        self.wps = {}
        S = rospy.Subscriber
        S("ground_truth", m["Odometry"], self.on_truth, queue_size=500)
        S("info", m["Info"], self.on_info, queue_size=200)
        S("status", m["PlannerStatus"], self.on_status, queue_size=200)
        S("patrol_status", m["PatrolStatus"], self.on_patrol, queue_size=50)
        S("collisions", m["UInt32"], self.on_collisions, queue_size=10)
        S("collisions_people", m["UInt32"], self.on_people, queue_size=10)

    def wall(self):
        return time.time() - self.wall0

    def on_truth(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        t = msg.header.stamp.to_sec()
        with self.lock:
            if self.last_xy is not None:
                d = math.hypot(p.x - self.last_xy[0], p.y - self.last_xy[1])
                if d < 1.0:  # a teleport is not travel
                    self.distance += d
            self.last_xy = (p.x, p.y)
            self.pose, self.sim = (p.x, p.y), t
            self.yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
            self.n_truth += 1
            if self.n_truth % 10 == 1:
                self.truth_t.append(t)
                self.truth_xy.append((p.x, p.y))
                self.truth_log.row(sim="%.2f" % t, session=self.session, x="%.3f" % p.x, y="%.3f" % p.y,
                                   yaw="%.3f" % self.yaw)

    def truth_at(self, t):
        with self.lock:
            i = bisect.bisect_left(self.truth_t, t)
            if i <= 0 or i >= len(self.truth_t):
                return self.truth_xy[min(max(i, 0), len(self.truth_xy) - 1)] if self.truth_xy else (0.0, 0.0)
            t0, t1 = self.truth_t[i - 1], self.truth_t[i]
            a, b = self.truth_xy[i - 1], self.truth_xy[i]
        f = (t - t0) / (t1 - t0) if t1 > t0 else 0.0
        if math.hypot(b[0] - a[0], b[1] - a[1]) > 1.0:  # across a teleport: the nearer sample
            return a if f < 0.5 else b
        return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]))

    def on_info(self, m):
        t = m.header.stamp.to_sec()
        with self.lock:
            s = self.session
            self.node_stamp[m.node_id] = t
            self.node_session[m.node_id] = s
            if m.loop_closure_id > 0:
                self.closures.append((m.node_id, m.loop_closure_id))
            self.last_info = m
            self.iters.row(wall="%.2f" % self.wall(), sim="%.2f" % t, session=s, node_id=m.node_id,
                           time_total="%.4f" % m.time_total, stm=m.stm_size, wm=m.wm_size, ltm=m.ltm_size,
                           local_map=m.local_map_size, transferred=m.transferred, retrieved=m.retrieved,
                           loop_closure_id=m.loop_closure_id, highest_hypothesis=m.highest_hypothesis,
                           highest_value="%.4f" % m.highest_value, loop_rejection=m.loop_rejection,
                           proximity_links=m.proximity_links,
                           frames_dropped=getattr(m, "frames_dropped", -1))

    def on_status(self, s):
        P = self.m["PlannerStatus"]
        t = s.header.stamp.to_sec()
        if s.state == P.ACCEPTED:
            with self.lock:
                self.accepted[s.goal_seq] = s
            return
        if s.state not in (P.REACHED, P.FAILED, P.CANCELED):
            return
        with self.lock:
            acc = self.accepted.pop(s.goal_seq, None)
            sess = self.session
        if acc is None:
            return  # an end already recorded, or a goal from before the recorder
        dist = float("nan")
        if s.goal_label in self.wps:
            x, y = self.truth_at(t)
            dist = math.hypot(x - self.wps[s.goal_label][0], y - self.wps[s.goal_label][1])
        name = {P.REACHED: "REACHED", P.FAILED: "FAILED", P.CANCELED: "CANCELED"}[s.state]
        self.goals.row(wall="%.2f" % self.wall(), sim="%.2f" % t, session=sess, goal_seq=s.goal_seq,
                       label=s.goal_label, state=name, reason=s.reason, true_distance="%.3f" % dist,
                       planning_time="%.6f" % acc.planning_time, map_time="%.6f" % acc.map_time,
                       global_map_size=acc.global_map_size)

    def on_patrol(self, m):
        with self.lock:
            self.patrol = m

    def _collision(self, kind, sim, pose, sess):
        x, y = pose or (float("nan"), float("nan"))
        self.colls.row(wall="%.2f" % self.wall(), sim="%.2f" % sim, session=sess, kind=kind, x="%.2f" % x, y="%.2f" % y)
        self.colls.f.flush()

    def on_collisions(self, m):
        with self.lock:
            new = m.data - self.coll_total
            self.coll_total = m.data
            where = (self.sim, self.pose, self.session)  # now, not when classified
        for _ in range(max(0, new)):
            threading.Timer(0.5, self._classify, args=where).start()  # collisions_people may come just after

    def on_people(self, m):
        with self.lock:
            self.coll_people = m.data

    def _classify(self, sim, pose, sess):
        with self.lock:
            kind = "person" if self.coll_people > self.people_seen else "static"
            if kind == "person":
                self.people_seen += 1
        self._collision(kind, sim, pose, sess)

    def counts(self):
        with self.lock:
            return self.coll_total, self.coll_people


def wait_for(cond, timeout, what):
    end = time.time() + timeout
    while time.time() < end:
        if cond():
            return
        time.sleep(0.05)
    raise RuntimeError("timed out waiting for " + what)


class Job:
    """The session loop on a running sim_patrol.launch."""

    def __init__(self, a, out, rospy, m, rec, charger, wps, route):
        self.a, self.out, self.rospy, self.m, self.rec = a, out, rospy, m, rec
        self.charger, self.wps, self.route = charger, wps, route
        self.rng = random.Random(a.seed)
        P = rospy.ServiceProxy
        self.label = P("label_waypoint", m["LabelWaypoint"])
        self.setw = P("set_waypoints", m["SetWaypoints"])
        self.cancel = P("cancel_goal", m["CancelGoal"])
        self.paused = P("set_paused", m["SetPaused"])
        self.teleport = P("teleport", m["SimTeleport"])
        self.door = P("set_door", m["SimSetDoor"])
        self.new_session = P("new_session", m["NewSession"])
        self.get_map = P("get_map", m["GetMap"])
        self.cmd = rospy.Publisher("cmd_vel", m["Twist"], queue_size=1)
        self.front = float("inf")  # m, nearest laser return within 25 deg of straight ahead
        rospy.Subscriber("scan", m["LaserScan"], self.on_scan, queue_size=2)
        self.rows = []
        self.labeled = {}  # waypoint -> its node and the node's true position (run.json)
        self.last_progress = 0.0
        self.on_session = lambda: None

    def on_scan(self, msg):
        best = float("inf")
        for i, r in enumerate(msg.ranges):
            a = msg.angle_min + i * msg.angle_increment
            if abs(a) < 0.44 and msg.range_min < r < msg.range_max:
                best = min(best, r)
        self.front = best

    def sim(self):
        with self.rec.lock:
            return self.rec.sim

    def progress(self, k, t0_sim, t0_wall, force=False):
        if not force and time.time() - self.last_progress < 30.0:
            return
        self.last_progress = time.time()
        r = self.rec
        with r.lock:
            p, info, sim = r.patrol, r.last_info, r.sim
        cyc = sum(row["cycles"] for row in self.rows) + (p.cycles if p else 0)
        ok = sum(row["reached"] for row in self.rows) + (p.successes if p else 0)
        att = sum(row["attempted"] for row in self.rows) + ((p.successes + p.failures) if p else 0)
        tot, ppl = r.counts()
        speed = (sim - t0_sim) / max(1e-3, time.time() - t0_wall)
        print("[long_term] session %d/%d  sim %.1f/%.0f min  cycles %d  waypoints %d/%d  collisions static %d people %d"
              "  WM %s LTM %s  x%.2f real time  wall %.1f min" % (
                  k, self.a.sessions, (sim - t0_sim) / 60.0, self.a.session_min, cyc, ok, att, tot - ppl, ppl,
                  info.wm_size if info else "-", info.ltm_size if info else "-", speed, r.wall() / 60.0), flush=True)

    def map_and_label(self):
        """Session 1: the scripted route `patrol` runs from the start; label each waypoint when the
        robot is within 0.4 m of it (wp1 at the start, the rest in the route's order)."""
        r = self.rec
        wait_for(lambda: r.node_stamp, 300, "the first node")
        for name in sorted(self.wps):
            wx, wy = self.wps[name]
            if name != "wp1":  # wp1 is where the robot starts: labeled at once (its first node)
                wait_for(lambda: r.pose and math.hypot(r.pose[0] - wx, r.pose[1] - wy) < 0.4, 3600, "near " + name)
            res = self.label(name)
            if res.status != 0:
                raise RuntimeError("label %s: %s" % (name, res.message))
            wait_for(lambda: res.node_id in r.node_stamp, 30, "node %d" % res.node_id)
            # The ground truth must cover the node's stamp (under load its subscription can connect
            # seconds after the first node: a waypoint must never be placed at a default).
            wait_for(lambda: r.truth_t and r.truth_t[-1] >= r.node_stamp[res.node_id], 60,
                     "the ground truth at node %d" % res.node_id)
            # From now on the waypoint is where its node truly is (REACHED distances are to it).
            self.wps[name] = r.truth_at(r.node_stamp[res.node_id])
            self.labeled[name] = dict(node=res.node_id, x=self.wps[name][0], y=self.wps[name][1])
            print("[long_term] labeled %s: node %d at true (%.2f, %.2f)" % ((name, res.node_id) + self.wps[name]), flush=True)
        # The route ends back at WP1, stopped.
        wait_for(lambda: r.pose and math.hypot(r.pose[0] - self.wps["wp1"][0], r.pose[1] - self.wps["wp1"][1]) < 0.6,
                 3600, "the end of the route")
        time.sleep(1.0)

    def stop_patrol(self):
        self.setw([], False, False)
        try:
            self.cancel()
        except Exception:  # noqa: BLE001
            pass
        for _ in range(5):
            self.cmd.publish(self.m["Twist"]())
            time.sleep(0.05)

    def carry_to_charger(self, k):
        """End of a session: pause the SLAM, carry the robot to the charger (a seeded placement
        within 0.15 m / 0.1 rad), reset odometry (the simulator's next session: its population and
        exposure), redraw the session doors, start the Slam's new session, resume."""
        self.stop_patrol()
        time.sleep(1.0)
        if self.paused(True).status != 0:
            raise RuntimeError("set_paused failed")
        time.sleep(1.0)
        x, y, th = self.charger
        pose = self.m["Pose2D"](x + self.rng.uniform(-0.15, 0.15), y + self.rng.uniform(-0.15, 0.15),
                                math.radians(th) + self.rng.uniform(-0.1, 0.1))
        res = self.teleport(pose, True)
        if res.status != 0:
            raise RuntimeError("teleport: " + res.message)
        r = self.rec
        wait_for(lambda: r.pose and math.hypot(r.pose[0] - pose.x, r.pose[1] - pose.y) < 0.3, 30, "the charger")
        doors = []
        for d in SESSION_DOORS:
            o = self.rng.random() < 0.5
            self.door(d, o)
            doors.append("%s %s" % (d, "open" if o else "closed"))
        with r.lock:
            r.session = k
        res = self.new_session()
        if self.paused(False).status != 0:
            raise RuntimeError("set_paused failed")
        return "map %d; doors: %s" % (res.map_id, ", ".join(doors))

    def relocalize(self, k, until_sim):
        """Drives the patrol's loop (the world's route `patrol`, from the charger: main corridor,
        room S1, the N-S corridor, the hall and back) steering on the ground truth, as an operator
        would, until a loop closure ties a node of session k to an earlier session; returns the
        simulated seconds of driving, or None at until_sim (the session's end). Someone in the way:
        in the main corridor it takes the other lane, elsewhere it waits. (Back and forth over a
        few metres would not do: the new session's own nodes of the way out then explain the images
        of the way back better than the earlier sessions' nodes.)"""
        r, rospy = self.rec, self.rospy
        t0 = self.sim()
        route = [(p[0], p[1]) for p in self.route]
        i, found, lane = 1, False, 18.0
        while self.sim() < until_sim and not rospy.is_shutdown():
            with r.lock:
                found = self.joined_to_first(k)
                p, yaw = r.pose, r.yaw
            if found:
                break
            self.progress(k, t0, self.session_wall0)
            if p is None:
                time.sleep(0.05)
                continue
            tx, ty = route[i]
            corridor_leg = abs(ty - 18.0) < 0.3 and abs(route[i - 1][1] - 18.0) < 0.3
            if corridor_leg and self.front < 1.2:  # someone in the way: the other lane (2.5 m wide)
                lane = 18.75 if lane < 18.4 else 18.0
            if corridor_leg:
                ty = lane
            if math.hypot(tx - p[0], ty - p[1]) < 0.3:
                i = (i + 1) % len(route)
                lane = 18.0
                continue
            err = math.atan2(math.sin(yaw - math.atan2(ty - p[1], tx - p[0])), math.cos(yaw - math.atan2(ty - p[1], tx - p[0])))
            t = self.m["Twist"]()
            t.angular.z = max(-0.6, min(0.6, -2.0 * err))
            t.linear.x = 0.3 if abs(err) < 0.6 and self.front > 0.6 else 0.0
            self.cmd.publish(t)
            rospy.sleep(0.1)  # simulated time
        for _ in range(5):
            self.cmd.publish(self.m["Twist"]())
            time.sleep(0.05)
        return (self.sim() - t0) if found else None

    def joined_to_first(self, k):
        """True when a loop closure chain ties session k to session 1's map (where the waypoints
        are labeled): a closure to a session already joined (rec.lock held)."""
        joined = {1}
        changed = True
        while changed:
            changed = False
            for n, c in self.rec.closures:
                a, b = self.rec.node_session.get(n), self.rec.node_session.get(c)
                if a and b and (a in joined) != (b in joined):
                    joined |= {a, b}
                    changed = True
        return k in joined

    def patrol_until(self, k, end_sim, t0_sim, t0_wall):
        """Patrols wp1..wp4 (a new list: the Patrol's counters restart) until simulated end_sim."""
        with self.rec.lock:
            self.rec.patrol = None
        res = self.setw([self.m["Waypoint"](0, n) for n in sorted(self.wps)], True, False)
        if res.status != 0:  # e.g. the waypoints' map is not joined after all: no patrol this session
            print("[long_term] session %d: set_waypoints refused: %s" % (k, res.message), flush=True)
            return None
        while self.sim() < end_sim and not self.rospy.is_shutdown():
            self.progress(k, t0_sim, t0_wall)
            time.sleep(0.5)
        with self.rec.lock:
            p = self.rec.patrol
        self.stop_patrol()
        return p

    def ate(self):
        """Global map (WM + LTM, optimized) rigidly aligned on the ground truth at the node stamps
        (Horn, 2D): (nodes, links, RMS error m, sessions joined in the largest map)."""
        res = self.get_map(global_map=True, optimized=True)
        if res.status != 0:
            return None
        with self.rec.lock:
            stamps = dict(self.rec.node_stamp)
        pairs = [((n.pose.x, n.pose.y), self.rec.truth_at(stamps.get(n.id, n.stamp))) for n in res.graph.nodes]
        if len(pairs) < 3:
            return None
        maps = set(nd.map_id for nd in res.graph.nodes)
        return len(res.graph.nodes), len(res.graph.links), horn_ate(pairs), len(maps)

    def session_row(self, k, t0_sim, t0_wall, dist0, coll0, patrol, reloc, note):
        r = self.rec
        sim, wall = self.sim(), time.time()
        tot, ppl = r.counts()
        with r.lock:
            within = sum(1 for n, c in r.closures if r.node_session.get(n) == k and r.node_session.get(c, 0) == k)
            across = sum(1 for n, c in r.closures if r.node_session.get(n) == k and r.node_session.get(c, k) < k)
            dist = r.distance - dist0
            info = r.last_info
            joined = self.joined_to_first(k)
        g = self.ate()
        row = dict(session=k, sim_min=(sim - t0_sim) / 60.0, wall_min=(wall - t0_wall) / 60.0,
                   speed=(sim - t0_sim) / max(1e-3, wall - t0_wall), distance=dist,
                   cycles=patrol.cycles if patrol else 0, reached=patrol.successes if patrol else 0,
                   attempted=(patrol.successes + patrol.failures) if patrol else 0,
                   coll_static=(tot - ppl) - (coll0[0] - coll0[1]), coll_people=ppl - coll0[1],
                   reloc_s=reloc, closures_within=within, closures_across=across, joined=joined,
                   wm=info.wm_size if info else 0, ltm=info.ltm_size if info else 0,
                   nodes=g[0] if g else 0, links=g[1] if g else 0, ate=g[2] if g else float("nan"),
                   maps=g[3] if g else 0, note=note)
        self.rows.append(row)
        with open(os.path.join(self.out, "sessions.json"), "w") as f:
            json.dump(self.rows, f, indent=1)
        print("[long_term] session %d done: %s" % (k, json.dumps(row)), flush=True)
        return row

    def run_sessions(self):
        a, r = self.a, self.rec
        for k in range(1, a.sessions + 1):
            t0_wall = self.session_wall0 = time.time()
            reloc, note = None, ""
            with r.lock:  # the session's distance and collisions: from here (the drive included)
                dist0, coll0 = r.distance, (r.coll_total, r.coll_people)
            if k == 1:
                self.map_and_label()
                with open(os.path.join(self.out, "labeled.json"), "w") as f:
                    json.dump(self.labeled, f, indent=1)
                with r.lock:
                    t0_sim = r.node_stamp[min(r.node_stamp)]
                note = "mapped the loop, wp1..wp4 labeled"
            else:
                note = self.carry_to_charger(k)
                t0_sim = self.sim()
                with r.lock:
                    r.patrol = None  # the progress line counts this session's patrol only
                reloc = self.relocalize(k, t0_sim + a.session_min * 60.0)
                if reloc is None:
                    note += "; NOT re-localized (drove the loop the whole session)"
            patrol = None
            if k == 1 or reloc is not None:
                patrol = self.patrol_until(k, t0_sim + a.session_min * 60.0, t0_sim, t0_wall)
            self.progress(k, t0_sim, t0_wall, force=True)
            self.session_row(k, t0_sim, t0_wall, dist0, coll0, patrol, reloc, note)
            with r.lock:
                for log in (r.iters, r.goals, r.colls, r.truth_log):
                    log.f.flush()
            self.on_session()  # report.md and the plots so far


def sampler(rec, out, db, stop):
    log = CsvLog(os.path.join(out, "samples.csv"), SAMPLE_FIELDS)
    while not stop.is_set():
        with rec.lock:
            info, sim, sess = rec.last_info, rec.sim, rec.session
        log.row(wall="%.1f" % rec.wall(), sim="%.1f" % sim, session=sess, rss_mib="%.1f" % rss_mib("__name:=sim_manager"),
                db_bytes=file_size(db), wal_bytes=file_size(db + "-wal"), wm=info.wm_size if info else 0,
                ltm=info.ltm_size if info else 0)
        log.f.flush()
        stop.wait(10.0)
    log.close()


def file_size(path):
    try:
        return os.path.getsize(path)
    except OSError:
        return 0


def rss_mib(pattern):
    """RSS (MiB) of the oldest process whose command line contains pattern (the nodelet manager)."""
    try:
        pid = subprocess.check_output(["pgrep", "-f", "-o", pattern], text=True).split()[0]
        with open("/proc/%s/status" % pid) as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except Exception:  # noqa: BLE001
        pass
    return float("nan")


def write_slam_config(a, path):
    import yaml
    with open(os.path.join(ROOT, "config", "slam.yaml")) as f:
        c = yaml.safe_load(f)
    c["memory"]["time_limit"] = a.time_limit
    c["memory"]["graph_reduction"] = bool(a.graph_reduction)
    c["memory"]["transfer_rule"] = a.transfer_rule
    c["features"]["detector"] = a.detector
    c["vocabulary"]["binary_index"] = "hierarchical"  # used by the binary detectors only
    with open(path, "w") as f:
        f.write("# config/slam.yaml with scripts/long_term's memory/time_limit, memory/graph_reduction, "
                "memory/transfer_rule, features/detector and vocabulary/binary_index\n")
        yaml.safe_dump(c, f, default_flow_style=False)


def world_routes(path):
    import yaml
    with open(path) as f:
        routes = yaml.safe_load(f)["routes"]
    wps = {"wp%d" % (i + 1): (p[0], p[1]) for i, p in enumerate(routes["waypoints"])}
    return wps, routes["charger"][0], routes["patrol"]


def machine():
    try:
        commit = subprocess.check_output(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"], text=True).strip()
        dirty = subprocess.call(["git", "-C", ROOT, "diff", "--quiet", "HEAD"]) != 0
    except Exception:  # noqa: BLE001
        commit, dirty = "unknown", False
    return dict(commit=commit + ("+changes" if dirty else ""), cpus=os.cpu_count(), load=os.getloadavg(),
                host=socket.gethostname(), date=time.strftime("%Y-%m-%d %H:%M:%S %Z"))


def start_core(out):
    """roscore on a free port, /use_sim_time set (before this process's rospy node: its
    subscriptions must be connected before the robot moves)."""
    port = free_port()
    env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port, ROS_LOG_DIR=out)
    os.environ.update(env)
    log = open(os.path.join(out, "roslaunch.log"), "w")
    core = subprocess.Popen(["roscore", "-p", str(port)], stdout=log, stderr=log, env=env, start_new_session=True)
    import rosgraph
    master = rosgraph.Master("/long_term", master_uri=env["ROS_MASTER_URI"])
    wait_for(lambda: _has_param(master, "/run_id"), 60, "roscore")
    master.setParam("/use_sim_time", True)
    return core, log, env


def start_launch(a, db, slam_yaml, log, env):
    return subprocess.Popen(
        ["roslaunch", "splam_mm", "sim_patrol.launch", "world:=" + WORLD, "route:=patrol", "clock_mode:=lockstep",
         "speed:=%g" % a.speed, "seed:=%d" % a.seed, "database_path:=" + db, "slam_config:=" + slam_yaml,
         "obstacle_period:=%g" % OBSTACLE_PERIOD,
         "camera_width:=%d" % a.camera_width, "camera_height:=%d" % a.camera_height,
         "camera_rate:=%g" % a.camera_rate],
        stdout=log, stderr=log, env=env, start_new_session=True)


def _has_param(master, name):
    try:
        master.getParam(name)
        return True
    except Exception:  # noqa: BLE001
        return False


def messages():
    from geometry_msgs.msg import Pose2D, Twist
    from sensor_msgs.msg import LaserScan
    from nav_msgs.msg import Odometry
    from std_msgs.msg import UInt32
    from splam_mm.msg import Info, PatrolStatus, PlannerStatus, Waypoint
    from splam_mm.srv import (CancelGoal, GetMap, LabelWaypoint, NewSession, SetPaused, SetWaypoints, SimSetDoor,
                              SimTeleport)
    return dict(Odometry=Odometry, UInt32=UInt32, Info=Info, PatrolStatus=PatrolStatus, PlannerStatus=PlannerStatus,
                Waypoint=Waypoint, LabelWaypoint=LabelWaypoint, SetWaypoints=SetWaypoints, GetMap=GetMap,
                NewSession=NewSession, SimTeleport=SimTeleport, SimSetDoor=SimSetDoor, CancelGoal=CancelGoal,
                Pose2D=Pose2D, Twist=Twist, SetPaused=SetPaused, LaserScan=LaserScan)


def run(a, out, lt):
    wall0 = time.time()
    db = os.path.join(out, "long_term.db")
    slam_yaml = os.path.join(out, "slam.yaml")
    write_slam_config(a, slam_yaml)
    wps, charger, route = world_routes(WORLD)
    meta = dict(args=vars(a), world=os.path.relpath(WORLD, ROOT), waypoints=wps, charger=charger,
                session_doors=SESSION_DOORS, start=machine())
    with open(os.path.join(out, "run.json"), "w") as f:
        json.dump(meta, f, indent=1)
    print("[long_term] %d sessions of %g simulated min, T = %g s, graph reduction %s, clock lockstep <= x%g; "
          "writing %s" % (a.sessions, a.session_min, a.time_limit, "on" if a.graph_reduction else "off", a.speed, out),
          flush=True)
    def on_term(signum, frame):
        raise SystemExit("signal %d" % signum)  # the finally below stops the ROS processes
    signal.signal(signal.SIGTERM, on_term)
    core, log, env = start_core(out)
    procs = [core]
    stop = threading.Event()
    rc = 1
    try:
        import rospy
        rospy.init_node("long_term", disable_signals=True)
        m = messages()
        rec = Recorder(rospy, m, out, wall0)
        rec.wps = wps
        procs.insert(0, start_launch(a, db, slam_yaml, log, env))
        threading.Thread(target=sampler, args=(rec, out, db, stop), daemon=True).start()
        rospy.wait_for_service("label_waypoint", timeout=180)
        job = Job(a, out, rospy, m, rec, charger, wps, route)
        job.on_session = lambda: lt.finish(out, quiet=True)
        meta["labeled"] = job.labeled  # filled as session 1 labels them
        job.run_sessions()
        rc = 0
    except (Exception, SystemExit, KeyboardInterrupt) as ex:  # noqa: BLE001
        print("[long_term] stopped: %s" % ex, flush=True)
    finally:
        stop.set()
        meta["end"] = machine()
        meta["wall_min"] = (time.time() - wall0) / 60.0
        with open(os.path.join(out, "run.json"), "w") as f:
            json.dump(meta, f, indent=1)
        for p in procs:
            try:
                os.killpg(p.pid, signal.SIGINT)
                p.wait(timeout=60)
            except Exception:  # noqa: BLE001
                os.killpg(p.pid, signal.SIGKILL)
        try:
            rec.iters.close()
            rec.goals.close()
            rec.colls.close()
            rec.truth_log.close()
        except Exception:  # noqa: BLE001
            pass
        lt.finish(out, final=True)
    return rc
