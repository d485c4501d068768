"""IWR: Intervention-Weighted Regression (Mandlekar et al. 2020, "Human-in-the-Loop Imitation Learning
using Remote Teleoperation").

Behaviour cloning on all the data: the demos, the learner's own executed
steps and the human's corrections.  The intervention samples are re-weighted
so that they carry a fixed share of the sampling mass, ``intervention_share``
(the original: one half), and the rest (demos and robot steps) share the other
half in proportion to their counts.  The original retrains on the growing
dataset after each round of collection; here the policy is refitted
continually, ``updates_per_step`` likelihood steps per env step on
minibatches drawn with those weights, so it always fits the current dataset.
The learner acts with its policy's mean.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..runs.learner import Transition
from .base import DEMO, INTERVENTION, ROBOT, BCLearner, register


@dataclass(frozen=True)
class IWRConfig:
    intervention_share: float = 0.5  # share of every minibatch's sampling mass on intervention samples
    updates_per_step: int = 1  # behaviour-cloning gradient steps per env step
    with_demos: bool = True

    def __post_init__(self) -> None:
        if not 0.0 < self.intervention_share < 1.0:
            raise ValueError(f"iwr.intervention_share: expected a share in (0, 1), got {self.intervention_share}")
        if self.updates_per_step < 1:
            raise ValueError(f"iwr.updates_per_step: expected a positive integer, got {self.updates_per_step}")


def class_masses(intervention_share: float, counts: dict[int, int], others=(DEMO, ROBOT)) -> dict[int, float]:
    """``intervention_share`` on the intervention class; the rest over ``others`` by their counts."""
    rest = sum(counts.get(label, 0) for label in others)
    masses = {label: (1.0 - intervention_share) * counts.get(label, 0) / rest for label in others} if rest else {}
    masses[INTERVENTION] = intervention_share
    return masses


@register("iwr")
class IWR(BCLearner):
    Config = IWRConfig

    def route(self, transition: Transition) -> None:
        label = INTERVENTION if transition.intervening else ROBOT
        self.data.add(transition.observation, transition.executed_action, label)

    def minibatch(self) -> dict:
        masses = class_masses(self.config.intervention_share, self.data.counts())
        return self.data.sample_by_class(self.rng, self.spec.bc.batch_size, masses)
