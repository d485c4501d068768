"""What every gating model g is, and the registry of them by name.

A gate decides *when* a simulated human takes over.  It is a frozen dataclass
of its parameters with two pure functions of a history of signals
(:mod:`steerbench.humans.signals`), each vectorised over steps:

- ``condition(sig)``: the deterministic rule (e.g. "progress over k steps is
  below delta"), the part that fitting chooses by F1 of predicting onsets;
- ``probability(sig)``: g, the probability of taking over at each step, which
  adds the rates (alpha/beta, a flip probability, a temperature) that fitting
  calibrates by maximum likelihood.

``sig`` maps signal names to arrays over steps, plus ``t`` (the step within
its episode), so that a window never reaches into the previous episode: at
step t a k-step look-back uses ``s_{max(t - k, 0)}``.  Arrays may hold one
episode or many concatenated; the training loop passes the current episode's
history and reads the last entry.  Randomness lives in the caller
(:class:`steerbench.humans.simulated.SimulatedHuman` draws against g with its
seeded generator), so gates stay pure.

What a run hands a gate is less than what fitting does, so a gate declares it:

- ``signals``: the names it reads (of :data:`steerbench.humans.signals.SIGNALS`);
  fitting passes all of them, a run computes only these, every step;
- ``window``: how many steps back it reads (``lagged(..., k)`` needs k); a run
  keeps ``window`` + 1 steps of history, fitting whole episodes.

A test runs every registered gate both ways and compares g
(``tests/test_takeovers.py``).  What fitting sets is declared too:
``shape_params`` with ``default_grid`` (chosen by the F1 of ``condition``),
``rate_params`` with ``calibrated`` (by likelihood); a gate with neither is
kept as it is, with its defaults (the fit's log says so).  ``TwoRateGate`` and ``ChoiceGate`` below
implement both for the common shapes.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import ClassVar

import numpy as np
from scipy.special import ndtr

from ...config import registry_name

GATES: dict[str, type["Gate"]] = {}


def register(name: str):
    """Class decorator: file the gate under its name (docs/architecture.md, "Names")."""
    registry_name("gate", name)

    def add(cls):
        if name in GATES:
            raise ValueError(f"gate {name!r} registered twice")
        cls.name = name
        GATES[name] = cls
        return cls

    return add


def lagged(values: np.ndarray, t: np.ndarray, k: int) -> np.ndarray:
    """values[i - min(k, t_i)]: the value k steps back, or at the episode's start if it is nearer."""
    index = np.arange(len(values)) - np.minimum(k, np.asarray(t))
    return np.asarray(values)[index]


def bernoulli_rate(onsets: np.ndarray, where: np.ndarray, floor: float = 1e-6) -> float:
    """Maximum-likelihood rate of onsets among the steps in ``where`` (clamped away from 0 and 1)."""
    count = int(where.sum())
    if count == 0:
        return floor
    return float(np.clip(onsets[where].mean(), floor, 1 - floor))


def best_by_likelihood(probabilities: list[np.ndarray], onsets: np.ndarray) -> int:
    """Index of the candidate probability vector with the highest Bernoulli log-likelihood of ``onsets``."""
    scores = []
    for p in probabilities:
        p = np.clip(np.nan_to_num(p, nan=1e-6), 1e-6, 1 - 1e-6)
        scores.append(float(np.sum(np.where(onsets, np.log(p), np.log1p(-p)))))
    return int(np.argmax(scores))


def normal_cdf(x: np.ndarray) -> np.ndarray:
    return ndtr(np.asarray(x, dtype=float))


