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


# -- a trained point-mass expert, shared by the expert tests ---------------------------

from steerbench.agents.sac import SACConfig  # noqa: E402
from point_mass import PointMassEnv, point_mass_demos  # noqa: E402
from steerbench.experts.train import ExpertConfig, ExpertTrainer  # noqa: E402

# RLPD's ensemble of 10 matters even here: with 4 members the policy oscillated between 40 % and 100 %.
TINY_SAC = SACConfig(hidden_dims=(64, 64), batch_size=128, utd_ratio=2, num_qs=10, init_temperature=0.01)


def tiny_config(**changes):
    base = dict(total_steps=3000, start_training=100, eval_every=1000, eval_episodes=20, log_every=1000,
                replay_capacity=5000, seed=0, sac=TINY_SAC)
    return ExpertConfig(**{**base, **changes})


def quiet(*_):
    pass


# The point-mass expert's budget: at 4000 steps three seeds stood at 85-90 % on one machine and another
# machine's numerics tipped seed 0 below; from 5000 all three succeed on every evaluation episode.
POINT_MASS_STEPS = 5000


@pytest.fixture(scope="session")
def trained_point_mass(tmp_path_factory):
    """A point-mass expert trained for POINT_MASS_STEPS steps: its folder and evaluation rows."""
    out = tmp_path_factory.mktemp("point_mass")
    rows = ExpertTrainer(PointMassEnv(), point_mass_demos(5), tiny_config(total_steps=POINT_MASS_STEPS), out,
                         log=quiet).run()
    return out, rows


# -- the Slurm test (tests/test_slurm.py) runs only when asked for -----------------------------

def pytest_collection_modifyitems(config, items):
    """Tests marked `slurm` start a real Slurm and take minutes: skipped unless named on the command line
    (`pytest tests/test_slurm.py`) or selected with `-m slurm`, so a plain `pytest` stays fast."""
    from pathlib import Path

    asked = "slurm" in (config.getoption("markexpr") or "") or any(
        Path(str(arg).split("::")[0]).name == "test_slurm.py" for arg in config.args)
    if asked:
        return
    skip = pytest.mark.skip(reason="a real Slurm run takes minutes: only with `pytest tests/test_slurm.py` "
                                   "or `pytest -m slurm`")
    for item in items:
        if item.get_closest_marker("slurm") is not None:
            item.add_marker(skip)
