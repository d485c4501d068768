"""Does an expert's exploration noise explain why its training episodes fail? (issue 16, Square)

Loads one checkpoint of an expert being trained (``<expert-dir>/checkpoints/step_<n>.msgpack``)
and plays the same seeded evaluation episodes twice: with the deterministic policy
(tanh of the Gaussian's mean, as every evaluation does) and with actions sampled from
the Gaussian (as the training episodes are). It also reports the policy's pre-tanh
standard deviation per action dimension (the median over the visited states). A
sampled policy that fails where the deterministic one succeeds means the critic
only ever sees failures of the policy's own making.

    taskset -c 0 python benchmarks/policy_noise.py --task square --step 10000 --episodes 20

The environment and network come from ``config.yaml`` at ``--scale`` (lite), as the
expert rule resolves them; run it from the worktree whose expert it reads.
"""

from __future__ import annotations

import argparse
import json
import os
import time

os.environ.setdefault("MUJOCO_GL", "disable")

import jax  # noqa: E402
import numpy as np  # noqa: E402

from steerbench.envs.tasks import ManipulationEnv  # noqa: E402
from steerbench.experts.bundle import CheckpointLoader  # noqa: E402
from steerbench.threads import pin_threads  # noqa: E402


def play(env, apply, episodes: int, seed: int, sampled: bool, rng) -> tuple[float, np.ndarray]:
    """Success rate over the seeded episodes, and the pre-tanh std at every step visited."""
    wins, stds = [], []
    for j in range(episodes):
        obs, _ = env.reset(seed=seed + j)
        while True:
            mean, log_std = (np.asarray(x)[0] for x in apply(obs[None]))
            std = np.exp(log_std)
            stds.append(std)
            pre_tanh = mean + std * rng.standard_normal(mean.shape) if sampled else mean
            obs, _, terminated, truncated, info = env.step(np.tanh(pre_tanh))
            if terminated or truncated:
                break
        wins.append(bool(info["success"]))
    return float(np.mean(wins)), np.asarray(stds)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    CheckpointLoader.add_arguments(parser)  # --task, --expert-dir, --config, --scale
    parser.add_argument("--step", type=int, required=True, help="the checkpoint's env step")
    parser.add_argument("--episodes", type=int, default=20)
    parser.add_argument("--seed", type=int, default=100000, help="episode j resets with seed + j (the experts' evaluation seeds)")
    args = parser.parse_args()
    pin_threads(1)
    loader = CheckpointLoader.from_arguments(args)
    agent = loader(f"checkpoints/step_{args.step}.msgpack")
    apply = jax.jit(lambda obs: agent.actor.apply_fn({"params": agent.actor.params}, obs))
    env = ManipulationEnv(loader.env)
    rng = np.random.default_rng(0)
    for mode in ("deterministic", "sampled"):
        start = time.perf_counter()
        success, stds = play(env, apply, args.episodes, args.seed, mode == "sampled", rng)
        print(json.dumps({"task": args.task, "step": args.step, "policy": mode, "episodes": args.episodes,
                          "success_rate": success, "median_pre_tanh_std": np.round(np.median(stds, axis=0), 3).tolist(),
                          "wall_s": round(time.perf_counter() - start, 1)}), flush=True)


if __name__ == "__main__":
    main()
