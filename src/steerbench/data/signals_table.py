"""The signals table: per step of intervention data, what the gates read from the expert (``steerbench human-signals``).

Its columns are the intervention schema's episode key and flags, the
:data:`SIGNALS` (``humans/signals.py`` computes them from the expert bundle)
and the discount.  Here only the names and the reader, so that fitting's
reports and the figures read the table without importing JAX.
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..errors import InputError
from .interventions import EPISODE_KEY

SIGNALS: tuple[str, ...] = ("v_star", "q_expert", "q_policy", "q_human", "action_diff")
SIGNAL_TABLE_COLUMNS = (*EPISODE_KEY, "t", "intervening", "learner_step", "episode_success", "source", *SIGNALS, "discount")


def read_signals(paths: dict[str, str | Path]) -> pd.DataFrame:
    """Signals tables (``steerbench human-signals``), checked for every column the fit and the figures read."""
    frames = []
    for task, path in paths.items():
        if not Path(path).is_file():
            raise InputError(f"{path}: no such signals table")
        try:
            table = pd.read_parquet(path)
        except Exception as error:  # pyarrow raises many types for a file that is not Parquet
            raise InputError(f"{path}: not readable as Parquet ({error})") from None
        for column in SIGNAL_TABLE_COLUMNS:
            if column not in table.columns:
                raise InputError(f"{path}: missing column {column!r}; expected a signals table (steerbench human-signals)")
        if set(table["task"]) != {task}:
            raise InputError(f"{path}: expected rows of task {task!r}, found {sorted(set(table['task']))}")
        frames.append(table)
    return pd.concat(frames, ignore_index=True)
