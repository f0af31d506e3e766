"""scripts/reliability's runner (not executable): the common helpers, the table, and the SIGKILL and
disk-full checks; the hostile databases and scans are in reliability_inputs.py."""
import os
import random
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time

import reliability_inputs
import reliability_ros

LOG_NAME = "aces-corrected.log.gz"


class Check:
    """One row of the table: runs, passed, failed, and notes (the first few failures, then facts)."""

    def __init__(self, name):
        self.name, self.runs, self.passed, self.notes, self.failures = name, 0, 0, [], []

    def result(self, ok, what):
        self.runs += 1
        if ok:
            self.passed += 1
        else:
            self.failures.append(what)
        print("  %s %s: %s" % ("ok  " if ok else "FAIL", self.name, what), flush=True)

    def row(self):
        notes = list(self.notes)
        if self.failures:
            notes = ["failed: " + "; ".join(self.failures[:3]) + (" (+%d more)" % (len(self.failures) - 3)
                                                                    if len(self.failures) > 3 else "")] + notes
        text = "; ".join(notes).replace("|", "\\|")
        return "| %s | %d | %d | %d | %s |" % (self.name, self.runs, self.passed, self.runs - self.passed, text)


class Env:
    """Where the programs, the data, the logs and the temporary files are; runs programs with logs."""

    def __init__(self, a, root):
        self.root, self.rng, self.quick = root, random.Random(a.seed), a.quick
        self.out = os.path.abspath(a.out)
        os.makedirs(self.out, exist_ok=True)
        for f in os.listdir(self.out):  # a previous run's logs (never anything else)
            if f.endswith(".log"):
                os.remove(os.path.join(self.out, f))
        self.tmp = tempfile.mkdtemp(prefix="splam_reliability_")
        data = os.environ.get("SPLAM_DATA_DIR") or os.path.join(root, "..", "shared", "data")
        self.carmen = os.path.join(data, "carmen", LOG_NAME)
        self.bin = {}
        self.serial = 0

    def program(self, name):
        if name not in self.bin:
            found = subprocess.run(["catkin_find", "--first-only", "--libexec", "splam_mm", name],
                                   stdout=subprocess.PIPE, universal_newlines=True).stdout.strip()
            if not found or not os.access(found, os.X_OK):
                raise RuntimeError("%s not found in the workspace (catkin_find): run scripts/setup" % name)
            self.bin[name] = found
        return self.bin[name]

    def log_path(self, tag):
        self.serial += 1
        return os.path.join(self.out, "%03d_%s.log" % (self.serial, tag))

    def start(self, cmd, tag, env=None):
        """Starts cmd (a program of the package by name, or a path) with its output in a log."""
        log = self.log_path(tag)
        f = open(log, "w")
        f.write("$ %s\n" % " ".join(cmd))
        f.flush()
        exe = cmd[0] if os.sep in cmd[0] or shutil.which(cmd[0]) else self.program(cmd[0])
        p = subprocess.Popen([exe] + cmd[1:], stdout=f, stderr=subprocess.STDOUT, cwd=self.tmp, env=env,
                             start_new_session=True)
        p.log, p.logfile = log, f
        return p

    def run(self, cmd, tag, timeout=300, env=None):
        """Runs cmd to its end: (exit status, its output)."""
        p = self.start(cmd, tag, env)
        try:
            rc = p.wait(timeout)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            rc = p.wait()
            p.logfile.write("\n[reliability: timed out after %d s, killed]\n" % timeout)
        p.logfile.close()
        with open(p.log, errors="replace") as f:
            return rc, f.read()

    def replay(self, db, frames, tag, extra=()):
        return self.run(["splam_replay", "--carmen", self.carmen, "--max-frames", str(frames), "--db", db]
                        + list(extra), tag)

    def cleanup(self):
        shutil.rmtree(self.tmp, ignore_errors=True)


def db_state(env, path):
    """integrity_check and counts of a database, read from a copy (the database and its -wal) so that
    the check neither recovers nor checkpoints what the next writer must find: a dict, or None and
    the reason."""
    copy = os.path.join(env.tmp, "state_copy.db")
    for suffix in ("", "-wal", "-shm"):
        if os.path.exists(copy + suffix):
            os.remove(copy + suffix)
    if not os.path.exists(path):  # killed before the open created it
        return {"nodes": 0, "maps": 0, "iterations": []}, None
    shutil.copyfile(path, copy)
    if os.path.exists(path + "-wal"):
        shutil.copyfile(path + "-wal", copy + "-wal")
    try:
        c = sqlite3.connect(copy)
        try:
            integrity = [r[0] for r in c.execute("PRAGMA integrity_check")]
            if integrity != ["ok"]:
                return None, "integrity_check: " + "; ".join(integrity[:3])
            tables = {r[0] for r in c.execute("SELECT name FROM sqlite_master WHERE type='table'")}
            if "nodes" not in tables:  # killed before the schema was committed
                return {"nodes": 0, "maps": 0, "iterations": []}, None
            return {"nodes": c.execute("SELECT count(*) FROM nodes").fetchone()[0],
                    "maps": c.execute("SELECT count(*) FROM maps").fetchone()[0],
                    "iterations": [r[0] for r in c.execute(
                        "SELECT iteration FROM statistics WHERE node_id IN (SELECT id FROM nodes) "
                        "ORDER BY iteration")]}, None
        finally:
            c.close()
    except sqlite3.Error as e:
        return None, "sqlite3: %s" % e


