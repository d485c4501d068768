"""Behaviour cloning alone on Square's scripted demos: which lever makes the task learnable (issue 16).

Makes (or reuses) a demo file with the given environment and demo settings, clones
the SAC actor on its first ``--demos`` episodes with the project's own loss
(``--loss warm_start``: ``SACAgent.bc_update``, the expert trainer's warm start,
squared error of the deterministic action, Adam; ``--loss learner``: the
behaviour-cloning learners' own ``BCAgent.update``, the tanh-Gaussian likelihood
that HG-DAgger, IWR and SIRIUS fit; ``--loss learner_squared_error`` and
``--loss learner_robomimic_gaussian``: the same learners with that ``runs.bc.loss``), and every ``--eval-every`` steps plays the
deterministic policy on the fixed evaluation seeds (``--eval-seed`` + j, the
experts' 100000..), printing the success rate.  One CSV row per evaluation goes to
``--out``.

A demo file is cached at ``--demo-file`` (default: a name under /tmp built from the
settings) and reused when it was made with the same environment and noise and holds
at least ``--demos`` episodes: its first N episodes are those of an N-episode file
(episode i resets with seed i, and failures are skipped the same way).

    taskset -c 0 python benchmarks/square_bc_probe.py --label base --demos 200
    taskset -c 0 python benchmarks/square_bc_probe.py --label yaw_pi4 --yaw-range -0.785 0.785
    taskset -c 0 python benchmarks/square_bc_probe.py --label learner_grid_demos --loss learner \
        --yaw-range -0.7853982 0.7853982 --demo-file <worktree>/results/lite/demos/square.hdf5 --eval-seed 300000 --eval-episodes 20

Run it pinned to one core (``taskset -c 0``); it sets the single-thread XLA flags itself.
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("XLA_FLAGS", "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1")
for _name in ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "OPENBLAS_NUM_THREADS"):
    os.environ.setdefault(_name, "1")
os.environ.setdefault("MUJOCO_GL", "disable")

COLUMNS = ("label", "loss", "task", "n_demos", "demo_transitions", "action_mode", "placement", "noise_std",
           "wrong_mode_prob", "actor_dims", "bc_batch", "bc_lr", "seed", "step", "bc_squared_error",
           "squared_error_saturated", "squared_error_unsaturated", "success_rate", "episode_length", "eval_episodes", "eval_seed", "wall_s")


def parse_args(argv=None) -> argparse.Namespace:
    from steerbench.agents.bc import LOSSES

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--label", required=True, help="names the probe in the CSV")
    parser.add_argument("--task", default="square")
    parser.add_argument("--demos", type=int, default=200, help="demo episodes cloned (the file's first N)")
    parser.add_argument("--demo-file", help="demo HDF5 to reuse or make (default: /tmp/sq/<settings>.hdf5)")
    parser.add_argument("--make-demos", type=int, help="episodes to make when the file must be made (default --demos)")
    parser.add_argument("--action-mode", default="osc_pose", choices=["osc_pose", "osc_yaw", "position"])
    parser.add_argument("--x-range", type=float, nargs=2, metavar=("LOW", "HIGH"))
    parser.add_argument("--y-range", type=float, nargs=2, metavar=("LOW", "HIGH"))
    parser.add_argument("--yaw-range", type=float, nargs=2, metavar=("LOW", "HIGH"), help="radians")
    parser.add_argument("--noise-std", type=float, default=0.0, help="demos.noise.action_std")
    parser.add_argument("--wrong-mode-prob", type=float, default=0.0, help="demos.noise.wrong_mode_prob")
    parser.add_argument("--actor-dims", type=int, nargs="+", default=[256, 256, 256])
    parser.add_argument("--steps", type=int, default=30000, help="behaviour-cloning steps")
    parser.add_argument("--eval-every", type=int, default=10000)
    parser.add_argument("--eval-episodes", type=int, default=50)
    parser.add_argument("--eval-seed", type=int, default=100000)
    parser.add_argument("--batch-size", type=int, default=256)
    parser.add_argument("--lr", type=float, default=3e-4)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--loss", default="warm_start",
                        choices=["warm_start", "learner", *(f"learner_{loss}" for loss in LOSSES if loss != "likelihood")],
                        help="warm_start: the expert trainer's squared error; learner: the BC learners' likelihood; "
                             "learner_<loss>: the BC learners with runs.bc.loss <loss>")
    parser.add_argument("--out", help="CSV to write (default docs/expert_runs/square_bc_<label>.csv)")
    return parser.parse_args(argv)


def env_config(args):
    from steerbench.envs.tasks import EnvConfig, Placement

    placement = None
    if args.x_range or args.y_range or args.yaw_range:
        placement = Placement(x_range=tuple(args.x_range) if args.x_range else None,
                              y_range=tuple(args.y_range) if args.y_range else None,
                              yaw_range=tuple(args.yaw_range) if args.yaw_range else None)
    return EnvConfig(task=args.task, action_mode=args.action_mode, placement=placement)


def default_demo_file(args, env) -> Path:
    parts = [args.task, env.action_mode]
    if env.placement is not None:
        for name in ("x_range", "y_range", "yaw_range"):
            value = getattr(env.placement, name)
            if value is not None:
                parts.append(f"{name[0] if name != 'yaw_range' else 'yaw'}{value[0]:g}_{value[1]:g}")
    if args.noise_std or args.wrong_mode_prob:
        parts.append(f"noise{args.noise_std:g}_{args.wrong_mode_prob:g}")
    return Path("/tmp/sq") / ("demos_" + "_".join(parts) + ".hdf5")


def ensure_demos(args, env, log):
    """The demo file's first ``args.demos`` episodes, making the file first if it is missing or too short."""
    from steerbench.config import to_jsonable
    from steerbench.data.demos import load_demos, read_env_args
    from steerbench.data.scripted_demos import DemoConfig, DemoJob, make_demo_file
    from steerbench.envs.scripted import ExpertNoise
    from steerbench.envs.tasks import ACTION_DIMS, TASKS, obs_key_dims

    noise = ExpertNoise(action_std=args.noise_std, wrong_mode_prob=args.wrong_mode_prob)
    path = Path(args.demo_file) if args.demo_file else default_demo_file(args, env)
    wanted_env, wanted_noise = to_jsonable(env), to_jsonable(noise)
    usable = False
    if path.is_file():
        record = read_env_args(path).get("steerbench", {})
        saved_env, wanted = dict(record.get("env", {})), json.loads(json.dumps(wanted_env))
        saved_env.setdefault("placement", None)  # files made before env.placement existed
        for entry in (saved_env, wanted):  # a null horizon is the task's default
            entry["horizon"] = entry.get("horizon") or TASKS[args.task].default_horizon
        same = saved_env == wanted and \
            record.get("demos", {}).get("noise") == json.loads(json.dumps(wanted_noise))
        if not same:
            raise SystemExit(f"{path}: made with other settings ({record.get('env')}, noise "
                             f"{record.get('demos', {}).get('noise')}); pass another --demo-file")
        usable = record["summary"]["successes"] >= args.demos
    made_s = None
    if not usable:
        path.parent.mkdir(parents=True, exist_ok=True)
        job = DemoJob(env=env, demos=DemoConfig(n_episodes=args.make_demos or args.demos, noise=noise))
        summary = make_demo_file(job, path, log=lambda line: None)
        made_s = summary["wall_s"]
        log(f"[demos] made {path}: {summary['successes']} episodes, scripted success "
            f"{summary['success_rate']:.1%}, {summary['wall_s']:.0f} s")
    demos = load_demos(path, obs_dims=obs_key_dims(args.task), action_dim=ACTION_DIMS[env.action_mode])
    if demos.num_episodes > args.demos:
        demos = first_episodes(demos, args.demos)
    return demos, path, made_s


