"""Shared fixtures.  Environments are expensive to build (~1 s), so each task's is built once."""

import os

os.environ.setdefault("MUJOCO_GL", "disable")

import pytest

from steerbench.envs.tasks import EnvConfig, ManipulationEnv

TASK_NAMES = ("lift", "can", "square")


@pytest.fixture(scope="session")
def env_cache():
    built: dict[tuple, ManipulationEnv] = {}

    def get(task: str, **kwargs) -> ManipulationEnv:
        key = (task, tuple(sorted(kwargs.items())))
        if key not in built:
            built[key] = ManipulationEnv(EnvConfig(task=task, **kwargs))
        return built[key]

    yield get
    for env in built.values():
        env.close()
