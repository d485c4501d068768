"""The random gate: take over at a constant rate, blind to the robot (Table 1's baseline).

Its rate is calibrated to the data: the fraction of decision steps at which a
takeover began.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import Gate, bernoulli_rate, check_probability, register


@register("random")
@dataclass(frozen=True)
class RandomGate(Gate):
    rate: float = 0.02  # probability of taking over at any step

    rate_params: ClassVar[tuple[str, ...]] = ("rate",)

    def __post_init__(self) -> None:
        check_probability(f"{self.name}.rate", self.rate)

    def condition(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return np.ones(len(sig["t"]), dtype=bool)

    def probability(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return np.full(len(sig["t"]), self.rate)

    def calibrated(self, sig, onsets, candidates, grid=None) -> "RandomGate":
        return self.replace(rate=bernoulli_rate(onsets, candidates))
