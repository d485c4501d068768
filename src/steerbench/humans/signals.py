"""What the gating models read from the expert bundle, per step: the *signals*.

A gate never calls a network itself.  For every step it is given, in one
batched and jitted call, the quantities it needs (:data:`SIGNALS`):

===============  ================================================================
``v_star``       V*(s) = E_{a ~ pi*} Q*(s, a)  (Monte-Carlo, common random numbers)
``q_expert``     Q*(s, pi*(s)): the value of the expert's action
``q_policy``     Q*(s, a_pi): the value of what the learner proposed
``q_human``      Q*(s, pi_h(s)): the value of the human's nominal action
``action_diff``  ||a_pi - pi*(s)||_2
===============  ================================================================

Fitting computes them once over a whole intervention table (the ``signals``
table of the DAG); the training loop computes them one state at a time.  The
cost of one step is measured by ``benchmarks/gate_cost.py``.
"""

from __future__ import annotations

import jax
import jax.numpy as jnp
import numpy as np

from ..data.signals_table import SIGNALS  # the names live with the table's reader
from ..experts.bundle import common_random_value


class SignalFunction:
    """The jitted computation of ``names`` for a bundle, built once and called every step.

    It closes over the networks (apply functions and parameters, which the
    expert never changes), so a call passes nothing but the state and the
    action: flattening two whole agents per call (optimiser states included)
    was most of the cost of a one-state call, and even passing the three
    parameter trees cost twice what the compiled computation does.  The
    signals come back stacked, in one device-to-host copy.
    """

    def __init__(self, bundle, names: tuple[str, ...] = SIGNALS):
        unknown = sorted(set(names) - set(SIGNALS))
        if unknown:
            raise ValueError(f"unknown signal(s) {unknown}; expected some of {list(SIGNALS)}")
        self.names = tuple(n for n in SIGNALS if n in names)
        self.params = (bundle.star.actor.params, bundle.star.critic.params, bundle.human.actor.params)
        actor, critic, human = bundle.star.actor.apply_fn, bundle.star.critic.apply_fn, bundle.human.actor.apply_fn
        names, v_samples = self.names, bundle.v_samples

        def signals(params, observations, policy_actions):
            actor_params, critic_params, human_params = params
            means, log_stds = actor({"params": actor_params}, observations)
            expert_actions = jnp.tanh(means)

            def q(actions):
                return critic({"params": critic_params}, observations, actions).mean(axis=0)

            out = {}
            if "v_star" in names:  # the bundle's own V*, common random numbers included
                out["v_star"] = common_random_value(means, log_stds, q, v_samples)
            if "q_expert" in names:
                out["q_expert"] = q(expert_actions)
            if "q_policy" in names:
                out["q_policy"] = q(policy_actions)
            if "q_human" in names:
                human_means, _ = human({"params": human_params}, observations)
                out["q_human"] = q(jnp.tanh(human_means))
            if "action_diff" in names:
                out["action_diff"] = jnp.linalg.norm(policy_actions - expert_actions, axis=-1)
            return jnp.stack([out[n] for n in names], axis=-1)

        params = self.params
        self._signals = jax.jit(lambda observations, policy_actions: signals(params, observations, policy_actions))

    def batch(self, observations, policy_actions) -> np.ndarray:
        """(batch, len(names)) float64 array."""
        return np.asarray(self._signals(observations, policy_actions), dtype=np.float64)

    def step(self, observation, policy_action) -> np.ndarray:
        """The signals of one state, in ``names`` order (the training loop's per-step call)."""
        return self.batch(np.asarray(observation, np.float32)[None], np.asarray(policy_action, np.float32)[None])[0]


def compute_signals(bundle, observations, policy_actions, names: tuple[str, ...] = SIGNALS, chunk: int = 4096) -> dict[str, np.ndarray]:
    """``names`` for a batch of states and the learner's actions there, as float64 arrays.

    A NaN policy action (not recorded, e.g. in imported HDF5) gives NaN for the
    signals that depend on it, ``q_policy`` and ``action_diff``.
    """
    function = SignalFunction(bundle, names)
    observations = np.asarray(observations, dtype=np.float32)
    policy_actions = np.asarray(policy_actions, dtype=np.float32)
    missing = np.isnan(policy_actions).any(axis=-1)
    parts = [
        function.batch(observations[start : start + chunk], np.nan_to_num(policy_actions[start : start + chunk]))
        for start in range(0, len(observations), chunk)
    ]
    stacked = np.concatenate(parts)
    out = {name: stacked[:, i].copy() for i, name in enumerate(function.names)}
    for name in ("q_policy", "action_diff"):
        if name in out:
            out[name][missing] = np.nan
    return out


def signal_step(bundle, observation, policy_action, names: tuple[str, ...]) -> dict[str, float]:
    """The signals of one state by name, building the function anew (tests; the loop keeps a :class:`SignalFunction`)."""
    function = SignalFunction(bundle, names)
    return dict(zip(function.names, function.step(observation, policy_action).tolist()))
