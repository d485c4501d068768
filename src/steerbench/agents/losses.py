"""Pure loss pieces of the learners, each unit-tested on tiny inputs (tests/test_sac.py)."""

from __future__ import annotations

import jax
import jax.numpy as jnp

from .distributions import tanh_gaussian_log_prob


def td_target(rewards, masks, next_qs, next_log_probs, temperature, discount, backup_entropy, clip=None):
    """r + gamma * mask * (min over the chosen members of Q'(s', a') - [alpha log pi(a'|s')]), clipped to ``clip``.

    ``next_qs`` is (members, batch), already restricted to the random subset.
    """
    next_q = jnp.min(next_qs, axis=0)
    if backup_entropy:
        next_q = next_q - temperature * next_log_probs
    targets = rewards + discount * masks * next_q
    if clip is not None:
        targets = jnp.clip(targets, clip[0], clip[1])
    return targets


def critic_loss(predicted_qs, targets, td_mask=None):
    """Mean squared TD error, averaged over the ensemble: (members, batch) vs (batch,).

    ``td_mask`` (batch,) zeroes the TD error of some rows; the mean stays over
    every row (PVP's original masks this way, ``stop_td * Q`` against ``stop_td * target``).
    """
    errors = (predicted_qs - targets[None, :]) ** 2
    if td_mask is not None:
        errors = errors * td_mask[None, :]
    return jnp.mean(errors)


def actor_loss(log_probs, qs, temperature):
    """E[alpha log pi(a|s) - mean over the ensemble of Q(s, a)]."""
    return jnp.mean(temperature * log_probs - jnp.mean(qs, axis=0))


def bc_loss(policy_actions, demo_actions):
    """Mean squared error between the policy's deterministic actions and the demos' (clipped to [-1, 1])."""
    return jnp.mean((policy_actions - jnp.clip(demo_actions, -1.0, 1.0)) ** 2)


def weighted_squared_error(policy_actions, actions, weights):
    """:func:`bc_loss` with rows weighted: the weighted mean over rows of each row's mean squared error."""
    per_row = jnp.mean((policy_actions - jnp.clip(actions, -1.0, 1.0)) ** 2, axis=-1)
    return jnp.sum(weights * per_row) / jnp.maximum(jnp.sum(weights), 1e-8)


def spread_nll(means, log_stds, demo_actions):
    """Negative log-likelihood of the demo actions per action dimension, with the policy's mean held fixed.

    Its gradient reaches the log-std only: it fits the policy's spread to the demos' spread around the mean.
    """
    return -jnp.mean(tanh_gaussian_log_prob(jax.lax.stop_gradient(means), log_stds, demo_actions)) / means.shape[-1]


def bc_weight_at(step, weight: float, decay_steps: int):
    """The behaviour-cloning weight after ``step`` actor updates: linear decay to 0 over ``decay_steps``."""
    if decay_steps == 0:
        return jnp.asarray(weight, jnp.float32)
    return weight * jnp.clip(1.0 - step / decay_steps, 0.0, 1.0)


def temperature_loss(temperature, entropy, target_entropy):
    """alpha * (H - H_target): the gradient lowers alpha when entropy exceeds its target."""
    return temperature * (entropy - target_entropy)


def weighted_nll(log_probs, weights):
    """Weighted mean of -log pi(a|s): behaviour cloning of a Gaussian policy, rows weighted (0 ignores a row)."""
    return -jnp.sum(weights * log_probs) / jnp.maximum(jnp.sum(weights), 1e-8)
