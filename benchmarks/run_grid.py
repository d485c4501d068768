"""Run the lite grid run by run, two at a time, shipping each run as soon as it completes.

Usage, from a worktree at a committed revision with its own virtual environment
(so that edits elsewhere never change a job midway, and every run records a
clean git revision)::

    git worktree add ../grid <revision> && cd ../grid
    python3.11 -m venv .venv && . .venv/bin/activate && pip install -e .
    nohup python benchmarks/run_grid.py --ship-to ../main/shipped/lite/runs \\
        --block lift:0-2 --block can:0-2 --block square:0-2 --block lift:3-4 > grid.log 2>&1 &

Each ``--block TASK:SEEDS[:HUMANS]`` names every grid run of that task (all
algorithms and human models of ``runs.grid`` at the scale, or only the human
models named) with those seeds.  The runs of all blocks form one queue, in
block order (the order that ships whole figures soonest, docs/grid_plan.md):

1. one Snakemake call builds what the runs read (demos, experts, the fitted
   humans; ``--omit-from run``);
2. then ``--cores`` workers take runs off the queue, each through its own
   one-run Snakemake call (``--nolock``: the calls share the finished upstream
   and write disjoint outputs), so that a block's last long run never leaves a
   core idle: the next block's runs start beside it;
3. each run that completes is copied at once to ``--ship-to``
   (``steerbench ship-runs``); commit them there.

After each run the driver prints how long the rest of the queue should take:
each queued run costs the mean wall time of the runs of its task and algorithm
shipped so far (their ``run.json``), or of its task where none is.

A run already complete in the worktree, or already shipped in ``--ship-to``
(checked again as each run is about to start, so that a second driver at the
same revision in another worktree can take blocks from the end of the queue),
costs nothing; a killed run resumes from its ``state.pkl`` on the same
machine.  Stopping the driver (Ctrl-C, ``kill``)
stops its runs too; one driver at a time may drive a worktree (a lock in
``.snakemake/``).  ``--workdir`` runs the grid of another
worktree with this driver (its own virtual environment must be active).
"""

from __future__ import annotations

import argparse
import fcntl
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import yaml

from steerbench.config import resolve_scale, run_grid

ROOT = Path(__file__).resolve().parents[1]


def parse_block(text: str) -> tuple[str, list[int], list[str]]:
    """``lift:0-2`` -> ("lift", [0, 1, 2], []); ``can:0,2:stagnation`` -> ("can", [0, 2], ["stagnation"])."""
    task, _, rest = text.partition(":")
    seeds, _, humans = rest.partition(":")
    if not task or not seeds:
        raise SystemExit(f"--block {text!r}: expected TASK:SEEDS[:HUMANS], e.g. lift:0-2, can:0,2 or "
                         f"lift:0-2:panel,random")
    chosen = []
    for part in seeds.split(","):
        low, dash, high = part.partition("-")
        try:
            chosen += list(range(int(low), int(high) + 1)) if dash else [int(low)]
        except ValueError:
            raise SystemExit(f"--block {text!r}: seeds must be integers or ranges such as 0-2") from None
    return task, chosen, [h for h in humans.split(",") if h]


def block_targets(resolved: dict, scale: str, task: str, seeds: list[int], humans: list[str] = ()) -> list[str]:
    """The metrics.csv of every grid run of ``task`` with one of ``seeds`` (and one of ``humans``, if given)."""
    runs = [r for r in run_grid(resolved)
            if r["task"] == task and r["seed"] in seeds and (not humans or r["human"] in humans)]
    return [f"results/{scale}/runs/{r['task']}/{r['algorithm']}/{r['human']}/seed{r['seed']}/metrics.csv" for r in runs]


def is_shipped(target: str, scale: str, shipped: Path | None) -> bool:
    """Whether ``results/<scale>/runs/<run>/metrics.csv`` already ships in ``shipped`` (with its run.json)."""
    if shipped is None:
        return False
    run = shipped / Path(target).parent.relative_to(f"results/{scale}/runs")
    return (run / "metrics.csv").is_file() and (run / "run.json").is_file()


