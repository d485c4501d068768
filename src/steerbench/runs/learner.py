"""What the loop hands a learner (:class:`Transition`) and what it asks of one (:class:`Learner`).

The learning algorithms (``steerbench.algorithms``) implement :class:`Learner`;
the loop knows nothing else about them: not their configs (the learners' half of
the ``runs:`` block reaches them when they are built, never through the loop),
not their agents' types (a checkpoint needs only ``runs.checkpoint.Networks``),
not the names of their diagnostics (whatever ``update`` returns is printed).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class Transition:
    """One executed env step, as the loop hands it to ``Learner.route``."""

    observation: np.ndarray
    policy_action: np.ndarray  # what the learner proposed
    executed_action: np.ndarray  # what ran: the human's while intervening, else the learner's
    reward: float  # the task reward (1 on success, else 0)
    terminated: bool
    next_observation: np.ndarray
    intervening: bool
    onset: bool  # the first step of a takeover
    env_step: int  # env steps taken before this one
    episode_step: int = 0  # this step's index within its episode (0: the episode's first step)


class Learner(Protocol):
    @property
    def policy(self):
        """The agent whose deterministic policy is evaluated (``eval_actions``) and checkpointed
        (:class:`~steerbench.runs.checkpoint.Networks`: an ``actor``, and a ``critic`` where it has one)."""

    def act(self, observation: np.ndarray) -> np.ndarray:
        """The learner's proposed action for one observation."""

    def route(self, transition: Transition) -> None:
        """Store the executed transition wherever this learner keeps it."""

    def update(self, env_step: int) -> dict:
        """Learn after env step ``env_step`` (1-based); diagnostics, empty when nothing was learned.

        The diagnostics are this learner's own (losses, temperature, STEER's pair weight, ...): the
        loop checks every float among them for divergence, and prints the scalar ones by name in
        its progress lines and ``diagnostics.csv``.
        """

    def state(self) -> dict:
        """Everything needed to continue exactly (agent, buffers, generators)."""

    def load_state(self, state: dict) -> None:
        ...

    def data_sizes(self) -> dict[str, int]:
        """Rows per buffer, for progress lines."""
