"""scripts/reliability's runs of slam_node (not executable): a roscore of its own on a free port
(use_sim_time), the IcpOdometry nodelet for the odometry tf, a scripts/make_scan_bag bag played by
`rosbag play --clock`; the SIGKILL runs and the hostile-scan runs."""
import os
import signal
import sqlite3
import subprocess
import time

from splam_workspace import free_port  # (scripts/splam_workspace.py)

RATE = 8  # bag play rate: 20 scans at 1 Hz in 2.5 s


def roscore(env):
    """Starts the roscore once: the environment for the ROS processes."""
    if getattr(env, "ros_env", None):
        return env.ros_env
    port = free_port()
    ros_env = dict(os.environ, ROS_MASTER_URI="http://127.0.0.1:%d" % port,
                   ROS_LOG_DIR=os.path.join(env.tmp, "roslog"))
    env.roscore = env.start(["roscore", "-p", str(port)], "roscore", ros_env)
    end = time.time() + 60
    while time.time() < end:
        r = subprocess.run(["rosparam", "set", "/use_sim_time", "true"], env=ros_env,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        if r.returncode == 0:
            env.ros_env = ros_env
            return ros_env
        if env.roscore.poll() is not None:
            break
        time.sleep(0.5)
    raise RuntimeError("roscore did not start (log %s)" % env.roscore.log)


def stop_roscore(env):
    core = getattr(env, "roscore", None)
    if core is not None and core.poll() is None:
        stop(core, 15)
    if core is not None:
        core.logfile.close()
        env.roscore = None


def stop(p, timeout):
    """SIGINT to p's process group, SIGKILL after timeout: its exit status."""
    if p.poll() is None:
        try:
            os.killpg(p.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
        try:
            p.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()
    return p.returncode


def bag(env, hostile):
    path = os.path.join(env.tmp, "hostile_scans.bag" if hostile else "scans.bag")
    if not os.path.exists(path):
        cmd = [os.path.join(env.root, "scripts", "make_scan_bag"), path] + (["--hostile"] if hostile else [])
        rc, out = env.run(cmd, "make_scan_bag")
        if rc != 0:
            raise RuntimeError("make_scan_bag failed: " + out[-300:])
    return path


class NodeRun:
    """slam_node on db with the IcpOdometry nodelet; play() starts the bag once the node is up."""

    def __init__(self, env, db, tag):
        self.env = env
        e = roscore(env)
        self.icp = env.start(["rosrun", "nodelet", "nodelet", "standalone", "splam_mm/IcpOdometry",
                              "__name:=icp_odometry", "_base_frame:=laser"], tag + "_icp_odometry", e)
        self.node = env.start(["slam_node", "_database_path:=" + db, "_base_frame:=laser"], tag, e)
        self.player = None
        self.started = time.time()
        import rosgraph
        self.master = rosgraph.Master("/reliability", master_uri=e["ROS_MASTER_URI"])

    def ready(self):
        """Both nodes subscribe to /scan (the Slam nodelet's last step of onInit; its log is buffered)."""
        try:
            _, subs, _ = self.master.getSystemState()[:3]
        except Exception:  # noqa: BLE001  (the master is busy: not ready yet)
            return False
        nodes = next((n for topic, n in subs if topic == "/scan"), [])
        return "/splam_slam" in nodes and "/icp_odometry" in nodes

    def play(self, path):
        self.player = self.env.start(["rosbag", "play", "--clock", "-d", "1", "-r", str(RATE), path],
                                     "rosbag_play", self.env.ros_env)

    def log(self):
        with open(self.node.log, errors="replace") as f:
            return f.read()

    def finish(self):
        """Stops the player and the odometry; the node's exit status if it had ended."""
        for p in (self.player, self.icp):
            if p is not None:
                stop(p, 10)
                p.logfile.close()
        self.node.logfile.close()


def clean_run(env, db, bag_path, tag):
    """The bag through slam_node to its end, then SIGINT: (exit status, alive at the bag's end, log)."""
    r = NodeRun(env, db, tag)
    end = time.time() + 30
    while not r.ready() and r.node.poll() is None and time.time() < end:
        time.sleep(0.2)
    alive = False
    if r.ready() and r.node.poll() is None:
        r.play(bag_path)
        try:
            r.player.wait(60)
        except subprocess.TimeoutExpired:
            pass
        time.sleep(1.5)  # the worker's last iterations
        alive = r.node.poll() is None
    rc = stop(r.node, 40)
    r.finish()
    return rc, alive, r.log()


def kills_slam_node(env, check, n, counts, check_after_kill, db_state):
    """n SIGKILLs of slam_node at a random moment between its start and the bag's end; each database
    reopened by slam_node playing the bag to its end."""
    if n == 0:
        return None
    db = os.path.join(env.tmp, "kill_slam_node.db")
    scans = bag(env, False)
    nodes = 0

    def reopen(path):
        rc, alive, log = clean_run(env, path, scans, "reopen_slam_node")
        if rc != 0 or not alive:
            return False, "slam_node rc %s, alive at the bag's end %s" % (rc, alive)
        return True, ""

    attempts = 0
    while counts["slam_node"] < n and attempts < 3 * n + 5:
        attempts += 1
        starting = env.rng.random() < 0.15  # during the start (the database's open), else while playing
        delay = env.rng.uniform(0.1, 1.5) if starting else env.rng.uniform(0.5, 1.0 + 20.0 / RATE + 1.0)
        r = NodeRun(env, db, "kill_slam_node")
        t0 = r.started
        while time.time() - t0 < delay and r.node.poll() is None and time.time() - r.started < 40:
            if not starting and r.player is None and r.ready():
                r.play(scans)
                t0 = time.time()  # the delay counts from the bag's start (its first scan after 1 s)
            elif not starting and r.player is None:
                t0 = time.time()
            time.sleep(0.02)
        killed = r.node.poll() is None
        if killed:
            os.kill(r.node.pid, signal.SIGKILL)
            r.node.wait()
        r.finish()
        if not killed:
            check.result(False, "slam_node ended rc %d before its kill (log %s)" % (r.node.returncode, r.node.log))
            return None
        counts["slam_node"] += 1
        phase = "%.2f s after the bag's start" % delay if r.player is not None else "%.2f s after its start" % delay
        got = check_after_kill(env, check, db, nodes, "slam_node killed %s" % phase, reopen)
        nodes = got if got is not None else nodes
    return "slam_node: the bag of scripts/make_scan_bag (20 scans) at -r %d with the IcpOdometry nodelet; " \
           "each database reopened by slam_node playing the bag to its end" % RATE


def nodes_after(db, stamp):
    c = sqlite3.connect("file:%s?mode=ro" % db, uri=True)
    try:
        return c.execute("SELECT count(*) FROM nodes WHERE stamp > ?", (stamp,)).fetchone()[0]
    finally:
        c.close()


def check_hostile_scans(env, Check, db_state):
    hostile = bag(env, True)
    runs = 1 if env.quick else 4
    node = Check("hostile scans (make_scan_bag --hostile) into slam_node")
    for k in range(runs):
        db = os.path.join(env.tmp, "hostile_scans_%d.db" % k)
        rc, alive, log = clean_run(env, db, hostile, "hostile_scans_slam_node")
        died = "process has died" in log or "Segmentation" in log
        after = nodes_after(db, 110.0) if os.path.exists(db) else 0
        st, err = db_state(env, db)
        ok = alive and rc == 0 and not died and after >= 5 and st is not None
        node.result(ok, "alive at the bag's end %s, exit %s, %d nodes after the hostile scan (stamp > 110 s)%s"
                    % (alive, rc, after, "" if st else ", " + str(err)))
    node.notes.append("scan 10 declares range_max 1e21, every second beam 1e20 m; pass: alive at the bag's "
                      "end, exit 0 on SIGINT, >= 5 of the 9 later scans committed as nodes, integrity ok")
    replay = Check("hostile scans (make_scan_bag --hostile) through splam_replay --bag")
    for k in range(runs):
        db = os.path.join(env.tmp, "hostile_scans_replay_%d.db" % k)
        rc, out = env.run(["splam_replay", "--bag", hostile, "--db", db], "hostile_scans_replay")
        after = nodes_after(db, 110.0) if os.path.exists(db) else 0
        replay.result(rc == 0 and after >= 5, "rc %d, %d nodes after the hostile scan" % (rc, after))
    return [node, replay]