@dataclass(frozen=True)
class Gate:
    """Base of the gating models; subclasses set the class attributes and the two rules."""

    name: ClassVar[str]
    signals: ClassVar[tuple[str, ...]] = ()  # the signals it reads
    shape_params: ClassVar[tuple[str, ...]] = ()  # chosen by F1 of the condition
    rate_params: ClassVar[tuple[str, ...]] = ()  # calibrated by likelihood
    corrective_policy: ClassVar[str] = "pi_h"  # the bundle policy that acts during its takeovers
    fitted_as: ClassVar[str | None] = None  # another gate whose fit gives this one's timing (then not fitted itself)

    @property
    def window(self) -> int:
        """Steps of history the gate looks back (0: Markovian)."""
        return 0

    def condition(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        raise NotImplementedError

    def probability(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        raise NotImplementedError

    # -- fitting ---------------------------------------------------------------

    @classmethod
    def default_grid(cls) -> dict[str, list]:
        """Candidate values of each shape parameter (config: humans.fit.grids.<name>)."""
        return {}

    def calibrated(self, sig: dict[str, np.ndarray], onsets: np.ndarray, candidates: np.ndarray,
                   grid: dict[str, list] | None = None) -> "Gate":
        """This gate with its rate parameters fitted to the onsets (at the decision steps ``candidates``).

        ``grid`` is the fit's grid of shape parameters (config ``humans.fit.grids``), for the gates
        that calibrate a threshold together with their noise.
        """
        return self

    def params(self) -> dict:
        return dataclasses.asdict(self)

    def replace(self, **changes) -> "Gate":
        return dataclasses.replace(self, **changes)


@dataclass(frozen=True)
class TwoRateGate(Gate):
    """A thresholded rule that fires with probability alpha while it holds and beta otherwise."""

    rate_params: ClassVar[tuple[str, ...]] = ("alpha", "beta")

    def probability(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return np.where(self.condition(sig), self.alpha, self.beta)

    def calibrated(self, sig, onsets, candidates, grid=None) -> "Gate":
        holds = self.condition(sig)
        return self.replace(
            alpha=bernoulli_rate(onsets, candidates & holds), beta=bernoulli_rate(onsets, candidates & ~holds)
        )


def check_probability(where: str, value: float) -> None:
    if not 0.0 <= value <= 1.0:
        raise ValueError(f"{where}: expected a probability in [0, 1], got {value}")


def check_positive(where: str, value: float) -> None:
    if not value > 0:
        raise ValueError(f"{where}: expected a positive number, got {value}")


@dataclass(frozen=True)
class ChoiceGate(Gate):
    """A choice model: g = link((score - threshold) / noise), a soft version of the rule score > threshold.

    Subclasses name their two fields (``threshold_field``, ``noise_field``),
    give the ``score`` and the ``link`` (logistic, normal CDF), and the grid of
    noise levels.  Threshold and noise are calibrated together by likelihood:
    the F1-best threshold of the rule alone may be "always", which no noise
    level could calibrate.
    """

    threshold_field: ClassVar[str]
    noise_field: ClassVar[str]
    noise_grid: ClassVar[tuple[float, ...]] = tuple(float(x) for x in np.geomspace(1e-3, 2.0, 28))

    def __post_init__(self) -> None:
        check_positive(f"{self.name}.{self.noise_field}", getattr(self, self.noise_field))

    def score(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        raise NotImplementedError

    @staticmethod
    def link(z: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def condition(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        return np.nan_to_num(self.score(sig), nan=-np.inf) > getattr(self, self.threshold_field)

    def probability(self, sig: dict[str, np.ndarray]) -> np.ndarray:
        z = (self.score(sig) - getattr(self, self.threshold_field)) / getattr(self, self.noise_field)
        return self.link(np.clip(np.nan_to_num(z, nan=-50.0), -50.0, 50.0))

    def calibrated(self, sig, onsets, candidates, grid=None) -> "ChoiceGate":
        sub = {name: value[candidates] for name, value in sig.items()}
        thresholds = (grid or self.default_grid())[self.threshold_field]
        options = [
            self.replace(**{self.threshold_field: threshold, self.noise_field: noise})
            for threshold in thresholds
            for noise in self.noise_grid
        ]
        return options[best_by_likelihood([g.probability(sub) for g in options], onsets[candidates])]
