"""scripts/long_term's run: the session loop, one launch of the ROS job per session (the robot is
shut down at a session's end, as the paper's was), a snapshot of the database after each finished
session (what --resume continues from). Files in OUT are written as the run goes (an interrupted
run keeps its figures)."""
import json
import math
import os
import random
import shutil
import signal
import socket
import subprocess
import threading
import time

from splam_workspace import free_port  # (scripts/splam_workspace.py)
from long_term_report import horn_ate  # (scripts/long_term_report.py)
from long_term_record import CsvLog, Recorder, SAMPLE_FIELDS  # (scripts/long_term_record.py)

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, ".."))
WORLD = os.path.join(ROOT, "config", "worlds", "office_long_term.yaml")
SESSION_DOORS = ["S0", "S3", "N0", "N3", "S4", "N4"]  # off the patrol; redrawn for each session
OBSTACLE_PERIOD = 0.2  # s: ObstacleDetection at 5 Hz (move_base's obstacle layers run at 5-10 Hz), not 15
def wait_for(cond, timeout, what):
    end = time.time() + timeout
    while time.time() < end:
        if cond():
            return
        time.sleep(0.05)
    raise RuntimeError("timed out waiting for " + what)


class Job:
    """The session loop: launcher(k, args) starts sim_patrol.launch for session k with extra
    roslaunch args and returns its process."""

    def __init__(self, a, out, rospy, m, rec, charger, wps, route, launcher):
        self.a, self.out, self.rospy, self.m, self.rec = a, out, rospy, m, rec
        self.charger, self.wps, self.route, self.launcher = charger, wps, route, launcher
        self.launch = None
        self.launch_log_pos = 0  # roslaunch.log's size when this session's launch started (check_job)
        P = rospy.ServiceProxy
        self.label = P("label_waypoint", m["LabelWaypoint"])
        self.setw = P("set_waypoints", m["SetWaypoints"])
        self.cancel = P("cancel_goal", m["CancelGoal"])
        self.door = P("set_door", m["SimSetDoor"])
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
        self.check_job()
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

    def check_job(self):
        """Raises if a node of this session's launch died (roslaunch's own log, since the launch):
        a job without its Slam or planners would leave the robot standing for the session."""
        path = os.path.join(self.out, "roslaunch.log")
        try:
            with open(path, errors="replace") as f:
                f.seek(self.launch_log_pos)
                died = [line.strip() for line in f if "process has died" in line]
        except OSError:
            return
        if died:
            raise RuntimeError("a node of the ROS job died (%s): %s" % (path, died[0][:300]))
        if self.launch is not None and self.launch.poll() is not None:
            raise RuntimeError("roslaunch exited with status %s (%s)" % (self.launch.returncode, path))

    def wait_for_job(self, service, timeout):
        """wait_for_service that fails at once when the job dies meanwhile (check_job)."""
        end = time.time() + timeout
        while True:
            try:
                self.rospy.wait_for_service(service, timeout=5)
                return
            except self.rospy.ROSException:
                self.check_job()
                if time.time() > end:
                    raise RuntimeError("timed out waiting for the %s service (%.0f s)" % (service, timeout))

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

    def start_session(self, k):
        """Starts the ROS job of session k: session 1 on an empty database, driving the route
        `patrol`; session k > 1 on the database as session k - 1 left it, the robot carried to the
        charger (a seeded placement within 0.15 m / 0.1 rad; odometry from 0), the simulator's clock
        going on and its session k - 1 begun (that population and exposure), some doors changed
        (seeded); the Slam nodelet starts a new session as it opens the database. Returns the note."""
        r = self.rec
        rng = random.Random(self.a.seed * 1000 + k)  # per session: a resumed run draws the same
        args = ["route:=patrol", "delete_database_on_start:=true"]
        if k > 1:
            x, y, th = self.charger
            pose = (x + rng.uniform(-0.15, 0.15), y + rng.uniform(-0.15, 0.15), math.radians(th) + rng.uniform(-0.1, 0.1))
            with r.lock:
                resume = r.sim  # the stamp is 1 s + the simulator's clock: one simulated second later
            args = ["delete_database_on_start:=false", "resume_time:=%.3f" % resume, "resume_session:=%d" % (k - 1),
                    "start_pose:=[%.4f, %.4f, %.4f]" % pose]
        r.new_launch()
        with r.lock:
            r.session = k
        t0 = time.time()
        log = os.path.join(self.out, "roslaunch.log")
        self.launch_log_pos = os.path.getsize(log) if os.path.exists(log) else 0
        self.launch = self.launcher(k, args)
        self.wait_for_job("label_waypoint", 900)  # the Slam opened the database
        if k == 1:  # the route drives from the start: wp1 is labeled at once (map_and_label)
            return "mapped the loop, wp1..wp4 labeled"
        self.wait_for_job("set_door", 60)
        wait_for(lambda: r.pose is not None, 120, "the ground truth of the new launch")
        doors = []
        for d in SESSION_DOORS:
            o = rng.random() < 0.5
            self.door(d, o)
            doors.append("%s %s" % (d, "open" if o else "closed"))
        return "restarted in %.0f s; doors: %s" % (time.time() - t0, ", ".join(doors))

    def end_session(self, k):
        """Shuts the ROS job down (the Slam nodelet closes the database), then snapshots the
        database for --resume (resume.json is written last: it names a complete snapshot)."""
        self.stop_patrol()
        stop_process(self.launch, 180)
        self.launch = None
        db = os.path.join(self.out, "long_term.db")
        snap = os.path.join(self.out, "session_end.db")
        for suffix in ("", "-wal"):
            if os.path.exists(snap + suffix):
                os.remove(snap + suffix)
            if os.path.exists(db + suffix):
                shutil.copyfile(db + suffix, snap + suffix)
        with self.rec.lock:
            state = dict(session=k, sim=self.rec.sim, wall=self.rec.wall())
        tmp = os.path.join(self.out, "resume.json.tmp")
        with open(tmp, "w") as f:
            json.dump(state, f, indent=1)
        os.replace(tmp, os.path.join(self.out, "resume.json"))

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

    def run_sessions(self, first=1):
        a, r = self.a, self.rec
        for k in range(first, a.sessions + 1):
            t0_wall = self.session_wall0 = time.time()
            reloc = None
            note = self.start_session(k)
            with r.lock:  # the session's distance and collisions: from here (the drive included)
                dist0, coll0 = r.distance, (r.coll_total, r.coll_people)
                r.patrol = None  # the progress line counts this session's patrol only
            if k == 1:
                self.map_and_label()
                with open(os.path.join(self.out, "labeled.json"), "w") as f:
                    json.dump(self.labeled, f, indent=1)
                with r.lock:
                    t0_sim = r.node_stamp[min(r.node_stamp)]
            else:
                t0_sim = self.sim()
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
            self.end_session(k)
            self.on_session()  # report.md and the plots so far


