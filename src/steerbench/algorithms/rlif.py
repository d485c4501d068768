"""RLIF: RL from intervention feedback (Luo et al. 2024a).

HIL's learner and routing (:mod:`.hil`), with the task reward replaced: -1 on
the transition where a takeover starts (the onset step: the human took over
because of what the learner was doing), 0 on every other step.  The
intervention itself is the only reward; the demos therefore carry reward 0.
``rlif_task_reward`` keeps the task reward as well (r + (-1 at onsets); the
demos keep theirs).

The TD targets are clipped to the range these rewards allow: [-1, 0] for
RLIF, [-1, 1] with the task reward (``sac.target_clip`` is the [0, 1] of the
task reward alone).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..agents.sac import SACConfig
from ..data.demos import Transitions
from .base import Transition, register
from .hil import HIL


@dataclass(frozen=True)
class RLIFConfig:
    task_reward: bool = False  # add the task reward to the intervention penalty
    penalty: float = -1.0  # reward on a takeover's first step
    interventions_to_offline: bool = True  # as HIL

    def __post_init__(self) -> None:
        if self.penalty >= 0:
            raise ValueError(f"rlif.penalty: expected a negative reward, got {self.penalty}")


@register("rlif")
@register("rlif_task_reward", task_reward=True)
class RLIF(HIL):
    Config = RLIFConfig

    def learner_settings(self, sac: SACConfig) -> SACConfig:
        if sac.target_clip is None:
            return sac
        high = sac.target_clip[1] if self.config.task_reward else 0.0
        return replace(sac, target_clip=(self.config.penalty, high))

    def demo_rewards(self, demos: Transitions) -> np.ndarray:
        return demos.rewards if self.config.task_reward else np.zeros_like(demos.rewards)

    def reward(self, transition: Transition) -> float:
        penalty = self.config.penalty if transition.onset else 0.0
        return penalty + (transition.reward if self.config.task_reward else 0.0)
