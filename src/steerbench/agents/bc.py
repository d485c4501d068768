"""Behaviour cloning of the tanh-Gaussian policy, as one immutable pytree with a jitted update.

The learner of HG-DAgger, IWR and SIRIUS: maximise the (weighted) likelihood
of the labelled actions, -sum_i w_i log pi(a_i | s_i) / sum_i w_i, with the
same actor network and distribution as the SAC learner (:mod:`.networks`,
:mod:`.distributions`), so a policy can move between the two.  The weights
are how IWR and SIRIUS re-weight intervention samples; plain BC passes ones.

Three losses (``runs.bc.loss``), all on the same actor outputs (mean, log-std):

- ``likelihood``: the tanh-squashed Gaussian's, the SAC learner's own distribution;
- ``robomimic_gaussian``: robomimic's Gaussian head, a Gaussian on the action
  with mean tanh(mean) and a floor on its spread (what IWR and SIRIUS build on);
- ``squared_error``: the deterministic action tanh(mean) by (weighted) squared
  error, the experts' warm-start fit of the mean without its spread term.

These learners act with the mean, tanh(mean), whichever loss fit it.  Why three:
``docs/diagnosis.md``, sections 6 and 7.
"""

from __future__ import annotations

from dataclasses import dataclass

import jax
import jax.numpy as jnp
import optax
from flax import struct
from flax.training.train_state import TrainState

from .distributions import bounded_mean_gaussian_log_prob, sample_bounded_mean_gaussian, tanh_gaussian_log_prob
from .losses import weighted_nll, weighted_squared_error
from .networks import TanhGaussianActor
from .policy import TanhGaussianPolicy


@dataclass(frozen=True)
class BCConfig:
    hidden_dims: tuple[int, ...] = (256, 256, 256)  # as the SAC actor's (Table 4)
    lr: float = 3e-4
    batch_size: int = 256
    loss: str = "likelihood"  # one of LOSSES (above)

    def __post_init__(self) -> None:
        if self.loss not in LOSSES:
            raise ValueError(f"bc.loss: expected one of {list(LOSSES)}, got {self.loss!r}")
        if self.lr <= 0:
            raise ValueError(f"bc.lr: expected a positive learning rate, got {self.lr}")
        if self.batch_size < 1:
            raise ValueError(f"bc.batch_size: expected a positive integer, got {self.batch_size}")


# The log-density each likelihood loss maximises; squared_error has none: it fits the deterministic action.
LOG_PROBS = {"likelihood": tanh_gaussian_log_prob, "robomimic_gaussian": bounded_mean_gaussian_log_prob}
LOSSES = (*LOG_PROBS, "squared_error")


class BCAgent(TanhGaussianPolicy, struct.PyTreeNode):
    actor: TrainState
    rng: jax.Array
    loss: str = struct.field(pytree_node=False, default="likelihood")  # static: jit compiles one loss

    @classmethod
    def create(cls, seed: int, obs_dim: int, action_dim: int, config: BCConfig = BCConfig()) -> "BCAgent":
        init_key, rng = jax.random.split(jax.random.PRNGKey(seed))
        module = TanhGaussianActor(config.hidden_dims, action_dim)
        params = module.init(init_key, jnp.zeros((1, obs_dim)))["params"]
        actor = TrainState.create(apply_fn=module.apply, params=params, tx=optax.adam(config.lr))
        return cls(actor=actor, rng=rng, loss=config.loss)

    @jax.jit
    def sample_actions(self, observations):
        """Stochastic actions from the distribution the loss fits (the squashed Gaussian for ``likelihood`` and
        ``squared_error``, robomimic's for ``robomimic_gaussian``); the learners themselves act with the mean."""
        if self.loss != "robomimic_gaussian":
            return TanhGaussianPolicy.sample_actions(self, observations)
        rng, key = jax.random.split(self.rng)
        means, log_stds = self.actor.apply_fn({"params": self.actor.params}, observations)
        return sample_bounded_mean_gaussian(key, means, log_stds), self.replace(rng=rng)

    @jax.jit
    def update(self, batch):
        """One gradient step on ``batch`` (observations, actions and, optionally, weights)."""
        weights = batch.get("weights", jnp.ones(batch["actions"].shape[0]))

        def loss_fn(params):
            means, log_stds = self.actor.apply_fn({"params": params}, batch["observations"])
            deterministic = jnp.tanh(means)
            abs_error = jnp.mean(jnp.abs(deterministic - batch["actions"]))
            if self.loss == "squared_error":
                return weighted_squared_error(deterministic, batch["actions"], weights), abs_error
            log_probs = LOG_PROBS[self.loss](means, log_stds, batch["actions"])
            return weighted_nll(log_probs, weights), abs_error

        (loss, abs_error), grads = jax.value_and_grad(loss_fn, has_aux=True)(self.actor.params)
        name = "bc_squared_error" if self.loss == "squared_error" else "bc_nll"
        return self.replace(actor=self.actor.apply_gradients(grads=grads)), {name: loss, "bc_abs_error": abs_error}
