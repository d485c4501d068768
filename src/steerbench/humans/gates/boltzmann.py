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

from .base import ChoiceGate, register


@register("boltzmann")
@dataclass(frozen=True)
class BoltzmannGate(ChoiceGate):
    cost: float = 0.05  # value the expert's action must gain before taking over is worth it
    temperature: float = 0.02  # rationality: lower is sharper

    signals: ClassVar[tuple[str, ...]] = ("q_expert", "q_policy")
    shape_params: ClassVar[tuple[str, ...]] = ("cost",)
    rate_params: ClassVar[tuple[str, ...]] = ("temperature",)
    threshold_field: ClassVar[str] = "cost"
    noise_field: ClassVar[str] = "temperature"

    def score(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return sig["q_expert"] - sig["q_policy"]

    @staticmethod
    def link(z: np.ndarray) -> np.ndarray:
        return 1.0 / (1.0 + np.exp(-z))

    @classmethod
    def default_grid(cls) -> dict[str, list]:
        # Value gaps lie in [-1, 1]; thresholds up to 2 let likelihood say "rarely, whatever the gap".
        return {"cost": [round(0.02 * i, 2) for i in range(-5, 101)]}
