"""Where does an expert's actor go when its critic's estimate jumps? (issue 16, Square)

Compares two checkpoints of an expert being trained, ``--before`` (e.g. the end
of a critic warm-up, the actor still the behaviour-cloned one) and ``--after``
(a few thousand updates later, when the evaluation has collapsed), on two sets
of states: the demos' and those the ``--before`` policy visits in a few seeded
episodes of its own. On each it reports

- how far the deterministic action moved (per action dimension, the median
  of |a_after - a_before|) and how many action coordinates sit at the tanh's
  bounds (|a| > 0.99), against the demos' own actions;
- each checkpoint's critic (the mean over its ensemble) at the demo action,
  at a_before and at a_after.

If the *before* critic already rates a_after above a_before, the actor
climbed its gradient to actions the critic had never seen (an extrapolation
that the actor exploits); if only the *after* critic does, the critic itself
moved.

    taskset -c 0 python benchmarks/action_drift.py --task square --before 10252 --after 12652

Run it from the worktree whose expert it reads (``config.yaml`` at ``--scale``
gives the environment and network, as the expert rule resolves them).
"""

from __future__ import annotations

import argparse
import json
import os

os.environ.setdefault("MUJOCO_GL", "disable")

import numpy as np  # noqa: E402

from steerbench.data.demos import load_demos  # noqa: E402
from steerbench.envs.tasks import ACTION_DIMS, ManipulationEnv, obs_key_dims  # noqa: E402
from steerbench.experts.bundle import CheckpointLoader  # noqa: E402
from steerbench.threads import pin_threads  # noqa: E402

SATURATED = 0.99


def visited_states(env, act, episodes: int, seed: int) -> tuple[np.ndarray, float]:
    """Every observation the deterministic policy visits in the seeded episodes, and its success rate."""
    states, wins = [], []
    for j in range(episodes):
        obs, _ = env.reset(seed=seed + j)
        while True:
            states.append(obs)
            obs, _, terminated, truncated, info = env.step(np.asarray(act(obs[None]))[0])
            if terminated or truncated:
                break
        wins.append(bool(info["success"]))
    return np.asarray(states, dtype=np.float32), float(np.mean(wins))


def compare(name: str, obs: np.ndarray, demo_actions: np.ndarray | None, agents: dict) -> dict:
    actions = {label: np.asarray(agent.eval_actions(obs)) for label, agent in agents.items()}
    if demo_actions is not None:
        actions["demo"] = demo_actions
    row = {"states": name, "n": len(obs),
           "median_abs_move": np.round(np.median(np.abs(actions["after"] - actions["before"]), axis=0), 3).tolist(),
           "saturated_share": {label: round(float(np.mean(np.abs(a) > SATURATED)), 3) for label, a in actions.items()}}
    for critic_label, agent in agents.items():
        row[f"q_{critic_label}_critic"] = {
            label: round(float(np.mean(np.asarray(agent.q_values(obs, a)))), 4) for label, a in actions.items()}
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    CheckpointLoader.add_arguments(parser)  # --task, --expert-dir, --config, --scale
    parser.add_argument("--before", type=int, required=True, help="the earlier checkpoint's env step")
    parser.add_argument("--after", type=int, required=True, help="the later checkpoint's env step")
    parser.add_argument("--demos", help="default: results/<scale>/demos/<task>.hdf5")
    parser.add_argument("--episodes", type=int, default=3, help="episodes of the --before policy for its states")
    parser.add_argument("--seed", type=int, default=100000, help="episode j resets with seed + j")
    args = parser.parse_args()
    pin_threads(1)
    loader = CheckpointLoader.from_arguments(args)
    agents = {label: loader(f"checkpoints/step_{step}.msgpack")
              for label, step in (("before", args.before), ("after", args.after))}
    demos = load_demos(args.demos or f"results/{args.scale}/demos/{args.task}.hdf5",
                       obs_dims=obs_key_dims(args.task), action_dim=ACTION_DIMS[loader.env.action_mode])
    print(json.dumps(compare("demos", demos.observations, demos.actions, agents)), flush=True)
    own, success = visited_states(ManipulationEnv(loader.env), agents["before"].eval_actions, args.episodes,
                                  args.seed)
    print(json.dumps({**compare("before_policy", own, None, agents), "before_policy_success": success}), flush=True)


if __name__ == "__main__":
    main()
