"""HIL: human-in-the-loop off-policy RL (Luo et al. 2024b, HIL-SERL; the paper's Algorithm 1).

Every executed transition goes to the replay buffer, the human's included, so
the corrections reach the policy only through the critic (Bellman backups of
the rewards the corrections earn, then policy extraction).  As in HIL-SERL,
intervention transitions also join the demonstration buffer, the offline half
of every symmetric minibatch (``interventions_to_offline: true``), so that
they are sampled far more often than one row among the whole replay;
Algorithm 1 itself only appends them to D_pi (set it false for that).

``human_transitions_to_replay: false`` keeps the human's transitions out of the
replay buffer.  With the copy still on they reach the critic through the demo
half; with both false they reach it nowhere, as in STEER's routing.  That is
not HIL but a diagnostic switch: one change from the run without the copy
tells whether the corrections in the critic's data make it optimistic
(``docs/diagnosis.md``, section 5).
"""

from __future__ import annotations

from dataclasses import dataclass

from .base import SACLearner, Transition, register


@dataclass(frozen=True)
class HILConfig:
    interventions_to_offline: bool = True  # HIL-SERL: interventions also join the demo half of the batch
    human_transitions_to_replay: bool = True  # HIL-SERL and Algorithm 1; false only to diagnose (module docstring)


@register("hil", label="HIL", colour="#0072B2")
class HIL(SACLearner):
    Config = HILConfig
    required_config = ("interventions_to_offline", "human_transitions_to_replay")  # what `route` reads

    def offline_capacity(self) -> int:
        return self.spec.replay_capacity if self.config.interventions_to_offline else 0

    def route(self, transition: Transition) -> None:
        if transition.intervening:
            if self.config.interventions_to_offline:
                self.store(self.offline, transition)
            if not self.config.human_transitions_to_replay:
                return
        self.store(self.replay, transition)
