"""Does a run's final critic predict the return its training episodes actually got?

For each finished run of a learner whose critic learns a reward that the takeover log determines (STEER,
STEER w/o decay and HIL: the task reward; RLIF: its intervention penalty; RLIF with the task reward: both;
PVP's proxy values have no observed counterpart), this loads the run's final critic (``final.msgpack``) and
its takeover log (``takeovers.parquet``: every training step), and compares, over the last third of
training, Q(s_t, a_t) at each executed step (mean over the critic ensemble) with the discounted return
observed from that step, sum_k gamma^k r_(t+k) to the episode's end, under the reward the learner itself was
given: the task reward is 1 on the success that ends an episode; RLIF's penalty (``algorithms.<name>.penalty``)
is the reward of the learner's step just before a takeover starts (none for a takeover at an episode's first
step).  An episode cut off by the time limit counts nothing after its last step, so for RLIF the observed
return near such an end is, if anything, above the true one.  The observed return is the
learner's and the human's together (the human takes over in those episodes), so for a learner that is worse
than the mixture a calibrated critic reads *below* it; a critic far above it is optimistic.

    python benchmarks/critic_calibration.py <worktree>/results/lite/runs --demos-root <worktree>/results/lite/demos \\
        --out docs/benchmarks/critic_calibration.csv

The takeover logs are megabytes per run and are not shipped, so this runs where the grid ran.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

TASK_REWARD_CRITICS = ("steer", "steer_no_decay", "hil")
PENALTY_CRITICS = ("rlif", "rlif_task_reward")  # their settings say the penalty and whether the task reward stays
CALIBRATED = TASK_REWARD_CRITICS + PENALTY_CRITICS


def step_rewards(log: pd.DataFrame, task_reward: bool = True, penalty: float | None = None) -> np.ndarray:
    """Per row of a whole takeover log (rows in any order): the reward the learner's critic was trained on.

    The task reward is 1 at the last step of an episode that succeeded; ``penalty`` (RLIF's) is the reward
    of the step just before a takeover starts within the same episode.
    """
    ordered = log.reset_index(drop=True).sort_values(["episode", "t"])
    episode = ordered["episode"].to_numpy()
    last_of_episode = np.r_[episode[1:] != episode[:-1], True]
    rewards = (last_of_episode & ordered["episode_success"].to_numpy(bool)).astype(float) * task_reward
    if penalty is not None:
        intervening = ordered["intervening"].to_numpy(bool)
        takeover_next = np.r_[intervening[1:] & ~intervening[:-1] & (episode[1:] == episode[:-1]), False]
        rewards = rewards + np.where(takeover_next, penalty, 0.0)
    by_row = np.empty(len(log))
    by_row[ordered.index.to_numpy()] = rewards
    return by_row


def observed_returns(log: pd.DataFrame, rewards: np.ndarray, discount: float) -> np.ndarray:
    """Per row of a whole takeover log (any order): sum_k gamma^k r_(t+k) over the rest of its episode."""
    from steerbench.runs.evaluation import discounted_returns

    rewards, returns = np.asarray(rewards, float), np.empty(len(log))
    episodes = log.reset_index(drop=True).groupby("episode")["t"]
    for _, steps in episodes:
        rows = steps.sort_values().index.to_numpy()
        returns[rows] = discounted_returns(rewards[rows], discount)
    return returns


def learner_rewards(log: pd.DataFrame, algorithm: str, algorithm_settings: dict) -> np.ndarray:
    """The rewards of :func:`step_rewards` as the run's algorithm defines them."""
    if algorithm in TASK_REWARD_CRITICS:
        return step_rewards(log)
    return step_rewards(log, task_reward=algorithm_settings["task_reward"], penalty=algorithm_settings["penalty"])


def final_learner(run_dir: Path, demos_root: Path):
    """The run's learner, rebuilt from its run.json settings, with the final checkpoint's networks."""
    from steerbench.algorithms import LearnerSpec, make_algorithm
    from steerbench.data.demos import load_demos
    from steerbench.envs.tasks import ACTION_DIMS, obs_key_dims
    from steerbench.runs.checkpoint import agent_from_checkpoint
    from steerbench.settings_check import RUN_SETTINGS_KEYS, run_job

    record = json.loads((run_dir / "run.json").read_text())
    settings = {key: record["settings"][key] for key in RUN_SETTINGS_KEYS}
    task, algorithm, human = record["task"], record["algorithm"], record["human"]
    job = run_job(settings, task, algorithm, human)
    action_dim = ACTION_DIMS[job.env.action_mode]
    demos = load_demos(str(demos_root / f"{task}.hdf5"), obs_dims=obs_key_dims(task), action_dim=action_dim)
    spec = LearnerSpec.of(job.learner, obs_dim=demos.observations.shape[1], action_dim=action_dim, demos=demos,
                          seed=record["settings"]["seed"])
    learner = make_algorithm(algorithm, spec, settings["algorithm"])
    policy = agent_from_checkpoint(learner.policy, (run_dir / "final.msgpack").read_bytes(), str(run_dir))
    return record, policy


def calibration(run_dir: Path, demos_root: Path, last_share: float = 1 / 3) -> dict:
    record, policy = final_learner(run_dir, demos_root)
    log = pd.read_parquet(run_dir / "takeovers.parquet")
    discount = record["settings"]["runs"]["sac"]["discount"]
    rewards = learner_rewards(log, record["algorithm"], record["settings"]["algorithm"])
    returns = observed_returns(log, rewards, discount)
    env_step = log["learner_step"] + log["t"]
    last = (env_step >= (1 - last_share) * env_step.max()).to_numpy()
    log, returns = log[last], returns[last]
    states = np.stack(log["observation"].to_numpy()).astype(np.float32)
    actions = np.stack(log["executed_action"].to_numpy()).astype(np.float32)
    q = np.asarray(policy.q_values(states, actions)).mean(axis=0)
    human = log["intervening"].to_numpy(bool)
    episodes = log.drop_duplicates("episode")
    return {"task": record["task"], "algorithm": record["algorithm"], "seed": record["settings"]["seed"],
            "steps": len(log), "episodes": len(episodes),
            "training_success": float(episodes["episode_success"].mean()),
            "q": float(q.mean()), "observed": float(returns.mean()), "bias": float((q - returns).mean()),
            "q_learner_steps": float(q[~human].mean()), "observed_learner_steps": float(returns[~human].mean()),
            "q_human_steps": float(q[human].mean()) if human.any() else np.nan,
            "observed_human_steps": float(returns[human].mean()) if human.any() else np.nan}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", type=Path, help="a runs folder: <task>/<algorithm>/<human>/seed<N>/")
    parser.add_argument("--demos-root", type=Path, required=True, help="the folder of the runs' <task>.hdf5 demos")
    parser.add_argument("--human", default="stagnation")
    parser.add_argument("--out", type=Path)
    args = parser.parse_args(argv)
    rows = []
    for run_dir in sorted(args.runs.glob(f"*/*/{args.human}/seed*")):
        if run_dir.parent.parent.name not in CALIBRATED or not (run_dir / "metrics.csv").is_file():
            continue
        rows.append(calibration(run_dir, args.demos_root))
        print(" ".join(f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}" for k, v in rows[-1].items()),
              flush=True)
    if not rows:
        raise SystemExit(f"{args.runs}: no finished run of {list(CALIBRATED)} under {args.human}")
    table = pd.DataFrame(rows)
    if args.out:
        table.to_csv(args.out, index=False, float_format="%.4f")
    return 0


if __name__ == "__main__":
    sys.exit(main())
