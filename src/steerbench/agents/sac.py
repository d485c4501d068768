"""SAC with RLPD's choices (Ball et al. 2023), as one immutable pytree with a jitted update.

- critic: an ensemble of ``num_qs`` MLPs with LayerNorm; the TD target takes the
  minimum over ``num_min_qs`` members drawn *without replacement* per update;
- actor: tanh-squashed Gaussian; temperature learned toward ``-|A| / 2``;
- ``backup_entropy`` (the entropy bonus inside the TD target) is an option, off
  for sparse 0/1 rewards as in RLPD's sparse-task settings, so that the true
  Q lies in [0, 1];
- one ``update(batch)`` call does all ``utd_ratio`` critic steps (``lax.scan``
  over the minibatches, compiled once) and then one actor and temperature step
  on the last minibatch.

The networks are in :mod:`.networks`, the tanh-Gaussian in
:mod:`.distributions` (shared with the behaviour-cloning learner,
:mod:`.bc`), and the pure loss pieces in :mod:`.losses`.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import partial

import jax
import jax.numpy as jnp
import optax
from flax import struct
from flax.training.train_state import TrainState

from .distributions import sample_tanh_gaussian
from .losses import actor_loss, bc_loss, bc_weight_at, critic_loss, spread_nll, td_target, temperature_loss
from .networks import LOG_STD_MAX, LOG_STD_MIN, CriticEnsemble, TanhGaussianActor, Temperature
from .policy import TanhGaussianPolicy

BC_ROWS = ("demos", "batch")  # sac.bc_rows: the rows of the actor's minibatch that the BC term covers


@dataclass(frozen=True)
class SACConfig:
    """Defaults are the paper's Table 4 and RLPD's."""

    hidden_dims: tuple[int, ...] = (256, 256, 256)
    actor_hidden_dims: tuple[int, ...] | None = None  # the actor's own widths; None: hidden_dims (actor and critics alike)
    actor_lr: float = 3e-4
    critic_lr: float = 3e-4
    temperature_lr: float = 3e-4
    discount: float = 0.99
    tau: float = 0.005
    batch_size: int = 256
    utd_ratio: int = 5
    num_qs: int = 10
    num_min_qs: int = 2
    critic_layer_norm: bool = True
    init_temperature: float = 1.0
    target_entropy: float | None = None  # None: -action_dim / 2
    backup_entropy: bool = False
    # TD targets are clipped to this range.  For the sparse 0/1 reward that
    # ends the episode (and no entropy backup) every true Q lies in [0, 1]; a
    # critic bootstrapping from itself can otherwise drift below or above it
    # (docs/expert_training_log.md: -0.7 and +1.9).  None: no clipping.
    target_clip: tuple[float, ...] | None = (0.0, 1.0)
    # A behaviour-cloning term on the demo half of the actor's minibatch:
    # actor loss + w_n * squared error of tanh(mean) to the demo actions, with
    # w_n = bc_weight * max(0, 1 - n / bc_decay_steps), n the actor's step counter
    # (warm-start BC steps included; bc_decay_steps 0: constant).  0 is RLPD (no such term).
    bc_weight: float = 0.0
    bc_decay_steps: int = 0
    # With that term, also fit the log-std on the demo half to the demos' spread around the policy's mean (the
    # warm start's likelihood with the mean held fixed, at the same weight w_n / |A|).  Without it nothing ties
    # the exploration noise to the demos: on Square the fresh Adam state turned the small entropy gradient into
    # a pre-tanh std of 0.4-1.3, and the sampled policy failed every episode the deterministic one half won
    # (docs/expert_recipes.md, R3).
    bc_spread: bool = False
    # The cap of the policy's pre-tanh log-std (RLPD's: 2).  A lower one bounds the exploration noise on every
    # state, the policy's own included, where nothing else ties it to the demos (docs/expert_recipes.md, R5).
    log_std_max: float = LOG_STD_MAX
    # Which rows of the actor's minibatch the BC term covers: "demos" (the demo half, toward the demos' actions)
    # or "batch" (every row: the online half toward the actions executed then, TD3+BC's form on the mixed
    # batch).  On its own states the actor is otherwise free to climb the critic toward actions the critic never
    # saw; on Square it did, and the critic's extrapolated values lifted every state's (docs/expert_recipes.md, R9).
    bc_rows: str = "demos"

    def __post_init__(self) -> None:
        if self.target_clip is not None and (
            len(self.target_clip) != 2 or not self.target_clip[0] < self.target_clip[1]
        ):
            raise ValueError(f"sac.target_clip: expected [low, high] with low < high, or null; got {list(self.target_clip)}")
        if self.bc_weight < 0 or self.bc_decay_steps < 0:
            raise ValueError("sac.bc_weight and sac.bc_decay_steps must be non-negative")
        if not LOG_STD_MIN < self.log_std_max <= LOG_STD_MAX:
            raise ValueError(f"sac.log_std_max: expected a number in ({LOG_STD_MIN}, {LOG_STD_MAX}], got {self.log_std_max}")
        if self.bc_rows not in BC_ROWS:
            raise ValueError(f"sac.bc_rows: expected one of {list(BC_ROWS)}, got {self.bc_rows!r}")
        if not 1 <= self.num_min_qs <= self.num_qs:
            raise ValueError(f"sac.num_min_qs: expected 1..num_qs ({self.num_qs}), got {self.num_min_qs}")
        if self.utd_ratio < 1 or self.batch_size < 2:
            raise ValueError("sac.utd_ratio must be >= 1 and sac.batch_size >= 2")
        for name in ("hidden_dims", "actor_hidden_dims"):
            widths = getattr(self, name)
            if widths is not None and (len(widths) == 0 or any(width < 1 for width in widths)):
                raise ValueError(f"sac.{name}: expected a non-empty list of positive widths, got {list(widths)}")

    @property
    def actor_widths(self) -> tuple[int, ...]:
        """The actor's MLP widths: ``actor_hidden_dims``, or ``hidden_dims`` when that is None."""
        return self.actor_hidden_dims if self.actor_hidden_dims is not None else self.hidden_dims


