"""RLIF: RL from intervention feedback (Luo et al. 2024a), as the original code does it.

The original (pd-perry/RLIF, ``examples/train_rlif_main.py``) runs RLPD and
replaces the task reward by the intervention signal:

- **where the -1 goes**: when a takeover starts at step t of an episode, the
  penalty is the reward of the learner's *previous* transition
  (s_{t-1}, a^pi_{t-1}, s_t), the action that made the person take over; a
  takeover that starts at t = 0 penalises nothing (there is no previous
  action).  Every other transition has reward 0.  The original inserts each
  transition one step late, once it knows whether the next step starts a
  takeover; so do we (:attr:`RLIF.pending`), so no minibatch ever sees the
  penalised transition with reward 0;
- **the offline data** (the demos) carry reward 0 and sit in the same replay
  buffer as the online data (the published runs use ``offline_ratio 0``).

Deviations, and why (``docs/runs.md`` has the table):

- the demos stay in RLPD's offline half of every minibatch (symmetric
  sampling), as for every SAC-based learner here, so that the RL core is the
  same for every algorithm of the comparison;
- every executed transition of a takeover enters the replay buffer.  The
  original's one-step-late insertion skips the human's steps of a takeover
  but its last, and each episode's last transition; the paper's algorithm
  adds the intervention data, and we read the skips as an artefact of the
  insertion order, not a choice;
- ``interventions_to_offline`` (HIL-SERL's copy of the human's steps into the
  offline half) is off by default: the original has no second buffer.

``rlif_task_reward`` keeps the task reward as well (r + the penalty; the demos
keep theirs).

The TD targets are clipped to the range the rewards allow: a penalty at most
every step gives returns down to penalty / (1 - gamma) (-100 at gamma 0.99),
so the clip is [penalty / (1 - gamma), 0] for RLIF and
[penalty / (1 - gamma), 1] with the task reward.  A narrower clip, such as
[-1, 0], would cut off every state from which two takeovers follow.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..agents.sac import SACConfig
from ..data.demos import TransitionDataset
from .base import Transition, register
from .hil import HIL


@dataclass(frozen=True)
class RLIFConfig:
    task_reward: bool = False  # add the task reward to the intervention penalty
    penalty: float = -1.0  # reward of the learner's transition that led to a takeover
    interventions_to_offline: bool = False  # HIL-SERL's copy into the offline half; the original has none
    human_transitions_to_replay: bool = True  # as HIL's: the human's steps in the replay buffer (false: diagnosis only)

    def __post_init__(self) -> None:
        if self.penalty >= 0:
            raise ValueError(f"rlif.penalty: expected a negative reward, got {self.penalty}")


def penalty_return_floor(penalty: float, discount: float) -> float:
    """The lowest discounted return a penalty at every step allows: penalty / (1 - gamma)."""
    return penalty / (1.0 - discount)


@register("rlif", label="RLIF", colour="#CC79A7")
@register("rlif_task_reward", label="RLIF + task reward", colour="#E5B8D3", task_reward=True)
class RLIF(HIL):
    Config = RLIFConfig
    required_config = ("task_reward", "penalty")  # the reward it gives, beside HIL's routing switches

    def __init__(self, spec, config: RLIFConfig):
        super().__init__(spec, config)
        self.pending: Transition | None = None  # the learner's last transition, stored once the next step is known

    def learner_settings(self, sac: SACConfig) -> SACConfig:
        if sac.target_clip is None:
            return sac
        low = penalty_return_floor(self.config.penalty, sac.discount)
        high = sac.target_clip[1] if self.config.task_reward else 0.0
        return replace(sac, target_clip=(low, high))

    def demo_rewards(self, demos: TransitionDataset) -> np.ndarray:
        return demos.rewards if self.config.task_reward else np.zeros_like(demos.rewards)

    def reward(self, transition: Transition, led_to_takeover: bool = False) -> float:
        penalty = self.config.penalty if led_to_takeover else 0.0
        return penalty + (transition.reward if self.config.task_reward else 0.0)

    def route(self, transition: Transition) -> None:
        if self.pending is not None:
            # The pending transition is the previous step of the same episode unless this one starts a new episode.
            same_episode = transition.episode_step > 0
            self.store(self.replay, self.pending,
                       reward=self.reward(self.pending, led_to_takeover=same_episode and transition.onset))
            self.pending = None
        if transition.intervening:
            super().route(transition)  # the human's steps: stored at once (nothing after them is penalised)
        elif transition.terminated:
            self.store(self.replay, transition)  # no next step in this episode
        else:
            self.pending = transition

    def state(self) -> dict:
        return {**super().state(), "pending": self.pending}

    def load_state(self, state: dict) -> None:
        super().load_state(state)
        self.pending = state["pending"]
