"""The stagnation gate (Section 4.4): take over when value has not risen over the last k steps.

    g(tau_{t-k:t}) = alpha  if V*(s_t) - V*(s_{t-k}) < delta,  else beta

Non-Markovian: it reads progress over a window, not the current action's
suboptimality.  Defaults are the paper's fit (Table 4: k = 9, delta = -0.158,
alpha = 0.599); the paper gives no beta, so it is 0 (never outside stagnation).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import TwoRateGate, check_probability, lagged, register


@register("stagnation")
@dataclass(frozen=True)
class StagnationGate(TwoRateGate):
    k: int = 9  # look-back horizon, steps
    delta: float = -0.158  # progress threshold on V*(s_t) - V*(s_{t-k})
    alpha: float = 0.599  # probability of taking over while stagnating
    beta: float = 0.0  # probability otherwise

    signals: ClassVar[tuple[str, ...]] = ("v_star",)
    shape_params: ClassVar[tuple[str, ...]] = ("k", "delta")

    def __post_init__(self) -> None:
        if self.k < 1:
            raise ValueError(f"{self.name}.k: expected a horizon of at least 1 step, got {self.k}")
        check_probability(f"{self.name}.alpha", self.alpha)
        check_probability(f"{self.name}.beta", self.beta)

    @property
    def window(self) -> int:
        return self.k

    def progress(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return sig["v_star"] - lagged(sig["v_star"], sig["t"], self.k)

    def condition(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return self.progress(sig) < self.delta

    @classmethod
    def default_grid(cls) -> dict[str, list]:
        return {"k": list(range(1, 21)), "delta": [round(-0.5 + 0.02 * i, 2) for i in range(36)]}
