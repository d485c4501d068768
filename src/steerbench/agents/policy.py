"""Acting with a tanh-Gaussian actor: what the SAC and the behaviour-cloning learners share.

A mixin for agents (``flax.struct.PyTreeNode``) that have an ``actor``
TrainState of :class:`~.networks.TanhGaussianActor` and an ``rng`` key.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .distributions import sample_tanh_gaussian


class TanhGaussianPolicy:
    @jax.jit
    def sample_actions(self, observations):
        """Stochastic actions for exploration; returns the agent with its key advanced."""
        rng, key = jax.random.split(self.rng)
        means, log_stds = self.actor.apply_fn({"params": self.actor.params}, observations)
        actions, _ = sample_tanh_gaussian(key, means, log_stds)
        return actions, self.replace(rng=rng)

    @jax.jit
    def eval_actions(self, observations):
        """The deterministic policy: tanh of the Gaussian's mean."""
        means, _ = self.actor.apply_fn({"params": self.actor.params}, observations)
        return jnp.tanh(means)
