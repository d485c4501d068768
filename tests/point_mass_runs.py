"""A tiny point-mass run for the algorithm tests: a scripted human and a loop factory.

Also a script: ``python tests/point_mass_runs.py ALGORITHM OUT_DIR`` runs one
such run to completion (the SIGKILL resume test starts it in a subprocess).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import yaml

from steerbench.agents.bc import BCConfig
from steerbench.agents.sac import SACConfig
from steerbench.algorithms import LearnerSettings, LearnerSpec, make_algorithm
from steerbench.config import algorithm_block_for_task, resolve_scale
from point_mass import PointMassEnv, point_mass_demos
from steerbench.runs.loop import InteractiveLoop, RunConfig
from steerbench.runs.mixture import Decision

TINY_SAC = SACConfig(hidden_dims=(32, 32), batch_size=32, utd_ratio=2, num_qs=2)
TINY_BC = BCConfig(hidden_dims=(32, 32), batch_size=32)


class ScriptedHuman:
    """Takes over for 4 steps, with probability 0.3, when the learner pushes away from the goal."""

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng(seed)
        self.left = 0

    def decide(self, observation, policy_action) -> Decision:
        toward = np.clip([(observation[1] - observation[0]) / 0.1], -1, 1).astype(np.float32)
        if self.left > 0:
            self.left -= 1
            return Decision(True, toward)
        if np.sign(policy_action[0]) != np.sign(toward[0]) and self.rng.random() < 0.3:
            self.left = 3
            return Decision(True, toward)
        return Decision(False)


def tiny_run_config(**changes) -> RunConfig:
    base = dict(total_steps=300, eval_every=100, eval_episodes=4, log_every=100)
    return RunConfig(**{**base, **changes})


def tiny_learner_settings(**changes) -> LearnerSettings:
    base = dict(start_training=50, replay_capacity=2000, sac=TINY_SAC, bc=TINY_BC)
    return LearnerSettings(**{**base, **changes})


CONFIG = resolve_scale(yaml.safe_load((Path(__file__).resolve().parents[1] / "config.yaml").read_text()), "smoke")


def algorithm_settings(name: str) -> dict:
    """config.yaml's block for ``name`` as a Lift run reads it: the contract test runs each algorithm's own block."""
    return algorithm_block_for_task(CONFIG, name, "lift")


def point_mass_loop(name: str, out_dir, seed: int = 0, config: RunConfig | None = None,
                    learner: LearnerSettings | None = None, log=lambda *_: None):
    config = config or tiny_run_config()
    spec = LearnerSpec.of(learner or tiny_learner_settings(), obs_dim=2, action_dim=1, demos=point_mass_demos(3),
                          seed=seed)
    algorithm = make_algorithm(name, spec, algorithm_settings(name))
    return InteractiveLoop(PointMassEnv(), PointMassEnv(), algorithm, ScriptedHuman(), config, out_dir, seed=seed,
                           record={"settings": {"algorithm": name, "seed": seed}}, source="simulated human: scripted",
                           log=log)


if __name__ == "__main__":
    point_mass_loop(sys.argv[1], sys.argv[2], config=tiny_run_config(total_steps=int(sys.argv[3])),
                    log=lambda line: print(line, flush=True)).run()