def stop_process(p, timeout):
    """SIGINT to p's process group (roslaunch shuts its nodes down), SIGKILL after timeout s."""
    if p is None or p.poll() is not None:
        return
    try:
        os.killpg(p.pid, signal.SIGINT)
        p.wait(timeout=timeout)
    except Exception:  # noqa: BLE001
        try:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=30)
        except Exception:  # noqa: BLE001
            pass


def sampler(rec, out, db, stop, append):
    log = CsvLog(os.path.join(out, "samples.csv"), SAMPLE_FIELDS, append=append)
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


def start_launch(a, db, slam_yaml, log, env, extra):
    log.write("\n[long_term] roslaunch %s\n" % " ".join(extra))
    log.flush()
    return subprocess.Popen(
        ["roslaunch", "splam_mm", "sim_patrol.launch", "world:=" + WORLD, "clock_mode:=lockstep",
         "speed:=%g" % a.speed, "seed:=%d" % a.seed, "database_path:=" + db, "slam_config:=" + slam_yaml,
         "obstacle_period:=%g" % OBSTACLE_PERIOD,
         "camera_width:=%d" % a.camera_width, "camera_height:=%d" % a.camera_height,
         "camera_rate:=%g" % a.camera_rate] + extra,
        stdout=log, stderr=log, env=env, start_new_session=True)


def _has_param(master, name):
    try:
        master.getParam(name)
        return True
    except Exception:  # noqa: BLE001
        return False


