"""One supervised episode: the learner proposes, the supervisor may take over, every step is recorded.

The live collector (a person at a device) and the synthetic panel both log
their episodes through :func:`supervised_episode`, so both write the same
rows of the intervention schema (``data/interventions.py``).
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from ..runs.mixture import MixedStep, RolloutMixture

StepHook = Callable[[int, MixedStep], None]  # (t, routed step), after each environment step


def supervised_episode(
    env, policy: Callable[[np.ndarray], np.ndarray], mixture: RolloutMixture, seed: int,
    max_steps: int | None = None, on_step: StepHook | None = None,
) -> tuple[list[dict[str, Any]], bool]:
    """The episode reset with ``seed``: per-step rows (t, observation, policy_action, executed_action,
    intervening) and whether it ended in success.  It ends on success, at the horizon, or after ``max_steps``."""
    observation, _ = env.reset(seed=seed)
    mixture.reset(seed)
    steps: list[dict[str, Any]] = []
    success = False
    while True:
        observation = np.asarray(observation, dtype=np.float32)
        routed = mixture.step(observation, np.asarray(policy(observation), dtype=np.float32))
        next_observation, _, terminated, truncated, info = env.step(routed.executed_action)
        steps.append({
            "t": len(steps),
            "observation": observation.copy(),  # copies: a policy or env may reuse its arrays
            "policy_action": routed.policy_action.copy(),
            "executed_action": routed.executed_action.copy(),
            "intervening": routed.intervening,
        })
        if on_step is not None:
            on_step(len(steps) - 1, routed)
        success = bool(info.get("success", terminated))
        observation = next_observation
        if terminated or truncated or (max_steps is not None and len(steps) >= max_steps):
            return steps, success