def build_queue(resolved: dict, scale: str, blocks: list[str], workdir: Path, shipped: Path | None = None) -> list[str]:
    """The runs still to make, block after block; within a block, runs killed midway first.

    Those resume from their ``state.pkl`` and ship soonest.  A run named by two blocks is queued once.  A run
    complete in ``workdir`` or already shipped in ``shipped`` is not queued: a block run from a new worktree
    makes only what the earlier blocks did not (e.g. Fig. 18's runs beside the three-task grid's).
    """
    queue: list[str] = []
    for text in blocks:
        task, seeds, humans = parse_block(text)
        if task not in resolved["tasks"]:
            raise SystemExit(f"--block {text!r}: {task!r} is not a task of scale {scale}")
        targets = [t for t in dict.fromkeys(block_targets(resolved, scale, task, seeds, humans)) if t not in queue]
        pending = [t for t in targets if not (workdir / t).is_file()]
        made = [t for t in pending if is_shipped(t, scale, shipped)]
        missing = [t for t in pending if t not in made]
        missing.sort(key=lambda t: not (workdir / t).with_name("state.pkl").is_file())
        resumed = sum((workdir / t).with_name("state.pkl").is_file() for t in missing)
        print(f"[grid] {text}: {len(targets)} runs, {len(made)} already shipped, {len(missing)} to run "
              f"({resumed} resume from a checkpoint)", flush=True)
        queue += missing
    return queue


class RunTimes:
    """Wall minutes of finished runs per (task, algorithm), to estimate the time the rest of a queue needs."""

    def __init__(self, run_jsons=()):
        self.minutes: dict[tuple[str, str], list[float]] = {}
        for path in run_jsons:
            self.add(path)

    @staticmethod
    def key(path: str | Path) -> tuple[str, str] | None:
        """``.../<task>/<algorithm>/<human>/seed<n>/<file>`` -> (task, algorithm); None outside that layout."""
        parts = Path(path).parts
        return (parts[-5], parts[-4]) if len(parts) >= 5 else None

    def add(self, run_json: str | Path) -> None:
        key, wall_s = self.key(run_json), json.loads(Path(run_json).read_text()).get("wall_s")
        if key and wall_s:
            self.minutes.setdefault(key, []).append(wall_s / 60)

    def estimate(self, target: str) -> float | None:
        """Minutes one run of ``target``'s task and algorithm takes (else of its task); None if none has run."""
        key = self.key(target)
        if key is None:
            return None
        same = self.minutes.get(key) or [m for (task, _), ms in self.minutes.items() if task == key[0] for m in ms]
        return sum(same) / len(same) if same else None

    def hours_left(self, pending: list[str], running: dict[str, float], workers: int) -> str:
        """The queue's remaining time, ``running`` mapping each running target to its minutes so far."""
        minutes, unknown = 0.0, 0
        for target in [*pending, *running]:
            estimate = self.estimate(target)
            if estimate is None:
                unknown += 1
                continue
            minutes += max(estimate - running.get(target, 0.0), 0.0)
        text = f"about {minutes / 60 / workers:.1f} h left at {workers} side by side"
        return text + (f", besides {unknown} run(s) of a task not timed yet" if unknown else "")


def snakemake(scale: str, cores: int, targets: list[str], *extra: str) -> list[str]:
    return ["snakemake", "--cores", str(cores), "--rerun-incomplete", "--config", f"scale={scale}", *extra,
            "--", *targets]


def start(command: list[str], workdir: Path) -> subprocess.Popen:
    """A call in its own process group, so that :func:`stop` reaches the training process under Snakemake."""
    return subprocess.Popen(command, cwd=workdir, start_new_session=True)


def stop(process: subprocess.Popen, grace_s: float = 60.0) -> None:
    """SIGTERM to the call's whole group, then SIGKILL after ``grace_s``.

    Snakemake alone, on SIGTERM, waits for its running job to end, and the run would go on orphaned: a later
    driver would start it a second time in the same folder.  The run itself stops at once; it resumes from its
    last ``state.pkl``.
    """
    if process.poll() is not None:
        return
    for sig in (signal.SIGTERM, signal.SIGKILL):
        try:
            os.killpg(process.pid, sig)
            process.wait(timeout=grace_s)
            return
        except ProcessLookupError:
            return
        except subprocess.TimeoutExpired:
            continue


