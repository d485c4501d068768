"""The networks of the SAC/RLPD learner and of the behaviour-cloning learner (Flax modules).

- :class:`MLP`: ReLU layers, optionally with LayerNorm (RLPD's critics);
- :class:`CriticEnsemble`: ``num_qs`` critics in one vectorised call, output (num_qs, batch);
- :class:`TanhGaussianActor`: the Gaussian head (means, log-stds clipped to
  [LOG_STD_MIN, LOG_STD_MAX]) that :mod:`.distributions` squashes with tanh;
- :class:`Temperature`: SAC's learned entropy coefficient.
"""

from __future__ import annotations

import math
from typing import Sequence

import flax.linen as nn
import jax.numpy as jnp

LOG_STD_MIN, LOG_STD_MAX = -20.0, 2.0


class MLP(nn.Module):
    hidden_dims: Sequence[int]
    layer_norm: bool = False

    @nn.compact
    def __call__(self, x):
        for width in self.hidden_dims:
            x = nn.Dense(width, kernel_init=nn.initializers.xavier_uniform())(x)
            if self.layer_norm:
                x = nn.LayerNorm()(x)
            x = nn.relu(x)
        return x


class Critic(nn.Module):
    hidden_dims: Sequence[int]
    layer_norm: bool

    @nn.compact
    def __call__(self, observations, actions):
        x = MLP(self.hidden_dims, self.layer_norm)(jnp.concatenate([observations, actions], axis=-1))
        return nn.Dense(1, kernel_init=nn.initializers.xavier_uniform())(x).squeeze(-1)


class CriticEnsemble(nn.Module):
    """``num_qs`` independent critics evaluated in one vectorised call: output (num_qs, batch)."""

    hidden_dims: Sequence[int]
    layer_norm: bool
    num_qs: int

    @nn.compact
    def __call__(self, observations, actions):
        ensemble = nn.vmap(
            Critic,
            variable_axes={"params": 0},
            split_rngs={"params": True},
            in_axes=None,
            out_axes=0,
            axis_size=self.num_qs,
        )
        return ensemble(self.hidden_dims, self.layer_norm)(observations, actions)


class TanhGaussianActor(nn.Module):
    hidden_dims: Sequence[int]
    action_dim: int
    log_std_max: float = LOG_STD_MAX  # a lower cap bounds the exploration noise (sac.log_std_max)

    @nn.compact
    def __call__(self, observations):
        x = MLP(self.hidden_dims)(observations)
        means = nn.Dense(self.action_dim, kernel_init=nn.initializers.xavier_uniform())(x)
        log_stds = nn.Dense(self.action_dim, kernel_init=nn.initializers.xavier_uniform())(x)
        return means, jnp.clip(log_stds, LOG_STD_MIN, self.log_std_max)


class Temperature(nn.Module):
    init_value: float

    @nn.compact
    def __call__(self):
        log_temp = self.param("log_temp", lambda _: jnp.asarray(math.log(self.init_value), jnp.float32))
        return jnp.exp(log_temp)
