"""What the paper-scale grid costs: each algorithm's learner time per env step at the paper's core, and the total.

    python benchmarks/paper_cost.py [--updates 60] [--seeds 5] [--cores 64] [--out docs/benchmarks/paper_cost.json]

The paper's core (``config.yaml`` at scale ``paper``, Table 4): 3 x 256 MLPs,
batch 256, UTD 5, 10 critics with min over 2, for every SAC-based learner;
the behaviour-cloning learners' batch 256.  For each algorithm this builds the
learner on made-up demos of Lift's shapes, routes a few thousand transitions
(a tenth of them in takeovers) so that every buffer it samples has data, and
times ``act`` and ``update`` per env step after compilation (one pinned core;
pause other jobs while it runs).  The environment's and the human's cost per
step and the evaluation's come from ``docs/benchmarks/evaluation_cost.json``
(measured on the same CPU).

The grid is every run the paper's figures and tables need (the figure registry, src/steerbench/plots/registry.py):
8 algorithms x 8 human models (the six gates, the perfect expert, the
reference humans) x 3 tasks x ``--seeds`` seeds, 40k env steps each, with
an evaluation of 20 episodes every 2000 steps; the CPU-hours assume every
evaluation episode runs to the horizon (an upper bound).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import jax
import numpy as np

from steerbench.algorithms import LearnerSpec, Transition, make_algorithm
from steerbench.config import load_config_file, resolve_scale, run_settings_for
from steerbench.data.demos import TransitionDataset
from steerbench.provenance import provenance
from steerbench.settings_check import runs_block

ALGORITHMS = ("steer", "steer_no_decay", "hil", "rlif", "pvp", "hg_dagger", "iwr", "sirius")
HUMAN_MODELS = 8  # stagnation, q_value, action_diff, random, boltzmann, probit, perfect_expert, panel
TASKS = ("lift", "can", "square")
OBS_DIM, ACTION_DIM = 19, 7  # Lift's proprio + object observation, osc_pose


def fake_demos(rng: np.random.Generator, episodes: int = 25, length: int = 60) -> TransitionDataset:
    n = episodes * length
    observations = rng.normal(size=(n, OBS_DIM)).astype(np.float32)
    rewards = np.zeros(n, np.float32)
    rewards[length - 1::length] = 1.0
    return TransitionDataset(observations=observations, actions=rng.uniform(-1, 1, (n, ACTION_DIM)).astype(np.float32),
                       rewards=rewards, next_observations=np.roll(observations, -1, axis=0), terminals=rewards.copy(),
                       episode_starts=np.arange(0, n, length))


def time_learner(name: str, settings: dict, updates: int, fill: int = 3000) -> dict:
    rng = np.random.default_rng(0)
    _, learner = runs_block(settings["runs"])
    spec = LearnerSpec(obs_dim=OBS_DIM, action_dim=ACTION_DIM, demos=fake_demos(rng), seed=0, sac=learner.sac,
                       bc=learner.bc, replay_capacity=100_000, start_training=0)
    learner = make_algorithm(name, spec, settings["algorithm"])
    observation = rng.normal(size=OBS_DIM).astype(np.float32)
    for step in range(fill):  # a takeover of 10 steps in every 100
        intervening = step % 100 >= 90
        nxt = rng.normal(size=OBS_DIM).astype(np.float32)
        learner.route(Transition(observation=observation, policy_action=rng.uniform(-1, 1, ACTION_DIM).astype(np.float32),
                                 executed_action=rng.uniform(-1, 1, ACTION_DIM).astype(np.float32), reward=0.0,
                                 terminated=False, next_observation=nxt, intervening=intervening,
                                 onset=step % 100 == 90, env_step=step, episode_step=step % 100))
        observation = nxt
    for step in range(fill, fill + 3):  # compile
        jax.block_until_ready(learner.update(step))
        learner.act(observation)
    start = time.perf_counter()
    for step in range(fill + 3, fill + 3 + updates):
        jax.block_until_ready(learner.update(step))
    update_ms = 1000 * (time.perf_counter() - start) / updates
    start = time.perf_counter()
    for _ in range(200):
        learner.act(observation)
    act_ms = 1000 * (time.perf_counter() - start) / 200
    return {"update_ms": round(update_ms, 2), "act_ms": round(act_ms, 3)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--updates", type=int, default=60, help="timed updates per algorithm")
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--cores", type=int, default=64, help="cluster cores (one run per core) for the wall time")
    parser.add_argument("--evaluation-cost", default="docs/benchmarks/evaluation_cost.json")
    parser.add_argument("--out")
    args = parser.parse_args()
    resolved = resolve_scale(load_config_file("config.yaml"), "paper")
    measured = json.loads(Path(args.evaluation_cost).read_text())
    learners = {}
    for name in ALGORITHMS:
        learners[name] = time_learner(name, run_settings_for(resolved, "lift", name), args.updates)
        print(f"{name}: update {learners[name]['update_ms']} ms, act {learners[name]['act_ms']} ms per env step",
              flush=True)
    steps, evaluations = 40_000, 40_000 // 2000 + 1
    runs_per_task = len(ALGORITHMS) * HUMAN_MODELS * args.seeds
    human_ms = measured["human_ms_from_shipped_runs"]
    tasks = {}
    for task in TASKS:
        lite = measured["tasks"][task]
        env_ms = lite["families"]["sac"]["split_ms"]["env"]
        eval_ms = lite["families"]["sac"]["evaluation_ms_per_step"]
        evaluation_s = evaluations * 20 * lite["horizon"] * eval_ms / 1000
        per_run_h = {name: (steps * (env_ms + human_ms + t["act_ms"] + t["update_ms"]) / 1000 + evaluation_s) / 3600
                     for name, t in learners.items()}
        tasks[task] = {"env_ms": env_ms, "evaluation_s_per_run": round(evaluation_s), "hours_per_run":
                       {k: round(v, 2) for k, v in per_run_h.items()},
                       "cpu_hours": round(args.seeds * HUMAN_MODELS * sum(per_run_h.values()), 1)}
    total = sum(t["cpu_hours"] for t in tasks.values())
    longest = max(max(t["hours_per_run"].values()) for t in tasks.values())
    wall = max(total / args.cores, longest)
    result = {"learners_ms_per_env_step": learners, "tasks": tasks, "runs": runs_per_task * len(TASKS),
              "cpu_hours": round(total, 1), "cluster_cores": args.cores, "wall_hours_on_cluster": round(wall, 1),
              "provenance": provenance()}
    print(f"{result['runs']} runs, {result['cpu_hours']} CPU-hours; on {args.cores} cores about "
          f"{result['wall_hours_on_cluster']} h of wall time (the longest run: {longest:.1f} h)")
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
