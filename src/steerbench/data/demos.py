"""Demonstrations in robomimic's HDF5 layout: writing, validating and loading.

The layout (robomimic's ``low_dim`` datasets)::

    data/                       attrs: total (transitions), env_args (JSON)
      demo_<i>/                 attrs: num_samples (T), model_file (MJCF XML of the scene)
        obs/<key>               (T, d)  observation before each action
        next_obs/<key>          (T, d)  observation after it
        actions                 (T, A)
        rewards                 (T,)
        dones                   (T,)    1 where the episode ended in success
        states                  (T, S)  MuJoCo's flattened state before each action

:func:`load_demos` reads a file (ours or a user's own robomimic ``low_dim``
file) into :class:`TransitionDataset`, the flat arrays the replay buffers take, and
refuses a file that lacks a key or has wrong shapes with a message naming the
file, the demo and the key.

``env_args`` is robomimic's: ``env_name``, ``type`` (1: robosuite) and
``env_kwargs``, exactly the keyword arguments of ``robosuite.make`` that rebuild
the environment (controller config included), so robomimic and robosuite's own
tools can recreate it and, with ``model_file``, restore each demo's scene
(docs/tasks.md, "Replaying the demos").  This project's own record (config, action
mode, versions) lives under ``env_args["steerbench"]``; files without it
(robomimic's own) are read all the same.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Sequence

import h5py
import numpy as np

from ..envs.tasks import OBS_KEYS
from ..errors import InputError


class DemoFileError(InputError):
    """A demonstration file that does not have the layout this project reads."""


@dataclass(frozen=True)
class TransitionDataset:
    """Flat, aligned transition arrays (float32 observations and actions)."""

    observations: np.ndarray  # (N, obs_dim)
    actions: np.ndarray  # (N, act_dim)
    rewards: np.ndarray  # (N,)
    next_observations: np.ndarray  # (N, obs_dim)
    terminals: np.ndarray  # (N,) 1.0 where the episode ended by success: no bootstrap
    episode_starts: np.ndarray  # (num_episodes,) index of each episode's first transition

    def __len__(self) -> int:
        return int(self.observations.shape[0])

    @property
    def num_episodes(self) -> int:
        return int(self.episode_starts.shape[0])


def write_demos(path: str | Path, episodes: Sequence[dict], env_args: dict) -> None:
    """Write episodes (as returned by :func:`steerbench.envs.scripted.rollout`) to ``path``.

    Each episode holds ``obs`` and ``states`` with one more entry than ``actions``
    (the final observation), and optionally ``model_file``, the scene's MJCF XML,
    stored as the demo's ``model_file`` attribute as robomimic does.  The file is
    written under a temporary name and renamed, so an interrupted run never leaves
    a half-written demo file behind.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    total = 0
    with h5py.File(tmp, "w") as f:
        data = f.create_group("data")
        for i, episode in enumerate(episodes):
            num = len(episode["actions"])
            group = data.create_group(f"demo_{i}")
            group.attrs["num_samples"] = num
            if episode.get("model_file"):
                group.attrs["model_file"] = episode["model_file"]
            obs = {k: np.stack([o[k] for o in episode["obs"]]) for k in OBS_KEYS}
            for key, values in obs.items():
                group.create_dataset(f"obs/{key}", data=values[:-1])
                group.create_dataset(f"next_obs/{key}", data=values[1:])
            group.create_dataset("actions", data=np.asarray(episode["actions"], dtype=np.float64))
            group.create_dataset("rewards", data=np.asarray(episode["rewards"], dtype=np.float64))
            group.create_dataset("dones", data=np.asarray(episode["dones"], dtype=np.int64))
            group.create_dataset("states", data=np.stack(episode["states"][:-1]))
            total += num
        data.attrs["total"] = total
        data.attrs["env_args"] = json.dumps(env_args)
    tmp.replace(path)


def demo_names(data: h5py.Group) -> list[str]:
    """``demo_<i>`` groups in numeric order (robomimic's own files sort this way)."""
    names = [name for name in data.keys() if re.fullmatch(r"demo_\d+", name)]  # not e.g. demo_mask
    return sorted(names, key=lambda name: int(name.split("_", 1)[1]))