def kill_at_random(env, cmd, tag, lo, hi):
    """Starts cmd, SIGKILLs it after a random delay in [lo, hi] s: (killed, delay, exit status)."""
    delay = env.rng.uniform(lo, hi)
    p = env.start(cmd, tag)
    try:
        rc = p.wait(delay)
        killed = False
    except subprocess.TimeoutExpired:
        os.kill(p.pid, signal.SIGKILL)
        rc = p.wait()
        killed = True
    p.logfile.close()
    return killed, delay, rc


def check_after_kill(env, check, db, before, what, reopen):
    """The checks after a kill: integrity, node count not lower than `before`, then `reopen` (a
    function running a writer on db: (ok, message)) gives one more map and no fewer nodes."""
    st, err = db_state(env, db)
    if st is None:
        check.result(False, "%s: %s" % (what, err))
        return None
    if st["nodes"] < before:
        check.result(False, "%s: nodes %d after the kill < %d before" % (what, st["nodes"], before))
        return None
    ok, msg = reopen(db)
    st2, err = db_state(env, db)
    if not ok or st2 is None:
        check.result(False, "%s: reopen: %s" % (what, msg if not ok else err))
        return None
    fresh = st["maps"] == 0  # killed before a session existed: the reopen makes the first one
    if st2["maps"] != st["maps"] + 1 and not (fresh and st2["maps"] >= 1):
        check.result(False, "%s: reopen made no new session (maps %d -> %d)" % (what, st["maps"], st2["maps"]))
        return None
    if st2["nodes"] <= st["nodes"]:
        check.result(False, "%s: nodes %d after the kill, %d after the reopen" % (what, st["nodes"], st2["nodes"]))
        return None
    check.result(True, "%s: nodes %d -> %d after the kill -> %d after the reopen (maps %d -> %d)"
                 % (what, before, st["nodes"], st2["nodes"], st["maps"], st2["maps"]))
    return st2["nodes"]


def reopen_with_replay(env, tag):
    def reopen(db):
        existed = os.path.exists(db)  # a kill before the open created it leaves nothing to continue
        rc, out = env.replay(db, 5, tag)
        if rc != 0:
            return False, "splam_replay rc %d: %s" % (rc, last_lines(out))
        if existed and "continuing the splam_mm database" not in out:
            return False, "splam_replay did not say it continues the database"
        return True, ""
    return reopen


def last_lines(text, n=2):
    return " / ".join(line.strip() for line in text.strip().splitlines()[-n:])


def kills_replay(env, check, n, counts):
    db = os.path.join(env.tmp, "kill_replay.db")
    nodes = 0
    attempts = 0
    while counts["replay"] < n and attempts < 3 * n + 5:
        attempts += 1
        limit = env.rng.choice(["0.2", "0.05", "0.02"])  # small T: memory transfers at most iterations
        frames = env.rng.choice([150, 300, 440])
        killed, delay, rc = kill_at_random(env, ["splam_replay", "--carmen", env.carmen, "--max-frames", str(frames),
                                                 "--time-limit", limit, "--db", db], "kill_replay", 0.05, 4.5)
        what = "splam_replay T=%s killed at %.2f s" % (limit, delay)
        if not killed:
            counts["finished"] += 1
            if rc != 0:
                check.result(False, "splam_replay ended rc %d before its kill" % rc)
                return
            st, _ = db_state(env, db)
            nodes = st["nodes"] if st else nodes
            continue
        counts["replay"] += 1
        got = check_after_kill(env, check, db, nodes, what, reopen_with_replay(env, "reopen_replay"))
        if got is None:  # a fresh database for the next kills
            for suffix in ("", "-wal", "-shm"):
                if os.path.exists(db + suffix):
                    os.remove(db + suffix)
            got = 0
        nodes = got


def kills_sim_eval(env, check, n, counts):
    attempts = 0
    while counts["sim_eval"] < n and attempts < 3 * n + 5:
        attempts += 1
        db = os.path.join(env.tmp, "kill_sim_eval_%d.db" % attempts)
        extra = env.rng.choice([[], ["--laser-only"], ["--time-limit", "0.05"]])
        killed, delay, rc = kill_at_random(env, ["splam_sim_eval", "--sessions", "1", "--db", db] + extra,
                                           "kill_sim_eval", 0.2, 9.0)
        what = "splam_sim_eval %s killed at %.2f s" % (" ".join(extra) or "(RGB-D)", delay)
        if not killed:
            counts["finished"] += 1
            if rc != 0:
                check.result(False, "splam_sim_eval ended rc %d before its kill" % rc)
                return
            continue
        counts["sim_eval"] += 1
        check_after_kill(env, check, db, 0, what, reopen_with_replay(env, "reopen_sim_eval"))
        for suffix in ("", "-wal", "-shm"):
            if os.path.exists(db + suffix):
                os.remove(db + suffix)