def first_episodes(demos, n: int):
    from steerbench.data.demos import TransitionDataset

    end = int(demos.episode_starts[n])
    return TransitionDataset(observations=demos.observations[:end], actions=demos.actions[:end],
                       rewards=demos.rewards[:end], next_observations=demos.next_observations[:end],
                       terminals=demos.terminals[:end], episode_starts=demos.episode_starts[:n])


def split_error(agent, demos, rows: int = 10000) -> tuple[float, float]:
    """The deterministic action's squared error on up to ``rows`` demo rows, over the action components the
    demos hold at the bound (|a| >= 0.999: a scripted controller's clipped command, tanh^-1 at its cap) and
    over the others; the gripper, always +-1, is left out of both."""
    import numpy as np

    picked = np.random.default_rng(0).choice(len(demos), size=min(rows, len(demos)), replace=False)  # the same rows
    actions = demos.actions[picked][:, :-1]
    predicted = np.asarray(agent.eval_actions(demos.observations[picked]))[:, :-1]
    at_bound = np.abs(actions) >= 0.999
    error = (predicted - actions) ** 2
    return tuple(float(error[rows].mean()) if rows.any() else float("nan") for rows in (at_bound, ~at_bound))


class DeterministicPolicy:
    """Only the actor's deterministic action: ``evaluate`` then skips the (untrained) critic's calibration."""

    def __init__(self, agent):
        self.eval_actions = agent.eval_actions


