"""Wall time per env step of the expert training loop, split into its parts; one job on k cores vs two side by side.

    python benchmarks/expert_loop.py --task lift --steps 1500 [--threads 1] [--out results/benchmarks/expert_loop.json]
    python benchmarks/expert_loop.py --task lift --steps 1500 --compare   # 1 job x 2 cores vs 2 jobs x 1 core

Runs the loop of :class:`steerbench.experts.train.ExpertTrainer` (the lite
scale's settings for the task, read from ``config.yaml``) with a timer around
each part: the env step, choosing the action (the actor's forward pass and its
transfer), sampling the symmetric replay batch, the update (waited for, so its
time is its own), and the rest (buffer insert, counters: bookkeeping).  The
first ``--warmup`` updating steps are not timed (compilation).

``--compare`` runs one job pinned to both cores, then two jobs at once pinned
to one core each, and reports the total env steps per second of each layout:
what decides how many cores an expert job should declare.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

import jax
import numpy as np


def time_loop(task: str, steps: int, warmup: int, scale: str) -> dict:
    import tempfile

    from steerbench.agents.sac import SACAgent
    from steerbench.config import demo_block_for_task, env_block_for_task, expert_block_for_task, load_config_file, resolve_scale
    from steerbench.data.demos import load_demos
    from steerbench.data.replay import ReplayBuffer, sample_symmetric
    from steerbench.data.scripted_demos import demo_job_from_settings, make_demo_file
    from steerbench.envs.tasks import ManipulationEnv, obs_key_dims
    from steerbench.algorithms.base import replay_from
    from steerbench.experts.train import expert_job_from_settings

    resolved = resolve_scale(load_config_file("config.yaml"), scale)
    env_block = env_block_for_task(resolved, task)
    job = expert_job_from_settings({"env": env_block, "experts": expert_block_for_task(resolved, task)})
    demo_block = {**demo_block_for_task(resolved, task), "n_episodes": 5}
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "demos.hdf5"
        make_demo_file(demo_job_from_settings({"env": env_block, "demos": demo_block}), path, log=lambda *_: None)
        env = ManipulationEnv(job.env)
        obs_dim, action_dim = env.observation_space.shape[0], env.action_space.shape[0]
        demos = replay_from(load_demos(path, obs_dims=obs_key_dims(task), action_dim=action_dim), 0)
    online = ReplayBuffer(obs_dim, action_dim, 100_000)
    sac = job.experts.sac
    agent = SACAgent.create(0, obs_dim, action_dim, sac)
    rng = np.random.default_rng(0)
    parts = {"env": 0.0, "act": 0.0, "sample": 0.0, "update": 0.0, "bookkeeping": 0.0}
    obs, _ = env.reset(seed=0)
    timed = 0
    total_start = None
    for step in range(steps + warmup):
        measuring = step >= warmup
        if measuring and total_start is None:
            total_start = time.perf_counter()
        t0 = time.perf_counter()
        actions, agent = agent.sample_actions(obs[None])
        action = np.asarray(actions)[0]
        t1 = time.perf_counter()
        next_obs, reward, terminated, truncated, _ = env.step(action)
        t2 = time.perf_counter()
        online.insert(obs, action, reward, terminated, next_obs)
        obs = next_obs
        if terminated or truncated:
            obs, _ = env.reset(seed=step)
        t3 = time.perf_counter()
        batch = sample_symmetric(online, demos, rng, sac.batch_size, sac.utd_ratio)
        t4 = time.perf_counter()
        agent, info = agent.update(batch)
        jax.block_until_ready(info)
        t5 = time.perf_counter()
        if measuring:
            timed += 1
            for name, seconds in (("act", t1 - t0), ("env", t2 - t1), ("bookkeeping", t3 - t2),
                                  ("sample", t4 - t3), ("update", t5 - t4)):
                parts[name] += seconds
    wall = time.perf_counter() - total_start
    per_step = {name: 1e3 * seconds / timed for name, seconds in parts.items()}
    return {"task": task, "scale": scale, "steps": timed, "env_steps_per_s": timed / wall,
            "ms_per_step": 1e3 * wall / timed, "ms_per_step_by_part": per_step,
            "sac": {"num_qs": sac.num_qs, "utd_ratio": sac.utd_ratio, "batch_size": sac.batch_size,
                    "hidden_dims": list(sac.hidden_dims)}}


def run_pinned(task: str, steps: int, threads: int, scale: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, __file__, "--task", task, "--steps", str(steps), "--threads", str(threads),
         "--scale", scale, "--json"],
        stdout=subprocess.PIPE, text=True,
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--task", default="lift")
    parser.add_argument("--scale", default="lite")
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--warmup", type=int, default=50)
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--compare", action="store_true")
    parser.add_argument("--json", action="store_true", help="print only the JSON result (used by --compare)")
    parser.add_argument("--out")
    args = parser.parse_args()
    if args.compare:
        one = run_pinned(args.task, args.steps, 2, args.scale)
        single = json.loads(one.communicate()[0].strip().splitlines()[-1])
        pair = [run_pinned(args.task, args.steps, 1, args.scale) for _ in range(2)]
        side = [json.loads(p.communicate()[0].strip().splitlines()[-1]) for p in pair]
        result = {
            "one_job_two_cores": single,
            "two_jobs_one_core_each": side,
            "total_env_steps_per_s": {
                "one_job_two_cores": single["env_steps_per_s"],
                "two_jobs_one_core_each": sum(s["env_steps_per_s"] for s in side),
            },
        }
    else:
        if args.threads is not None:
            from steerbench.threads import pin_threads

            pin_threads(args.threads)
        result = time_loop(args.task, args.steps, args.warmup, args.scale)
        result["threads"] = args.threads
    from steerbench.provenance import provenance

    result["provenance"] = provenance()
    text = json.dumps(result, indent=2)
    print(json.dumps(result) if args.json else text)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
