"""The demos job: scripted demonstrations for a task, or a user's robomimic file imported and checked."""

from __future__ import annotations

from pathlib import Path
from typing import Callable


def make_demos(settings: dict, task: str, out: str | Path, log: Callable[[str], None] = print) -> None:
    """Write ``out`` from the resolved ``env`` and ``demos`` blocks: scripted episodes, or ``demos.file`` imported."""
    from ..config import ConfigError
    from ..data.demos import import_demos
    from ..data.scripted_demos import demo_job_from_settings, make_demo_file
    from ..envs.tasks import ACTION_DIMS, obs_key_dims

    job = demo_job_from_settings(settings)
    if job.env.task != task:
        raise ConfigError(f"--settings: env.task is {job.env.task!r} but --task is {task!r}")
    if job.demos.source == "file":
        transitions = import_demos(job.demos.file, out, obs_key_dims(task), ACTION_DIMS[job.env.action_mode])
        log(f"[demos {task}] imported {job.demos.file}: {transitions.num_episodes} episodes, "
            f"{len(transitions)} transitions -> {out}")
        return
    make_demo_file(job, out)