def main(argv=None) -> int:
    args = parse_args(argv)
    log = lambda line: print(line, flush=True)  # noqa: E731
    import numpy as np
    import optax

    from steerbench.agents.bc import BCAgent, BCConfig
    from steerbench.agents.sac import SACAgent, SACConfig
    from steerbench.algorithms.base import replay_from
    from steerbench.envs.tasks import ManipulationEnv
    from steerbench.runs.evaluation import evaluate

    start = time.perf_counter()
    env = env_config(args)
    demos, path, _ = ensure_demos(args, env, log)
    log(f"[probe {args.label}] {demos.num_episodes} demos, {len(demos)} transitions from {path}")
    obs_dim, action_dim = demos.observations.shape[1], demos.actions.shape[1]
    if args.loss.startswith("learner"):
        loss = args.loss.removeprefix("learner_") if args.loss != "learner" else "likelihood"
        config = BCConfig(tuple(args.actor_dims), args.lr, args.batch_size, loss=loss)
        agent = BCAgent.create(args.seed, obs_dim, action_dim, config)
        step_of = BCAgent.update
    else:
        sac = SACConfig(actor_hidden_dims=tuple(args.actor_dims), num_qs=2, batch_size=args.batch_size)
        agent = SACAgent.create(args.seed, obs_dim, action_dim, sac).with_actor_optimizer(optax.adam(args.lr))
        step_of = SACAgent.bc_update
    buffer = replay_from(demos, 0)
    rng = np.random.default_rng(args.seed)
    eval_env = ManipulationEnv(env)
    out = Path(args.out or f"docs/expert_runs/square_bc_{args.label}.csv")
    out.parent.mkdir(parents=True, exist_ok=True)
    placement = "robosuite" if env.placement is None else json.dumps(
        {k: v for k, v in (("x", env.placement.x_range), ("y", env.placement.y_range),
                           ("yaw", env.placement.yaw_range)) if v is not None})
    rows, error = [], float("nan")
    for step in range(1, args.steps + 1):
        batch = buffer.sample(rng, args.batch_size)
        agent, info = step_of(agent, batch)
        if step % args.eval_every == 0 or step == args.steps:
            # the deterministic action's squared error on the last batch, the same measure for either loss
            error = float(np.mean((np.asarray(agent.eval_actions(batch["observations"])) - batch["actions"]) ** 2))
            saturated, unsaturated = split_error(agent, demos)
            result = evaluate(DeterministicPolicy(agent), eval_env, args.eval_episodes, args.eval_seed)
            rows.append({
                "label": args.label, "loss": args.loss, "task": args.task, "n_demos": demos.num_episodes, "demo_transitions": len(demos),
                "action_mode": env.action_mode, "placement": placement, "noise_std": args.noise_std,
                "wrong_mode_prob": args.wrong_mode_prob, "actor_dims": "x".join(map(str, args.actor_dims)),
                "bc_batch": args.batch_size, "bc_lr": args.lr, "seed": args.seed, "step": step,
                "bc_squared_error": round(error, 5), "squared_error_saturated": round(saturated, 5),
                "squared_error_unsaturated": round(unsaturated, 5), "success_rate": result["success_rate"],
                "episode_length": round(result["episode_length"], 1), "eval_episodes": args.eval_episodes,
                "eval_seed": args.eval_seed, "wall_s": round(time.perf_counter() - start, 1),
            })
            with open(out, "w", newline="") as handle:
                writer = csv.DictWriter(handle, fieldnames=COLUMNS)
                writer.writeheader()
                writer.writerows(rows)
            log(f"[probe {args.label}] step {step}: success {result['success_rate']:.0%} over "
                f"{args.eval_episodes} episodes (mean length {result['episode_length']:.0f}), "
                f"BC squared error {error:.4f} (saturated demo actions {saturated:.4f}, the others "
                f"{unsaturated:.4f}), {time.perf_counter() - start:.0f} s")
    log(f"[probe {args.label}] wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
