"""Every job's settings, typed and checked before any job starts.

The schema (``workflow/schemas/config.schema.yaml``) checks names and basic
types; the typed configs check values (a decay in (0, 1), a positive budget,
...).  Checked only inside a job, a bad value would pass the schema and a dry
run, and Snakemake would delete the job's earlier outputs (a completed run's
``metrics.csv``) before the job failed.  :func:`check_every_job` builds each
job's typed settings exactly as its CLI command does, for every task and every
run of the grid, and raises one :class:`ConfigError` that names each bad
setting; the Snakefile calls it while it builds the DAG.

:func:`run_job` is the one parser of a run's settings, shared by
``steerbench run`` and the check; :func:`runs_block` types its ``runs:``
block, which configures two layers: the loop's schedule and what every
learner shares.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

from .config import (ConfigError, algorithm_block_for_task, dataclass_from_mapping, dataclasses_from_mapping,
                     demo_block_for_task, env_block_for_task, expert_block_for_task, run_grid, run_settings_for)
from .errors import InputError

RUN_SETTINGS_KEYS = ("env", "runs", "algorithm", "humans")


@dataclass(frozen=True)
class RunJob:
    """A run's typed settings: environment, loop, learners, the algorithm's block, the simulated human and the panel."""

    env: Any  # envs.tasks.EnvConfig
    run: Any  # runs.loop.RunConfig: the loop's half of the runs: block
    learner: Any  # algorithms.base.LearnerSettings: the learners' half of the runs: block
    algorithm: Any  # the algorithm's config dataclass
    human: Any  # humans.models.SimulatedHumanConfig
    panel: Any  # humans.panel.PanelConfig


def run_job(settings: Any, task: str, algorithm: str, human: str | None = None) -> RunJob:
    """A run's settings (``config.run_settings_for``, or ``--settings``) as typed configs; bad ones raise by name."""
    parts, problems = _run_parts(settings, task, algorithm, human)
    if problems:
        raise ConfigError("; ".join(problems))
    return RunJob(**parts)


def runs_block(runs: Any, where: str = "runs") -> tuple:
    """The ``runs:`` block of one run (``config.run_block_for_task``) typed as its two halves: the loop's schedule
    (``runs.loop.RunConfig``) and the settings every learner shares (``algorithms.base.LearnerSettings``)."""
    from .algorithms.base import LearnerSettings
    from .runs.loop import RunConfig

    return dataclasses_from_mapping((RunConfig, LearnerSettings), runs, where)


def _run_parts(settings: Any, task: str, algorithm: str, human: str | None) -> tuple[dict, list[str]]:
    """Each part of a run's settings typed on its own, so that every bad part is reported, not the first only."""
    from .algorithms import algorithm_config
    from .envs.tasks import EnvConfig
    from .humans.models import SimulatedHumanConfig
    from .humans.panel import PanelConfig

    if not isinstance(settings, dict) or set(settings) != set(RUN_SETTINGS_KEYS):
        raise ConfigError(f"--settings: expected a mapping with keys {list(RUN_SETTINGS_KEYS)}")
    humans = settings["humans"]
    if not isinstance(humans, dict) or not {"parameters", "gates", "action_noise", "panel"} <= set(humans):
        raise ConfigError("humans: expected a mapping with parameters, gates, action_noise and panel")

    def env():
        config = dataclass_from_mapping(EnvConfig, settings["env"], "env")
        if config.task != task:
            raise ConfigError(f"--settings: env.task is {config.task!r} but --task is {task!r}")
        return config

    builders = {
        "env": env,
        "runs": lambda: runs_block(settings["runs"]),
        "algorithm": lambda: algorithm_config(algorithm, settings["algorithm"]),
        "human": lambda: dataclass_from_mapping(
            SimulatedHumanConfig, {k: humans[k] for k in ("parameters", "gates", "action_noise")}, "humans"),
        "panel": lambda: dataclass_from_mapping(PanelConfig, humans["panel"], "humans.panel"),
    }
    parts, problems = {}, []
    if human is not None:
        _collect(problems, lambda: _check_human(human))
    for name, build in builders.items():
        parts[name] = _collect(problems, build)
    parts["run"], parts["learner"] = parts.pop("runs") or (None, None)
    return parts, problems


def _collect(problems: list[str], build: Callable[[], Any]) -> Any:
    """``build()``, or None with its error's message appended to ``problems``."""
    try:
        return build()
    except KeyError as error:
        problems.append(f"missing key {error}")
    except (InputError, ValueError, TypeError) as error:
        problems.append(str(error))
    return None


