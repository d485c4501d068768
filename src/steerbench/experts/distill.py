"""Distil an expert's best checkpoints into one actor, after its RL training.

On Square the RLPD checkpoints swing between evaluations, and not because each
is worse everywhere: R10b's 20.2k and 30.1k actors fail on almost disjoint
test episodes and between them solve 99 of 100 (docs/expert_recipes.md). The
student made here does what its teachers do between them:

1. **collect**: the ``teachers`` checkpoints of the training run with the best
   evaluation success (best first, the later among ties; a checkpoint at 0 %
   teaches nothing and is left out) play each collection seed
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
4. the student keeps the best teacher's critic, so that if the selection
   makes the student pi*, Q* is that teacher's critic judging the student's
   actions; the student's evaluation row reports that critic's calibration on
   the student's own episodes, as every checkpoint's row does for its own.

The student is saved as ``checkpoints/step_<n>.msgpack`` with ``n`` the env
steps of training plus every env step the distillation played, evaluated on
the evaluation seeds like any checkpoint, and appended to ``eval.csv`` as a
``distilled`` row (not a point of the learning curve); the selection then
treats it as one more candidate. Its record (``distill.json``: the training
run's last step, the teachers and their success, seeds solved, data size,
each DAgger round's success) lets a rerun reuse it, and only while all of that
still matches. If no teacher solves a collection seed there is no student: the
job logs it and goes on with the training run's checkpoints.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..data.expert_eval import DISTILLED, EVAL_COLUMNS, is_trained, write_eval_table
from ..data.replay import ReplayBuffer
from ..errors import InputError
from ..fileio import atomic_write_bytes
from ..runs.checkpoint import checkpoint_bytes
from ..runs.evaluation import evaluate
from .cloning import bc_warmstart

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


class NothingSolved(RuntimeError):
    """No teacher solved any collection seed, so there is nothing to distil."""


def teacher_steps(eval_rows: list[dict], count: int) -> list[int]:
    """The steps of the (at most) ``count`` best training checkpoints by evaluation success, best first (the later
    among ties); checkpoints at 0 % are left out."""
    trained = [row for row in eval_rows if is_trained(row) and row["success_rate"] > 0]
    ranked = sorted(trained, key=lambda row: (row["success_rate"], row["step"]), reverse=True)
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
        raise NothingSolved(f"no teacher (the checkpoints of steps {order}) solved any of the {settings.episodes} "
                            f"collection seeds {settings.seed}..{settings.seed + settings.episodes - 1}")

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
    student = student.replace(critic=teachers[order[0]].critic)  # checkpoints keep no target critic
    record = {
        "settings": dataclasses.asdict(settings), "teachers": order,
        "solved_by_teacher": {str(step): sum(t == step for t in teacher_of.values()) for step in order},
        "unsolved_seeds": settings.episodes - len(teacher_of), "transitions": len(data),
        "dagger": rounds, "env_steps": env_steps, "wall_s": round(time.perf_counter() - start, 1),
    }
    return student, record


def distill_expert(out_dir: str | Path, eval_rows: list[dict], load_agent: Callable[[str], object], template, env,
                   config, log: Callable = print) -> list[dict]:
    """``eval_rows`` (the training run's) with the student's evaluation appended (made, or reused from
    ``distill.json``), or unchanged when distillation is off (``config.distill.teachers`` 0) or had nothing
    to learn from.

    Writes ``checkpoints/step_<n>.msgpack``, ``distill.json`` and ``eval.csv`` in ``out_dir``. ``template`` is
    a fresh agent of the expert's shape (seeded with the expert's seed), whose actor the student starts from.
    """
    settings = config.distill
    if settings.teachers == 0:
        return eval_rows
    out_dir = Path(out_dir)
    steps = teacher_steps(eval_rows, settings.teachers)
    if not steps:
        log("[distill] skipped: no training checkpoint has any success on the evaluation seeds")
        return eval_rows
    if len(steps) < settings.teachers:
        log(f"[distill] only {len(steps)} checkpoint(s) with any success, of the {settings.teachers} teachers asked "
            f"for (experts.distill.teachers)")
    success = {int(row["step"]): float(row["success_rate"]) for row in eval_rows}
    trained = [int(row["step"]) for row in eval_rows if is_trained(row)]
    made_from = {"after_step": max(trained), "settings": dataclasses.asdict(settings),
                 "teachers": steps, "teacher_success": [success[step] for step in steps]}
    record_path = out_dir / RECORD
    reused = reusable_student(record_path, made_from)
    if reused is not None:
        log(f"[distill] reusing the student in {record_path} (step {reused['step']})")
        rows = [*eval_rows, reused]
        write_eval_table(out_dir, rows)  # the trainer rewrote it without the student
        return rows
    log(f"[distill] teachers: the checkpoints of steps {steps} (best first)")
    teachers = {step: load_agent(f"checkpoints/step_{step}.msgpack") for step in steps}
    try:
        student, record = distill(teachers, template, env, config, log)
    except NothingSolved as error:
        log(f"[distill] skipped: {error}; the selection uses the training checkpoints alone")
        return eval_rows
    step = made_from["after_step"] + record["env_steps"]
    relative = f"checkpoints/step_{step}.msgpack"
    atomic_write_bytes(out_dir / relative, checkpoint_bytes(student))
    result = evaluate(student, env, config.eval_episodes, config.eval_seed)
    row = {"step": step, **{k: float(v) for k, v in result.items()},
           "wall_s": round(max(float(r["wall_s"]) for r in eval_rows) + record["wall_s"], 2), "kind": DISTILLED}
    log(f"[distill] the student (step {step}): success {result['success_rate']:.1%} over {config.eval_episodes} "
        f"evaluation episodes, Q bias {result['q_bias']:+.3f} under the best teacher's critic")
    record = {**made_from, **record, "row": {**{k: row[k] for k in EVAL_COLUMNS}, "checkpoint": relative}}
    atomic_write_bytes(record_path, (json.dumps(record, indent=2) + "\n").encode())
    rows = [*eval_rows, row]
    write_eval_table(out_dir, rows)
    return rows


def reusable_student(record_path: Path, made_from: dict) -> dict | None:
    """The student's ``eval.csv`` row from ``record_path`` if it was made from the same training run, settings and
    teachers (``made_from``) and its checkpoint is still there; None otherwise (distil again)."""
    if not record_path.is_file():
        return None
    try:
        record = json.loads(record_path.read_text())
        row, checkpoint = {k: record["row"][k] for k in EVAL_COLUMNS}, record["row"]["checkpoint"]
    except (json.JSONDecodeError, KeyError, TypeError) as error:
        raise InputError(f"{record_path}: not a distillation record ({type(error).__name__}: {error}); delete it "
                         f"to distil again") from None
    if any(record.get(key) != value for key, value in made_from.items()):
        return None
    return row if (record_path.parent / checkpoint).is_file() else None
