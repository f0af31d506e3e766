"""scripts/reliability's hostile database files (not executable): each one is given to splam_export
and to `splam_replay --db` (no --overwrite); both must refuse it with a message and leave it
byte-identical, with nothing new beside it."""
import hashlib
import os
import shutil
import sqlite3


def md5(path):
    with open(path, "rb") as f:
        return hashlib.md5(f.read()).hexdigest()


def real_database(env):
    """A cleanly closed splam_mm database of 40 CARMEN frames (with its sensor data)."""
    db = os.path.join(env.tmp, "real.db")
    rc, out = env.replay(db, 40, "hostile_real_db")
    if rc != 0:
        raise RuntimeError("splam_replay could not make the real database: " + out[-300:])
    return db


def set_pragma(src, dst, pragma):
    shutil.copyfile(src, dst)
    c = sqlite3.connect(dst)
    c.execute(pragma)
    c.commit()
    c.close()


def make_files(env, real, folder):
    """The hostile files: {name: path}, each alone in its folder."""
    rng = env.rng
    size = os.path.getsize(real)
    files = {}

    def path(name):
        d = os.path.join(folder, name)
        os.makedirs(d)
        files[name] = os.path.join(d, "h.db")
        return files[name]

    with open(path("random bytes"), "wb") as f:
        f.write(bytes(rng.getrandbits(8) for _ in range(65536)))
    with open(real, "rb") as f:
        data = f.read()
    with open(path("truncated copy"), "wb") as f:
        f.write(data[:size // 2 + 123])  # mid-page
    set_pragma(real, path("user_version 99"), "PRAGMA user_version = 99")
    set_pragma(real, path("user_version 0 (older)"), "PRAGMA user_version = 0")
    set_pragma(real, path("user_version -1"), "PRAGMA user_version = -1")
    c = sqlite3.connect(path("another application's"))
    c.execute("CREATE TABLE customers(id INTEGER PRIMARY KEY, name TEXT)")
    c.execute("INSERT INTO customers(name) VALUES ('Ada'), ('Grace')")
    c.commit()
    c.close()
    c = sqlite3.connect(path("SQLite without tables"))
    c.execute("PRAGMA user_version = 3")
    c.commit()
    c.close()
    corrupt = bytearray(data)
    page = 4096
    start = (len(corrupt) // page // 2) * page + 100  # a page in the middle, past its header bytes
    for i in range(start, min(start + 2000, len(corrupt))):
        corrupt[i] = rng.getrandbits(8)
    with open(path("corrupt pages"), "wb") as f:
        f.write(bytes(corrupt))
    open(path("zero length"), "wb").close()
    return files


def refused(env, check, name, path, cmd, tool):
    before = md5(path)
    listing = sorted(os.listdir(os.path.dirname(path)))
    rc, out = env.run(cmd, "hostile_db_" + tool)
    message = [line for line in out.splitlines()[1:] if line.strip()]
    after = md5(path)
    left = sorted(set(os.listdir(os.path.dirname(path))) - set(listing))
    ok = rc != 0 and rc > 0 and message and after == before and not left
    why = ("rc %d" % rc if rc <= 0 else "no message" if not message else "file changed" if after != before
           else "left beside it: %s" % ", ".join(left) if left else "")
    check.result(ok, "%s, %s: %s" % (name, tool, ("refused: " + message[-1].strip()[:150]) if ok else why))
    return ok


def check_hostile_databases(env, Check, db_state):
    check = Check("hostile database files refused, left byte-identical")
    folder = os.path.join(env.tmp, "hostile")
    real = real_database(env)
    st, err = db_state(env, real)
    if st is None or st["nodes"] == 0:
        check.result(False, "the real database is not usable: %s" % (err or st))
        return check
    files = make_files(env, real, folder)
    for name, path in files.items():
        refused(env, check, name, path, ["splam_export", path], "splam_export")
        refused(env, check, name, path, ["splam_replay", "--carmen", env.carmen, "--max-frames", "5", "--db", path],
                "splam_replay")
    check.notes.append("%d files (%s), each by splam_export and splam_replay --db; the real one: %d nodes"
                       % (len(files), ", ".join(files), st["nodes"]))
    return check
