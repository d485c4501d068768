"""Typed configuration machinery: load, merge scales, resolve per task, build dataclasses from mappings.

This module is machinery only: it imports nothing from the package, and each
settings dataclass lives beside the code it configures (``EnvConfig`` in
``envs/tasks.py``, ``DemoConfig`` in ``data/scripted_demos.py``,
``ExpertConfig`` in ``experts/train.py``, the humans' in ``humans/``).  The
Snakefile resolves scales and per-task values with the functions here too, so
the resolution exists once.

``config.yaml`` (checked by ``workflow/schemas/config.schema.yaml`` before any
job runs) is the source of the values; the Snakemake rules hand each CLI
subcommand the resolved block it needs as JSON (``--settings``), and
:func:`job_from_settings` turns that into those dataclasses, refusing
unknown keys and wrong types with a message naming the field.  Calling the CLI
by hand works the same way, or with ``--config config.yaml --scale lite``.
"""

from __future__ import annotations

import copy
import dataclasses
import json
import re
import types
import typing
from pathlib import Path
from typing import Any

import yaml

from .errors import InputError



class ConfigError(InputError):
    """A configuration value that is missing, unknown or of the wrong type."""


# A task, algorithm or human model name as config.schema.yaml allows it: the Snakefile's wildcards, the
# plots' run paths (plots/run_curves.RUN_NAME) and the registries (checked when a name is registered) use it.
NAME = "[a-z][a-z0-9_]*"


def registry_name(kind: str, name: str) -> str:
    """``name`` if it may name a ``kind`` in config.yaml and in a run's path, else a ValueError saying why."""
    if not (isinstance(name, str) and re.fullmatch(NAME, name)):
        raise ValueError(f"{kind} name {name!r}: expected lower-case letters, digits and underscores, starting "
                         f"with a letter ({NAME}): config.yaml's schema and the rules' run paths allow no other")
    return name


def _check_type(value: Any, annotation: Any, where: str) -> Any:
    origin = typing.get_origin(annotation)
    if origin in (typing.Union, types.UnionType):
        options = typing.get_args(annotation)
        if value is None and type(None) in options:
            return None
        errors = []
        for option in options:
            if option is type(None):
                continue
            try:
                return _check_type(value, option, where)
            except ConfigError as error:
                errors.append(str(error))
        raise ConfigError(errors[0])
    if origin is tuple:
        item_type = typing.get_args(annotation)[0]
        if not isinstance(value, (list, tuple)):
            raise ConfigError(f"{where}: expected a list, got {value!r}")
        return tuple(_check_type(item, item_type, f"{where}[{i}]") for i, item in enumerate(value))
    if dataclasses.is_dataclass(annotation):
        return dataclass_from_mapping(annotation, value, where)
    if annotation is bool:
        if not isinstance(value, bool):
            raise ConfigError(f"{where}: expected true or false, got {value!r}")
        return value
    if annotation is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{where}: expected an integer, got {value!r}")
        return value
    if annotation is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: expected a number, got {value!r}")
        return float(value)
    if annotation is str:
        if not isinstance(value, str):
            raise ConfigError(f"{where}: expected a string, got {value!r}")
        return value
    return value


def _check_keys(mapping: Any, known: set[str], where: str) -> None:
    if not isinstance(mapping, dict):
        raise ConfigError(f"{where}: expected a mapping, got {mapping!r}")
    unknown = sorted(set(mapping) - known)
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {unknown}; expected some of {sorted(known)}")


def _field_names(cls: type) -> set[str]:
    return {f.name for f in dataclasses.fields(cls)}


def dataclass_from_mapping(cls: type, mapping: Any, where: str) -> Any:
    """Build dataclass ``cls`` from a mapping, naming ``where.field`` in every error."""
    _check_keys(mapping, _field_names(cls), where)
    hints = typing.get_type_hints(cls)
    values = {name: _check_type(value, hints[name], f"{where}.{name}") for name, value in mapping.items()}
    try:
        return cls(**values)
    except (ValueError, TypeError) as error:
        raise ConfigError(_located(str(error), where, _field_names(cls))) from None


