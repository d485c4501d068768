"""Core pinning for jobs that run side by side."""

import os

import pytest

from steerbench import threads


@pytest.fixture
def two_cores():
    """Skip unless this process may use two cores now (checked when the test runs, not when it is collected)."""
    if len(os.sched_getaffinity(0)) < 2:
        pytest.skip("needs two cores to share out")


@pytest.fixture
def restore_affinity():
    before = os.sched_getaffinity(0)
    env = {name: os.environ.get(name) for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}
    held = list(threads._held)
    yield
    os.sched_setaffinity(0, before)
    for handle in threads._held[len(held):]:
        handle.close()
    del threads._held[len(held):]
    for name, value in env.items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value


def test_two_jobs_claim_different_cores(two_cores, tmp_path, restore_affinity):
    first = threads.pin_threads(1, lock_dir=tmp_path)
    assert os.sched_getaffinity(0) == set(first) and len(first) == 1
    os.sched_setaffinity(0, set(range(os.cpu_count())))  # the second job starts with every core allowed
    second = threads.pin_threads(1, lock_dir=tmp_path)
    assert len(second) == 1 and second != first  # the first job's core is taken
    assert os.environ["OMP_NUM_THREADS"] == "1"


def test_a_job_started_on_one_core_claims_it_so_the_next_job_goes_elsewhere(two_cores, tmp_path, restore_affinity):
    every = set(os.sched_getaffinity(0))
    os.sched_setaffinity(0, {min(every)})  # as under ``taskset -c <core>``
    assert threads.pin_threads(1, lock_dir=tmp_path) == [min(every)]
    os.sched_setaffinity(0, every)  # the next job starts with every core allowed
    second = threads.pin_threads(1, lock_dir=tmp_path)
    assert len(second) == 1 and second != [min(every)]


def test_asking_for_every_core_pins_nothing(tmp_path, restore_affinity):
    allowed = sorted(os.sched_getaffinity(0))
    assert threads.pin_threads(len(allowed) + 3, lock_dir=tmp_path) == allowed
    assert sorted(os.sched_getaffinity(0)) == allowed


def test_zero_threads_is_refused(tmp_path):
    with pytest.raises(ValueError, match="--threads: expected a positive integer"):
        threads.pin_threads(0, lock_dir=tmp_path)


def test_with_every_core_claimed_a_job_shares_the_least_busy(two_cores, tmp_path, restore_affinity, monkeypatch):
    every = sorted(os.sched_getaffinity(0))
    for core in every:  # every core held by another job (a second lock on the same file fails, in-process too)
        assert threads._claim(tmp_path, core)
    monkeypatch.setattr(threads, "core_busy", lambda cores, interval=0.2: {c: (0.1 if c == every[-1] else 0.9) for c in cores})
    os.sched_setaffinity(0, set(every))
    assert threads.pin_threads(1, lock_dir=tmp_path) == [every[-1]]



def test_jobs_sharing_one_after_another_spread_over_the_cores(two_cores, tmp_path, restore_affinity, monkeypatch):
    every = sorted(os.sched_getaffinity(0))
    for core in every:  # another pipeline holds every core (paused, it measures idle)
        assert threads._claim(tmp_path, core)
    monkeypatch.setattr(threads, "core_busy", lambda cores, interval=0.2: {c: 0.0 for c in cores})
    shared = []
    for _ in range(len(every) + 1):  # one more job than cores: the first core gets a second sharer
        os.sched_setaffinity(0, set(every))
        shared += threads.pin_threads(1, lock_dir=tmp_path)
    assert shared == every + [every[0]]

def test_core_busy_reads_a_share_per_core():
    allowed = sorted(os.sched_getaffinity(0))
    busy = threads.core_busy(allowed, interval=0.05)
    assert sorted(busy) == (allowed if os.path.exists("/proc/stat") else [])
    assert all(0.0 <= b <= 1.0 for b in busy.values())


def test_a_sharer_goes_to_the_core_with_the_fewest_sharers_also_when_slots_have_gaps(
        two_cores, tmp_path, restore_affinity, monkeypatch):
    every = sorted(os.sched_getaffinity(0))[:2]
    for core in every:
        assert threads._claim(tmp_path, core)
    first, second = every
    # the first core's sharers hold slots 1 and 2 (slot 0's job has ended); the second core has one sharer
    assert threads._claim(tmp_path, first, ".share1") and threads._claim(tmp_path, first, ".share2")
    assert threads._claim(tmp_path, second, ".share0")
    (tmp_path / f"core{first}.share0.lock").touch()  # the ended job's lock file stays behind, unlocked
    monkeypatch.setattr(threads, "core_busy", lambda cores, interval=0.2: {c: 0.0 for c in cores})
    os.sched_setaffinity(0, set(every))
    assert threads.pin_threads(1, lock_dir=tmp_path) == [second]
    assert threads._held_slots(tmp_path, second) == {0, 1} and threads._held_slots(tmp_path, first) == {1, 2}
