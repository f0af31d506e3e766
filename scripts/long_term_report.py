"""scripts/long_term's report: report.md (per-session table, targets met or not) and the plots, from
the files of OUT (also of an interrupted run: scripts/long_term --plots OUT)."""
import csv
import json
import math
import os

WAL_BOUND = 64 << 20  # SqliteStoreOptions::max_wal_bytes
SIM_START = 1.0  # s: the Simulator's ~start_time (ROS time of its t = 0)


def read_csv(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def pct(values, q):
    v = sorted(values)
    return v[min(len(v) - 1, int(q * len(v)))] if v else float("nan")


def slope(xs, ys):
    n = len(xs)
    if n < 2:
        return 0.0
    mx, my = sum(xs) / n, sum(ys) / n
    den = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / den if den > 0 else 0.0


def load(out):
    d = {}
    for name in ("run", "sessions"):
        p = os.path.join(out, name + ".json")
        d[name] = json.load(open(p)) if os.path.exists(p) else ({} if name == "run" else [])
    for name in ("iterations", "samples", "goals", "collisions", "truth"):
        d[name] = read_csv(os.path.join(out, name + ".csv"))
    return d


def session_table(rows):
    md = ["| session | simulated / wall (min) | speed | distance (m) | cycles | waypoints reached / attempted | "
          "collisions static / people | people met (within 2 m) | re-localized after (s of driving) | loop closures within / across | "
          "WM / LTM at the end | global map nodes / links | ATE (m) | note |", "|" + "---|" * 14]
    for r in rows:
        reloc = "-" if r["session"] == 1 else ("%.0f" % r["reloc_s"] if r["reloc_s"] is not None else "**no**")
        md.append("| %d | %.1f / %.1f | x%.2f | %.0f | %d | %d / %d | %d / %d | %s | %s | %d / %d | %d / %d | %d / %d | %.3f | %s |" % (
            r["session"], r["sim_min"], r["wall_min"], r["speed"], r["distance"], r["cycles"], r["reached"],
            r["attempted"], r["coll_static"], r["coll_people"], r.get("people_met", "-"), reloc, r["closures_within"], r["closures_across"],
            r["wm"], r["ltm"], r["nodes"], r["links"], r["ate"], r["note"]))
    if rows:
        sim = sum(r["sim_min"] for r in rows)
        wall = sum(r["wall_min"] for r in rows)
        md.append("| all | %.1f / %.1f | x%.2f | %.0f | %d | %d / %d | %d / %d | %s | | %d / %d | | | | |" % (
            sim, wall, sim / max(1e-9, wall), sum(r["distance"] for r in rows), sum(r["cycles"] for r in rows),
            sum(r["reached"] for r in rows), sum(r["attempted"] for r in rows), sum(r["coll_static"] for r in rows),
            sum(r["coll_people"] for r in rows), sum(r.get("people_met", 0) for r in rows), sum(r["closures_within"] for r in rows),
            sum(r["closures_across"] for r in rows)))
    return md


def targets(d):
    rows, it, sm, goals = d["sessions"], d["iterations"], d["samples"], d["goals"]
    T = float(d["run"].get("args", {}).get("time_limit", 0.2))
    out = []

    def target(name, met, figure):
        out.append("| %s | %s | %s |" % (name, "met" if met else "**not met**", figure))
    later = [r for r in rows if r["session"] > 1]
    relocs = [r["reloc_s"] for r in later]
    target("every session re-localizes within 30 s of moving", bool(later) and all(x is not None and x <= 30 for x in relocs),
           ", ".join("s%d %s" % (r["session"], "%.0f s" % r["reloc_s"] if r["reloc_s"] is not None else "never") for r in later) or "no later session")
    ok, att, cyc = sum(r["reached"] for r in rows), sum(r["attempted"] for r in rows), sum(r["cycles"] for r in rows)
    target("waypoints reached >= 99.8% over >= 100 cycles", att > 0 and ok >= 0.998 * att and cyc >= 100,
           "%d / %d (%.2f%%) over %d cycles" % (ok, att, 100.0 * ok / max(1, att), cyc))
    st = sum(r["coll_static"] for r in rows)
    target("0 collisions with static obstacles", st == 0, "%d (people: %d)" % (st, sum(r["coll_people"] for r in rows)))
    times = [float(r["time_total"]) for r in it]
    target("p99 iteration time <= T, max <= 2T", bool(times) and pct(times, 0.99) <= T and max(times) <= 2 * T,
           "p99 %.3f s, max %.3f s, T = %.3f s (%d iterations)" % (pct(times, 0.99), max(times or [0]), T, len(times)))
    last = sorted(set(int(r["session"]) for r in it))[-5:]
    reached = next((i for i, r in enumerate(it) if int(r["transferred"]) > 0), None)
    if reached is not None and len(last) >= 2:
        pts = [(float(r["sim"]), int(r["wm"])) for r in it[reached:] if int(r["session"]) in last]
        sl = slope([p[0] for p in pts], [p[1] for p in pts]) * 3600.0
        mean = sum(p[1] for p in pts) / max(1, len(pts))
        target("WM bounded after T is first reached (no upward trend over the last 5 sessions)",
               sl * (pts[-1][0] - pts[0][0]) / 3600.0 < 0.05 * mean,  # a shrinking WM is bounded
               "WM %.0f nodes on average, trend %+.1f nodes/h over sessions %s (first transfer to LTM at sim %.0f s)" % (
                   mean, sl, ",".join(map(str, last)), float(it[reached]["sim"])))
    else:
        target("WM bounded after T is first reached", False, "T never reached (no transfer to LTM)" if reached is None else "fewer than 2 sessions")
    s1 = [float(r["rss_mib"]) for r in sm if int(r["session"]) == 1 and r["rss_mib"] != "nan"]
    later_rss = [float(r["rss_mib"]) for r in sm if int(r["session"]) > 1 and r["rss_mib"] != "nan"]
    if s1 and later_rss:
        target("RSS after session 1 grows by less than 10%", max(later_rss) < 1.1 * s1[-1],
               "%.0f MiB at the end of session 1, %.0f MiB at most later" % (s1[-1], max(later_rss)))
    wal = [int(r["wal_bytes"]) for r in sm]
    target("WAL <= its bound (64 MiB) at every sample", bool(wal) and max(wal) <= WAL_BOUND,
           "max %.1f MiB over %d samples" % (max(wal or [0]) / 2.0 ** 20, len(wal)))
    tpp = [g for g in goals if g["planning_time"]]
    if tpp:
        tail = tpp[-10:]
        ms = sorted(1e3 * float(g["planning_time"]) for g in tail)
        target("TPP on the final global map <= 50 ms", ms[len(ms) // 2] <= 50.0,
               "median %.2f ms, max %.2f ms over the last %d goals (global map %s nodes)" % (
                   ms[len(ms) // 2], ms[-1], len(ms), tail[-1]["global_map_size"]))
    if rows:
        last = rows[-1]
        target("ATE of the final global map <= 0.5 m (every session joined in it)",
               last["ate"] <= 0.5 and last["maps"] == len(rows),
               "%.3f m over %d nodes, %d of %d sessions joined (get_map: optimized when <= "
               "global_map/optimize_max_nodes, else the background optimization re-anchored)" % (last["ate"], last["nodes"], last["maps"], len(rows)))
    return ["| target | | figure |", "|---|---|---|"] + out


def reached_distances(out, d):
    """Ground-truth distance from the robot to the waypoint's node (labeled.json: where the node
    truly is) at each REACHED, against D = planner/goal_radius (0.5 m)."""
    p = os.path.join(out, "labeled.json")
    if not os.path.exists(p) or not d["truth"]:
        return []
    import bisect
    labeled = json.load(open(p))
    ts = [float(r["sim"]) for r in d["truth"]]
    dist = []
    for g in d["goals"]:
        if g["state"] != "REACHED" or g["label"] not in labeled:
            continue
        i = min(bisect.bisect_left(ts, float(g["sim"])), len(ts) - 1)
        x, y = float(d["truth"][i]["x"]), float(d["truth"][i]["y"])
        w = labeled[g["label"]]
        dist.append(((x - w["x"]) ** 2 + (y - w["y"]) ** 2) ** 0.5)
    if not dist:
        return []
    v = sorted(dist)
    return ["True distance to the waypoint's node at REACHED: median %.2f m, p95 %.2f m, max %.2f m; "
            "%d of %d beyond D = 0.5 m" % (v[len(v) // 2], v[int(0.95 * (len(v) - 1))], v[-1],
                                             sum(x > 0.5 for x in v), len(v))]


def horn_ate(pairs):
    """RMS (m) of 2D points [(estimate, truth)] after the rigid alignment (Horn) of the estimates."""
    import math
    n = float(len(pairs))
    mx, my = sum(p[0][0] for p in pairs) / n, sum(p[0][1] for p in pairs) / n
    gx, gy = sum(p[1][0] for p in pairs) / n, sum(p[1][1] for p in pairs) / n
    sxx = sum((p[0][0] - mx) * (p[1][0] - gx) + (p[0][1] - my) * (p[1][1] - gy) for p in pairs)
    sxy = sum((p[0][0] - mx) * (p[1][1] - gy) - (p[0][1] - my) * (p[1][0] - gx) for p in pairs)
    th = math.atan2(sxy, sxx)
    c, s = math.cos(th), math.sin(th)
    e2 = sum((gx + c * (x - mx) - s * (y - my) - tx) ** 2 + (gy + s * (x - mx) + c * (y - my) - ty) ** 2
             for (x, y), (tx, ty) in pairs)
    return math.sqrt(e2 / n)


def offline_ate(out, d):
    """The final database's map (splam_export --g2o: the newest node's map, every joined session)
    as stored, and after a full exact optimization (splam_optimize), against the ground truth at
    the node stamps: report lines."""
    import bisect
    import subprocess
    import tempfile
    tools = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".ws", "devel", "lib", "splam_mm")
    db = os.path.join(out, "long_term.db")
    if not os.path.exists(db) or not d["truth"]:
        return []
    stamp = {int(r["node_id"]): float(r["sim"]) for r in d["iterations"]}
    ts = [float(r["sim"]) for r in d["truth"]]

    def truth(t):
        i = min(bisect.bisect_left(ts, t), len(ts) - 1)
        return float(d["truth"][i]["x"]), float(d["truth"][i]["y"])

    def vertices(path):
        v = {}
        for line in open(path):
            f = line.split()
            if f and f[0] == "VERTEX_SE2" and int(f[1]) in stamp:
                v[int(f[1])] = (float(f[2]), float(f[3]))
        return v
    lines = []
    with tempfile.TemporaryDirectory() as tmp:
        g2o, opt = os.path.join(tmp, "map.g2o"), os.path.join(tmp, "opt.g2o")
        try:
            subprocess.run([os.path.join(tools, "splam_export"), db, "--g2o", g2o], check=True, capture_output=True, timeout=600)
            t0 = __import__("time").time()
            subprocess.run([os.path.join(tools, "splam_optimize"), g2o, "--backend", "exact", "--output", opt],
                           check=True, capture_output=True, timeout=1800)
            secs = __import__("time").time() - t0
        except Exception as ex:  # noqa: BLE001
            return ["offline ATE: %s" % ex]
        for name, path in (("as stored (the local maps' optimizations)", g2o),
                           ("after a full exact optimization (splam_optimize, %.1f s)" % secs, opt)):
            v = vertices(path)
            if len(v) >= 3:
                lines.append("ATE of the final map %s: %.3f m over %d nodes" % (
                    name, horn_ate([(p, truth(stamp[i])) for i, p in v.items()]), len(v)))
    return lines


def plots(d, out):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    it, sm, goals = d["iterations"], d["samples"], d["goals"]
    if not it:
        return []
    T = float(d["run"].get("args", {}).get("time_limit", 0.2))
    t0 = float(it[0]["sim"])
    h = [(float(r["sim"]) - t0) / 3600.0 for r in it]
    fig, ax = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    ax[0].plot(h, [int(r["wm"]) for r in it], lw=0.6, label="WM")
    ax[0].plot(h, [int(r["local_map"]) for r in it], lw=0.6, label="local map")
    ax[0].set_ylabel("nodes")
    ax[0].legend()
    ax[0].set_title("(a) WM and local map size")
    ax[1].plot(h, [float(r["time_total"]) for r in it], ",", alpha=0.5)
    ax[1].axhline(T, color="r", lw=1, label="T = %.2f s" % T)
    ax[1].set_ylabel("iteration time (s)")
    ax[1].set_xlabel("simulated time (h), all sessions")
    ax[1].legend()
    ax[1].set_title("(b) processing time per iteration")
    fig.tight_layout()
    fig.savefig(os.path.join(out, "fig9.png"), dpi=110)
    plt.close(fig)
    files = ["fig9.png"]
    if sm:
        hs = [(float(r["sim"]) - t0) / 3600.0 for r in sm]
        fig, ax = plt.subplots(4, 1, figsize=(10, 9), sharex=True)
        ax[0].plot(hs, [int(r["ltm"]) for r in sm])
        ax[0].set_ylabel("LTM nodes")
        ax[1].plot(hs, [int(r["db_bytes"]) / max(1, int(r["ltm"]) + int(r["wm"])) / 1024.0 for r in sm])
        ax[1].set_ylabel("database KiB / node")
        ax[2].plot(hs, [int(r["wal_bytes"]) / 2.0 ** 20 for r in sm])
        ax[2].axhline(WAL_BOUND / 2.0 ** 20, color="r", lw=1)
        ax[2].set_ylabel("WAL (MiB)")
        ax[3].plot(hs, [float(r["rss_mib"]) for r in sm])
        ax[3].set_ylabel("RSS (MiB)")
        ax[3].set_xlabel("simulated time (h)")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "memory.png"), dpi=110)
        plt.close(fig)
        files.append("memory.png")
    g = [x for x in goals if x["planning_time"]]
    if g:
        fig, ax = plt.subplots(figsize=(8, 4))
        ax.plot([int(x["global_map_size"]) for x in g], [1e3 * float(x["planning_time"]) for x in g], ".", ms=3)
        ax.set_xlabel("global map nodes")
        ax.set_ylabel("TPP planning time (ms)")
        fig.tight_layout()
        fig.savefig(os.path.join(out, "tpp.png"), dpi=110)
        plt.close(fig)
        files.append("tpp.png")
    return files


def finish(out, quiet=False, final=False):
    d = load(out)
    run = d["run"]
    md = ["# Long-term experiment (scripts/long_term)", ""]
    if run:
        md += ["- arguments: `%s`" % json.dumps(run.get("args", {})), "- world: %s; waypoints %s; charger %s" % (
            run.get("world"), run.get("waypoints"), run.get("charger")),
            "- start: %s" % json.dumps(run.get("start")), "- end: %s; wall %.1f min" % (
                json.dumps(run.get("end")), run.get("wall_min", float("nan"))), ""]
    if d["truth"]:  # distances from the ground truth samples (5 Hz; a jump over 1 m is a teleport)
        dist, last = {}, None
        for r in d["truth"]:
            x, y, k = float(r["x"]), float(r["y"]), int(r["session"])
            if last is not None:
                step = ((x - last[0]) ** 2 + (y - last[1]) ** 2) ** 0.5
                if step < 1.0:
                    dist[k] = dist.get(k, 0.0) + step
            last = (x, y)
        for r in d["sessions"]:
            r["distance"] = dist.get(r["session"], 0.0)
    for r in d["sessions"]:  # collisions from collisions.csv (each with its time, place and kind)
        mine = [c for c in d["collisions"] if int(c["session"]) == r["session"]]
        r["coll_static"] = sum(c["kind"] == "static" for c in mine)
        r["coll_people"] = sum(c["kind"] == "person" for c in mine)
    if d["truth"] and run.get("world"):
        truth = [(float(r["sim"]), int(r["session"]), float(r["x"]), float(r["y"])) for r in d["truth"][::5]]
        met = people_met(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", run["world"]), truth)
        for r in d["sessions"]:
            r["people_met"] = met.get(r["session"], 0)
    md += session_table(d["sessions"]) + [""] + targets(d) + [""]
    md += reached_distances(out, d) + [""]
    if final:
        md += offline_ate(out, d) + [""]
    failures = [g for g in d["goals"] if g["state"] != "REACHED"]
    if failures:
        md += ["Goals not reached:", ""] + ["- session %s, sim %s s: %s %s (%s)" % (
            g["session"], g["sim"], g["label"], g["state"], g["reason"]) for g in failures[:50]] + [""]
    if d["collisions"]:
        md += ["Collisions:", ""] + ["- session %s, sim %s s, %s at true (%s, %s)" % (
            c["session"], c["sim"], c["kind"], c["x"], c["y"]) for c in d["collisions"][:100]] + [""]
    dropped = [int(r["frames_dropped"]) for r in d["iterations"] if r["frames_dropped"] not in ("", "-1")]
    if dropped:
        md.append("Frames dropped by the Slam nodelet (mailbox replaced before the engine took it): %d" % max(dropped))
    try:
        md += ["", "Plots: " + ", ".join(plots(d, out))]
    except Exception as ex:  # noqa: BLE001
        md += ["", "plots failed: %s" % ex]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    if not quiet:
        print("\n".join(md), flush=True)


def person_position(p, t):
    """World::personPosition (src/core/sim/world.cpp) for the report's "people met": the loop of
    waypoints at `speed`, standing `waits[i]` at waypoint i on arrival, `phase` m along the loop at
    t = 0 (waits of the waypoints passed on the way to it included)."""
    w, speed = p["waypoints"], float(p.get("speed", 1.0))
    waits = [max(0.0, float(x)) for x in p.get("waits", [])] + [0.0] * len(w)
    n = len(w)
    legs = [math.hypot(w[(i + 1) % n][0] - w[i][0], w[(i + 1) % n][1] - w[i][1]) for i in range(n)]
    length = sum(legs)
    if n == 1 or length <= 0 or speed <= 0:
        return w[0]
    period = length / speed + sum(waits[:n])
    s = float(p.get("phase", 0.0)) % length
    tau, cum = s / speed, 0.0
    for j in range(1, n):
        cum += legs[j - 1]
        if cum > s:
            break
        tau += waits[j]
    tau = (tau + max(0.0, t)) % period
    for i in range(n):
        a, b, walk = w[i], w[(i + 1) % n], legs[i] / speed
        if tau < walk:
            f = tau * speed / legs[i]
            return (a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]))
        tau -= walk
        stand = waits[(i + 1) % n]
        if tau < stand:
            return b
        tau -= stand
    return w[0]


def people_met(world_file, truth, radius=2.0):
    """Distinct people (of their session) who came within `radius` m of the robot: {session: count}
    from truth rows (sim, session, x, y). The simulator's session index is scripts/long_term's - 1."""
    import yaml
    with open(world_file) as f:
        people = yaml.safe_load(f).get("people", [])
    met = {}
    for p in people:
        sessions = set(p.get("sessions", [])) or None
        for sim, sess, x, y in truth:
            if sessions is not None and sess - 1 not in sessions:
                continue
            px, py = person_position(p, sim - SIM_START)
            if (px - x) ** 2 + (py - y) ** 2 < radius * radius:
                met[sess] = met.get(sess, 0) + 1
                break
    return met
