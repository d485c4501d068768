"""The tanh-squashed Gaussian policy distribution, shared by the SAC and the behaviour-cloning learners."""

from __future__ import annotations

import jax
import jax.numpy as jnp


def gaussian_log_prob(pre_tanh, means, log_stds):
    """Per-dimension log N(pre_tanh; mean, exp(log_std))."""
    return -0.5 * (((pre_tanh - means) / jnp.exp(log_stds)) ** 2 + 2 * log_stds + jnp.log(2 * jnp.pi))


def sample_tanh_gaussian(key, means, log_stds):
    """Reparameterised sample of tanh(N(mean, std)) and its log-probability."""
    pre_tanh = means + jnp.exp(log_stds) * jax.random.normal(key, means.shape)
    actions = jnp.tanh(pre_tanh)
    # log|d tanh(u)/du| = 2 (log 2 - u - softplus(-2u)), numerically stable
    log_det = 2.0 * (jnp.log(2.0) - pre_tanh - jax.nn.softplus(-2.0 * pre_tanh))
    return actions, jnp.sum(gaussian_log_prob(pre_tanh, means, log_stds) - log_det, axis=-1)


def tanh_gaussian_log_prob(means, log_stds, actions, bound: float = 0.999):
    """log pi(a|s) of given actions (clipped inside (-1, 1), where tanh^-1 is finite)."""
    actions = jnp.clip(actions, -bound, bound)
    pre_tanh = jnp.arctanh(actions)
    return jnp.sum(gaussian_log_prob(pre_tanh, means, log_stds) - jnp.log1p(-actions**2), axis=-1)
