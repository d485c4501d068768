"""The expert bundle: pi*, Q*, V* and the human's corrective policy pi_h for one task.

Loaded from an expert folder (``results/<scale>/experts/<task>/``) through its
``selected.json``.  Every function is batched and jitted, because simulated
humans call them every env step:

- ``pi_star(obs)``: the best checkpoint's deterministic action, tanh(mean);
- ``q_star(obs, actions)``: that checkpoint's critic, mean over the ensemble;
- ``v_star(obs)``: E_{a ~ pi*(.|s)} Q*(s, a), a Monte-Carlo average over
  ``v_samples`` actions drawn from pi*'s stochastic policy with a fixed key, so
  the same state always gets the same value;
- ``pi_h(obs)``: the deterministic action of the 50-70 % checkpoint.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import cached_property, partial
from pathlib import Path

import jax
import jax.numpy as jnp
import numpy as np

from ..agents.sac import SACAgent
from ..config import dataclass_from_mapping, env_block_for_task, expert_block_for_task, load_config_file, resolve_scale
from ..data.expert_eval import TRAINED, read_eval_table
from ..envs.tasks import ACTION_DIMS, EnvConfig, obs_key_dims
from ..runs.checkpoint import agent_from_checkpoint
from .train import ExpertConfig, expert_job_from_settings
from ..errors import InputError

V_SAMPLES = 16  # actions per state in the Monte-Carlo estimate of V*
V_KEY = 0  # fixed PRNG key for those samples


def load_agent(path: Path, template: SACAgent) -> SACAgent:
    if not path.is_file():
        raise InputError(f"{path}: checkpoint missing; expected a file saved by the expert's training or distillation "
                         f"(selected.json and eval.csv name checkpoints by step)")
    return agent_from_checkpoint(template, path.read_bytes(), str(path))


@dataclass(frozen=True)
class CheckpointLoader:
    """Loads a checkpoint (a path relative to ``expert_dir``) into an agent of the run's network shape."""

    expert_dir: str | Path
    env: EnvConfig
    experts: ExpertConfig

    @cached_property
    def template(self) -> SACAgent:
        """An agent of the checkpoints' shape to load them into (its own initial parameters never show)."""
        return self.fresh_agent(0)

    def fresh_agent(self, seed: int) -> SACAgent:
        """A newly initialised agent of the expert's shape, from ``seed``."""
        obs_dim = sum(obs_key_dims(self.env.task).values())
        return SACAgent.create(seed, obs_dim, ACTION_DIMS[self.env.action_mode], self.experts.sac)

    def __call__(self, relative: str) -> SACAgent:
        return load_agent(Path(self.expert_dir) / relative, self.template)

    @classmethod
    def for_task(cls, config_path: str | Path, scale: str, task: str,
                 expert_dir: str | Path | None = None) -> "CheckpointLoader":
        """The loader of ``task``'s expert checkpoints with the env and network that ``config_path`` gives the
        expert rule at ``scale`` (default folder: ``results/<scale>/experts/<task>``), for scripts that
        probe an expert being trained."""
        resolved = resolve_scale(load_config_file(config_path), scale)
        job = expert_job_from_settings({"env": env_block_for_task(resolved, task),
                                        "experts": expert_block_for_task(resolved, task)})
        return cls(expert_dir or f"results/{scale}/experts/{task}", job.env, job.experts)

    @staticmethod
    def add_arguments(parser) -> None:
        """The arguments of a probe script that names an expert being trained (see :meth:`from_arguments`)."""
        parser.add_argument("--task", required=True)
        parser.add_argument("--expert-dir", help="default: results/<scale>/experts/<task>")
        parser.add_argument("--config", default="config.yaml")
        parser.add_argument("--scale", default="lite")

    @classmethod
    def from_arguments(cls, args) -> "CheckpointLoader":
        """The loader the arguments of :meth:`add_arguments` name."""
        return cls.for_task(args.config, args.scale, args.task, args.expert_dir)