def run_queue(queue: list[str], workdir: Path, workers: int, command, ship, poll_s: float = 10.0,
              times: RunTimes | None = None, skip=None) -> list[str]:
    """Run ``command(target)`` for each target of ``queue``, ``workers`` at a time, and ``ship()`` after each success.

    A run has succeeded when its command exits 0 and its target exists.  Returns the targets that failed.
    ``skip(target)``, asked as each run is about to start, drops a run that is no longer needed (shipped
    meanwhile by a second driver working through another worktree).
    A ship that fails is reported and the queue goes on (the next ship copies that run too).  With ``times``,
    each report ends with the time the rest should take, and each run that completes adds its own.
    """
    times = times or RunTimes()
    running: dict[str, tuple[subprocess.Popen, float]] = {}
    pending, failed, done = list(queue), [], 0
    try:
        while pending or running:
            while pending and len(running) < workers:
                target = pending.pop(0)
                if skip is not None and skip(target):
                    print(f"[grid] {Path(target).parent}: shipped meanwhile, not run", flush=True)
                    continue
                running[target] = (start(command(target), workdir), time.time())
            time.sleep(poll_s)
            for target, (process, started) in list(running.items()):
                if process.poll() is None:
                    continue
                del running[target]
                ok = process.returncode == 0 and (workdir / target).is_file()
                done += ok
                failed += [] if ok else [target]
                if ok and (workdir / target).with_name("run.json").is_file():
                    times.add((workdir / target).with_name("run.json"))
                elapsed = {t: (time.time() - t0) / 60 for t, (_, t0) in running.items()}
                print(f"[grid] {Path(target).parent}: {'complete' if ok else f'FAILED (exit {process.returncode})'} "
                      f"in {(time.time() - started) / 60:.0f} min; {done + len(failed)}/{len(queue)} done, "
                      f"{len(running)} running, {len(pending)} queued; "
                      f"{times.hours_left(pending, elapsed, workers)}", flush=True)
                if ok:
                    try:
                        ship()
                    except (OSError, subprocess.CalledProcessError) as error:
                        print(f"[grid] shipping failed ({error}); the queue goes on", flush=True)
    finally:  # stopped (Ctrl-C, kill): stop the runs too; each resumes from its state.pkl next time
        for process, _ in running.values():
            stop(process)
    return failed


def hold_lock(workdir: Path):
    """One driver per worktree: a second would start the same runs again (the one-run calls use ``--nolock``)."""
    handle = (workdir / ".snakemake").joinpath("grid_driver.lock")
    handle.parent.mkdir(exist_ok=True)
    lock = handle.open("w")
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        raise SystemExit(f"another run_grid.py drives {workdir} ({handle} is locked); stop it first") from None
    return lock


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--block", action="append", required=True,
                        help="TASK:SEEDS[:HUMANS] (human models, comma-separated; default all), in the order to run")
    parser.add_argument("--scale", default="lite")
    parser.add_argument("--cores", type=int, default=2, help="runs side by side, one thread each")
    parser.add_argument("--ship-to", required=True, help="the repository's shipped/<scale>/runs folder")
    parser.add_argument("--workdir", type=Path, default=ROOT, help="the worktree whose grid to run (default: this one)")
    args = parser.parse_args(argv)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(143))  # so `kill` stops the runs too (run_queue's finally)
    workdir = args.workdir.resolve()
    ship_to = str(Path(args.ship_to).resolve())
    resolved = resolve_scale(yaml.safe_load((workdir / "config.yaml").read_text()), args.scale)
    lock = hold_lock(workdir)  # noqa: F841 (held until the driver exits)
    queue = build_queue(resolved, args.scale, args.block, workdir, Path(ship_to))
    if not queue:
        return 0
    started = time.time()
    # what the runs read (demos, experts, fitted humans), once; what fails here (a task whose expert does not
    # train) fails only its own runs below, which may not rebuild it (--allowed-rules run)
    upstream = start(snakemake(args.scale, args.cores, queue, "--omit-from", "run", "--keep-going"), workdir)
    try:
        upstream.wait()
    finally:
        stop(upstream)
    failed = run_queue(
        queue, workdir, args.cores,
        command=lambda target: snakemake(args.scale, 1, [target], "--nolock", "--allowed-rules", "run",
                                         "--quiet", "all"),
        ship=lambda: subprocess.run(["steerbench", "ship-runs", f"results/{args.scale}/runs", "--to", ship_to],
                                    cwd=workdir, check=True),
        times=RunTimes(sorted(Path(ship_to).glob("*/*/*/seed*/run.json"))),
        skip=lambda target: is_shipped(target, args.scale, Path(ship_to)))
    print(f"[grid] {len(queue) - len(failed)}/{len(queue)} runs complete in "
          f"{(time.time() - started) / 3600:.1f} h", flush=True)
    for target in failed:
        run = Path(target).parent.relative_to(f"results/{args.scale}/runs")
        print(f"[grid] failed: {target}; its log: results/{args.scale}/logs/runs/{run}.log", flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
