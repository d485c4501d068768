"""Would averaging an expert's actor over training steady its success? (issue 16, Square)

Square's RL runs (R10, R10b in ``docs/expert_recipes.md``) swing by 20-35 points
between evaluations 2500-5000 steps apart, on the same seeded episodes, so the
swing is the policy's, not the evaluation's. Weight averaging (Nikishin et al.,
2018, "Improving stability in deep reinforcement learning with weight
averaging") is the classic answer, but it only helps if the checkpoints lie in
one basin, where their average is a policy at least as good as they are.
This probe asks that before any training change: it loads the actor of each
checkpoint given, averages their parameters uniformly, and plays the averaged
actor on the experts' evaluation episodes (seed + j, as ``eval.csv``'s rows), so
its success compares directly with the checkpoints' own rows there.

    taskset -c 0 python benchmarks/actor_average.py --task square --steps 20183 25152 30078 35211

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
from steerbench.runs.evaluation import evaluate  # noqa: E402
from steerbench.threads import pin_threads  # noqa: E402


def averaged_actor(agents, base):
    """``base`` (its critic included) with its actor's parameters replaced by the uniform mean over ``agents``."""
    params = jax.tree_util.tree_map(lambda *leaves: np.mean(np.stack(leaves), axis=0),
                                    *[agent.actor.params for agent in agents])
    return base.replace(actor=base.actor.replace(params=params))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    CheckpointLoader.add_arguments(parser)  # --task, --expert-dir, --config, --scale
    parser.add_argument("--steps", type=int, nargs="+", required=True, help="the checkpoints' env steps")
    parser.add_argument("--episodes", type=int, default=50, help="as many as eval.csv's rows used")
    parser.add_argument("--seed", type=int, default=100000, help="episode j resets with seed + j (the experts' evaluation seeds)")
    args = parser.parse_args()
    pin_threads(1)
    loader = CheckpointLoader.from_arguments(args)
    agents = [loader(f"checkpoints/step_{step}.msgpack") for step in args.steps]
    env = ManipulationEnv(loader.env)
    start = time.perf_counter()
    # the critic is the last checkpoint's, so the Q columns say how that critic rates the averaged actor
    result = evaluate(averaged_actor(agents, base=agents[-1]), env, args.episodes, args.seed)
    print(json.dumps({"task": args.task, "averaged_steps": args.steps, "episodes": args.episodes,
                      **{key: round(float(value), 4) for key, value in result.items()},
                      "wall_s": round(time.perf_counter() - start, 1)}), flush=True)


if __name__ == "__main__":
    main()
