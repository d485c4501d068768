"""SIRIUS (Liu et al. 2023, "Robot Learning on the Job: Human-in-the-Loop Autonomy and Learning During
Deployment"): weighted behaviour cloning over four classes of samples.

- *demo*: the demonstrations;
- *intervention*: the human's corrections;
- *pre-intervention*: the learner's steps just before a takeover, the
  ``pre_intervention_steps`` steps before each onset within the episode
  (relabelled from robot to pre-intervention when the takeover starts: they
  are what made the human step in);
- *robot*: every other step the learner took itself.

Each class gets a share of the sampling mass: the intervention class
``intervention_share`` (as IWR, on which SIRIUS builds), the pre-intervention
class weight ``pre_intervention_weight`` relative to a robot sample (0: they
are dropped from the fit, SIRIUS's default of not imitating the behaviour
that led to an intervention), and the demos and robot samples the rest, in
proportion to their counts.

Memory management: first-in-first-out, the simplest of the strategies the
original compares: when more than ``memory_size`` deployment samples (all but
the demos) are held, the oldest are dropped (checked at episode starts, so an
episode's rows stay in place while it runs); ``memory_size: null`` keeps all.
The policy is refitted continually, as IWR's here (:mod:`.iwr`), and, as
there, the robot's steps of an episode join the data only if it succeeded
(``robot_samples: successful``; in the original the person keeps every
deployment successful); the relabelling happens while they are held.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..runs.learner import Transition
from .base import DEMO, PRE_INTERVENTION, ROBOT, LearnerSpec, register
from .iwr import IWR, ROBOT_SAMPLES, class_masses


@dataclass(frozen=True)
class SiriusConfig:
    intervention_share: float = 0.5  # sampling mass on intervention samples
    pre_intervention_steps: int = 15  # learner steps before an onset relabelled pre-intervention (0.75 s at 20 Hz)
    pre_intervention_weight: float = 0.0  # per-sample weight of a pre-intervention step relative to a robot step
    memory_size: int | None = None  # FIFO bound on the deployment samples (all but the demos); null: keep all
    updates_per_step: int = 1
    with_demos: bool = True
    robot_samples: str = "successful"  # as IWR: the robot's steps of successful episodes only, or all

    def __post_init__(self) -> None:
        if not 0.0 < self.intervention_share < 1.0:
            raise ValueError(f"sirius.intervention_share: expected a share in (0, 1), got {self.intervention_share}")
        if self.pre_intervention_steps < 0 or self.pre_intervention_weight < 0:
            raise ValueError("sirius.pre_intervention_steps and sirius.pre_intervention_weight must be >= 0")
        if self.memory_size is not None and self.memory_size < 1:
            raise ValueError(f"sirius.memory_size: expected a positive integer or null, got {self.memory_size}")
        if self.updates_per_step < 1:
            raise ValueError(f"sirius.updates_per_step: expected a positive integer, got {self.updates_per_step}")
        if self.robot_samples not in ROBOT_SAMPLES:
            raise ValueError(f"sirius.robot_samples: expected one of {list(ROBOT_SAMPLES)}, got {self.robot_samples!r}")


@register("sirius", label="SIRIUS", colour="#999999")
class Sirius(IWR):
    Config = SiriusConfig

    def __init__(self, spec: LearnerSpec, config: SiriusConfig):
        super().__init__(spec, config)
        self.window_start = 0  # index into episode_robot after the last takeover (the relabelling window's floor)

    def start_episode(self) -> None:
        self.window_start = 0
        self.forget()

    def on_intervention(self, transition: Transition) -> None:
        if transition.onset:
            k = self.config.pre_intervention_steps
            first = max(self.window_start, len(self.episode_robot) - k) if k else len(self.episode_robot)
            for entry in self.episode_robot[first:]:
                entry[2] = PRE_INTERVENTION
            self.window_start = len(self.episode_robot)  # a later takeover's window starts after this one

    def forget(self) -> None:
        """FIFO: drop the oldest deployment samples beyond ``memory_size``."""
        if self.config.memory_size is None:
            return
        labels = self.data.labels[: len(self.data)]
        deployment = np.flatnonzero(labels != DEMO)
        excess = len(deployment) - self.config.memory_size
        if excess > 0:
            keep = np.ones(len(self.data), bool)
            keep[deployment[:excess]] = False
            self.data.keep(keep)

    def minibatch(self) -> dict:
        counts = self.data.counts()
        masses = class_masses(self.config.intervention_share, counts)
        robot_mass_per_row = masses.get(ROBOT, 0.0) / counts[ROBOT] if counts.get(ROBOT) else 0.0
        if not robot_mass_per_row and counts.get(DEMO):  # no robot rows yet: weigh against a demo row
            robot_mass_per_row = masses[DEMO] / counts[DEMO]
        masses[PRE_INTERVENTION] = self.config.pre_intervention_weight * robot_mass_per_row * counts.get(PRE_INTERVENTION, 0)
        return self.data.sample_by_class(self.rng, self.spec.bc.batch_size, masses)

    def state(self) -> dict:
        return {**super().state(), "window_start": self.window_start}

    def load_state(self, state: dict) -> None:
        super().load_state(state)
        self.window_start = int(state["window_start"])
