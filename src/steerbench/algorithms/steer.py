"""STEER: Supervised Takeovers for Efficient Exploration in RL (the paper's Section 5, Algorithm 2).

Routing: the learner's own transitions go to D_pi, the replay buffer the
critic learns on (with the demos, RLPD's symmetric sampling); each
intervention pair (s, a_h) goes to D_intervene.  As in Algorithm 2, the
executed human transitions are *not* added to D_pi by default
(``human_transitions_to_replay: false``): STEER uses them to steer the actor,
and the critic learns from what the policy itself did.  Setting it true also
gives the critic the human's transitions (as HIL does).

Loss (the one override of the SAC core): actor loss = SAC's policy loss on
D_pi + mean over a D_intervene minibatch of lambda_i * (-log pi(a_h | s)).
Pair i's weight starts at ``lambda_0`` when it is stored and is multiplied by
(1 - ``decay``) at every actor update after that, so after n updates it is
lambda_0 (1 - decay)^n.  Only each pair's birth (the number of actor updates
done when it arrived) is stored; weights are computed for the sampled rows
when a minibatch is drawn, never by touching every pair.

``decay`` is the paper's epsilon (Table 4): 5e-4 on Lift, 1e-4 on Can.  The
paper gives none for Square; config.yaml uses Can's 1e-4 there, since Square
is the longer-horizon task and its interventions stay useful for longer.
``steer_no_decay`` is the ablation with decay 0 (a constant weight).
"""

from __future__ import annotations

from dataclasses import dataclass

import jax.numpy as jnp
import numpy as np

from ..agents.distributions import tanh_gaussian_log_prob
from ..agents.sac import SACAgent
from .base import LearnerSpec, SACLearner, Transition, register


@dataclass(frozen=True)
class SteerConfig:
    lambda_0: float = 1.0  # initial weight of each intervention pair (Table 4)
    decay: float = 5e-4  # epsilon: per-actor-update decay of each pair's weight (Table 4: 5e-4 Lift, 1e-4 Can)
    human_transitions_to_replay: bool = False  # Algorithm 2: D_pi holds the policy's transitions only

    def __post_init__(self) -> None:
        if self.lambda_0 < 0:
            raise ValueError(f"steer.lambda_0: expected a weight >= 0, got {self.lambda_0}")
        if not 0.0 <= self.decay < 1.0:
            raise ValueError(f"steer.decay: expected epsilon in [0, 1), got {self.decay}")


def pair_weights(births: np.ndarray, actor_updates: int, lambda_0: float, decay: float) -> np.ndarray:
    """lambda_i = lambda_0 (1 - decay)^(actor updates since pair i was stored)."""
    return (lambda_0 * (1.0 - decay) ** (actor_updates - births)).astype(np.float32)


class SteerAgent(SACAgent):
    def extra_actor_loss(self, params, extra):
        """Mean over the intervention minibatch of lambda_i * (-log pi(a_h | s))."""
        means, log_stds = self.actor.apply_fn({"params": params}, extra["observations"])
        nll = -tanh_gaussian_log_prob(means, log_stds, extra["actions"])
        term = jnp.mean(extra["weights"] * nll)
        return term, {"steer_weight": jnp.mean(extra["weights"]), "steer_nll": jnp.mean(nll), "steer_loss": term,
                      "log_std_mean": jnp.mean(log_stds)}


class InterventionPairs:
    """D_intervene: (s, a_h) pairs and the actor-update count at which each was stored."""

    def __init__(self, obs_dim: int, action_dim: int, capacity: int):
        self.observations = np.zeros((capacity, obs_dim), np.float32)
        self.actions = np.zeros((capacity, action_dim), np.float32)
        self.births = np.zeros(capacity, np.int64)
        self.size = 0
        self.cursor = 0

    def __len__(self) -> int:
        return self.size

    def add(self, observation, action, birth: int) -> None:
        row = self.cursor
        self.observations[row], self.actions[row], self.births[row] = observation, action, birth
        self.cursor = (row + 1) % len(self.births)
        self.size = min(self.size + 1, len(self.births))

    def state(self) -> dict:
        n = self.size
        return {"observations": self.observations[:n], "actions": self.actions[:n], "births": self.births[:n],
                "cursor": self.cursor}

    def load_state(self, state: dict) -> None:
        n = len(state["births"])
        self.observations[:n], self.actions[:n], self.births[:n] = state["observations"], state["actions"], state["births"]
        self.size, self.cursor = n, int(state["cursor"])


@register("steer", label="STEER", colour="#D55E00")
@register("steer_no_decay", label="STEER w/o decay", colour="#E69F00", decay=0.0)
class Steer(SACLearner):
    Config = SteerConfig
    agent_class = SteerAgent

    def __init__(self, spec: LearnerSpec, config: SteerConfig):
        super().__init__(spec, config)
        self.interventions = InterventionPairs(spec.obs_dim, spec.action_dim, spec.replay_capacity)
        self.actor_updates = 0  # actor updates done so far (one per env step from start_training on)

    def route(self, transition: Transition) -> None:
        if transition.intervening:
            self.interventions.add(transition.observation, transition.executed_action, self.actor_updates)
            if not self.config.human_transitions_to_replay:
                return
        self.store(self.replay, transition)

    def actor_extra(self) -> dict:
        """A D_intervene minibatch with each pair's current weight (all zero while D_intervene is empty)."""
        batch_size = self.sac.batch_size
        if len(self.interventions) == 0:
            return {"observations": np.zeros((batch_size, self.spec.obs_dim), np.float32),
                    "actions": np.zeros((batch_size, self.spec.action_dim), np.float32),
                    "weights": np.zeros(batch_size, np.float32)}
        rows = self.rng.integers(0, len(self.interventions), size=batch_size)
        weights = pair_weights(self.interventions.births[rows], self.actor_updates, self.config.lambda_0,
                               self.config.decay)
        return {"observations": self.interventions.observations[rows],
                "actions": self.interventions.actions[rows], "weights": weights}

    def update(self, env_step: int) -> dict:
        info = super().update(env_step)
        if info:
            self.actor_updates += 1
        return info

    def data_sizes(self) -> dict[str, int]:
        return {**super().data_sizes(), "intervene": len(self.interventions)}

    def state(self) -> dict:
        return {**super().state(), "interventions": self.interventions.state(), "actor_updates": self.actor_updates}

    def load_state(self, state: dict) -> None:
        super().load_state(state)
        self.interventions.load_state(state["interventions"])
        self.actor_updates = int(state["actor_updates"])
