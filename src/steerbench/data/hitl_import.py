"""Intervention data from outside: human-in-the-loop HDF5 files, and one loader for any source.

:func:`import_hitl_hdf5` reads the human-in-the-loop HDF5 that robomimic-based
systems such as Sirius write.  It has the demo layout of :mod:`.demos`, plus
labels saying who controlled the robot at each step::

    data/
      demo_<i>/                 read in the order of i (as robomimic does)
        obs/<key>               (T, d)  for every key of envs.tasks.OBS_KEYS
        actions                 (T, A)  the action executed at each step
        action_modes            (T,) or (T, 1): -1 demonstration, 0 robot, 1 intervention
                                (Sirius also writes -10, see below); ``intv_labels``
                                with the same values is read when ``action_modes`` is absent
        rewards / dones         (T,)    success; else the demo's attribute ``success``

It returns the table of :mod:`.interventions` (validated).  What the file does
not record is filled in, and said here so nobody mistakes it for data:

- ``policy_action``: the files keep only what was executed, so it is the
  executed action on robot steps and NaN on intervention steps (the learner's
  proposal during a takeover is unknown);
- ``learner_step``: -1 (unknown);
- ``-10`` labels: Sirius's preprocessing marks the robot steps just before a
  takeover "pre-intervention"; the robot executed them, so they are robot steps (0);
- demonstrations: a demo whose labels are all -1 (or that has no label array
  at all) was not a policy under supervision, so it is skipped; the names of the
  skipped demos are in ``table.attrs["skipped_demos"]``.  A demo that mixes -1
  with 0/1 is refused, as it cannot be split into a supervised episode.

:func:`load_interventions_source` is the one entry point for a path of any
kind: this HDF5, or our Parquet schema or CSV with the same columns (what a
released dataset is), read by :func:`.interventions.read_interventions`.
Every error is an :class:`~.interventions.InterventionDataError` naming the
file (and the demo and the array, for HDF5).
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pandas as pd

from ..envs.tasks import OBS_KEYS, TASKS, obs_key_dims
from .demos import demo_names
from .interventions import InterventionDataError, read_interventions, validate_interventions

LABEL_KEYS = ("action_modes", "intv_labels")  # read in this order: the first present is used
DEMONSTRATION, ROBOT, INTERVENTION, PRE_INTERVENTION = -1, 0, 1, -10
KNOWN_LABELS = (DEMONSTRATION, ROBOT, INTERVENTION, PRE_INTERVENTION)
DEFAULT_PARTICIPANT = "imported"
SKIPPED_ATTR = "skipped_demos"  # table.attrs key: names of the demos skipped as pure demonstrations
HDF5_SUFFIXES = (".hdf5", ".h5")
TABLE_SUFFIXES = (".parquet", ".pq", ".csv")


def import_hitl_hdf5(
    path: str | Path,
    task: str,
    participant: str = DEFAULT_PARTICIPANT,
    source: str = "imported hdf5",
) -> pd.DataFrame:
    """A human-in-the-loop HDF5 file as the intervention table (see the module docstring).

    ``task`` names the rows (the file does not); when it is one of
    :data:`~steerbench.envs.tasks.TASKS` the observation widths are checked
    against it too.  Imported demos are numbered 0, 1, ... in file order as
    ``episode``; the names of the demos skipped as pure demonstrations are in
    the result's ``attrs["skipped_demos"]``.
    """
    path = Path(path)
    if not path.is_file():
        raise InterventionDataError(f"{path}: no such file")
    try:
        handle = h5py.File(path, "r")
    except OSError as error:
        raise InterventionDataError(f"{path}: not a readable HDF5 file ({error})") from None
    widths = obs_key_dims(task) if task in TASKS else None
    episodes, skipped = [], []
    with handle:
        if "data" not in handle or not isinstance(handle["data"], h5py.Group):
            raise InterventionDataError(f"{path}: missing group 'data' (robomimic layout: data/demo_<i>/...)")
        names = demo_names(handle["data"])
        if not names:
            raise InterventionDataError(f"{path}: group 'data' holds no 'demo_<i>' groups")
        for name in names:
            episode = _read_demo(handle["data"][name], f"{path}: data/{name}", widths)
            if episode is None:
                skipped.append(name)
            else:
                episodes.append(episode)
    if not episodes:
        raise InterventionDataError(
            f"{path}: all {len(names)} demos are pure demonstrations (labels -1 or none); nothing was supervised"
        )
    frames = [
        _episode_rows(episode, task=task, participant=participant, source=source, index=index)
        for index, episode in enumerate(episodes)
    ]
    table = validate_interventions(pd.concat(frames, ignore_index=True), str(path))
    table.attrs[SKIPPED_ATTR] = skipped
    return table


def load_interventions_source(
    path: str | Path, task: str | None = None, participant: str | None = None
) -> pd.DataFrame:
    """Intervention data from ``path``, chosen by its suffix, validated.

    - ``.hdf5`` / ``.h5``: :func:`import_hitl_hdf5`; ``task`` is required (the
      file does not name it) and ``participant`` labels the rows (default
      ``"imported"``);
    - ``.parquet`` / ``.pq`` / ``.csv``: :func:`~.interventions.read_interventions`
      (a released dataset); ``task`` and ``participant``, when given, keep only
      the rows of that task / participant, and a filter that keeps nothing is an error.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in HDF5_SUFFIXES:
        if task is None:
            raise InterventionDataError(f"{path}: an HDF5 file does not say which task it is; give the task (--task)")
        return import_hitl_hdf5(path, task, participant if participant is not None else DEFAULT_PARTICIPANT)
    if suffix not in TABLE_SUFFIXES:
        raise InterventionDataError(
            f"{path}: expected {'/'.join(HDF5_SUFFIXES)} (human-in-the-loop HDF5) or "
            f"{'/'.join(TABLE_SUFFIXES)} (the intervention table)"
        )
    table = read_interventions(path)
    for column, wanted in (("task", task), ("participant", participant)):
        if wanted is None:
            continue
        kept = table[table[column] == wanted]
        if kept.empty:
            raise InterventionDataError(
                f"{path}: column {column!r}: no rows for {wanted!r} (found {sorted(table[column].unique())})"
            )
        table = kept
    return table.reset_index(drop=True)


