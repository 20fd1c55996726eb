"""Kill-safe saves: SIGKILL a process that is saving a database, at random moments.

The child saves two databases A and B over the same file in turn, as fast as
it can; the parent kills it after a random delay. Whatever the moment, the
file must be exactly A's or B's bytes and load; the killed save's temporary
file may be left, and the next save (of A, by the parent) must remove it: no
file but the target remains. ``make test`` kills 3 saves; ``make fuzz``
``FOOTSEE_KILLS`` (35).
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time

import pytest

from footsee.database import load_database
from footsee.io.atomic import TEMP_SUFFIX, temp_files

KILLS = int(os.environ.get("FOOTSEE_KILLS", "3"))

_DATABASES = r"""
import numpy as np
from scipy.spatial.transform import Rotation
from footsee.database import Database, Take
from footsee.motion import Motion
from footsee.pressure import PadSpec, PressureSequence
from footsee.skeleton import common_skeleton

def database(seed, seconds=40):
    rng = np.random.default_rng(seed)
    sk, T = common_skeleton(), 60 * seconds
    motion = Motion(sk, Rotation.from_rotvec(rng.normal(0, 0.3, (T, sk.n_joints, 3))),
                    rng.normal(0, 0.1, (T, 3)), 60.0, name="m")
    frames = rng.integers(0, 256, (T // 5, 64, 80)).astype(np.uint8)  # noise: slow to compress
    return Database((Take("t", motion, PressureSequence.from_array(frames, PadSpec())),), f"db{seed}")
"""
_CHILD = _DATABASES + r"""
import sys, time
target, scratch = sys.argv[1], sys.argv[2]
a, b = database(1), database(2)
t = time.perf_counter()
b.save(scratch)
print("ready", time.perf_counter() - t, flush=True)
while True:
    b.save(target)
    a.save(target)
"""


def _child(target, scratch) -> tuple[subprocess.Popen, float]:
    proc = subprocess.Popen([sys.executable, "-c", _CHILD, str(target), str(scratch)], stdout=subprocess.PIPE,
                            text=True)
    line = proc.stdout.readline().split()
    assert line and line[0] == "ready", line
    return proc, float(line[1])


def test_a_killed_save_leaves_the_old_or_the_new_file_and_the_next_save_sweeps(tmp_path):
    folder, scratch = tmp_path / "data", tmp_path / "scratch"
    folder.mkdir()
    scratch.mkdir()
    target = folder / "db.fsdb"
    ns: dict = {}
    exec(_DATABASES, ns)  # the same databases as the child's; saves are byte-reproducible
    ns["database"](1).save(target)
    ns["database"](2).save(scratch / "b.fsdb")
    versions = {target.read_bytes(): "A", (scratch / "b.fsdb").read_bytes(): "B"}
    rng = random.Random(20030826)
    mid_save, seen = 0, set()
    for kill in range(KILLS):
        proc, seconds = _child(target, scratch / "b.fsdb")
        time.sleep(rng.uniform(0.0, 3.0 * seconds))
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=60)
        assert proc.returncode == -signal.SIGKILL
        left = temp_files(target)
        mid_save += bool(left)
        now = target.read_bytes()
        assert now in versions, f"kill {kill}: the file is neither A nor B"
        seen.add(versions[now])
        assert load_database(target).name in ("db1", "db2")  # it loads, whatever the moment of the kill
        ns["database"](1).save(target)  # the next save sweeps the killed one's temporary file
        assert sorted(p.name for p in folder.iterdir()) == ["db.fsdb"], f"kill {kill}: left {left}"
    print(f"{KILLS} kills, {mid_save} of them mid-write (a temporary file present right after the kill), "
          f"versions seen {sorted(seen)}, temporary files left after the next save: 0")
    if os.environ.get("FOOTSEE_FUZZ_REPORT"):
        with open(os.environ["FOOTSEE_FUZZ_REPORT"], "a") as fh:
            fh.write(json.dumps({"kills": KILLS, "mid_write": mid_save, "left_after_next_save": 0,
                                 "versions_seen": sorted(seen)}) + "\n")
    assert mid_save >= 1 or KILLS < 3, "no kill landed inside a save: the delays do not test anything"


def test_a_live_writers_temporary_file_is_not_swept(tmp_path):
    """Only temporary files of processes that no longer run (or older than an hour) are stale."""
    from footsee.io.atomic import atomic_write, sweep_stale

    target = tmp_path / "x.bin"
    live = tmp_path / f".x.bin.{os.getppid()}-abcd{TEMP_SUFFIX}"  # the parent process: alive
    dead = tmp_path / f".x.bin.999999999-abcd{TEMP_SUFFIX}"
    old = tmp_path / f".x.bin.{os.getppid()}-ef01{TEMP_SUFFIX}"
    other = tmp_path / f".y.bin.999999999-abcd{TEMP_SUFFIX}"  # another target's: not ours to touch
    for p in (live, dead, old, other):
        p.write_bytes(b"partial")
    os.utime(old, (time.time() - 7200, time.time() - 7200))
    assert sorted(p.name for p in sweep_stale(target)) == sorted([dead.name, old.name])
    with pytest.raises(RuntimeError):
        with atomic_write(target) as fh:
            fh.write(b"half")
            raise RuntimeError("disk full")
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted([live.name, other.name])
