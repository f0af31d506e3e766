"""Imported by the Python scripts of scripts/ that need ROS (not executable): `ensure()` re-runs the
calling script inside its catkin workspace's environment (SPLAM_WS, default .ws of the checkout:
devel/setup.bash) unless that environment is already set up (the workspace or an install space
sourced), and stops with a clear message when the workspace is not built."""
import importlib.util
import os
import socket
import sys

_GUARD = "SPLAM_WORKSPACE_SOURCED"


def _environment_ready():
    return bool(os.environ.get("ROS_PACKAGE_PATH")) and importlib.util.find_spec("splam_mm") is not None


def ensure():
    if _environment_ready():
        return
    script = os.path.abspath(sys.argv[0])
    name = os.path.basename(script)
    root = os.path.dirname(os.path.dirname(os.path.realpath(script)))
    ws = os.environ.get("SPLAM_WS") or os.path.join(root, ".ws")
    setup = os.path.join(ws, "devel", "setup.bash")
    if os.environ.get(_GUARD):
        sys.exit("%s: %s was sourced but the package splam_mm is still not found: rebuild with scripts/setup"
                 % (name, setup))
    if not os.path.isfile(setup):
        sys.exit("%s: the workspace is not built (no %s): run scripts/setup first, or source the setup.bash "
                 "of the workspace or install space that holds splam_mm" % (name, setup))
    os.environ[_GUARD] = "1"
    sys.stdout.flush()
    os.execv("/bin/bash", ["bash", "-c", 'source "$0" && exec /usr/bin/python3 "$@"', setup, script] + sys.argv[1:])


def free_port():
    """A TCP port free on 127.0.0.1 now (for a script's own roscore)."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port