def _located(message: str, where: str, fields: set[str]) -> str:
    """A dataclass's own check message put at the setting's path in the config.

    A config's checks name the field they refuse, after whatever block name
    its author gave it ("sac.num_min_qs: ...", "decay: ..."); the same class
    may sit at several paths (SAC's block under ``experts`` and ``runs``, one
    config shared by ``steer`` and ``steer_no_decay``), so the name in front
    is replaced by the path it was read from ("experts.sac.num_min_qs: ...").
    """
    token, space, rest = message.partition(" ")
    path = token.rstrip(":,")
    segments = path.split(".")
    for i, segment in enumerate(segments):
        if segment in fields:  # the path from the first field on: "fit.grids.stagnation" -> "grids.stagnation"
            return f"{where}.{'.'.join(segments[i:])}{token[len(path):]}{space}{rest}"
    return message if message.startswith(where) else f"{where}: {message}"


def dataclasses_from_mapping(classes: tuple[type, ...], mapping: Any, where: str) -> tuple:
    """One block that configures several layers, split by field name: each of ``classes`` built from its own
    fields' keys (as :func:`dataclass_from_mapping` would), a key none of them has refused."""
    _check_keys(mapping, set().union(*map(_field_names, classes)), where)
    return tuple(dataclass_from_mapping(cls, {key: value for key, value in mapping.items() if key in _field_names(cls)},
                                        where) for cls in classes)


def deep_merge(base: dict, override: dict) -> dict:
    """``base`` with ``override`` merged in, recursively (a scale block over the defaults)."""
    merged = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = deep_merge(merged[key], value)
        else:
            merged[key] = copy.deepcopy(value)
    return merged


def resolve_scale(config: dict, scale: str | None = None) -> dict:
    """The config with ``scales[<scale>]`` merged over the top-level blocks (mirrors common.smk)."""
    scale = scale or config.get("scale", "smoke")
    scales = config.get("scales", {})
    if scale not in scales:
        raise ConfigError(f"scale: expected one of {sorted(scales)}, got {scale!r}")
    resolved = deep_merge({k: v for k, v in config.items() if k != "scales"}, scales[scale])
    resolved["scale"] = scale
    return resolved


def per_task(value: Any, task: str, where: str) -> Any:
    """``value`` itself, or its entry for ``task`` when it is given per task (a mapping); a mapping without
    ``task`` is refused (read as None it would silently drop the setting, a memory limit becoming no limit)."""
    if not isinstance(value, dict):
        return value
    if task not in value:
        raise ConfigError(f"{where}: given per task, as {sorted(value)}, but has no entry for task {task!r}; "
                          f"expected one value or one per task")
    return value[task]


def env_block_for_task(resolved: dict, task: str) -> dict:
    """The ``env:`` block with the per-task horizon, action mode and placement picked out (mirrored in common.smk)."""
    env = dict(resolved["env"])
    horizons = env.pop("horizon", {}) or {}
    env["action_mode"] = per_task(env.get("action_mode", "osc_pose"), task, "env.action_mode")
    placements = env.pop("placement", None) or {}  # always per task: a placement is itself a mapping
    if placements.get(task) is not None:
        env["placement"] = placements[task]
    return {**env, "task": task, "horizon": horizons.get(task)}


def demo_block_for_task(resolved: dict, task: str) -> dict:
    """The ``demos:`` block for one task: its file (if any), its episode count and its ``by_task`` overrides
    (noise, seed, max_attempts) merged in (mirrored in common.smk)."""
    demos = dict(resolved["demos"])
    overrides = (demos.pop("by_task", None) or {}).get(task) or {}
    demos = deep_merge(demos, overrides)
    demos["n_episodes"] = per_task(demos.get("n_episodes", 25), task, "demos.n_episodes")
    files = demos.pop("files", {}) or {}
    demos["file"] = files.get(task)
    demos["source"] = "file" if demos["file"] else "scripted"
    return demos