def check_kills(env, total):
    check = Check("SIGKILL at a random moment, then integrity, node count, reopen")
    n_node = total // 4
    n_sim = total // 4
    n_replay = total - n_node - n_sim
    counts = {"replay": 0, "sim_eval": 0, "slam_node": 0, "finished": 0}
    kills_replay(env, check, n_replay, counts)
    kills_sim_eval(env, check, n_sim, counts)
    node_note = reliability_ros.kills_slam_node(env, check, n_node, counts, check_after_kill, db_state)
    killed = counts["replay"] + counts["sim_eval"] + counts["slam_node"]
    check.notes.append("%d kills: splam_replay --carmen %d, splam_sim_eval %d, slam_node %d (%d runs ended "
                       "before their kill, not counted)" % (killed, counts["replay"], counts["sim_eval"],
                                                            counts["slam_node"], counts["finished"]))
    check.notes.append("reopen: the same tool for a few frames (splam_sim_eval's database by splam_replay: "
                       "splam_sim_eval refuses to continue one by design)")
    if node_note:
        check.notes.append(node_note)
    if killed < total:
        check.result(False, "only %d of %d kills happened" % (killed, total))
    return check


def check_disk_full(env):
    check = Check("disk full (tmpfs), then integrity, committed iterations, reopen")
    sizes = ["600k"] if env.quick else ["600k", "1m"]
    for size in sizes:
        mnt = os.path.join(env.tmp, "tmpfs_" + size)
        os.makedirs(mnt)
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=" + size, "tmpfs", mnt],
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, universal_newlines=True)
        if r.returncode != 0:
            check.notes.append("skipped: mount -t tmpfs not permitted (%s)" % r.stdout.strip())
            return check
        try:
            disk_full_run(env, check, mnt, size)
        finally:
            subprocess.run(["umount", mnt])
    return check


def disk_full_run(env, check, mnt, size):
    db = os.path.join(mnt, "full.db")
    rc, out = env.replay(db, 440, "disk_full_" + size)
    what = "tmpfs %s" % size
    full_lines = [line for line in out.splitlines()[1:] if "disk is full" in line or "disk full" in line]
    if rc == 0 or not full_lines:
        check.result(False, "%s: rc %d, no 'full' message (%s)" % (what, rc, last_lines(out)))
        return
    first_failed = None
    for line in full_lines:
        if "storing iteration " in line:
            first_failed = int(line.split("storing iteration ")[1].split()[0])
            break
    st, err = db_state(env, db)
    if st is None:
        check.result(False, "%s: %s" % (what, err))
        return
    want = list(range(1, first_failed)) if first_failed else list(range(1, len(st["iterations"]) + 1))
    if st["iterations"][:len(want)] != want:
        check.result(False, "%s: iterations committed before the failure are missing (have %d, want 1..%d)"
                     % (what, len(st["iterations"]), len(want)))
        return
    r = subprocess.run(["mount", "-o", "remount,size=64m", mnt])
    if r.returncode != 0:
        check.result(False, "%s: remount bigger failed" % what)
        return
    rc2, out2 = env.replay(db, 5, "disk_full_reopen_" + size)
    st2, err2 = db_state(env, db)
    if rc2 != 0 or st2 is None or st2["maps"] != st["maps"] + 1 or st2["nodes"] <= st["nodes"]:
        check.result(False, "%s: reopen after remount: rc %d, %s" % (what, rc2, err2 or st2))
        return
    check.result(True, "%s: rc %d, '%s'; %d iterations kept (first failed %s); reopened: nodes %d -> %d"
                 % (what, rc, full_lines[0].strip()[:120], len(st["iterations"]), first_failed, st["nodes"],
                    st2["nodes"]))
    check.notes.append("%s: %d iterations committed before the disk filled, all kept; error: \"%s\""
                       % (size, len(st["iterations"]), short_error(full_lines[0])))


def short_error(line):
    i = line.find("database or disk is full")
    return line[i:i + 24] if i >= 0 else line.strip()[:80]


def run(a, root):
    env = Env(a, root)
    if not os.path.isfile(env.carmen):
        print("reliability: the CARMEN log %s is missing (SPLAM_DATA_DIR)" % env.carmen, file=sys.stderr)
        return 2
    start = time.time()
    rows = []
    try:
        if "kill" in a.only:
            rows.append(check_kills(env, a.kills))
        if "hostile" in a.only:
            rows.append(reliability_inputs.check_hostile_databases(env, Check, db_state))
        if "disk" in a.only:
            rows.append(check_disk_full(env))
        if "scans" in a.only:
            rows.extend(reliability_ros.check_hostile_scans(env, Check, db_state))
    finally:
        reliability_ros.stop_roscore(env)
        env.cleanup()
    print("\n| check | runs | passed | failed | notes |\n| --- | --- | --- | --- | --- |")
    for r in rows:
        print(r.row())
    failed = sum(r.runs - r.passed for r in rows)
    print("\nseed %d, wall time %.0f s, logs in %s" % (a.seed, time.time() - start, env.out))
    return 1 if failed else 0