# -- one demo ------------------------------------------------------------------


def _read_demo(demo: h5py.Group, where: str, widths: dict[str, int] | None) -> dict | None:
    """A demo's arrays (observations, actions, intervening flags, success), or None for a pure demonstration."""
    actions = np.asarray(_require(demo, "actions", where), dtype=np.float64)
    if actions.ndim != 2 or actions.shape[0] == 0:
        raise InterventionDataError(f"{where}/actions: expected shape (T, action_dim) with T >= 1, got {actions.shape}")
    steps = actions.shape[0]
    labels = _labels(demo, steps, where)
    demonstrating = labels == DEMONSTRATION
    if demonstrating.all():
        return None
    if demonstrating.any():
        raise InterventionDataError(
            f"{where}/{_label_key(demo)}: mixes demonstration steps (-1, {int(demonstrating.sum())} of {steps}) "
            f"with robot/intervention steps (0/1); only all -1 (skipped) or only 0/1 can be imported"
        )
    return {
        "observation": _observations(demo, steps, where, widths),
        "executed_action": actions,
        "intervening": labels == INTERVENTION,
        "episode_success": _success(demo, steps, where),
    }


def _label_key(demo: h5py.Group) -> str | None:
    return next((key for key in LABEL_KEYS if key in demo), None)


