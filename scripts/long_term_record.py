"""scripts/long_term's recorder: every subscription of the run, each figure written to OUT's CSV
files as it comes; kept across the per-session restarts of the ROS job (one rospy node for the run),
and rebuilt from those files when an interrupted run is resumed (scripts/long_term --resume)."""
import bisect
import csv
import math
import os
import threading
import time

ITER_FIELDS = ["wall", "sim", "session", "node_id", "time_total", "stm", "wm", "ltm", "local_map", "transferred",
               "retrieved", "loop_closure_id", "highest_hypothesis", "highest_value", "loop_rejection",
               "proximity_links", "frames_dropped"]
SAMPLE_FIELDS = ["wall", "sim", "session", "rss_mib", "db_bytes", "wal_bytes", "wm", "ltm"]
GOAL_FIELDS = ["wall", "sim", "session", "goal_seq", "label", "state", "reason", "true_distance", "planning_time",
               "map_time", "global_map_size"]
COLLISION_FIELDS = ["wall", "sim", "session", "kind", "x", "y"]
TRUTH_FIELDS = ["sim", "session", "x", "y", "yaw"]


def keep_sessions(path, fields, last):
    """Rewrites the CSV file at path with its rows of sessions <= last (a resumed run drops what the
    interrupted session wrote); returns those rows."""
    rows = []
    if os.path.exists(path):
        with open(path, newline="") as f:
            rows = [r for r in csv.DictReader(f) if r.get("session", "").isdigit() and int(r["session"]) <= last]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(rows)
    return rows


class CsvLog:
    def __init__(self, path, fields, append=False):
        """A new file with its header, or (append) rows added after an existing file's."""
        new = not (append and os.path.exists(path))
        self.f = open(path, "w" if new else "a", newline="")
        self.w = csv.DictWriter(self.f, fieldnames=fields)
        if new:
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
    """Every subscription of the run; figures under self.lock. resumed: the last session finished by
    an interrupted run in out (its rows are kept, the later ones dropped, the state rebuilt from them),
    0 for a new run."""

    def __init__(self, rospy, m, out, wall0, resumed=0):
        self.rospy, self.m, self.out, self.wall0 = rospy, m, out, wall0
        self.lock = threading.Lock()
        self.session = resumed + 1
        self.truth_t, self.truth_xy = [], []  # 5 Hz
        self.pose, self.yaw, self.sim = None, 0.0, 0.0
        self.n_truth, self.distance, self.last_xy = 0, 0.0, None
        self.node_stamp, self.node_session = {}, {}
        self.closures = []  # (node, match)
        self.last_info = None
        self.patrol = None
        self.accepted = {}
        self.coll_total, self.coll_people, self.people_seen = 0, 0, 0  # over the run
        self.launch_total, self.launch_people = 0, 0  # the simulator's counters: from 0 at each launch
        if resumed:
            self._rebuild(resumed)
        j = os.path.join
        self.iters = CsvLog(j(out, "iterations.csv"), ITER_FIELDS, append=bool(resumed))
        self.goals = CsvLog(j(out, "goals.csv"), GOAL_FIELDS, append=bool(resumed))
        self.colls = CsvLog(j(out, "collisions.csv"), COLLISION_FIELDS, append=bool(resumed))
        self.truth_log = CsvLog(j(out, "truth.csv"), TRUTH_FIELDS, append=bool(resumed))
        self.wps = {}
        S = rospy.Subscriber
        S("ground_truth", m["Odometry"], self.on_truth, queue_size=500)
        S("info", m["Info"], self.on_info, queue_size=200)
        S("status", m["PlannerStatus"], self.on_status, queue_size=200)
        S("patrol_status", m["PatrolStatus"], self.on_patrol, queue_size=50)
        S("collisions", m["UInt32"], self.on_collisions, queue_size=10)
        S("collisions_people", m["UInt32"], self.on_people, queue_size=10)

    def _rebuild(self, last):
        j = os.path.join
        for r in keep_sessions(j(self.out, "iterations.csv"), ITER_FIELDS, last):
            n, c = int(r["node_id"]), int(r["loop_closure_id"])
            self.node_stamp[n], self.node_session[n] = float(r["sim"]), int(r["session"])
            if c > 0:
                self.closures.append((n, c))
        for r in keep_sessions(j(self.out, "truth.csv"), TRUTH_FIELDS, last):
            self.truth_t.append(float(r["sim"]))
            self.truth_xy.append((float(r["x"]), float(r["y"])))
        self.sim = self.truth_t[-1] if self.truth_t else 0.0
        keep_sessions(j(self.out, "goals.csv"), GOAL_FIELDS, last)
        colls = keep_sessions(j(self.out, "collisions.csv"), COLLISION_FIELDS, last)
        self.coll_total = len(colls)
        self.coll_people = self.people_seen = sum(c["kind"] == "person" for c in colls)
        keep_sessions(j(self.out, "samples.csv"), SAMPLE_FIELDS, last)

    def new_launch(self):
        """The ROS job restarts (a new session): the simulator's collision counters start at 0
        again and the robot is carried (not travel)."""
        with self.lock:
            self.launch_total, self.launch_people = 0, 0
            self.last_xy = None
            self.pose = None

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
            new = m.data - self.launch_total
            self.launch_total = m.data
            self.coll_total += max(0, new)
            where = (self.sim, self.pose, self.session)  # now, not when classified
        for _ in range(max(0, new)):
            threading.Timer(0.5, self._classify, args=where).start()  # collisions_people may come just after

    def on_people(self, m):
        with self.lock:
            self.coll_people += max(0, m.data - self.launch_people)
            self.launch_people = m.data

    def _classify(self, sim, pose, sess):
        with self.lock:
            kind = "person" if self.coll_people > self.people_seen else "static"
            if kind == "person":
                self.people_seen += 1
        self._collision(kind, sim, pose, sess)

    def counts(self):
        with self.lock:
            return self.coll_total, self.coll_people