@dataclass(frozen=True)
class ExpertBundle:
    task: str
    star: SACAgent
    human: SACAgent
    selection: dict
    loader: CheckpointLoader
    v_samples: int = V_SAMPLES

    @classmethod
    def load(cls, expert_dir: str | Path, v_samples: int = V_SAMPLES) -> "ExpertBundle":
        expert_dir = Path(expert_dir)
        selected_path = expert_dir / "selected.json"
        if not selected_path.is_file():
            raise InputError(f"{selected_path}: no selection; run the expert rule first")
        selection = json.loads(selected_path.read_text())
        try:
            run = selection["run"]
            env = dataclass_from_mapping(EnvConfig, run["env"], f"{selected_path}: run.env")
            experts = dataclass_from_mapping(ExpertConfig, run["experts"], f"{selected_path}: run.experts")
        except KeyError as missing:
            raise InputError(f"{selected_path}: missing key {missing}") from None
        load = CheckpointLoader(expert_dir, env, experts)
        star, human = load(selection["pi_star"]["checkpoint"]), load(selection["pi_h"]["checkpoint"])
        return cls(task=env.task, star=star, human=human, selection=selection, loader=load, v_samples=v_samples)

    @property
    def env(self) -> EnvConfig:
        """The environment the experts were trained in (task, action mode, horizon)."""
        return self.loader.env

    @property
    def action_dim(self) -> int:
        return ACTION_DIMS[self.env.action_mode]

    @property
    def discount(self) -> float:
        return self.loader.experts.sac.discount

    def stages(self) -> list[dict]:
        """Checkpoints along the expert's learning curve: step, eval_success_rate, checkpoint (relative path).

        A shipped expert lists the stages it keeps in ``selected.json``; a trained
        one has a checkpoint at every evaluation in ``eval.csv``.
        """
        if "stages" in self.selection:
            return [dict(stage) for stage in self.selection["stages"]]
        rows = read_eval_table(Path(self.loader.expert_dir) / "eval.csv")
        return [  # a distilled student is no stage of learning
            {"step": int(r.step), "eval_success_rate": float(r.success_rate), "checkpoint": f"checkpoints/step_{int(r.step)}.msgpack"}
            for r in rows[rows["kind"] == TRAINED].itertuples()
        ]

    def load_stage(self, checkpoint: str) -> SACAgent:
        """One stage's agent (its actor at least), from a path relative to the expert folder."""
        return self.loader(checkpoint)

    def pi_star(self, observations) -> np.ndarray:
        return np.asarray(self.star.eval_actions(jnp.asarray(observations)))

    def pi_h(self, observations) -> np.ndarray:
        return np.asarray(self.human.eval_actions(jnp.asarray(observations)))

    def q_star(self, observations, actions) -> np.ndarray:
        return np.asarray(mean_q(self.star, jnp.asarray(observations), jnp.asarray(actions)))

    def v_star(self, observations) -> np.ndarray:
        return np.asarray(monte_carlo_value(self.star, jnp.asarray(observations), self.v_samples))


@jax.jit
def mean_q(agent: SACAgent, observations, actions):
    return agent.q_values(observations, actions).mean(axis=0)


@partial(jax.jit, static_argnames="samples")
def monte_carlo_value(agent: SACAgent, observations, samples: int):
    """Mean of Q*(s, a) over ``samples`` actions a ~ pi*(.|s) (:func:`common_random_value`)."""
    means, log_stds = agent.actor.apply_fn({"params": agent.actor.params}, observations)
    return common_random_value(means, log_stds, lambda actions: agent.q_values(observations, actions).mean(axis=0), samples)


def common_random_value(means, log_stds, q, samples: int):
    """Mean of ``q(a)`` over ``samples`` actions a = tanh(mean + std * eps) of the tanh-Gaussian.

    The same ``samples`` standard-normal draws (key ``V_KEY``) are used for
    every state (common random numbers), so V*(s) depends on s alone, not on
    its position in the batch or on the batch's size.  Traced inside jit by
    :func:`monte_carlo_value` and by the gates' signals.
    """
    noise = jax.random.normal(jax.random.PRNGKey(V_KEY), (samples, means.shape[-1]))
    return jax.vmap(lambda eps: q(jnp.tanh(means + jnp.exp(log_stds) * eps)))(noise).mean(axis=0)
