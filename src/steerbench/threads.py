"""Pin a job to its share of the CPU cores, so that jobs running side by side do not fight.

Snakemake's ``threads:`` says how many cores a job may use but not which; XLA
and MuJoCo would otherwise each size their thread pools to every core of the
machine, and two jobs side by side would time-share all of them.  A job calls
:func:`pin_threads` with its ``threads`` before the first JAX computation (XLA
sizes its pool from the process's CPU affinity when the backend starts).  It
claims that many cores no other steerbench job on this machine has claimed (an
advisory ``flock`` per core under the system's temporary folder, released when
the process ends, also when it is killed) and restricts itself to them.  If
fewer are free, it shares, and says so: the cores with the fewest jobs already
sharing them (a ``flock`` per sharing slot), the least busy first (measured
over a fifth of a second), so that jobs that start together while another
pipeline holds every core (paused, say) spread out instead of piling onto the
same one.  A job that may use no more cores than
it asks for (started under ``taskset``, or asking for every core) keeps them
and claims them too, so that later jobs avoid them.  The BLAS and OpenMP pools
are sized through their usual variables.
"""

from __future__ import annotations

import fcntl
import os
import tempfile
import time
from pathlib import Path

from .errors import InputError

LOCK_DIR = Path(tempfile.gettempdir()) / "steerbench-cores"
_held: list = []  # open lock files: the claim lasts as long as the process


def pin_threads(threads: int, lock_dir: Path = LOCK_DIR) -> list[int]:
    """Restrict this process to ``threads`` cores and return them (sorted)."""
    if threads < 1:
        raise InputError(f"--threads: expected a positive integer, got {threads}")
    allowed = sorted(os.sched_getaffinity(0))
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[name] = str(threads)
    lock_dir.mkdir(parents=True, exist_ok=True)
    if threads >= len(allowed):
        # Every allowed core is this job's (it asked for all of them, or was started under ``taskset``): it
        # keeps them, and claims those still free, so that a job started later goes to another core.
        for core in allowed:
            _claim(lock_dir, core)
        return allowed
    claimed = []
    for core in allowed:
        if len(claimed) == threads:
            break
        if _claim(lock_dir, core):
            claimed.append(core)
    if len(claimed) < threads:  # every core is claimed: share
        claimed += _share(lock_dir, [core for core in allowed if core not in claimed], threads - len(claimed))
        print(f"[threads] fewer than {threads} free cores; sharing {sorted(claimed)}, those with the fewest "
              "jobs already sharing them and the least busy", flush=True)
    os.sched_setaffinity(0, claimed)
    return sorted(claimed)


def _share(lock_dir: Path, cores: list[int], count: int) -> list[int]:
    """``count`` of ``cores`` to share: those with the fewest sharing slots held, then the least busy.

    A job takes the lowest free slot of the core it picked (one ``flock``); a job that starts at the same
    moment and picked the same slot fails to take it, counts again and goes elsewhere.
    """
    busy = core_busy(cores)
    chosen: list[int] = []
    while len(chosen) < count:
        held = {core: _held_slots(lock_dir, core) for core in cores if core not in chosen}
        core = min(held, key=lambda c: (len(held[c]), busy.get(c, 0.0), c))
        slot = min(set(range(len(held[core]) + 1)) - held[core])
        if _claim(lock_dir, core, f".share{slot}"):
            chosen.append(core)
    return chosen


def _held_slots(lock_dir: Path, core: int) -> set[int]:
    """The sharing slots of ``core`` that jobs hold now (a free slot's lock is taken and dropped at once)."""
    held = set()
    for path in lock_dir.glob(f"core{core}.share*.lock"):
        handle = _try_lock(path)
        if handle is None:
            held.add(int(path.name[len(f"core{core}.share"):-len(".lock")]))
        else:
            handle.close()  # closing the file releases its flock
    return held


def _claim(lock_dir: Path, core: int, slot: str = "") -> bool:
    """Take the advisory lock of ``core`` (with ``slot``: of that sharing slot of it) for as long as this
    process lives; False if another job holds it."""
    handle = _try_lock(lock_dir / f"core{core}{slot}.lock")
    if handle is None:
        return False
    _held.append(handle)
    return True


def _try_lock(path: Path):
    """The open file at ``path`` with its exclusive ``flock`` taken, or None if another open file holds it."""
    handle = open(path, "a")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.close()
        return None
    return handle


def core_busy(cores: list[int], interval: float = 0.2) -> dict[int, float]:
    """The share of ``interval`` each core spent busy (from /proc/stat); {} where that cannot be read."""

    def sample() -> dict[int, tuple[int, int]]:
        times = {}
        with open("/proc/stat") as stat:
            for line in stat:
                name, *fields = line.split()
                if name.startswith("cpu") and name[3:].isdigit() and int(name[3:]) in cores:
                    ticks = [int(f) for f in fields[:8]]
                    times[int(name[3:])] = (sum(ticks), ticks[3] + ticks[4])  # total, idle + iowait
        return times

    try:
        before = sample()
        time.sleep(interval)
        after = sample()
    except OSError:
        return {}
    busy = {}
    for core, (total, idle) in after.items():
        elapsed = total - before[core][0]
        busy[core] = 1.0 - (idle - before[core][1]) / elapsed if elapsed > 0 else 0.0
    return busy
