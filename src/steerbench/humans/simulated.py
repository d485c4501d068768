"""A simulated human H = (g, pi_h): a gate says when, a corrective policy says how.

:class:`SimulatedHuman` is a :class:`~steerbench.runs.mixture.Supervisor`:
at every step it records the gate's signals for the current state (one jitted
call on the expert bundle), and, outside a takeover, draws against the gate's
probability with its own seeded generator.  When the gate fires it takes
control for a segment whose length is drawn from :class:`SegmentLengths` and
acts with the bundle's pi_h (pi* for the ``perfect_expert`` model), with
optional Gaussian action noise.  No new decision is made inside a segment.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from .gates import Gate
from ..runs.mixture import Decision
from .signals import SignalFunction
from .takeover import SegmentLengths


class SimulatedHuman:
    def __init__(
        self,
        gate: Gate,
        bundle,
        lengths: SegmentLengths,
        seed: int = 0,
        action_noise: float = 0.0,
    ):
        self.gate = gate
        self.bundle = bundle
        self.lengths = lengths
        self.seed = seed
        self.action_noise = action_noise
        policies = {"pi_h": bundle.pi_h, "pi_star": bundle.pi_star}
        self.corrective_policy = policies[gate.corrective_policy]
        self.signals = SignalFunction(bundle, gate.signals) if gate.signals else None
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng([self.seed, seed])
        # The gate looks back ``window`` steps; keep that many plus the current one (rows in names order).
        self.history: deque[np.ndarray] = deque(maxlen=self.gate.window + 1)
        self.t = 0
        self.remaining = 0  # steps left in the current takeover segment
        self.last_probability = 0.0
        self.decisions_made = 0  # gate evaluations this episode (none inside a segment)

    def _act(self, observation: np.ndarray) -> np.ndarray:
        action = self.corrective_policy(np.asarray(observation, np.float32)[None])[0]
        if self.action_noise > 0:
            action = action + self.rng.normal(scale=self.action_noise, size=action.shape)
        return np.clip(action, -1.0, 1.0).astype(np.float32)

    def _probability(self) -> float:
        window = np.array(self.history)
        sig = dict(zip(self.signals.names, window.T)) if self.signals else {}
        sig["t"] = np.arange(self.t - len(self.history) + 1, self.t + 1)
        return float(self.gate.probability(sig)[-1])

    def decide(self, observation: np.ndarray, policy_action: np.ndarray) -> Decision:
        self.history.append(self.signals.step(observation, policy_action) if self.signals else np.empty(0))
        try:
            if self.remaining > 0:
                self.remaining -= 1
                return Decision(True, self._act(observation))
            self.last_probability = self._probability()
            self.decisions_made += 1
            if self.rng.random() < self.last_probability:
                self.remaining = self.lengths.sample(self.rng) - 1
                return Decision(True, self._act(observation))
            return Decision(False)
        finally:
            self.t += 1