def _labels(demo: h5py.Group, steps: int, where: str) -> np.ndarray:
    """Per-step labels as integers -1/0/1 (-10 mapped to 0); all -1 when the demo has no label array."""
    key = _label_key(demo)
    if key is None:
        return np.full(steps, DEMONSTRATION, dtype=np.int64)
    values = _per_step(demo, key, steps, where)
    known = np.isin(values, KNOWN_LABELS)
    if not known.all():
        step = int(np.flatnonzero(~known)[0])
        raise InterventionDataError(
            f"{where}/{key}: value {values[step]:g} at step {step}; expected -1 (demonstration), 0 (robot), "
            f"1 (intervention) or -10 (Sirius's pre-intervention, a robot step)"
        )
    labels = values.astype(np.int64)
    labels[labels == PRE_INTERVENTION] = ROBOT
    return labels


def _per_step(demo: h5py.Group, key: str, steps: int, where: str) -> np.ndarray:
    """A per-step array (``(T,)`` or ``(T, 1)``, any numeric dtype) as finite float64 of length ``steps``."""
    values = np.asarray(demo[key])
    if values.dtype.kind not in "biuf":
        raise InterventionDataError(f"{where}/{key}: expected numbers, found dtype {values.dtype}")
    if values.ndim == 2 and values.shape[1] == 1:
        values = values[:, 0]
    if values.ndim != 1 or values.shape[0] != steps:
        raise InterventionDataError(
            f"{where}/{key}: expected shape ({steps},) or ({steps}, 1) to match 'actions', got {values.shape}"
        )
    values = values.astype(np.float64)
    finite = np.isfinite(values)
    if not finite.all():
        step = int(np.flatnonzero(~finite)[0])
        raise InterventionDataError(f"{where}/{key}: non-finite value {values[step]} at step {step}")
    return values


def _observations(demo: h5py.Group, steps: int, where: str, widths: dict[str, int] | None) -> np.ndarray:
    """``obs/<key>`` for every key of OBS_KEYS, side by side in that order: (T, obs_dim)."""
    columns = []
    for key in OBS_KEYS:
        values = np.asarray(_require(demo, f"obs/{key}", where), dtype=np.float64)
        if values.ndim == 1:
            values = values[:, None]
        if values.ndim != 2 or values.shape[0] != steps:
            raise InterventionDataError(
                f"{where}/obs/{key}: expected shape ({steps}, d) to match 'actions', got {values.shape}"
            )
        if widths is not None and values.shape[1] != widths[key]:
            raise InterventionDataError(f"{where}/obs/{key}: expected width {widths[key]}, got {values.shape[1]}")
        columns.append(values)
    return np.concatenate(columns, axis=1)


def _success(demo: h5py.Group, steps: int, where: str) -> bool:
    """``rewards`` (max > 0), else ``dones`` (any), else the demo's attribute ``success``."""
    if "rewards" in demo:
        return bool(_per_step(demo, "rewards", steps, where).max() > 0)
    if "dones" in demo:
        return bool(_per_step(demo, "dones", steps, where).any())
    if "success" in demo.attrs:
        value = np.asarray(demo.attrs["success"])
        if value.size != 1 or value.dtype.kind not in "biuf":
            raise InterventionDataError(f"{where}: attribute 'success': expected true/false, found {value!r}")
        return bool(value.item())
    raise InterventionDataError(f"{where}: no 'rewards', 'dones' or attribute 'success' to tell whether it succeeded")


def _require(group: h5py.Group, key: str, where: str) -> h5py.Dataset:
    if key not in group:
        raise InterventionDataError(f"{where}: missing key '{key}'")
    return group[key]


def _episode_rows(episode: dict, *, task: str, participant: str, source: str, index: int) -> pd.DataFrame:
    """One imported demo as rows of the intervention table (not yet validated)."""
    executed = episode["executed_action"]
    intervening = episode["intervening"]
    proposed = executed.copy()
    proposed[intervening] = np.nan  # not recorded during a takeover
    steps = executed.shape[0]
    return pd.DataFrame({
        "task": task,
        "participant": participant,
        "episode": index,
        "t": np.arange(steps),
        "observation": list(episode["observation"]),
        "policy_action": list(proposed),
        "executed_action": list(executed),
        "intervening": intervening,
        "learner_step": -1,
        "episode_success": episode["episode_success"],
        "source": source,
    })
