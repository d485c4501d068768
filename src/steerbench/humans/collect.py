"""Live collection of interventions: a person supervises a learner, every step is logged.

:func:`collect_interventions` runs seeded episodes of ``policy`` with every step
routed through :class:`~steerbench.runs.mixture.RolloutMixture` (the same
routing the training loop uses), so the robot does the supervisor's action
while it intervenes and the learner's otherwise.  Each step becomes one row of
the intervention dataset (:mod:`steerbench.data.interventions`, source
``collected``): the observation before the action, what the learner proposed
(always, also during takeovers) and what was executed.

The supervisor is normally a :class:`~steerbench.humans.devices.DeviceSupervisor`
behind a keyboard or SpaceMouse; the learner is one stage of a trained expert
(:func:`policy_from_expert`), the paper's setting of a fixed policy supervised by
a person.  ``steerbench collect-interventions`` wires them together.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pandas as pd

from ..data.interventions import validate_interventions
from .devices import DeviceUnavailableError
from .episodes import supervised_episode
from ..runs.mixture import MixedStep, RolloutMixture, Supervisor
from ..errors import InputError


class SessionStopped(DeviceUnavailableError):
    """The device stopped mid-session; ``table`` holds the episodes finished before it did, to be written."""

    def __init__(self, message: str, table: pd.DataFrame):
        super().__init__(message)
        self.table = table


Policy = Callable[[np.ndarray], np.ndarray]
StepHook = Callable[[int, int, MixedStep], None]  # (episode, t, routed step), after env.step


def collect_interventions(
    env,
    policy: Policy,
    supervisor: Supervisor,
    episodes: int,
    seed: int,
    task: str,
    participant: str,
    learner_step: int = -1,
    max_steps: int | None = None,
    on_step: StepHook | None = None,
) -> pd.DataFrame:
    """``episodes`` supervised episodes (episode ``i`` resets with ``seed + i``), as a validated intervention table.

    An episode ends on success, at the environment's horizon, or after
    ``max_steps`` steps.  ``on_step(episode, t, step)`` runs after every
    environment step (the CLI paces the loop to real time there).  One progress
    line per episode is printed.  Ctrl+C (KeyboardInterrupt) ends the session
    early and keeps the episodes already finished; with none finished it is
    raised again.  A device that stops mid-session raises
    :class:`SessionStopped`, which carries the finished episodes (with none
    finished, the device's :class:`DeviceUnavailableError` itself).
    """
    if episodes < 1:
        raise InputError(f"episodes: expected a positive count, got {episodes}")
    mixture = RolloutMixture(supervisor)
    rows: list[dict[str, Any]] = []
    for episode in range(episodes):
        try:
            rows.extend(_supervised_episode(env, policy, mixture, seed + episode, episode, max_steps, on_step,
                                            {"task": task, "participant": participant, "episode": episode,
                                             "learner_step": learner_step, "source": "collected"}, episodes))
        except KeyboardInterrupt:
            if not rows:
                raise
            print(f"[collect {task} {participant}] interrupted: keeping the {episode} finished episode(s)", flush=True)
            break
        except DeviceUnavailableError as error:
            if not rows:
                raise
            kept = validate_interventions(pd.DataFrame(rows), f"collected {task}/{participant}")
            raise SessionStopped(f"{error}; episode {episode + 1} was cut short, the {episode} finished "
                                 "episode(s) are kept", kept) from error
    return validate_interventions(pd.DataFrame(rows), f"collected {task}/{participant}")


def _supervised_episode(env, policy, mixture, episode_seed, episode, max_steps, on_step, shared, episodes) -> list[dict]:
    """One supervised episode's rows (``shared`` holds the columns that are the same on all of them)."""
    hook = None if on_step is None else (lambda t, routed: on_step(episode, t, routed))
    steps, success = supervised_episode(env, policy, mixture, episode_seed, max_steps, hook)
    person_share = np.mean([step["intervening"] for step in steps])
    print(f"[collect {shared['task']} {shared['participant']}] episode {episode + 1}/{episodes} (seed {episode_seed}): "
          f"{len(steps)} steps, {mixture.takeovers} takeovers ({person_share:.0%} of steps by the person), "
          f"{'success' if success else 'failure'}", flush=True)
    return [{**shared, "episode_success": success, **step} for step in steps]


def real_time(hz: float) -> StepHook:
    """An ``on_step`` hook that holds the loop to ``hz`` steps per second, so a person can follow and steer."""
    pace = pacer(hz)

    def wait(episode: int, t: int, step: MixedStep) -> None:
        pace(after_reset=t == 0)  # the first step of an episode follows a reset: no waiting

    return wait


def pacer(hz: float) -> Callable[..., None]:
    """Call it after every step: it sleeps what is left of ``1 / hz`` s since the previous call.

    A loop slower than ``hz`` (a learner's update on a CPU) is never slowed further.
    """
    period = 1.0 / hz
    last = [time.perf_counter()]

    def wait(after_reset: bool = False) -> None:
        remaining = period - (time.perf_counter() - last[0])
        if remaining > 0 and not after_reset:
            time.sleep(remaining)
        last[0] = time.perf_counter()

    return wait


@dataclass(frozen=True)
class StagePolicy:
    """One learning stage of an expert as a deterministic policy, with what the collector logs about it."""

    agent: Any  # SACAgent
    step: int  # the checkpoint's training step (the table's learner_step)
    env: Any  # EnvConfig the expert was trained in (task, action mode, horizon)

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        return np.asarray(self.agent.eval_actions(np.asarray(observation, np.float32)[None]))[0]


def policy_from_expert(expert_dir: str | Path, stage: str | int = "pi_h") -> StagePolicy:
    """The deterministic policy (tanh of the mean) of ``stage``: ``pi_h``, ``pi_star`` or a step of ``bundle.stages()``."""
    from ..experts.bundle import ExpertBundle

    bundle = ExpertBundle.load(expert_dir)
    if stage == "pi_h":
        return StagePolicy(bundle.human, int(bundle.selection["pi_h"]["step"]), bundle.env)
    if stage == "pi_star":
        return StagePolicy(bundle.star, int(bundle.selection["pi_star"]["step"]), bundle.env)
    try:
        step = int(stage)
    except ValueError:
        raise InputError(f"stage: expected pi_h, pi_star or a checkpoint step, got {stage!r}") from None
    stages = {int(entry["step"]): entry for entry in bundle.stages()}
    if step not in stages:
        raise InputError(f"{expert_dir}: no stage at step {step}; its stages are {sorted(stages)}")
    return StagePolicy(bundle.load_stage(stages[step]["checkpoint"]), step, bundle.env)
