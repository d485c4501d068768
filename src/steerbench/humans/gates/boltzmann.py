"""Boltzmann-rational takeover (after Bajcsy et al. 2018): choose between the two actions softly.

The human compares the expert's action with the learner's and takes over
with the Boltzmann (logit) choice probability of preferring the expert's,
less a cost c of the effort of taking over:

    g = sigmoid((Q*(s, pi*(s)) - Q*(s, a_pi) - c) / temperature)

Markovian.  Table 1's rule columns use the F1-best cost of the rule "gap >
cost"; the simulated gate takes cost and temperature jointly by likelihood.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .base import Gate, best_by_likelihood, check_positive, register


@register("boltzmann")
@dataclass(frozen=True)
class BoltzmannGate(Gate):
    cost: float = 0.05  # value the expert's action must gain before taking over is worth it
    temperature: float = 0.02  # rationality: lower is sharper

    signals: ClassVar[tuple[str, ...]] = ("q_expert", "q_policy")
    shape_params: ClassVar[tuple[str, ...]] = ("cost",)
    rate_params: ClassVar[tuple[str, ...]] = ("temperature",)
    temperatures: ClassVar[tuple[float, ...]] = tuple(float(x) for x in np.geomspace(1e-3, 1.0, 25))

    def __post_init__(self) -> None:
        check_positive(f"{self.name}.temperature", self.temperature)

    def gap(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return sig["q_expert"] - sig["q_policy"]

    def condition(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return np.nan_to_num(self.gap(sig), nan=-np.inf) > self.cost

    def probability(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        z = np.nan_to_num((self.gap(sig) - self.cost) / self.temperature, nan=-50.0)
        return 1.0 / (1.0 + np.exp(-np.clip(z, -50.0, 50.0)))

    def calibrated(self, sig, onsets, candidates):
        # A choice model: its threshold and its noise are fitted together by likelihood (the
        # F1-best threshold of the rule alone may be "always", which no noise level can calibrate).
        sub = {name: value[candidates] for name, value in sig.items()}
        options = [
            self.replace(**{"cost": x, "temperature": y}) for x in self.default_grid()["cost"] for y in self.temperatures
        ]
        return options[best_by_likelihood([g.probability(sub) for g in options], onsets[candidates])]

    @classmethod
    def default_grid(cls) -> dict[str, list]:
        return {"cost": [round(0.01 * i, 2) for i in range(-10, 51)]}
