"""Behaviour cloning of an expert's actor: the warm start before RL, and the fit of a distilled student.

Both fit the actor of a :class:`~steerbench.agents.sac.SACAgent` to (observation, action) pairs with the
agent's own ``bc_update`` (squared error on the deterministic action, plus the spread term when
``sac.bc_spread`` is set), under a fresh Adam optimiser at its own learning rate; the agent's RL optimiser
is put back afterwards, so RL (or the next fit) starts from a clean optimiser state.
"""

from __future__ import annotations

from typing import Callable

import numpy as np
import optax

from ..agents.sac import SACAgent
from ..data.replay import ReplayBuffer


def bc_warmstart(
    agent: SACAgent, demos: ReplayBuffer, steps: int, batch_size: int, lr: float, rng: np.random.Generator, log,
    select_every: int = 0, score: Callable[[SACAgent], float] | None = None,
) -> tuple[SACAgent, list[dict]]:
    """``steps`` behaviour-cloning steps of the actor with Adam at ``lr``; RL then starts with a fresh optimiser.

    With ``select_every`` > 0, ``score`` (the clone's success on the selection episodes) is measured every
    ``select_every`` steps and at the last, and the clone with the best score is kept (the later among ties).
    Returns the agent and the measured ``{"bc_step", "success_rate"}`` rows (empty without selection).
    """
    if steps == 0:
        return agent, []
    rl_optimizer = agent.actor.tx
    agent = agent.with_actor_optimizer(optax.adam(lr))
    scores, best_row, best_agent = [], None, None
    for i in range(steps):
        agent, info = agent.bc_update(demos.sample(rng, batch_size))
        if (i + 1) % max(1, steps // 5) == 0:
            log(f"[bc] step {i + 1}/{steps}: squared error {float(info['bc_squared_error']):.4f}, "
                f"spread nll {float(info['bc_spread_nll']):.3f}")
        if select_every and ((i + 1) % select_every == 0 or i + 1 == steps):
            scores.append({"bc_step": i + 1, "success_rate": float(score(agent))})
            if best_row is None or scores[-1]["success_rate"] >= best_row["success_rate"]:
                best_row, best_agent = scores[-1], agent
            log(f"[bc] step {i + 1}/{steps}: clone success {scores[-1]['success_rate']:.1%} on the selection "
                f"episodes (best so far {best_row['success_rate']:.1%}, at step {best_row['bc_step']})")
    if best_agent is not None:
        agent = best_agent
        log(f"[bc] kept the clone of step {best_row['bc_step']} ({best_row['success_rate']:.1%})")
    return agent.with_actor_optimizer(rl_optimizer), scores
