"""An expert folder's ``eval.csv``: one row per evaluated checkpoint, written by training and distillation.

``kind`` says where a row's checkpoint came from: ``rl``, a checkpoint of the training run (its step is
the env step it was saved at), or ``distilled``, the student of ``steerbench.experts.distill`` (its
step counts the distillation's env steps too, so it is not a point of the learning curve). In a table
written before the column existed every row is a training row, except a student distilled then, which
shipping marks from the run's ``distill.json`` (``steerbench.experts.shipped``).
"""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from ..fileio import atomic_write_csv

TRAINED = "rl"
DISTILLED = "distilled"
EVAL_COLUMNS = ("step", "success_rate", "return", "episode_length", "q_mean", "q_bias", "q_abs_error", "wall_s",
                "kind")


def write_eval_table(out_dir: str | Path, rows: list[dict]) -> None:
    """``out_dir``/eval.csv with ``rows``, written atomically; a row without ``kind`` is a training row (a
    resumed ``state.pkl`` from before the column)."""
    atomic_write_csv(Path(out_dir) / "eval.csv", [{"kind": TRAINED, **row} for row in rows], EVAL_COLUMNS)


def is_trained(row: dict) -> bool:
    """Whether an eval.csv row (a dict, as written or as read by ``csv``) is a training checkpoint's."""
    return (row.get("kind") or TRAINED) == TRAINED


def with_kinds(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` with ``kind`` filled in (``rl``) where it predates the column."""
    kinds = table["kind"].fillna(TRAINED) if "kind" in table.columns else TRAINED
    return table.assign(kind=kinds)


def read_eval_table(path: str | Path) -> pd.DataFrame:
    """``eval.csv`` as a table, with ``kind`` filled in (``rl``) where the file predates the column."""
    return with_kinds(pd.read_csv(path))
