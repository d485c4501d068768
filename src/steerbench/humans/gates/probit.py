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

from .base import Gate, best_by_likelihood, check_positive, normal_cdf, register


@register("probit")
@dataclass(frozen=True)
class ProbitGate(Gate):
    c: float = 0.05  # advantage of the human's action needed for a 50 % chance of taking over
    sigma: float = 0.05  # noise of the human's value judgement

    signals: ClassVar[tuple[str, ...]] = ("q_human", "q_policy")
    shape_params: ClassVar[tuple[str, ...]] = ("c",)
    rate_params: ClassVar[tuple[str, ...]] = ("sigma",)
    sigmas: ClassVar[tuple[float, ...]] = tuple(float(x) for x in np.geomspace(1e-3, 1.0, 25))

    def __post_init__(self) -> None:
        check_positive(f"{self.name}.sigma", self.sigma)

    def advantage(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return sig["q_human"] - sig["q_policy"]

    def condition(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return np.nan_to_num(self.advantage(sig), nan=-np.inf) > self.c

    def probability(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        z = np.nan_to_num((self.advantage(sig) - self.c) / self.sigma, nan=-50.0)
        return normal_cdf(np.clip(z, -50.0, 50.0))

    def calibrated(self, sig, onsets, candidates):
        # A choice model: its threshold and its noise are fitted together by likelihood (the
        # F1-best threshold of the rule alone may be "always", which no noise level can calibrate).
        sub = {name: value[candidates] for name, value in sig.items()}
        options = [
            self.replace(**{"c": x, "sigma": y}) for x in self.default_grid()["c"] for y in self.sigmas
        ]
        return options[best_by_likelihood([g.probability(sub) for g in options], onsets[candidates])]

    @classmethod
    def default_grid(cls) -> dict[str, list]:
        return {"c": [round(0.01 * i, 2) for i in range(-10, 51)]}
