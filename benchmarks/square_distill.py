"""Can one actor do what several Square checkpoints do between them? (issue 16)

`benchmarks/square_failures.py` found that R10b's checkpoints fail on different
initial states: its 20.2k and 30.1k actors (74 % and 77 % on the test seeds) fail
together on one test episode of 100. This probe distils them into one actor:

1. for each collection seed, the teachers play in the order given until one succeeds
   (deterministic actions, tanh of the mean); that one successful episode is kept, so
   each initial state contributes the actions of a single teacher;
2. a fresh actor of the expert's shape is fitted to those (observation, action) pairs by
   the warm start's loss (``bc_warmstart``: squared error of tanh(mean), then the
   log-std's likelihood), with the expert's batch size and BC learning rate;
3. optionally (``--dagger``), DAgger rounds: the student plays every collection seed that a
   teacher solved, each state it visits is labelled with the action of the teacher that solved
   that seed, the pairs are added and the student is fitted again (``--dagger-bc-steps``,
   continuing from its weights), so that it learns to recover from its own drift;
4. the student plays the evaluation seeds and the held-out test seeds.

The collection seeds (``--collect-seed``, default 300000) are disjoint from the
evaluation (100000), selection (150000) and test (200000) seeds. The student's actor is
written to ``--out`` (a checkpoint of the expert's agent, its critic the first teacher's),
so that RL can continue from it. ``--cache`` keeps the teachers' episodes in an ``.npz`` file
and reads them from there when it exists (the collection is most of the cost).

    taskset -c 0 python benchmarks/square_distill.py --task square --teachers 30078,20183 \\
        --episodes 200 --bc-steps 20000 --out distilled.msgpack
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "disable")

import jax  # noqa: E402
import numpy as np  # noqa: E402

from steerbench.data.replay import ReplayBuffer  # noqa: E402
from steerbench.envs.tasks import ManipulationEnv  # noqa: E402
from steerbench.experts.bundle import CheckpointLoader  # noqa: E402
from steerbench.experts.train import bc_warmstart  # noqa: E402
from steerbench.runs.checkpoint import checkpoint_bytes  # noqa: E402
from steerbench.threads import pin_threads  # noqa: E402


def deterministic(agent):
    apply = jax.jit(lambda obs: agent.actor.apply_fn({"params": agent.actor.params}, obs)[0])
    return lambda obs: np.tanh(np.asarray(apply(obs[None]))[0])


def episode(env, act, seed: int) -> tuple[bool, list[np.ndarray], list[np.ndarray]]:
    """One deterministic episode: whether it succeeded, its observations and actions."""
    obs, _ = env.reset(seed=seed)
    observations, actions = [], []
    while True:
        action = act(obs)
        observations.append(obs)
        actions.append(action)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            return bool(info["success"]), observations, actions


def success_rate(env, act, first_seed: int, episodes: int) -> float:
    return float(np.mean([episode(env, act, first_seed + j)[0] for j in range(episodes)]))


def collect(env, acts, steps, episodes: int, first_seed: int, data: ReplayBuffer, start: float) -> dict[int, int]:
    """Each seed's first successful teacher episode into ``data``; the seed -> teacher step map."""
    teacher_of: dict[int, int] = {}
    for j in range(episodes):
        for s in steps:
            won, observations, actions = episode(env, acts[s], first_seed + j)
            if won:
                teacher_of[first_seed + j] = s
                for o, a in zip(observations, actions):
                    data.insert(o, a, 0.0, False, o)  # only observations and actions are read
                break
        if (j + 1) % 25 == 0:
            print(f"[collect] {j + 1}/{episodes} seeds: {len(teacher_of)} solved, {len(data)} transitions, "
                  f"{time.perf_counter() - start:.0f} s", flush=True)
    return teacher_of