# -- networks -------------------------------------------------------------------


# -- the agent --------------------------------------------------------------------


class SACAgent(TanhGaussianPolicy, struct.PyTreeNode):
    actor: TrainState
    critic: TrainState
    target_critic_params: dict
    temperature: TrainState
    rng: jax.Array
    config: SACConfig = struct.field(pytree_node=False)
    target_entropy: float = struct.field(pytree_node=False)

    @classmethod
    def create(cls, seed: int, obs_dim: int, action_dim: int, config: SACConfig = SACConfig()) -> "SACAgent":
        rng = jax.random.PRNGKey(seed)
        rng, actor_key, critic_key, temp_key = jax.random.split(rng, 4)
        observations = jnp.zeros((1, obs_dim))
        actions = jnp.zeros((1, action_dim))
        actor_def = TanhGaussianActor(config.actor_widths, action_dim, config.log_std_max)
        critic_def = CriticEnsemble(config.hidden_dims, config.critic_layer_norm, config.num_qs)
        temp_def = Temperature(config.init_temperature)
        actor = TrainState.create(
            apply_fn=actor_def.apply,
            params=actor_def.init(actor_key, observations)["params"],
            tx=optax.adam(config.actor_lr),
        )
        critic_params = critic_def.init(critic_key, observations, actions)["params"]
        critic = TrainState.create(apply_fn=critic_def.apply, params=critic_params, tx=optax.adam(config.critic_lr))
        temperature = TrainState.create(
            apply_fn=temp_def.apply, params=temp_def.init(temp_key)["params"], tx=optax.adam(config.temperature_lr)
        )
        target_entropy = config.target_entropy if config.target_entropy is not None else -action_dim / 2
        # Strongly typed step counters: a Python 0 here would make the first
        # update's inputs differ in type from every later one, and jit would
        # compile the update twice more (seconds each at the paper's size).
        actor, critic, temperature = (
            state.replace(step=jnp.zeros((), jnp.int32)) for state in (actor, critic, temperature)
        )
        return cls(
            actor=actor,
            critic=critic,
            target_critic_params=critic_params,
            temperature=temperature,
            rng=rng,
            config=config,
            target_entropy=float(target_entropy),
        )

    # -- acting (sample_actions, eval_actions: policy.TanhGaussianPolicy) ---------

    @jax.jit
    def q_values(self, observations, actions):
        """(num_qs, batch) critic values."""
        return self.critic.apply_fn({"params": self.critic.params}, observations, actions)

    # -- learning -------------------------------------------------------------

    def next_actions(self, key, next_observations):
        """a' ~ pi(.|s') and log pi(a'|s') for the TD target."""
        means, log_stds = self.actor.apply_fn({"params": self.actor.params}, next_observations)
        return sample_tanh_gaussian(key, means, log_stds)

    def extra_critic_loss(self, params, extra):
        """A term an algorithm adds to the critic loss, on its own ``extra`` minibatch; none in SAC/RLPD.

        The critic-side override point (PVP's proxy values, :mod:`steerbench.algorithms.pvp`);
        ``extra`` arrives one minibatch at a time, like the TD batch.
        """
        return jnp.zeros(())

    def td_mask(self, extra):
        """Per-row weights of the TD term (None: every row counts); PVP masks its takeover starts."""
        return None

    def _critic_step(self, batch, next_actions, next_log_probs, extra=None):
        """One critic step on ``batch`` given the sampled next actions (the actor is fixed meanwhile)."""
        config = self.config
        rng, subset_key = jax.random.split(self.rng)
        temperature = self.temperature.apply_fn({"params": self.temperature.params})
        # Only the members that enter the min are evaluated: the subset's
        # parameters are gathered and run as a num_min_qs-member ensemble
        # (as RLPD does), rather than running all num_qs and discarding most.
        subset = jax.random.choice(subset_key, config.num_qs, (config.num_min_qs,), replace=False)
        subset_params = jax.tree_util.tree_map(lambda p: p[subset], self.target_critic_params)
        target_def = CriticEnsemble(config.hidden_dims, config.critic_layer_norm, config.num_min_qs)
        next_qs = target_def.apply({"params": subset_params}, batch["next_observations"], next_actions)
        targets = td_target(
            batch["rewards"], batch["masks"], next_qs, next_log_probs, temperature,
            config.discount, config.backup_entropy, config.target_clip,
        )

        def loss_fn(params):
            qs = self.critic.apply_fn({"params": params}, batch["observations"], batch["actions"])
            loss = critic_loss(qs, targets, None if extra is None else self.td_mask(extra))
            if extra is not None:
                loss = loss + self.extra_critic_loss(params, extra)
            return loss, qs

        (loss, qs), grads = jax.value_and_grad(loss_fn, has_aux=True)(self.critic.params)
        critic = self.critic.apply_gradients(grads=grads)
        target_params = optax.incremental_update(critic.params, self.target_critic_params, config.tau)
        info = {"critic_loss": loss, "q_mean": qs.mean(), "q_max": qs.max(), "q_min": qs.min()}
        return self.replace(critic=critic, target_critic_params=target_params, rng=rng), info

    def extra_actor_loss(self, params, extra):
        """A term an algorithm adds to the actor loss, on its own ``extra`` batch; none in SAC/RLPD.

        The one loss override an algorithm may make (STEER's weighted
        likelihood of the human's actions, :mod:`steerbench.algorithms.steer`).
        Returns the term and a dict of diagnostics.
        """
        return jnp.zeros(()), {}

    def _actor_step(self, batch, extra=None):
        """One actor and temperature step on a symmetric minibatch (online rows first, then demo rows)."""
        config = self.config
        rng, key = jax.random.split(self.rng)
        temperature = self.temperature.apply_fn({"params": self.temperature.params})
        bc_weight = bc_weight_at(self.actor.step, config.bc_weight, config.bc_decay_steps)
        demo_rows = slice(config.batch_size // 2, None)
        bc_rows = demo_rows if config.bc_rows == "demos" else slice(None)

        def loss_fn(params):
            means, log_stds = self.actor.apply_fn({"params": params}, batch["observations"])
            actions, log_probs = sample_tanh_gaussian(key, means, log_stds)
            qs = self.critic.apply_fn({"params": self.critic.params}, batch["observations"], actions)
            loss = actor_loss(log_probs, qs, temperature)
            if config.bc_weight > 0:
                loss = loss + bc_weight * bc_loss(jnp.tanh(means[bc_rows]), batch["actions"][bc_rows])
            if config.bc_weight > 0 and config.bc_spread:
                loss = loss + bc_weight * spread_nll(means[demo_rows], log_stds[demo_rows], batch["actions"][demo_rows])
            extra_info = {}
            if extra is not None:
                term, extra_info = self.extra_actor_loss(params, extra)
                loss = loss + term
            return loss, (-log_probs.mean(), extra_info)

        (loss, (entropy, extra_info)), grads = jax.value_and_grad(loss_fn, has_aux=True)(self.actor.params)
        actor = self.actor.apply_gradients(grads=grads)

        def temp_loss_fn(params):
            value = self.temperature.apply_fn({"params": params})
            return temperature_loss(value, entropy, self.target_entropy)

        temp_loss, temp_grads = jax.value_and_grad(temp_loss_fn)(self.temperature.params)
        temp_state = self.temperature.apply_gradients(grads=temp_grads)
        info = {"actor_loss": loss, "entropy": entropy, "temperature": temperature, "temperature_loss": temp_loss,
                "bc_weight": bc_weight, **extra_info}
        return self.replace(actor=actor, temperature=temp_state, rng=rng), info

    @jax.jit
    def bc_update(self, batch):
        """One behaviour-cloning step of the actor on demo transitions (the warm start).

        The mean is fitted by the squared error of the deterministic action
        tanh(mean) to the demo action.  Not by the log-likelihood: on
        near-deterministic scripted demos that drives the log-std to its floor
        (loss about -20), and the resulting policy failed every Lift
        evaluation episode, whereas this loss reaches 70-100 %
        (docs/expert_training_log.md).  The log-std is then fitted by the
        likelihood with the mean held fixed, so it settles at the spread of
        the demos around the fitted mean instead of collapsing, and the
        exploring policy starts out acting like the demos.
        """

        def loss_fn(params):
            means, log_stds = self.actor.apply_fn({"params": params}, batch["observations"])
            squared_error = bc_loss(jnp.tanh(means), batch["actions"])
            spread = spread_nll(means, log_stds, batch["actions"])
            return squared_error + spread, (squared_error, spread * means.shape[-1])

        (loss, (squared_error, spread)), grads = jax.value_and_grad(loss_fn, has_aux=True)(self.actor.params)
        actor = self.actor.apply_gradients(grads=grads)
        info = {"bc_loss": loss, "bc_squared_error": squared_error, "bc_spread_nll": spread}
        return self.replace(actor=actor), info

    def with_actor_optimizer(self, tx: optax.GradientTransformation) -> "SACAgent":
        """The actor with optimiser ``tx`` and a fresh state for it.

        Behaviour cloning runs with its own learning rate, and RL then starts
        from a new Adam state: Adam's second moments from a converged BC fit
        are tiny, so the first RL gradients would be scaled up several-fold
        and move every weight at once (after 12 such steps the Lift BC policy
        went from 76 % to 0 %).
        """
        return self.replace(actor=self.actor.replace(tx=tx, opt_state=tx.init(self.actor.params)))

    @partial(jax.jit, static_argnames="update_actor")
    def update(self, batch, update_actor: bool = True, actor_extra=None, critic_extra=None):
        """All ``utd_ratio`` critic steps, then one actor/temperature step, in one compiled call.

        ``actor_extra`` is an algorithm's own batch for :meth:`extra_actor_loss`, and
        ``critic_extra`` (``utd_ratio * batch_size`` rows, split like ``batch``) for
        :meth:`extra_critic_loss` (None: plain SAC; the call then compiles without them).

        ``update_actor=False`` does the critic steps only (the critic warm-up
        after a behaviour-cloning start, so the actor does not follow an
        untrained critic away from the demos).

        ``batch`` holds ``utd_ratio * batch_size`` rows per field (minibatch k is
        rows k*B..(k+1)*B, as :func:`steerbench.data.replay.sample_symmetric` lays them out).
        """
        config = self.config
        # The actor does not change during the critic steps, so a' ~ pi(.|s')
        # for all utd_ratio minibatches comes from one batched actor call
        # before the loop instead of one small call per step.
        rng, actions_key = jax.random.split(self.rng)
        next_actions, next_log_probs = self.next_actions(actions_key, batch["next_observations"])
        minibatches = jax.tree_util.tree_map(
            lambda x: x.reshape(config.utd_ratio, config.batch_size, *x.shape[1:]),
            (batch, next_actions, next_log_probs, critic_extra),
        )

        # Carry only what the critic steps change; the actor and temperature
        # (and their optimiser states) stay outside the loop as constants, so
        # XLA does not thread, and copy, them through every iteration.
        def body(carry, minibatch):
            critic, target_params, rng = carry
            agent = self.replace(critic=critic, target_critic_params=target_params, rng=rng)
            agent, info = agent._critic_step(*minibatch)
            return (agent.critic, agent.target_critic_params, agent.rng), info

        carry = (self.critic, self.target_critic_params, rng)
        (critic, target_params, rng), critic_infos = jax.lax.scan(body, carry, minibatches)
        agent = self.replace(critic=critic, target_critic_params=target_params, rng=rng)
        last = jax.tree_util.tree_map(lambda x: x[-1], minibatches[0])
        info = {name: value[-1] for name, value in critic_infos.items()}
        if update_actor:
            agent, actor_info = agent._actor_step(last, actor_extra)
            info.update(actor_info)
        else:
            info["temperature"] = agent.temperature.apply_fn({"params": agent.temperature.params})
        return agent, info
