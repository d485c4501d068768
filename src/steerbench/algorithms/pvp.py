"""PVP: Proxy Value Propagation (Peng et al. 2023, "Learning from Active Human Involvement through
Proxy Value Propagation"), on the shared SAC core.

Reward-free.  Two buffers, as in the original:

- the *human* buffer B_h holds every takeover step with both actions, the
  human's a_h (executed) and the novice's a_n (what the learner proposed);
  it starts with the demos, whose actions count as human actions (they have
  no novice action, so only their +1 target applies);
- the *novice* buffer B_n holds the learner's own steps.

Critic loss per minibatch (half from each buffer, as the original samples
both equally):

    J = TD on the whole minibatch with reward 0
      + mean over the B_h half of (Q(s, a_h) - 1)^2 + [a_n known] (Q(s, a_n) + 1)^2

with weight 1 on each term (the original's balance).  As in the original
(``pvp_td3.py``, ``intervention_start_stop_td``, on by default), the TD term
is masked on the transition where a takeover starts (the first human step,
whose state the novice's last action led into): its weight is 0 there, and
the mean stays over the whole minibatch (``stop_td * Q`` against
``stop_td * target``).  ``intervention_start_stop_td: false`` applies TD
everywhere.  The TD targets are
gamma * Q'(s', a') clipped to the proxy range [-1, 1]: the reward-free
backup only propagates the proxy values to states the human never labelled.
The actor maximises Q as in SAC (the original uses TD3's deterministic actor;
here it is the shared SAC actor, with its entropy term).  The task reward is
never used.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import jax.numpy as jnp
import numpy as np
from flax import struct

from ..agents.sac import SACAgent, SACConfig
from ..data.replay import FIELDS
from ..runs.learner import Transition
from .base import LearnerSpec, SACLearner, register


@dataclass(frozen=True)
class PVPConfig:
    proxy_weight: float = 1.0  # weight of the proxy-value term beside the TD term (the original: 1)
    demos_as_human: bool = True  # the demos join the human buffer (their +1 target only)
    intervention_start_stop_td: bool = True  # no TD on a takeover's first transition (the original's default)

    def __post_init__(self) -> None:
        if self.proxy_weight <= 0:
            raise ValueError(f"pvp.proxy_weight: expected a positive weight, got {self.proxy_weight}")


class PVPAgent(SACAgent):
    proxy_weight: float = struct.field(pytree_node=False, default=1.0)

    def extra_critic_loss(self, params, extra):
        """Mean over the human rows of (Q(s,a_h) - 1)^2 + novice_mask (Q(s,a_n) + 1)^2, ensemble-averaged."""
        human_q = self.critic.apply_fn({"params": params}, extra["observations"], extra["human_actions"])
        novice_q = self.critic.apply_fn({"params": params}, extra["observations"], extra["novice_actions"])
        rows = extra["human_rows"]
        per_row = jnp.mean((human_q - 1.0) ** 2, axis=0) + extra["novice_mask"] * jnp.mean((novice_q + 1.0) ** 2, axis=0)
        return self.proxy_weight * jnp.sum(rows * per_row) / jnp.maximum(jnp.sum(rows), 1.0)

    def td_mask(self, extra):
        """0 on the takeover starts, 1 elsewhere (all 1 with ``intervention_start_stop_td: false``)."""
        return extra["td_mask"]


@register("pvp", label="PVP", colour="#56B4E9")
class PVP(SACLearner):
    Config = PVPConfig
    agent_class = PVPAgent

    def __init__(self, spec: LearnerSpec, config: PVPConfig):
        super().__init__(spec, config)
        self.agent = self.agent.replace(proxy_weight=config.proxy_weight)
        # B_n is self.replay; B_h is self.offline (the demos, if used, then every takeover step).
        # The novice's action of each B_h row, and whether it is known (not for the demos).
        capacity = len(self.offline.data["rewards"])
        self.novice_actions = np.zeros((capacity, spec.action_dim), np.float32)
        self.novice_known = np.zeros(capacity, np.float32)
        self.takeover_start = np.zeros(capacity, np.float32)  # 1 on the B_h rows where a takeover began
        if not config.demos_as_human:
            self.offline.size = self.offline.cursor = 0

    def learner_settings(self, sac: SACConfig) -> SACConfig:
        return replace(sac, target_clip=(-1.0, 1.0))  # the proxy values' range

    def offline_capacity(self) -> int:
        return self.spec.replay_capacity

    def demo_rewards(self, demos) -> np.ndarray:
        return np.zeros_like(demos.rewards)  # reward-free

    def reward(self, transition: Transition) -> float:
        return 0.0

    def route(self, transition: Transition) -> None:
        if transition.intervening:
            row = self.offline.cursor
            self.store(self.offline, transition)
            self.novice_actions[row] = transition.policy_action
            self.novice_known[row] = 1.0
            self.takeover_start[row] = float(transition.onset)
        else:
            self.store(self.replay, transition)

    def update(self, env_step: int) -> dict:
        if env_step < self.spec.start_training:
            return {}
        batch, extra = self.sample(self.sac.utd_ratio)
        self.agent, info = self.agent.update(batch, critic_extra=extra)
        return info

    def sample(self, minibatches: int) -> tuple[dict, dict]:
        """``minibatches`` minibatches, each half B_n rows then half B_h rows (all B_h while B_n is
        empty, all B_n while B_h is), and the proxy inputs aligned with them."""
        size = self.sac.batch_size
        half = size // 2 if len(self.replay) and len(self.offline) else (0 if not len(self.replay) else size)
        novice_rows = self.rng.integers(0, max(len(self.replay), 1), size=(minibatches, half))
        human_rows = self.rng.integers(0, max(len(self.offline), 1), size=(minibatches, size - half))
        batch = {name: np.concatenate([self.replay.data[name][novice_rows], self.offline.data[name][human_rows]],
                                      axis=1).reshape(minibatches * size, *self.replay.data[name].shape[1:])
                 for name in FIELDS}
        is_human = np.concatenate([np.zeros((minibatches, half)), np.ones((minibatches, size - half))], axis=1)
        novice = np.concatenate([np.zeros((minibatches, half, self.spec.action_dim), np.float32),
                                 self.novice_actions[human_rows]], axis=1)
        known = np.concatenate([np.zeros((minibatches, half)), self.novice_known[human_rows]], axis=1)
        starts = self.takeover_start[human_rows] if self.config.intervention_start_stop_td else np.zeros_like(
            self.takeover_start[human_rows])
        td_mask = np.concatenate([np.ones((minibatches, half)), 1.0 - starts], axis=1)
        flat = lambda x: x.reshape(minibatches * size, *x.shape[2:]).astype(np.float32)  # noqa: E731
        extra = {"observations": batch["observations"], "human_actions": batch["actions"],
                 "novice_actions": flat(novice), "novice_mask": flat(known), "human_rows": flat(is_human),
                 "td_mask": flat(td_mask)}
        return batch, extra

    def data_sizes(self) -> dict[str, int]:
        return {"novice": len(self.replay), "human": len(self.offline)}

    def state(self) -> dict:
        return {**super().state(), "novice_actions": self.novice_actions[: len(self.offline)],
                "novice_known": self.novice_known[: len(self.offline)],
                "takeover_start": self.takeover_start[: len(self.offline)]}

    def load_state(self, state: dict) -> None:
        super().load_state(state)
        n = len(state["novice_known"])
        self.novice_actions[:n], self.novice_known[:n] = state["novice_actions"], state["novice_known"]
        self.takeover_start[:n] = state["takeover_start"]
