"""What evaluation costs beside training, per task and learner family, and the schedule that keeps it under a share.

    python benchmarks/evaluation_cost.py [--tasks lift can square] [--train-steps 1000] [--out FILE.json]

For each task, at the lite scale's settings (``config.yaml``):

1. **an evaluation step**: the deterministic policy of an untrained SAC agent
   (which fails, so every episode runs to the horizon: the worst case) plays
   3 seeded evaluation episodes through ``runs.evaluation.evaluate``, Q
   calibration included; milliseconds per env step;
2. **a training step** of each learner family, SAC (``steer``) and BC
   (``hg_dagger``): the shared loop with nobody intervening, ``--train-steps``
   updates after a short start, from two scripted demos; the loop's own
   ``StepTimer`` split (env, act, update, bookkeeping) plus the simulated
   human's cost per step measured in the shipped lite runs (``human_ms``).

Then, for the three-task grid's lite budgets, the evaluation share of a run's
wall time for 10, 15 and 20 points per curve at 20 episodes each, for
evaluation episodes that all run to the horizon (an upper bound: successes end
early).  Run it pinned to one core (``taskset -c 1``) and say what else ran.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from steerbench.algorithms import LearnerSettings, LearnerSpec, make_algorithm
from steerbench.config import dataclass_from_mapping, load_config_file, resolve_scale, run_settings_for
from steerbench.data.demos import load_demos, write_demos
from steerbench.data.scripted_demos import DemoConfig, DemoJob, collect_demos, env_args
from steerbench.envs.tasks import ACTION_DIMS, EnvConfig, ManipulationEnv, obs_key_dims
from steerbench.runs.evaluation import evaluate
from steerbench.runs.loop import InteractiveLoop, RunConfig
from steerbench.settings_check import runs_block

BUDGETS = {"lift": 20_000, "can": 30_000, "square": 30_000}  # the three-task grid's lite budgets
FAMILIES = {"sac": "steer", "bc": "hg_dagger"}
EPISODES_PER_POINT = 20


def shipped_human_ms() -> float:
    """The simulated human's milliseconds per env step in the shipped lite runs (stagnation gate)."""
    values = [json.loads(p.read_text())["time_per_step"]["human_ms"]
              for p in Path("shipped/lite/runs").glob("*/*/stagnation/seed*/run.json")]
    return float(np.mean(values)) if values else float("nan")


def demos_for(env_config: EnvConfig, folder: Path):
    job = DemoJob(env_config, DemoConfig(n_episodes=2))
    episodes, summary = collect_demos(job, log=lambda *_: None)
    path = folder / f"{env_config.task}.hdf5"
    write_demos(path, episodes, env_args(job, summary))
    return load_demos(path, obs_dims=obs_key_dims(env_config.task), action_dim=ACTION_DIMS[env_config.action_mode])


def evaluation_ms(algorithm, env: ManipulationEnv, episodes: int = 3) -> float:
    evaluate(algorithm.policy, env, 1, seed=300_000)  # compile
    start = time.perf_counter()
    result = evaluate(algorithm.policy, env, episodes, seed=300_000)
    return 1000 * (time.perf_counter() - start) / (episodes * result["episode_length"])


def training_ms(name: str, env_config: EnvConfig, run: RunConfig, learner: LearnerSettings, demos, steps: int,
                folder: Path) -> dict:
    config = replace(run, total_steps=200 + steps, eval_every=10 * (200 + steps), eval_episodes=1,
                     log_every=10 * (200 + steps))
    spec = LearnerSpec.of(replace(learner, start_training=200), obs_dim=demos.observations.shape[1],
                          action_dim=demos.actions.shape[1], demos=demos, seed=0)
    algorithm = make_algorithm(name, spec, {})
    loop = InteractiveLoop(ManipulationEnv(env_config), ManipulationEnv(env_config), algorithm, None, config,
                           folder / name, record={"settings": {}}, log=lambda *_: None)
    loop.run()
    totals = loop.timer.totals
    per_step = {part: 1000 * totals[part] / loop.step for part in ("env", "act", "update", "bookkeeping")}
    return {"ms": {k: round(v, 3) for k, v in per_step.items()}, "algorithm": algorithm}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", default=list(BUDGETS))
    parser.add_argument("--train-steps", type=int, default=1000)
    parser.add_argument("--out", help="write the results here as JSON")
    args = parser.parse_args()
    resolved = resolve_scale(load_config_file("config.yaml"), "lite")
    human_ms = shipped_human_ms()
    results = {"human_ms_from_shipped_runs": round(human_ms, 3), "tasks": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for task in args.tasks:
            settings = run_settings_for(resolved, task, "steer")
            env_config = dataclass_from_mapping(EnvConfig, settings["env"], "env")
            run, learner = runs_block(settings["runs"])
            demos = demos_for(env_config, Path(tmp))
            entry = {"horizon": env_config.resolved_horizon, "budget": BUDGETS[task], "families": {}}
            for family, name in FAMILIES.items():
                timing = training_ms(name, env_config, run, learner, demos, args.train_steps, Path(tmp) / task)
                eval_ms = evaluation_ms(timing["algorithm"], ManipulationEnv(env_config))
                train_ms = sum(timing["ms"].values()) + human_ms
                shares = {}
                for points in (10, 15, 20):
                    evaluation_s = points * EPISODES_PER_POINT * env_config.resolved_horizon * eval_ms / 1000
                    training_s = BUDGETS[task] * train_ms / 1000
                    shares[points] = {"eval_every": BUDGETS[task] // points,
                                      "evaluation_share_upper_bound": round(evaluation_s / (evaluation_s + training_s), 3),
                                      "run_minutes_upper_bound": round((evaluation_s + training_s) / 60, 1)}
                entry["families"][family] = {"algorithm": name, "training_ms_per_step": round(train_ms, 3),
                                             "split_ms": timing["ms"], "evaluation_ms_per_step": round(eval_ms, 3),
                                             "schedules": shares}
                print(f"{task} {family}: training {train_ms:.1f} ms/step ({timing['ms']}), evaluation "
                      f"{eval_ms:.1f} ms/step; share at 10/15/20 points: "
                      + ", ".join(f"{s['evaluation_share_upper_bound']:.0%}" for s in shares.values()), flush=True)
            results["tasks"][task] = entry
    if args.out:
        Path(args.out).write_text(json.dumps(results, indent=2) + "\n")


if __name__ == "__main__":
    main()
