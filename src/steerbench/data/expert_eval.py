"""An expert folder's ``eval.csv``: one row per evaluated checkpoint, written by training and distillation."""

from __future__ import annotations

from pathlib import Path

from ..fileio import atomic_write_csv

EVAL_COLUMNS = ("step", "success_rate", "return", "episode_length", "q_mean", "q_bias", "q_abs_error", "wall_s")


def write_eval_table(out_dir: str | Path, rows: list[dict]) -> None:
    """``out_dir``/eval.csv with ``rows`` (each with at least :data:`EVAL_COLUMNS`), written atomically."""
    atomic_write_csv(Path(out_dir) / "eval.csv", rows, EVAL_COLUMNS)