def expert_block_for_task(resolved: dict, task: str) -> dict:
    """The ``experts:`` block for one task: its step budget, and its ``by_task`` overrides merged in."""
    experts = dict(resolved["experts"])
    budgets = experts.pop("total_steps")
    overrides = (experts.pop("by_task", None) or {}).get(task) or {}
    return deep_merge({**experts, "total_steps": budgets[task]}, overrides)


RUN_GRID_KEYS = ("grid", "threads")  # how the DAG lays out and schedules runs, not how one run behaves


def run_block_for_task(resolved: dict, task: str) -> dict:
    """The ``runs:`` block for one run on ``task``: its step budget and evaluation spacing picked out,
    the grid keys dropped."""
    runs = {k: v for k, v in resolved["runs"].items() if k not in RUN_GRID_KEYS}
    runs["total_steps"] = per_task(runs["total_steps"], task, "runs.total_steps")
    runs["eval_every"] = per_task(runs["eval_every"], task, "runs.eval_every")
    return runs


def algorithm_block_for_task(resolved: dict, algorithm: str, task: str) -> dict:
    """``algorithms.<algorithm>`` with every per-task value (a mapping such as ``{lift: 5e-4, can: 1e-4}``)
    picked out for ``task``."""
    block = (resolved.get("algorithms") or {}).get(algorithm) or {}
    return {key: per_task(value, task, f"algorithms.{algorithm}.{key}") for key, value in block.items()}


def run_settings_for(resolved: dict, task: str, algorithm: str) -> dict:
    """Everything one `steerbench run` needs besides its paths: env, runs, algorithm and humans blocks."""
    humans = resolved["humans"]
    return {
        "env": env_block_for_task(resolved, task),
        "runs": run_block_for_task(resolved, task),
        "algorithm": algorithm_block_for_task(resolved, algorithm, task),
        "humans": {key: humans[key] for key in ("parameters", "gates", "action_noise", "panel")},
    }


def run_grid(resolved: dict) -> list[dict]:
    """The runs the DAG makes: the union of the ``runs.grid`` blocks, each a product of tasks x algorithms
    x humans x seeds (``tasks: null`` is every task of the scale), in a stable order without repeats."""
    seen, runs = set(), []
    for i, block in enumerate(resolved["runs"]["grid"]):
        tasks = block.get("tasks") or resolved["tasks"]
        for task in tasks:
            if task not in resolved["tasks"]:
                raise ConfigError(f"runs.grid[{i}].tasks: {task!r} is not among this scale's tasks {resolved['tasks']}")
            for algorithm in block["algorithms"]:
                for human in block["humans"]:
                    for seed in block["seeds"]:
                        key = (task, algorithm, human, int(seed))
                        if key not in seen:
                            seen.add(key)
                            runs.append(dict(zip(("task", "algorithm", "human", "seed"), key)))
    return runs


def job_from_settings(job_cls: type, settings: Any, where: str = "--settings") -> Any:
    """A job dataclass (``DemoJob``, ``ExpertJob``) from its settings mapping, one block per field."""
    names = [f.name for f in dataclasses.fields(job_cls)]
    if not isinstance(settings, dict) or set(settings) != set(names):
        raise ConfigError(f"{where}: expected a mapping with keys {' and '.join(repr(n) for n in names)}")
    hints = typing.get_type_hints(job_cls)
    return job_cls(**{name: dataclass_from_mapping(hints[name], settings[name], name) for name in names})


def load_config_file(path: str | Path) -> dict:
    path = Path(path)
    try:
        with open(path) as handle:
            config = yaml.safe_load(handle)
    except FileNotFoundError:
        raise ConfigError(f"{path}: no such config file") from None
    except yaml.YAMLError as error:
        raise ConfigError(f"{path}: not valid YAML ({error})") from None
    if not isinstance(config, dict):
        raise ConfigError(f"{path}: expected a mapping at the top level")
    return config


def parse_settings(text: str) -> dict:
    try:
        return json.loads(text)
    except json.JSONDecodeError as error:
        raise ConfigError(f"--settings: not valid JSON ({error})") from None


def to_jsonable(obj: Any) -> Any:
    """A dataclass (nested) as plain JSON-able values, for run records."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    return obj
