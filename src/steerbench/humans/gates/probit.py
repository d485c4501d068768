"""The probit choice model (Korkmaz & Biyik 2025): take over when the human's action is clearly better.

    g = Phi((Q*(s, a_h) - E_{a' ~ pi} Q*(s, a') - c) / sigma)

a_h is the human's nominal action, pi_h(s); the expectation over the
learner's policy is estimated by its proposed action (one sample, what a
log holds).  Markovian.  Table 1's rule columns use the F1-best c of the rule
"advantage > c"; the simulated gate takes c and sigma jointly by likelihood.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import ChoiceGate, normal_cdf, register


@register("probit")
@dataclass(frozen=True)
class ProbitGate(ChoiceGate):
    c: float = 0.05  # advantage of the human's action needed for a 50 % chance of taking over
    sigma: float = 0.05  # noise of the human's value judgement

    signals: ClassVar[tuple[str, ...]] = ("q_human", "q_policy")
    shape_params: ClassVar[tuple[str, ...]] = ("c",)
    rate_params: ClassVar[tuple[str, ...]] = ("sigma",)
    threshold_field: ClassVar[str] = "c"
    noise_field: ClassVar[str] = "sigma"

    def score(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return sig["q_human"] - sig["q_policy"]

    @staticmethod
    def link(z: np.ndarray) -> np.ndarray:
        return normal_cdf(z)

    @classmethod
    def default_grid(cls) -> dict[str, list]:
        # Value gaps lie in [-1, 1]; thresholds up to 2 let likelihood say "rarely, whatever the gap".
        return {"c": [round(0.02 * i, 2) for i in range(-5, 101)]}
