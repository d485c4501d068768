"""The intervention dataset: one table schema for every log of who controlled the robot.

One row per environment step.  Every source writes it: the synthetic panel,
live collection from a person at a keyboard or SpaceMouse, the training loop's
simulated humans, and the importers of released data and of robomimic/Sirius
human-in-the-loop HDF5.  Stored as Parquet (CSV with the same columns is read
too; list columns are then JSON arrays, ``[0.1, 0.2]``).

==================  =============  ==========================================================
column              type           meaning
==================  =============  ==========================================================
task                string         ``lift``, ``can``, ``square`` (or a user's task name)
participant         string         who supervised: ``P1``..  for the panel, a name or id otherwise
episode             int            episode index, unique per (task, participant)
t                   int            step in the episode: 0, 1, 2, ... without gaps
observation         list[float]    the flattened low-dim observation before the action
                                   (``envs.tasks.OBS_KEYS`` order); one width per task
policy_action       list[float]    what the learner proposed at this step; NaN where it was
                                   not recorded (e.g. imported HDF5 during a takeover)
executed_action     list[float]    what the robot did: the person's action while intervening
intervening         bool           the person (or simulated human) was in control at this step
learner_step        int            the learner's training step when this episode ran; -1 unknown
episode_success     bool           the episode ended in success (the same on all its rows)
source              string         provenance: ``synthetic panel``, ``collected``, ``released``,
                                   ``imported hdf5``, or ``simulated human: <model>``
==================  =============  ==========================================================

A *takeover* (intervention segment) is a maximal run of ``intervening`` rows in
one episode; its first row is the *onset*.  :func:`validate_interventions`
refuses anything else with an :class:`InterventionDataError` that names the
file and the column.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from ..fileio import atomic_write_with
from ..errors import InputError

COLUMNS: tuple[str, ...] = (
    "task",
    "participant",
    "episode",
    "t",
    "observation",
    "policy_action",
    "executed_action",
    "intervening",
    "learner_step",
    "episode_success",
    "source",
)
STRING_COLUMNS = ("task", "participant", "source")
INTEGER_COLUMNS = ("episode", "t", "learner_step")
BOOL_COLUMNS = ("intervening", "episode_success")
VECTOR_COLUMNS = ("observation", "policy_action", "executed_action")
FIXED_SOURCES = ("synthetic panel", "collected", "released", "imported hdf5")
SIMULATED_PREFIX = "simulated human: "
EPISODE_KEY = ["task", "participant", "episode"]


class InterventionDataError(InputError):
    """An intervention table that does not follow the schema; the message names the file and the column."""


def _fail(where: str, column: str | None, message: str) -> None:
    prefix = f"{where}: column {column!r}: " if column else f"{where}: "
    raise InterventionDataError(prefix + message)


def _first_bad(mask: np.ndarray) -> int:
    return int(np.flatnonzero(mask)[0])


def validate_interventions(df: pd.DataFrame, where: str = "<table>") -> pd.DataFrame:
    """``df`` in canonical form (column order, dtypes, float32 vectors, sorted), or an error naming ``where``."""
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        _fail(where, missing[0], f"missing (the schema's columns are {', '.join(COLUMNS)})")
    extra = [c for c in df.columns if c not in COLUMNS]
    if extra:
        _fail(where, extra[0], f"not in the schema (expected only {', '.join(COLUMNS)})")
    if len(df) == 0:
        _fail(where, None, "no rows")
    out = pd.DataFrame(index=df.index)
    for column in STRING_COLUMNS:
        values = df[column]
        bad = ~values.map(lambda v: isinstance(v, str) and v != "").to_numpy()
        if bad.any():
            _fail(where, column, f"expected a non-empty string, row {_first_bad(bad)} has {values.iloc[_first_bad(bad)]!r}")
        out[column] = values.astype(str)
    for column in INTEGER_COLUMNS:
        values = df[column]
        if values.isna().any() or not pd.api.types.is_numeric_dtype(values) or pd.api.types.is_bool_dtype(values):
            _fail(where, column, f"expected integers, found dtype {values.dtype} (or missing values)")
        if not np.all(np.equal(np.mod(values.to_numpy(dtype=float), 1), 0)):
            _fail(where, column, "expected integers, found fractional values")
        out[column] = values.astype(np.int64)
    for column in BOOL_COLUMNS:
        values = df[column]
        if pd.api.types.is_bool_dtype(values):
            out[column] = values.astype(bool)
            continue
        words = {"true": 1, "false": 0}
        numeric = pd.to_numeric(values.map(lambda v: words.get(v.strip().lower(), v) if isinstance(v, str) else v), errors="coerce")
        if numeric.isna().any() or not numeric.isin([0, 1]).all():
            _fail(where, column, f"expected true/false (or 0/1), found {values.iloc[_first_bad((numeric.isna() | ~numeric.isin([0, 1])).to_numpy())]!r}")
        out[column] = numeric.astype(bool)
    sources = out["source"]
    bad_source = ~(sources.isin(FIXED_SOURCES) | sources.str.startswith(SIMULATED_PREFIX))
    if bad_source.any():
        _fail(where, "source", f"expected one of {list(FIXED_SOURCES)} or '{SIMULATED_PREFIX}<model>', "
              f"found {sources[bad_source].iloc[0]!r}")
    for column in VECTOR_COLUMNS:
        out[column] = _vectors(df[column], where, column, out["task"])
    if (out["episode"] < 0).any() or (out["t"] < 0).any():
        _fail(where, "episode" if (out["episode"] < 0).any() else "t", "expected values >= 0")
    if (out["learner_step"] < -1).any():
        _fail(where, "learner_step", "expected a step >= 0, or -1 for unknown")
    executed_nan = out["executed_action"].map(lambda v: bool(np.isnan(v).any())).to_numpy()
    if executed_nan.any():
        _fail(where, "executed_action", f"NaN in row {_first_bad(executed_nan)} (only policy_action may be unknown)")
    observed_nan = out["observation"].map(lambda v: bool(np.isnan(v).any())).to_numpy()
    if observed_nan.any():
        _fail(where, "observation", f"NaN in row {_first_bad(observed_nan)}")
    out = out[list(COLUMNS)].sort_values(EPISODE_KEY + ["t"], kind="stable").reset_index(drop=True)
    groups = out.groupby(EPISODE_KEY, sort=False)
    expected_t = groups.cumcount().to_numpy()
    if not np.array_equal(out["t"].to_numpy(), expected_t):
        row = _first_bad(out["t"].to_numpy() != expected_t)
        key = tuple(out.loc[row, EPISODE_KEY])
        _fail(where, "t", f"episode {key} must count 0, 1, 2, ... without gaps or repeats; step {out.loc[row, 't']} "
              f"where {expected_t[row]} was expected")
    for column in ("episode_success", "source", "learner_step"):
        varying = groups[column].nunique() > 1
        if varying.any():
            _fail(where, column, f"must be constant within an episode; episode {varying[varying].index[0]} varies")
    return out


def _vectors(values: pd.Series, where: str, column: str, tasks: pd.Series) -> pd.Series:
    """Each cell as a float32 vector (JSON strings from CSV accepted); one width per task."""
    converted = []
    for row, value in enumerate(values):
        if isinstance(value, str):
            try:
                value = json.loads(value)
            except json.JSONDecodeError:
                _fail(where, column, f"row {row}: expected a list of numbers, found {value[:40]!r}")
        try:
            vector = np.asarray(value, dtype=np.float32)
        except (TypeError, ValueError):
            _fail(where, column, f"row {row}: expected a list of numbers, found {value!r}")
        if vector.ndim != 1 or vector.size == 0:
            _fail(where, column, f"row {row}: expected a non-empty flat list of numbers, found shape {vector.shape}")
        converted.append(vector)
    widths = pd.Series([v.size for v in converted], index=values.index)
    per_task = widths.groupby(tasks.to_numpy()).nunique()
    if (per_task > 1).any():
        task = per_task[per_task > 1].index[0]
        _fail(where, column, f"every row of task {task!r} must have the same length; found "
              f"{sorted(widths[tasks.to_numpy() == task].unique())}")
    return pd.Series(converted, index=values.index, dtype=object)


def read_interventions(path: str | Path) -> pd.DataFrame:
    """A Parquet (or CSV) intervention file, validated; errors name ``path``."""
    path = Path(path)
    if not path.is_file():
        raise InterventionDataError(f"{path}: no such file")
    try:
        if path.suffix.lower() == ".csv":
            df = pd.read_csv(path, dtype={column: str for column in STRING_COLUMNS})
        elif path.suffix.lower() in (".parquet", ".pq"):
            df = pd.read_parquet(path)
        else:
            raise InterventionDataError(f"{path}: expected a .parquet or .csv file")
    except InterventionDataError:
        raise
    except Exception as error:  # pyarrow and pandas raise many types for a corrupt file
        raise InterventionDataError(f"{path}: not readable as {path.suffix[1:]} ({error})") from None
    return validate_interventions(df, str(path))


def write_interventions(df: pd.DataFrame, path: str | Path) -> pd.DataFrame:
    """Validate ``df`` and write it as Parquet, atomically; returns the canonical table."""
    table = validate_interventions(df, str(path))
    stored = table.copy()
    for column in VECTOR_COLUMNS:
        stored[column] = stored[column].map(lambda v: np.asarray(v, dtype=np.float32))
    atomic_write_with(path, lambda tmp: stored.to_parquet(tmp, index=False))
    return table


def takeover_segments(df: pd.DataFrame) -> pd.DataFrame:
    """One row per takeover: task, participant, episode, onset (t of its first step), length (steps)."""
    rows = []
    for key, episode in df.groupby(EPISODE_KEY, sort=False):
        flags = episode["intervening"].to_numpy()
        starts, lengths = runs_of_true(flags)
        t0 = episode["t"].to_numpy()
        for start, length in zip(starts, lengths):
            rows.append((*key, int(t0[start]), int(length)))
    return pd.DataFrame(rows, columns=EPISODE_KEY + ["onset", "length"])


def runs_of_true(flags: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start indices and lengths of the maximal runs of True in a boolean vector."""
    flags = np.asarray(flags, dtype=bool)
    padded = np.concatenate([[False], flags, [False]]).astype(np.int8)
    edges = np.diff(padded)
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1)
    return starts, ends - starts


def summary(df: pd.DataFrame) -> pd.DataFrame:
    """Per task and participant: episodes, steps, takeovers, intervening share, success rate."""
    segments = takeover_segments(df)
    per = df.groupby(["task", "participant"]).agg(
        episodes=("episode", "nunique"),
        steps=("t", "size"),
        intervening_share=("intervening", "mean"),
        source=("source", "first"),
    )
    per["takeovers"] = segments.groupby(["task", "participant"]).size().reindex(per.index).fillna(0).astype(int)
    success = df.groupby(EPISODE_KEY)["episode_success"].first().groupby(["task", "participant"]).mean()
    per["episode_success"] = success
    return per.reset_index()