def dagger_round(env, student_act, acts, teacher_of: dict[int, int], data: ReplayBuffer) -> float:
    """The student plays each solved seed; its states get that seed's teacher's action. Its success rate."""
    wins = []
    for seed, teacher in teacher_of.items():
        won, observations, _ = episode(env, student_act, seed)
        wins.append(won)
        for o in observations:
            data.insert(o, acts[teacher](o), 0.0, False, o)
    return float(np.mean(wins))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    CheckpointLoader.add_arguments(parser)  # --task, --expert-dir, --config, --scale
    parser.add_argument("--teachers", required=True, help="checkpoint steps, comma-separated, in the order tried")
    parser.add_argument("--episodes", type=int, default=200, help="collection seeds")
    parser.add_argument("--collect-seed", type=int, default=300000)
    parser.add_argument("--bc-steps", type=int, default=20000)
    parser.add_argument("--eval-episodes", type=int, default=50)
    parser.add_argument("--test-episodes", type=int, default=100)
    parser.add_argument("--dagger", type=int, default=0, help="DAgger rounds after the first fit")
    parser.add_argument("--dagger-bc-steps", type=int, default=10000)
    parser.add_argument("--cache", help="an .npz of the teachers' kept episodes (read if it exists, else written)")
    parser.add_argument("--out", help="where to write the student's checkpoint")
    args = parser.parse_args()
    pin_threads(1)
    loader = CheckpointLoader.from_arguments(args)
    config = loader.experts
    env = ManipulationEnv(loader.env)
    steps = [int(s) for s in args.teachers.split(",")]
    teachers = {s: loader(f"checkpoints/step_{s}.msgpack") for s in steps}
    acts = {s: deterministic(agent) for s, agent in teachers.items()}

    start = time.perf_counter()
    capacity = args.episodes * env.horizon * (1 + args.dagger)
    data = ReplayBuffer(env.observation_space.shape[0], env.action_space.shape[0], capacity)
    if args.cache and Path(args.cache).is_file():
        cached = np.load(args.cache)
        for o, a in zip(cached["observations"], cached["actions"]):
            data.insert(o, a, 0.0, False, o)
        teacher_of = dict(zip(cached["seeds"].tolist(), cached["teachers"].tolist()))
        print(f"[collect] {len(data)} transitions of {len(teacher_of)} seeds from {args.cache}", flush=True)
    else:
        teacher_of = collect(env, acts, steps, args.episodes, args.collect_seed, data, start)
        if args.cache:
            np.savez(args.cache, observations=data.data["observations"][:len(data)],
                     actions=data.data["actions"][:len(data)], seeds=np.array(list(teacher_of)),
                     teachers=np.array(list(teacher_of.values())))
    by_teacher = {s: sum(t == s for t in teacher_of.values()) for s in steps}
    unsolved = args.episodes - len(teacher_of)
    collect_s = time.perf_counter() - start

    start = time.perf_counter()
    rng = np.random.default_rng(config.seed)
    log = lambda line: print(line, flush=True)  # noqa: E731
    student, _ = bc_warmstart(loader.template, data, args.bc_steps, config.sac.batch_size, config.bc_lr, rng, log)
    dagger = []
    for round_ in range(args.dagger):
        on_own = dagger_round(env, deterministic(student), acts, teacher_of, data)
        student, _ = bc_warmstart(student, data, args.dagger_bc_steps, config.sac.batch_size, config.bc_lr, rng, log)
        dagger.append({"round": round_ + 1, "student_success_on_collection_seeds": on_own, "transitions": len(data)})
        print(f"[dagger] round {round_ + 1}: the student solved {on_own:.1%} of the solved collection seeds "
              f"before the refit; {len(data)} transitions", flush=True)
    student = student.replace(critic=teachers[steps[0]].critic,
                              target_critic_params=teachers[steps[0]].target_critic_params)
    bc_s = time.perf_counter() - start
    if args.out:
        Path(args.out).write_bytes(checkpoint_bytes(student))

    start = time.perf_counter()
    act = deterministic(student)
    result = {
        "task": args.task, "teachers": steps, "collection_seeds": args.episodes, "kept_by_teacher": by_teacher,
        "unsolved_by_every_teacher": unsolved, "transitions": len(data), "bc_steps": args.bc_steps, "dagger": dagger,
        "eval_success": success_rate(env, act, config.eval_seed, args.eval_episodes),
        "test_success": success_rate(env, act, config.test_seed, args.test_episodes),
        "collect_s": round(collect_s), "bc_s": round(bc_s), "evaluate_s": round(time.perf_counter() - start),
    }
    print(json.dumps(result), flush=True)


if __name__ == "__main__":
    main()
