"""HG-DAgger (Kelly et al. 2019, "Michael et al." in the paper): behaviour cloning on human-gated corrections.

The learner is a Gaussian policy fitted by maximum likelihood (``agents/bc.py``,
the same tanh-Gaussian actor as SAC's) to the demos plus every state the human
labelled: each intervening step's (s, a_h) joins the data, all with weight 1,
and the policy is refitted continually as the data grow (``updates_per_step``
gradient steps per env step) instead of in rounds.  The learner's own
transitions are not used: HG-DAgger treats the human as the optimal expert.
``hg_dagger_no_offline`` (the paper's Appendix A) starts without the demos, so
it learns only from interventions.
"""

from __future__ import annotations

from dataclasses import dataclass

from .base import INTERVENTION, BCLearner, Transition, register


@dataclass(frozen=True)
class HGDaggerConfig:
    with_demos: bool = True  # the demos are part of the data from the start
    updates_per_step: int = 1  # behaviour-cloning gradient steps per env step

    def __post_init__(self) -> None:
        if self.updates_per_step < 1:
            raise ValueError(f"hg_dagger.updates_per_step: expected a positive integer, got {self.updates_per_step}")


@register("hg_dagger", label="HG-DAgger", colour="#009E73")
@register("hg_dagger_no_offline", label="HG-DAgger (no offline)", colour="#7FC9B3", with_demos=False)
class HGDagger(BCLearner):
    Config = HGDaggerConfig

    def route(self, transition: Transition) -> None:
        if transition.intervening:
            self.data.add(transition.observation, transition.executed_action, INTERVENTION)
