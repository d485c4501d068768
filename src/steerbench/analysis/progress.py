"""The progress score of Section 4.2: how much value a takeover segment gained, per step, against optimal.

Under a sparse terminal reward an optimal k-step segment from s_t satisfies
V*(s_t) = gamma^k V*(s_{t+k}), so

    Progress(s_t -> s_{t+k}) = (1/k) log_gamma(V*(s_t) / V*(s_{t+k}))

is 1 for an optimal segment, below 1 for a slower one, and negative where
value fell.  For a takeover starting at s_t and lasting k steps, s_{t+k} is
the first state after it; when the episode ended inside the takeover, its
last logged state (k - 1 steps on).  V* is clipped below at ``floor`` because
the logarithm needs positive values and a critic may dip below 0.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..data.interventions import EPISODE_KEY, runs_of_true

V_FLOOR = 1e-3


def progress_score(v_start: np.ndarray, v_end: np.ndarray, k: np.ndarray, discount: float, floor: float = V_FLOOR) -> np.ndarray:
    v_start = np.maximum(np.asarray(v_start, dtype=float), floor)
    v_end = np.maximum(np.asarray(v_end, dtype=float), floor)
    return (np.log(v_start) - np.log(v_end)) / (np.asarray(k, dtype=float) * np.log(discount))


def segment_progress(signals: pd.DataFrame) -> pd.DataFrame:
    """One row per takeover segment: keys, onset, length, k, V* at both ends and the progress score."""
    rows = []
    for key, episode in signals.groupby(EPISODE_KEY, sort=False):
        episode = episode.sort_values("t")
        values = episode["v_star"].to_numpy()
        discount = float(episode["discount"].iloc[0])
        starts, lengths = runs_of_true(episode["intervening"].to_numpy())
        for start, length in zip(starts, lengths):
            end = start + length
            k = length
            if end >= len(values):  # the episode ended during the takeover
                end, k = len(values) - 1, length - 1
            if k < 1:
                continue
            rows.append((*key, int(start), int(length), int(k), values[start], values[end], discount))
    table = pd.DataFrame(rows, columns=EPISODE_KEY + ["onset", "length", "k", "v_start", "v_end", "discount"])
    if len(table):
        table["progress"] = [
            float(progress_score(r.v_start, r.v_end, r.k, r.discount)) for r in table.itertuples()
        ]
    else:
        table["progress"] = []
    return table
