#!/usr/bin/python3
"""A roslaunch launch-prefix that holds a node back until other nodes are up.

    launch-prefix="after_ready.py NAME [NAME ...] --"

waits until each NAME (a resolved topic or service, e.g. /get_map) is published or served on the
master, then execs the rest of the command line (the node's own command). Used by
sim_load_order.test to load the Simulator nodelet into its manager after every other nodelet, the
order in which an onInit that waits for ROS time (the Simulator's /clock) deadlocks the manager's
loader. After 30 s (wall) it goes on anyway, printing what was missing (the test's own, longer
timeouts then report what did not work).
"""
import os
import sys
import time

import rosgraph


def ready(master, names):
    pubs, _, srvs = master.getSystemState()
    up = {t for t, _ in pubs} | {s for s, _ in srvs}
    return [n for n in names if n not in up]


def main(argv):
    if "--" not in argv or argv.index("--") == len(argv) - 1:
        sys.stderr.write("usage: after_ready.py NAME [NAME ...] -- COMMAND [ARGS ...]\n")
        return 2
    split = argv.index("--")
    names = [n if n.startswith("/") else "/" + n for n in argv[1:split]]
    command = argv[split + 1:]
    master = rosgraph.Master("/after_ready")
    end = time.time() + 30.0
    missing = names
    while time.time() < end:
        try:
            missing = ready(master, names)
        except Exception:  # the master may not be up yet
            missing = names
        if not missing:
            break
        time.sleep(0.2)
    if missing:
        sys.stderr.write("after_ready.py: still missing after 30 s: %s; starting anyway\n" % " ".join(missing))
    else:
        sys.stdout.write("after_ready.py: %s up; starting %s\n" % (" ".join(names), command[0]))
    sys.stdout.flush()
    os.execvp(command[0], command)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
