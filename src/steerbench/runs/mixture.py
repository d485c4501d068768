"""The rollout mixture of Section 3: who acts at each step, the learner or the human.

    pi'(a | s_t, tau) = g(tau) pi_h(a | tau) + (1 - g(tau)) pi_theta(a | s_t)

A :class:`Supervisor` is anything that watches the robot and may take over: a
simulated human (:class:`steerbench.humans.simulated.SimulatedHuman`, a gate
plus a corrective policy), the synthetic panel's participants, or a real
person behind a keyboard or SpaceMouse (:mod:`steerbench.humans.devices`).
It sees every step (the observation and the learner's proposed action),
whether or not it is in control, so that its history window is complete.

:class:`RolloutMixture` routes: the executed action is the supervisor's while
it intervenes, else the learner's, and every step is reported with the flags
the intervention dataset and the learning algorithms need (intervening, onset,
segment id).  A takeover that begins on the step right after another ended
continues it: the intervention data cannot tell the two apart (a takeover is a
run of intervening steps), so neither does the mixture.  The training loop and
the live collector both use it as is.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

# The human of a run whose supervisor is a real person at a keyboard or SpaceMouse, live
# (`steerbench run --human person`): never simulated, never in the grid; where such runs exist
# they are the figures' reference humans (plots/reference.py).
PERSON = "person"


@dataclass(frozen=True)
class Decision:
    """A supervisor's answer for one step: in control or not, and its action when it is."""

    intervening: bool
    action: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.intervening and self.action is None:
            raise ValueError("Decision: an intervening supervisor must give its action")


class Supervisor(Protocol):
    """Watches every step and may take over; a simulated human or a person behind a device."""

    def reset(self, seed: int) -> None:
        """A new episode starts (``seed`` seeds any randomness of the supervisor for it)."""

    def decide(self, observation: np.ndarray, policy_action: np.ndarray) -> Decision:
        """Intervene at this step or not, seeing the state and what the learner proposes."""


@dataclass(frozen=True)
class MixedStep:
    """One routed step: what ran, and who chose it."""

    executed_action: np.ndarray
    policy_action: np.ndarray
    intervening: bool
    onset: bool  # the first step of a takeover segment
    segment: int  # takeover segment id within the episode (counting from 0); -1 while the learner acts


class RolloutMixture:
    """Routes each step to the learner or the supervisor and numbers the takeover segments."""

    def __init__(self, supervisor: Supervisor):
        self.supervisor = supervisor
        self._segments = 0
        self._was_intervening = False

    def reset(self, seed: int) -> None:
        self.supervisor.reset(seed)
        self._segments = 0
        self._was_intervening = False

    @property
    def takeovers(self) -> int:
        """Takeover segments begun in this episode so far."""
        return self._segments

    def step(self, observation: np.ndarray, policy_action: np.ndarray) -> MixedStep:
        policy_action = np.asarray(policy_action, dtype=np.float32)
        decision = self.supervisor.decide(observation, policy_action)
        onset = decision.intervening and not self._was_intervening
        if onset:
            self._segments += 1
        self._was_intervening = decision.intervening
        if decision.intervening:
            executed = np.asarray(decision.action, dtype=np.float32)
            if executed.shape != policy_action.shape:
                raise ValueError(
                    f"supervisor's action has shape {executed.shape}, the learner's {policy_action.shape}"
                )
        else:
            executed = policy_action
        return MixedStep(
            executed_action=executed,
            policy_action=policy_action,
            intervening=decision.intervening,
            onset=onset,
            segment=self._segments - 1 if decision.intervening else -1,
        )