def _require(group: h5py.Group, key: str, where: str) -> h5py.Dataset:
    if key not in group:
        raise DemoFileError(f"{where}: missing key '{key}'")
    return group[key]


def load_demos(
    path: str | Path,
    obs_keys: Iterable[str] = OBS_KEYS,
    obs_dims: dict[str, int] | None = None,
    action_dim: int | None = None,
) -> TransitionDataset:
    """Read a robomimic-layout HDF5 file into :class:`TransitionDataset`.

    ``obs_dims`` and ``action_dim``, when given, are the widths the caller's
    environment expects; a file whose data do not match is refused.
    """
    path = Path(path)
    if not path.is_file():
        raise DemoFileError(f"{path}: no such demonstration file")
    obs_keys = tuple(obs_keys)
    try:
        f = h5py.File(path, "r")
    except OSError as error:
        raise DemoFileError(f"{path}: not a readable HDF5 file ({error})") from None
    with f:
        if "data" not in f:
            raise DemoFileError(f"{path}: missing group 'data' (robomimic layout: data/demo_<i>/...)")
        names = demo_names(f["data"])
        if not names:
            raise DemoFileError(f"{path}: group 'data' holds no 'demo_<i>' groups")
        parts: dict[str, list[np.ndarray]] = {k: [] for k in ("obs", "next_obs", "actions", "rewards", "dones")}
        starts, offset = [], 0
        for name in names:
            where = f"{path}: data/{name}"
            demo = f["data"][name]
            actions = np.asarray(_require(demo, "actions", where))
            if actions.ndim != 2:
                raise DemoFileError(f"{where}/actions: expected shape (T, action_dim), got {actions.shape}")
            steps = actions.shape[0]
            parts["actions"].append(actions)
            if action_dim is not None and actions.shape[1] != action_dim:
                raise DemoFileError(
                    f"{where}/actions: expected {action_dim} action dimensions, got {actions.shape[1]}"
                )
            for group_name, target in (("obs", "obs"), ("next_obs", "next_obs")):
                columns = []
                for key in obs_keys:
                    values = np.asarray(_require(demo, f"{group_name}/{key}", where))
                    if values.ndim == 1:
                        values = values[:, None]
                    if values.ndim != 2 or values.shape[0] != steps:
                        raise DemoFileError(
                            f"{where}/{group_name}/{key}: expected shape ({steps}, d) to match 'actions', "
                            f"got {values.shape}"
                        )
                    if obs_dims is not None and key in obs_dims and values.shape[1] != obs_dims[key]:
                        raise DemoFileError(
                            f"{where}/{group_name}/{key}: expected width {obs_dims[key]}, got {values.shape[1]}"
                        )
                    columns.append(values)
                parts[target].append(np.concatenate(columns, axis=1))
            for key in ("rewards", "dones"):
                values = np.asarray(_require(demo, key, where)).reshape(-1)
                if values.shape[0] != steps:
                    raise DemoFileError(f"{where}/{key}: expected {steps} entries to match 'actions', got {values.shape[0]}")
                parts[key].append(values)
            starts.append(offset)
            offset += steps
    return TransitionDataset(
        observations=np.concatenate(parts["obs"]).astype(np.float32),
        actions=np.concatenate(parts["actions"]).astype(np.float32),
        rewards=np.concatenate(parts["rewards"]).astype(np.float32),
        next_observations=np.concatenate(parts["next_obs"]).astype(np.float32),
        terminals=np.concatenate(parts["dones"]).astype(np.float32),
        episode_starts=np.asarray(starts, dtype=np.int64),
    )


def read_env_args(path: str | Path) -> dict:
    """The ``env_args`` attribute robomimic stores on ``data`` (empty when absent)."""
    with h5py.File(path, "r") as f:
        raw = f["data"].attrs.get("env_args")
    return json.loads(raw) if raw else {}


def import_demos(source: str | Path, out: str | Path, obs_dims: dict[str, int], action_dim: int) -> TransitionDataset:
    """Check a user's robomimic ``low_dim`` file against the task, then copy it to ``out``."""
    import shutil

    transitions = load_demos(source, obs_dims=obs_dims, action_dim=action_dim)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    shutil.copyfile(source, tmp)
    tmp.replace(out)
    return transitions
