"""Digests of every registered algorithm's point-mass run and of a point-mass expert training: a
restructuring of the code must leave every one of them unchanged.

Usage (from the repository root, with ``steerbench`` importable)::

    python benchmarks/point_mass_identity.py > /tmp/identity_before.txt   # before the change
    # ... restructure ...
    python benchmarks/point_mass_identity.py > /tmp/identity_after.txt
    diff /tmp/identity_before.txt /tmp/identity_after.txt && echo identical

``--out FILE`` writes the same lines to FILE as well; ``--only NAME`` (repeatable) runs only those
(an algorithm's registry name, or ``expert``).

What runs: for each algorithm in the registry (``steerbench.algorithms.ALGORITHMS``), the tests'
point-mass run (``tests/point_mass_runs.py``: ``point_mass_loop(name, out_dir)``, 300 env steps,
seed 0, a scripted human); and the expert trainer (``experts/train.py``) on the point mass for 300
env steps with a behaviour-cloning warm start, random first actions and a critic warm-up, so that
every branch of its learner runs.  Everything is seeded, so two runs of the same code on the same
machine give the same digests.

One line per run and file, ``<run> <what> <sha256>``, of:

- ``final.msgpack`` / ``checkpoints/*.msgpack``: the saved parameters, byte for byte;
- ``agent``: the whole final agent (parameters, optimiser states, targets) as Flax bytes;
- ``metrics.csv`` / ``eval.csv`` / ``progress.csv``: the rows without the ``wall_s`` column;
- ``diagnostics.csv``, ``takeovers.parquet`` (its table), ``takeover_points.csv``: as written;
- ``run.json``: its contents in their key order, less the timing entries (``wall_s``, ``time_per_step``);
- ``log``: the progress lines, with the speeds (``... env steps/s``, ``... critic updates/s``) masked.

Timings differ from run to run and are left out; nothing else is.  It takes about a minute
(compilation dominates); JAX runs on the CPU.
"""

from __future__ import annotations

import argparse
import csv
import hashlib
import io
import json
import os
import re
import sys
import tempfile
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "disable")
os.environ.setdefault("JAX_PLATFORMS", "cpu")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))  # the point-mass environment and run helpers live with the tests

TIMING_COLUMNS = {"wall_s"}
TIMING_RECORD_KEYS = {"wall_s", "time_per_step"}
SPEEDS = re.compile(r"[0-9.]+ (env steps/s|critic updates/s)")


def sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def csv_digest(path: Path) -> str:
    """The CSV's header and rows without the timing columns."""
    with path.open(newline="") as handle:
        rows = list(csv.reader(handle))
    keep = [i for i, name in enumerate(rows[0]) if name not in TIMING_COLUMNS]
    out = io.StringIO()
    csv.writer(out, lineterminator="\n").writerows([[row[i] for i in keep] for row in rows])
    return sha(out.getvalue().encode())


def record_digest(path: Path) -> str:
    record = json.loads(path.read_text())
    return sha(json.dumps({k: v for k, v in record.items() if k not in TIMING_RECORD_KEYS}).encode())


def parquet_digest(path: Path) -> str:
    import pandas as pd

    table = pd.read_parquet(path)
    columns = [(name, [repr(value.tolist() if hasattr(value, "tolist") else value) for value in table[name]])
               for name in table.columns]
    return sha(repr(columns).encode())


def folder_digests(folder: Path) -> list[tuple[str, str]]:
    """(what, digest) for every result file the loop or the trainer writes into ``folder``."""
    lines = []
    for path in sorted(folder.rglob("*")):
        name = path.relative_to(folder).as_posix()
        if path.suffix == ".msgpack":
            lines.append((name, sha(path.read_bytes())))
        elif path.suffix == ".csv":
            lines.append((name, csv_digest(path)))
        elif path.suffix == ".parquet":
            lines.append((name, parquet_digest(path)))
        elif path.name == "run.json":
            lines.append((name, record_digest(path)))
    return lines


def log_digest(lines: list[str]) -> str:
    return sha("\n".join(SPEEDS.sub("<speed>", line) for line in lines).encode())


def algorithm_run(name: str, folder: Path) -> list[tuple[str, str]]:
    from flax import serialization
    from point_mass_runs import point_mass_loop

    lines: list[str] = []
    loop = point_mass_loop(name, folder, seed=0, log=lines.append)
    loop.run()
    return [*folder_digests(folder), ("agent", sha(serialization.to_bytes(loop.algorithm.policy))),
            ("log", log_digest(lines))]


def expert_run(folder: Path) -> list[tuple[str, str]]:
    from flax import serialization
    from point_mass import PointMassEnv, point_mass_demos

    from steerbench.agents.sac import SACConfig
    from steerbench.experts.train import ExpertConfig, ExpertTrainer

    sac = SACConfig(hidden_dims=(32, 32), batch_size=32, utd_ratio=2, num_qs=2, init_temperature=0.01)
    config = ExpertConfig(total_steps=300, random_steps=20, start_training=50, eval_every=100, eval_episodes=4,
                          log_every=100, replay_capacity=2000, bc_warmstart_steps=10, critic_warmup_steps=50,
                          seed=0, sac=sac)
    lines: list[str] = []
    trainer = ExpertTrainer(PointMassEnv(), point_mass_demos(3), config, folder, log=lines.append)
    trainer.run()
    return [*folder_digests(folder), ("agent", sha(serialization.to_bytes(trainer.agent))),
            ("log", log_digest(lines))]


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, help="also write the digests here")
    parser.add_argument("--only", action="append", help="run only this algorithm (or 'expert'); repeatable")
    args = parser.parse_args(argv)

    from steerbench.algorithms import ALGORITHMS

    names = [*sorted(ALGORITHMS), "expert"]
    if args.only:
        unknown = set(args.only) - set(names)
        if unknown:
            parser.error(f"--only: unknown {sorted(unknown)}; expected some of {names}")
        names = [name for name in names if name in args.only]
    out: list[str] = []
    with tempfile.TemporaryDirectory() as scratch:
        for name in names:
            folder = Path(scratch) / name
            digests = expert_run(folder) if name == "expert" else algorithm_run(name, folder)
            for what, digest in digests:
                out.append(f"{name} {what} {digest}")
                print(out[-1], flush=True)
    if args.out:
        args.out.write_text("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
