"""Action suboptimality on Q* (RLIF, Luo et al. 2024a): take over when the learner's action is worse.

    g(s_t, a_t) = 1[Q*(s_t, pi*(s_t)) - Q*(s_t, a_t) > threshold], flipped with probability ``flip``

Markovian: it looks at the current step only.  Table 1's rule columns use the
F1-best threshold; the simulated gate takes threshold and flip jointly by
likelihood.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import Gate, best_by_likelihood, check_probability, register


@register("q_value")
@dataclass(frozen=True)
class QValueGate(Gate):
    threshold: float = 0.1  # value gap Q*(s, a*) - Q*(s, a_pi) above which the human takes over
    flip: float = 0.0  # probability that the decision is the opposite of the rule's

    signals: ClassVar[tuple[str, ...]] = ("q_expert", "q_policy")
    shape_params: ClassVar[tuple[str, ...]] = ("threshold",)
    rate_params: ClassVar[tuple[str, ...]] = ("flip",)

    def __post_init__(self) -> None:
        check_probability(f"{self.name}.flip", self.flip)

    def condition(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return np.nan_to_num(sig["q_expert"] - sig["q_policy"], nan=-np.inf) > self.threshold

    def probability(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return np.where(self.condition(sig), 1.0 - self.flip, self.flip)

    def calibrated(self, sig, onsets, candidates, grid=None) -> "QValueGate":
        # One noise level for both sides of the rule, so threshold and flip are fitted together by
        # likelihood: with the F1-best threshold alone an uninformative rule ("always") would force
        # a flip above 0.5.  For a given threshold the best flip is the rule's disagreement rate.
        options = []
        for threshold in (grid or self.default_grid())["threshold"]:
            rule = self.replace(threshold=threshold)
            holds = rule.condition(sig)[candidates]
            disagree = float(np.mean(holds != onsets[candidates])) if candidates.any() else 0.0
            options.append(rule.replace(flip=float(np.clip(disagree, 1e-6, 0.5))))
        sub = {name: value[candidates] for name, value in sig.items()}
        return options[best_by_likelihood([g.probability(sub) for g in options], onsets[candidates])]

    @classmethod
    def default_grid(cls) -> dict[str, list]:
        return {"threshold": [round(0.02 * i, 2) for i in range(0, 51)]}  # value gaps lie in [-1, 1]
