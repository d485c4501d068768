"""Run the lite grid block by block, shipping each block's runs as soon as it completes.

Usage, from a worktree at a committed revision with its own virtual environment
(so that edits elsewhere never change a job midway, and every run records a
clean git revision)::

    git worktree add ../grid <revision> && cd ../grid
    python3.11 -m venv .venv && . .venv/bin/activate && pip install -e .
    nohup python benchmarks/run_grid.py --ship-to ../main/shipped/lite/runs \\
        --block lift:0-2 --block can:0-2 --block square:0-2 --block lift:3-4 > grid.log 2>&1 &

Each ``--block TASK:SEEDS[:HUMANS]`` runs every grid run of that task (all
algorithms and human models of ``runs.grid`` at the scale, or only the human
models named) with those seeds, through Snakemake
(``--cores``, one thread per run), then copies the completed runs' small tables
to ``--ship-to`` (``steerbench ship-runs``).  A block whose runs are already
complete costs nothing; a killed block resumes from each run's ``state.pkl``
on the same machine.  The order of the blocks is the order that ships whole
figures soonest (docs/grid_plan.md).
"""

from __future__ import annotations

import argparse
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--block", action="append", required=True,
                        help="TASK:SEEDS[:HUMANS] (human models, comma-separated; default all), in the order to run")
    parser.add_argument("--scale", default="lite")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--ship-to", required=True, help="the repository's shipped/<scale>/runs folder")
    args = parser.parse_args(argv)
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    resolved = resolve_scale(config, args.scale)
    for text in args.block:
        task, seeds, humans = parse_block(text)
        if task not in resolved["tasks"]:
            raise SystemExit(f"--block {text!r}: {task!r} is not a task of scale {args.scale}")
        targets = block_targets(resolved, args.scale, task, seeds, humans)
        if not targets:
            print(f"[grid] {text}: no runs in runs.grid", flush=True)
            continue
        started = time.time()
        print(f"[grid] {text}: {len(targets)} runs", flush=True)
        done = subprocess.run(["snakemake", "--cores", str(args.cores), "--keep-going", "--rerun-incomplete",
                               "--config", f"scale={args.scale}", "--", *targets], cwd=ROOT)
        complete = sum((ROOT / t).is_file() for t in targets)
        print(f"[grid] {text}: {complete}/{len(targets)} complete in {(time.time() - started) / 60:.0f} min "
              f"(snakemake exit {done.returncode})", flush=True)
        if complete:
            subprocess.run(["steerbench", "ship-runs", f"results/{args.scale}/runs", "--to", args.ship_to],
                           cwd=ROOT, check=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
