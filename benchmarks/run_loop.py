"""Time per env step of a learning run, split into env, human, act, update and bookkeeping; one job vs two.

    python benchmarks/run_loop.py [--algorithm steer] [--human stagnation] [--steps 3000] [--out FILE.json]

Runs ``steerbench run`` on lite Lift (the lite scale's settings from
``config.yaml``, with ``--steps`` env steps and a single evaluation at the
start and end), first alone on one pinned core, then two such jobs side by side
on one core each, and reports from each run's ``run.json`` the milliseconds
per env step of every part of the loop (``runs/loop.py``'s ``StepTimer``),
bookkeeping's share, and the env steps per second of training (evaluation
excluded) of one job and of the pair.  Needs the lite Lift demos, expert and
fitted humans: ``snakemake --cores 2 results/lite/humans/fitted.json
results/lite/experts/lift/selected.json results/lite/demos/lift.hdf5 --config scale=lite``.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

from steerbench.config import load_config_file, resolve_scale, run_settings_for

LITE = Path("results/lite")


def start(settings: dict, algorithm: str, human: str, seed: int, out_dir: Path) -> subprocess.Popen:
    command = ["steerbench", "run", "--task", "lift", "--algorithm", algorithm, "--human", human, "--seed", str(seed),
               "--demos", str(LITE / "demos/lift.hdf5"), "--expert-dir", str(LITE / "experts/lift"),
               "--fitted", str(LITE / "humans/fitted.json"), "--settings", json.dumps(settings),
               "--out-dir", str(out_dir), "--threads", "1"]
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def summary(out_dir: Path) -> dict:
    record = json.loads((out_dir / "run.json").read_text())
    split = record["time_per_step"]
    # evaluation is left out: it is not part of a training step
    training_ms = sum(split[f"{part}_ms"] for part in ("env", "human", "act", "update", "bookkeeping"))
    return {
        "ms_per_step": {part: split[f"{part}_ms"] for part in ("env", "human", "act", "update", "bookkeeping")},
        "bookkeeping_share_of_step": round(split["bookkeeping_ms"] / training_ms, 4),
        "training_steps_per_s": round(1000.0 / training_ms, 2),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--algorithm", default="steer")
    parser.add_argument("--human", default="stagnation")
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--out", help="write the results here as JSON")
    args = parser.parse_args()
    settings = run_settings_for(resolve_scale(load_config_file("config.yaml"), "lite"), "lift", args.algorithm)
    settings["runs"].update(total_steps=args.steps, eval_every=args.steps, eval_episodes=1)
    results = {"algorithm": args.algorithm, "human": args.human, "steps": args.steps}
    with tempfile.TemporaryDirectory() as tmp:
        for layout, seeds in (("one job", [0]), ("two jobs side by side", [0, 1])):
            folders = [Path(tmp) / f"{layout.replace(' ', '_')}_{seed}" for seed in seeds]
            jobs = [start(settings, args.algorithm, args.human, seed, folder) for seed, folder in zip(seeds, folders)]
            for job in jobs:
                _, err = job.communicate()
                if job.returncode:
                    sys.exit(f"steerbench run failed:\n{err}")
            runs = [summary(folder) for folder in folders]
            results[layout] = {"runs": runs, "total_training_steps_per_s":
                               round(sum(r["training_steps_per_s"] for r in runs), 2)}
            print(f"{layout}: " + "; ".join(
                f"{r['training_steps_per_s']} steps/s, ms per step {r['ms_per_step']}, bookkeeping "
                f"{r['bookkeeping_share_of_step']:.1%}" for r in runs), flush=True)
    one, two = results["one job"], results["two jobs side by side"]
    print(f"throughput: one job {one['total_training_steps_per_s']} env steps/s, two side by side "
          f"{two['total_training_steps_per_s']} ({two['total_training_steps_per_s'] / one['total_training_steps_per_s']:.2f}x)")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