def _check_algorithm_blocks(resolved: dict) -> None:
    """Every block under ``algorithms:`` names a registered algorithm and types as its config on every task."""
    from .algorithms import ALGORITHMS, algorithm_config

    for name in resolved.get("algorithms") or {}:
        if name not in ALGORITHMS:
            raise ConfigError(f"algorithms.{name}: not a registered algorithm; registered: {sorted(ALGORITHMS)} "
                              f"(a new one's module must be imported in algorithms/__init__.py)")
        for task in resolved["tasks"]:
            algorithm_config(name, algorithm_block_for_task(resolved, name, task))


def _human_config(humans: dict):
    from .humans.models import SimulatedHumanConfig

    return dataclass_from_mapping(SimulatedHumanConfig, {k: humans[k] for k in ("parameters", "gates", "action_noise")
                                                          if k in humans}, "humans")


def run_human_names() -> tuple[str, ...]:
    """Who may supervise a learning run: every simulated human model, or a real person live."""
    from .humans.models import human_model_names
    from .runs.mixture import PERSON

    return (*human_model_names(), PERSON)


def _check_human(name: str, in_grid: bool = False) -> None:
    from .runs.mixture import PERSON

    if in_grid and name == PERSON:
        simulated = [n for n in run_human_names() if n != PERSON]
        raise ConfigError(f"human model {PERSON!r}: a real person supervises a run live (steerbench run --human "
                          f"{PERSON}), so it cannot be a run of the grid; expected one of {simulated}")
    known = list(run_human_names())
    if name not in known:
        raise ConfigError(f"human model {name!r}: expected one of {known}")


def _check_fitted(name: str, fit, human_config) -> None:
    """A grid run's gate whose parameters come from the fit (humans.parameters: fitted) must be one it fits."""
    from .humans.gates import GATES
    from .humans.models import fitted_as

    if name not in GATES or human_config.parameters != "fitted":
        return
    source = fitted_as().get(name, name)
    if source not in fit.gates:
        by = f"the fit of gate {source!r}" if source != name else "its fit"
        raise ConfigError(f"humans.fit.gates: the grid's runs with human model {name!r} take their parameters from "
                          f"{by}, which this list leaves out ({list(fit.gates)}); add {source!r} to it (or set it "
                          f"to null: every registered gate), or give the runs humans.parameters: config")


def check_every_job(resolved: dict, where: str = "config") -> None:
    """Build every job's typed settings for this resolved scale; one ConfigError naming each bad setting."""
    from .data.scripted_demos import demo_job_from_settings
    from .experts.train import expert_job_from_settings
    from .humans.fitting import FitConfig
    from .humans.panel import PanelConfig

    jobs_of: dict[str, list[str]] = {}  # message -> the jobs it would fail

    def attempt(job: str, build: Callable[[], Any]) -> None:
        problems: list[str] = []
        _collect(problems, build)
        for message in problems:
            jobs_of.setdefault(message, []).append(job)

    for task in resolved["tasks"]:
        attempt(f"demos {task}", lambda: demo_job_from_settings(
            {"env": env_block_for_task(resolved, task), "demos": demo_block_for_task(resolved, task)}))
        attempt(f"expert {task}", lambda: expert_job_from_settings(
            {"env": env_block_for_task(resolved, task), "experts": expert_block_for_task(resolved, task)}))
    attempt("algorithms", lambda: _check_algorithm_blocks(resolved))
    humans = resolved.get("humans", {})
    human_config = []
    attempt("humans.gates", lambda: human_config.append(_human_config(humans)))
    attempt("panel", lambda: dataclass_from_mapping(PanelConfig, humans.get("panel", {}), "humans.panel"))
    fit = []
    attempt("fit-humans", lambda: fit.append(dataclass_from_mapping(FitConfig, humans.get("fit", {}), "humans.fit")))
    runs = []
    attempt("runs.grid", lambda: runs.extend(run_grid(resolved)))
    # A run's settings depend on its task and algorithm only; its human adds just a name to check.
    first_human = {}
    for run in runs:
        first_human.setdefault((run["task"], run["algorithm"]), run["human"])
    for (task, algorithm), human in first_human.items():
        settings = []
        attempt(f"run {task}/{algorithm}", lambda: settings.append(run_settings_for(resolved, task, algorithm)))
        for message in _run_parts(settings[0], task, algorithm, None)[1] if settings else ():
            jobs_of.setdefault(message, []).append(f"run {task}/{algorithm}")
    for human in dict.fromkeys(run["human"] for run in runs):
        attempt("runs.grid", lambda: _check_human(human, in_grid=True))
        if fit and human_config:
            attempt("fit-humans", lambda: _check_fitted(human, fit[0], human_config[0]))
    if jobs_of:
        lines = [f"{message}  [{', '.join(jobs[:3])}{f' and {len(jobs) - 3} more' if len(jobs) > 3 else ''}]"
                 for message, jobs in jobs_of.items()]
        raise ConfigError(f"{where}: {len(lines)} setting(s) would fail their jobs, so no job was started:\n  "
                          + "\n  ".join(lines))
