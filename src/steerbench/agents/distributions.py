"""The tanh-squashed Gaussian policy distribution, shared by the SAC and the behaviour-cloning learners.

The behaviour-cloning learners may instead read the same actor outputs as
robomimic's Gaussian head does (:func:`bounded_mean_gaussian_log_prob`).
"""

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


ROBOMIMIC_MIN_STD = 0.01  # robomimic's BC config: algo.gaussian.min_std


def bounded_mean_gaussian_log_prob(means, log_stds, actions, min_std: float = ROBOMIMIC_MIN_STD):
    """log N(a; tanh(mean), max(std, min_std)), summed over the action: robomimic's Gaussian head.

    robomimic's ``GaussianActorNetwork`` (``use_tanh=False``, its default) bounds the mean with tanh and
    puts the Gaussian on the action itself, so an action at the bound (+-1) costs a finite squared
    distance; the tanh-squashed likelihood (:func:`tanh_gaussian_log_prob`) clips it to 0.999 and pays
    tanh^-1 and the Jacobian's log there instead.  The deterministic action, tanh(mean), is the same.

    The spread's floor is a clamp, as robomimic's is (``torch.clamp(scale, min_std, 7.5)``, so no
    gradient below it either).  robomimic's spread comes from a softplus scaled to its initial std; ours
    is the shared actor's exp(log_std), log_std in [-20, 2] (std at most 7.39).
    """
    log_stds = jnp.maximum(log_stds, jnp.log(min_std))
    return jnp.sum(gaussian_log_prob(jnp.clip(actions, -1.0, 1.0), jnp.tanh(means), log_stds), axis=-1)


def sample_bounded_mean_gaussian(key, means, log_stds, min_std: float = ROBOMIMIC_MIN_STD):
    """A sample of N(tanh(mean), max(std, min_std)), the distribution above, clipped to the action bounds
    (where the environment would clip it)."""
    stds = jnp.maximum(jnp.exp(log_stds), min_std)
    return jnp.clip(jnp.tanh(means) + stds * jax.random.normal(key, means.shape), -1.0, 1.0)
