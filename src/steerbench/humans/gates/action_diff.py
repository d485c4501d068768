"""Action difference (Appendix A.2): take over when the learner's action is far from the expert's.

    g = alpha  if ||a_pi - pi*(s)||_2 > threshold,  else beta

Markovian, and blind to values: it needs pi* only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import TwoRateGate, check_probability, register


@register("action_diff")
@dataclass(frozen=True)
class ActionDiffGate(TwoRateGate):
    threshold: float = 0.5  # distance in the [-1, 1] action box
    alpha: float = 1.0
    beta: float = 0.0

    signals: ClassVar[tuple[str, ...]] = ("action_diff",)
    shape_params: ClassVar[tuple[str, ...]] = ("threshold",)

    def __post_init__(self) -> None:
        check_probability(f"{self.name}.alpha", self.alpha)
        check_probability(f"{self.name}.beta", self.beta)

    def condition(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return np.nan_to_num(sig["action_diff"], nan=-np.inf) > self.threshold

    @classmethod
    def default_grid(cls) -> dict[str, list]:
        return {"threshold": [round(0.05 * i, 2) for i in range(0, 61)]}
