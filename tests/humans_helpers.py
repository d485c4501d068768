"""Synthetic signal tables for the gate and fitting tests (no networks, no environments)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from steerbench.humans.takeover import SegmentLengths


def simulate_gate_table(gate, episodes=150, steps=100, lengths=(3, 4, 5, 6, 8), seed=0, task="lift") -> pd.DataFrame:
    """A signals table whose takeovers come from ``gate`` itself, on random-walk V* and Q* signals."""
    rng = np.random.default_rng(seed)
    segment = SegmentLengths(tuple(lengths))
    rows = []
    for episode in range(episodes):
        v = np.clip(0.5 + np.cumsum(rng.normal(0.004, 0.04, steps)), 0.01, 1.0)
        q_policy = np.clip(v + rng.normal(0, 0.05, steps), 0, 1)
        q_expert = np.clip(v + np.abs(rng.normal(0.03, 0.05, steps)), 0, 1)
        q_human = np.clip(v + rng.normal(0.02, 0.05, steps), 0, 1)
        action_diff = np.abs(rng.normal(0.6, 0.4, steps))
        intervening = np.zeros(steps, dtype=bool)
        remaining = 0
        for t in range(steps):
            if remaining > 0:
                intervening[t], remaining = True, remaining - 1
                continue
            window = slice(max(0, t - gate.window), t + 1)
            sig = {"v_star": v[window], "q_policy": q_policy[window], "q_expert": q_expert[window],
                   "q_human": q_human[window], "action_diff": action_diff[window],
                   "t": np.arange(window.start, t + 1)}
            if rng.random() < gate.probability(sig)[-1]:
                intervening[t] = True
                remaining = segment.sample(rng) - 1
        for t in range(steps):
            rows.append({"task": task, "participant": "S1", "episode": episode, "t": t, "intervening": intervening[t],
                         "learner_step": 0, "episode_success": False, "source": "simulated human: test",
                         "v_star": v[t], "q_expert": q_expert[t], "q_policy": q_policy[t], "q_human": q_human[t],
                         "action_diff": action_diff[t], "discount": 0.99})
    return pd.DataFrame(rows)