def messages():
    from geometry_msgs.msg import Twist
    from sensor_msgs.msg import LaserScan
    from nav_msgs.msg import Odometry
    from std_msgs.msg import UInt32
    from splam_mm.msg import Info, PatrolStatus, PlannerStatus, Waypoint
    from splam_mm.srv import CancelGoal, GetMap, LabelWaypoint, SetWaypoints, SimSetDoor
    return dict(Odometry=Odometry, UInt32=UInt32, Info=Info, PatrolStatus=PatrolStatus, PlannerStatus=PlannerStatus,
                Waypoint=Waypoint, LabelWaypoint=LabelWaypoint, SetWaypoints=SetWaypoints, GetMap=GetMap,
                SimSetDoor=SimSetDoor, CancelGoal=CancelGoal, Twist=Twist, LaserScan=LaserScan)


def resume_state(out):
    """What --resume continues from: the last finished session (resume.json), whose database
    snapshot is put back in place; None when out holds no finished session."""
    try:
        with open(os.path.join(out, "resume.json")) as f:
            state = json.load(f)
    except (OSError, ValueError):
        return None
    db, snap = os.path.join(out, "long_term.db"), os.path.join(out, "session_end.db")
    if not os.path.exists(snap):
        return None
    for suffix in ("", "-wal", "-shm"):
        if os.path.exists(db + suffix):
            os.remove(db + suffix)
        if suffix != "-shm" and os.path.exists(snap + suffix):
            shutil.copyfile(snap + suffix, db + suffix)
    return state


def _load_json(path, default):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return default


def run(a, out, lt, state=None):
    """Sessions 1..a.sessions, or (state: resume_state's) the ones after state["session"]."""
    done = state["session"] if state else 0
    wall0 = time.time() - (state["wall"] if state else 0.0)
    db = os.path.join(out, "long_term.db")
    slam_yaml = os.path.join(out, "slam.yaml")
    wps, charger, route = world_routes(WORLD)
    if state:
        meta = _load_json(os.path.join(out, "run.json"), {})
        meta.setdefault("resumed", []).append(dict(after_session=done, **machine()))
    else:
        write_slam_config(a, slam_yaml)
        meta = dict(args=vars(a), world=os.path.relpath(WORLD, ROOT), waypoints=wps, charger=charger,
                    session_doors=SESSION_DOORS, start=machine())
    with open(os.path.join(out, "run.json"), "w") as f:
        json.dump(meta, f, indent=1)
    print("[long_term] %d sessions of %g simulated min, T = %g s, graph reduction %s, clock lockstep <= x%g; "
          "writing %s%s" % (a.sessions, a.session_min, a.time_limit, "on" if a.graph_reduction else "off", a.speed, out,
                            "; resuming after session %d" % done if done else ""), flush=True)
    def on_term(signum, frame):
        raise SystemExit("signal %d" % signum)  # the finally below stops the ROS processes
    signal.signal(signal.SIGTERM, on_term)
    core, log, env = start_core(out)
    stop = threading.Event()
    rc, job = 1, None
    try:
        import rospy
        rospy.init_node("long_term", disable_signals=True)
        m = messages()
        rec = Recorder(rospy, m, out, wall0, resumed=done)
        rec.wps = wps
        threading.Thread(target=sampler, args=(rec, out, db, stop, bool(done)), daemon=True).start()
        job = Job(a, out, rospy, m, rec, charger, wps, route,
                  lambda k, extra: start_launch(a, db, slam_yaml, log, env, extra))
        job.on_session = lambda: lt.finish(out, quiet=True)
        if done:
            job.rows = [r for r in _load_json(os.path.join(out, "sessions.json"), []) if r["session"] <= done]
            job.labeled.update(_load_json(os.path.join(out, "labeled.json"), {}))
            for name, v in job.labeled.items():  # REACHED distances are to where the nodes truly are
                wps[name] = (v["x"], v["y"])
        meta["labeled"] = job.labeled  # filled as session 1 labels them
        job.run_sessions(first=done + 1)
        rc = 0
    except (Exception, SystemExit, KeyboardInterrupt) as ex:  # noqa: BLE001
        print("[long_term] stopped: %s" % ex, flush=True)
    finally:
        stop.set()
        meta["end"] = machine()
        meta["wall_min"] = (time.time() - wall0) / 60.0
        with open(os.path.join(out, "run.json"), "w") as f:
            json.dump(meta, f, indent=1)
        stop_process(job.launch if job else None, 60)
        stop_process(core, 60)
        try:
            for log_ in (rec.iters, rec.goals, rec.colls, rec.truth_log):
                log_.close()
        except Exception:  # noqa: BLE001
            pass
        lt.finish(out, final=True)
    return rc
