"""A run's takeover points: the small per-run table that Figs. 3 and 15 read.

The full takeover log (``takeovers.parquet``: every step's observation and
actions) is megabytes per run and is not shipped; this table is kilobytes and
is.  One row per takeover onset of the run's finished training episodes:

- when it happened: ``episode``, ``t`` (step in the episode), ``env_step``;
- under the expert's critic Q* (``experts/bundle.py``), at the onset state s:
  ``q_star_human`` = Q*(s, a_h) with a_h the human's first corrective action
  (the action executed at the onset, noise included) and ``q_star_pi_star`` =
  Q*(s, pi*(s)).  Their ratio over training is Fig. 15;
- at the run's end, at the same states: the converged learner's deterministic
  action ``final_action_<i>`` = a_final, ``q_star_final`` = Q*(s, a_final),
  and for a learner with a critic (the SAC-based ones) its own final critic's
  ``q_final_final`` = Q(s, a_final) and ``q_final_human`` = Q(s, a_h), mean
  over the ensemble; NaN for the behaviour-cloning learners.  Fig. 3 is
  Q(s, a_final) - Q(s, a_h) under either critic.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

ONSET_COLUMNS = ("episode", "t", "env_step")
VALUE_COLUMNS = ("q_star_human", "q_star_pi_star", "q_star_final", "q_final_final", "q_final_human")


def onset_rows(log: pd.DataFrame) -> pd.DataFrame:
    """The rows of a takeover log where a takeover starts (intervening, and not at the previous step of the episode)."""
    log = log.sort_values(["episode", "t"], kind="stable")
    intervening = log["intervening"].to_numpy(bool)
    same_episode = np.concatenate([[False], log["episode"].to_numpy()[1:] == log["episode"].to_numpy()[:-1]])
    before = np.concatenate([[False], intervening[:-1]]) & same_episode
    return log[intervening & ~before]


def takeover_points(log: pd.DataFrame, bundle, final_policy) -> pd.DataFrame:
    """The table above from a run's takeover log, its expert bundle and its final learner.

    ``bundle`` needs ``q_star`` and ``pi_star`` (an :class:`~steerbench.experts.bundle.ExpertBundle`);
    ``final_policy`` needs ``eval_actions`` and, where it has a ``critic``, ``q_values``.
    """
    onsets = onset_rows(log)
    action_dim = bundle.action_dim
    table = pd.DataFrame({"episode": onsets["episode"].to_numpy(int), "t": onsets["t"].to_numpy(int),
                          "env_step": (onsets["learner_step"] + onsets["t"]).to_numpy(int)})
    if onsets.empty:
        for name in VALUE_COLUMNS:
            table[name] = np.zeros(0)
        for i in range(action_dim):
            table[f"final_action_{i}"] = np.zeros(0)
        return table
    states = np.stack(onsets["observation"].to_numpy()).astype(np.float32)
    human_actions = np.stack(onsets["executed_action"].to_numpy()).astype(np.float32)
    final_actions = np.asarray(final_policy.eval_actions(states), np.float32)
    table["q_star_human"] = bundle.q_star(states, human_actions)
    table["q_star_pi_star"] = bundle.q_star(states, bundle.pi_star(states))
    table["q_star_final"] = bundle.q_star(states, final_actions)
    if hasattr(final_policy, "critic"):
        table["q_final_final"] = np.asarray(final_policy.q_values(states, final_actions).mean(axis=0))
        table["q_final_human"] = np.asarray(final_policy.q_values(states, human_actions).mean(axis=0))
    else:
        table["q_final_final"] = table["q_final_human"] = np.nan
    for i in range(action_dim):
        table[f"final_action_{i}"] = final_actions[:, i]
    return table
