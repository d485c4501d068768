"""Distil an expert's best checkpoints into one actor, after its RL training.

On Square the RLPD checkpoints swing between evaluations, and not because each
is worse everywhere: R10b's 20.2k and 30.1k actors fail on almost disjoint
test episodes and between them solve 99 of 100 (docs/expert_recipes.md). The
student made here does what its teachers do between them:

1. **collect**: the ``teachers`` checkpoints with the best evaluation success
   (best first, the later among ties) play each collection seed
   (``seed + j``, disjoint from every other seed range) in that order until one
   succeeds; that episode is kept, so each initial state contributes one
   teacher's actions;
2. **fit** a fresh actor of the expert's shape to those (observation, action)
   pairs with the warm start's loss (:func:`~steerbench.experts.cloning.bc_warmstart`),
   ``bc_steps`` steps at the warm start's learning rate;
3. **DAgger** (Ross et al., 2011), ``dagger_rounds`` times: the student plays
   every solved collection seed, each state it visits is labelled with the
   action of the teacher that solved that seed, the pairs join the data and the
   student is fitted ``dagger_bc_steps`` more steps, so that it learns to come
   back from its own drift;
4. the student keeps the best teacher's critic (its Q* calibration on the
   student is measured with every other checkpoint's).

The student is saved as ``checkpoints/step_<n>.msgpack`` with ``n`` the env
steps of training plus every env step the distillation played, evaluated on
the evaluation seeds like any checkpoint, and appended to ``eval.csv``; the
selection then treats it as one more checkpoint. Its record
(``distill.json``: teachers, seeds solved, data size, each DAgger round's
success) lets a rerun reuse it.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..data.replay import ReplayBuffer
from ..fileio import atomic_write_bytes
from ..runs.checkpoint import checkpoint_bytes
from ..runs.evaluation import evaluate
from .cloning import bc_warmstart
from .eval_table import EVAL_COLUMNS, write_eval_table

RECORD = "distill.json"


@dataclass(frozen=True)
class DistillConfig:
    """``experts.distill``: off unless ``teachers`` > 0."""

    teachers: int = 0  # how many of the best checkpoints teach (0: no distillation)
    episodes: int = 250  # collection seeds
    seed: int = 300_000  # collection episode j resets with seed + j
    bc_steps: int = 30_000  # fit of the fresh actor to the teachers' episodes
    dagger_rounds: int = 0
    dagger_bc_steps: int = 15_000  # further fit after each round

    def __post_init__(self) -> None:
        for name in ("teachers", "dagger_rounds"):
            if getattr(self, name) < 0:
                raise ValueError(f"experts.distill.{name}: expected a non-negative integer, got {getattr(self, name)}")
        for name in ("episodes", "bc_steps", "dagger_bc_steps"):
            if getattr(self, name) < 1:
                raise ValueError(f"experts.distill.{name}: expected a positive integer, got {getattr(self, name)}")


def teacher_steps(eval_rows: list[dict], count: int) -> list[int]:
    """The steps of the ``count`` best checkpoints by evaluation success, best first (the later among ties)."""
    ranked = sorted(eval_rows, key=lambda row: (row["success_rate"], row["step"]), reverse=True)
    return [int(row["step"]) for row in ranked[:count]]


def play(agent, env, seed: int) -> tuple[bool, list[np.ndarray]]:
    """One episode of the deterministic policy: whether it succeeded, and the observations it acted on."""
    obs, _ = env.reset(seed=seed)
    observations = []
    while True:
        observations.append(obs)
        obs, _, terminated, truncated, info = env.step(np.asarray(agent.eval_actions(obs[None]))[0])
        if terminated or truncated:
            return bool(info["success"]), observations


def label(agent, observations: list[np.ndarray], horizon: int) -> np.ndarray:
    """The agent's deterministic actions at ``observations``, in one call padded to ``horizon`` rows (one
    compiled shape for every episode length)."""
    batch = np.zeros((horizon, len(observations[0])), np.float32)
    batch[:len(observations)] = observations
    return np.asarray(agent.eval_actions(batch))[:len(observations)]


def add(data: ReplayBuffer, observations: list[np.ndarray], actions: np.ndarray) -> None:
    for obs, action in zip(observations, actions):
        data.insert(obs, action, 0.0, False, obs)  # the fit reads observations and actions only


def distill(teachers: dict[int, object], template, env, config, log: Callable = print) -> tuple[object, dict]:
    """The student of ``teachers`` (step -> agent, best first) and its record (see the module docstring).

    ``config`` is the expert's :class:`~steerbench.experts.train.ExpertConfig`; ``template`` a fresh agent of
    the expert's shape, whose actor the student starts from.
    """
    settings = config.distill
    order = list(teachers)
    capacity = settings.episodes * env.horizon * (1 + settings.dagger_rounds)
    data = ReplayBuffer(env.observation_space.shape[0], env.action_space.shape[0], capacity)
    start, env_steps, teacher_of = time.perf_counter(), 0, {}
    for j in range(settings.episodes):
        seed = settings.seed + j
        for step in order:
            won, observations = play(teachers[step], env, seed)
            env_steps += len(observations)
            if won:
                teacher_of[seed] = step
                add(data, observations, label(teachers[step], observations, env.horizon))
                break
        if (j + 1) % max(1, settings.episodes // 10) == 0:
            log(f"[distill] collected {j + 1}/{settings.episodes} seeds: {len(teacher_of)} solved by a teacher, "
                f"{len(data)} transitions, {time.perf_counter() - start:.0f} s")
    if not teacher_of:
        raise RuntimeError(f"distill: no teacher ({order}) solved any of the {settings.episodes} collection seeds")

    rng = np.random.default_rng(config.seed)
    student, _ = bc_warmstart(template, data, settings.bc_steps, config.sac.batch_size, config.bc_lr, rng, log)
    rounds = []
    for round_ in range(settings.dagger_rounds):
        wins = []
        for seed, step in teacher_of.items():
            won, observations = play(student, env, seed)
            env_steps += len(observations)
            wins.append(won)
            add(data, observations, label(teachers[step], observations, env.horizon))
        student, _ = bc_warmstart(student, data, settings.dagger_bc_steps, config.sac.batch_size, config.bc_lr, rng,
                                  log)
        rounds.append({"round": round_ + 1, "student_success_before_refit": float(np.mean(wins)),
                       "transitions": len(data)})
        log(f"[distill] DAgger round {round_ + 1}: the student solved {np.mean(wins):.1%} of the solved collection "
            f"seeds before this round's fit; {len(data)} transitions")
    best = teachers[order[0]]
    student = student.replace(critic=best.critic, target_critic_params=best.target_critic_params)
    record = {
        "settings": dataclasses.asdict(settings), "teachers": order,
        "solved_by_teacher": {str(step): sum(t == step for t in teacher_of.values()) for step in order},
        "unsolved_seeds": settings.episodes - len(teacher_of), "transitions": len(data),
        "dagger": rounds, "env_steps": env_steps, "wall_s": round(time.perf_counter() - start, 1),
    }
    return student, record


def distill_expert(out_dir: str | Path, eval_rows: list[dict], load_agent: Callable[[str], object], template, env,
                   config, log: Callable = print) -> list[dict]:
    """``eval_rows`` with the student's evaluation appended (made, or reused from ``distill.json``).

    Writes ``checkpoints/step_<n>.msgpack``, ``distill.json`` and ``eval.csv`` in ``out_dir``. Off
    (``eval_rows`` unchanged) when ``config.distill.teachers`` is 0.
    """
    settings = config.distill
    if settings.teachers == 0:
        return eval_rows
    out_dir = Path(out_dir)
    steps = teacher_steps(eval_rows, settings.teachers)
    record_path = out_dir / RECORD
    if record_path.is_file():
        record = json.loads(record_path.read_text())
        checkpoint = out_dir / record["row"]["checkpoint"] if "row" in record else None
        if (record.get("settings") == dataclasses.asdict(settings) and record.get("teachers") == steps
                and checkpoint is not None and checkpoint.is_file()):
            log(f"[distill] reusing the student in {record_path} (step {record['row']['step']})")
            rows = [*eval_rows, {k: record["row"][k] for k in EVAL_COLUMNS}]
            write_eval_table(out_dir, rows)  # the trainer rewrote it without the student
            return rows
    log(f"[distill] teachers: the checkpoints of steps {steps} (best first)")
    teachers = {step: load_agent(f"checkpoints/step_{step}.msgpack") for step in steps}
    student, record = distill(teachers, template, env, config, log)
    step = max(int(row["step"]) for row in eval_rows) + record["env_steps"]
    relative = f"checkpoints/step_{step}.msgpack"
    atomic_write_bytes(out_dir / relative, checkpoint_bytes(student))
    result = evaluate(student, env, config.eval_episodes, config.eval_seed)
    row = {"step": step, **{k: float(v) for k, v in result.items()},
           "wall_s": round(max(float(r["wall_s"]) for r in eval_rows) + record["wall_s"], 2)}
    log(f"[distill] the student (step {step}): success {result['success_rate']:.1%} over {config.eval_episodes} "
        f"evaluation episodes, Q bias {result['q_bias']:+.3f} under the best teacher's critic")
    record["row"] = {**{k: row[k] for k in EVAL_COLUMNS}, "checkpoint": relative}
    atomic_write_bytes(record_path, (json.dumps(record, indent=2) + "\n").encode())
    rows = [*eval_rows, row]
    write_eval_table(out_dir, rows)
    return rows
