"""Make the warm-start demonstrations: scripted-expert episodes, only the successful ones."""

from __future__ import annotations

import time
from pathlib import Path

from dataclasses import dataclass, field

from ..config import ConfigError, job_from_settings, to_jsonable
from ..envs.scripted import ExpertNoise, make_expert, rollout
from ..envs.tasks import TASKS, EnvConfig, ManipulationEnv, robosuite_kwargs
from ..provenance import provenance
from .demos import write_demos
from ..errors import SteerbenchError


class NotEnoughDemos(SteerbenchError, RuntimeError):
    pass


@dataclass(frozen=True)
class DemoConfig:
    """``demos:`` block: how the warm-start demonstrations are made or where they come from."""

    source: str = "scripted"  # "scripted" or "file"
    file: str | None = None  # the robomimic low_dim HDF5 to use when source is "file"
    n_episodes: int = 25  # successful episodes kept (the paper warm-starts with 25)
    seed: int = 0  # episode i is reset with seed + i
    max_attempts: int = 100  # give up after this many episodes beyond n_episodes that failed
    noise: ExpertNoise = field(default_factory=ExpertNoise)

    def __post_init__(self) -> None:
        if self.source not in ("scripted", "file"):
            raise ConfigError(f"demos.source: expected 'scripted' or 'file', got {self.source!r}")
        if self.source == "file" and not self.file:
            raise ConfigError("demos.file: source is 'file', so a path to a robomimic low_dim HDF5 is required")
        if self.n_episodes < 1:
            raise ConfigError(f"demos.n_episodes: expected a positive integer, got {self.n_episodes}")


@dataclass(frozen=True)
class DemoJob:
    """What one ``steerbench demos`` call needs: the task's environment and the demo settings."""

    env: EnvConfig
    demos: DemoConfig


def demo_job_from_settings(settings, where: str = "--settings") -> DemoJob:
    return job_from_settings(DemoJob, settings, where)


def collect_demos(job: DemoJob, log=print) -> tuple[list[dict], dict]:
    """Roll out the scripted expert until ``n_episodes`` successes; returns them and a summary.

    Episode ``i`` is reset with seed ``demos.seed + i``, so the file is a pure
    function of the config.  Failed episodes are counted and dropped.
    """
    env = ManipulationEnv(job.env)
    expert = make_expert(env, noise=job.demos.noise, seed=job.demos.seed)
    kept, attempts, failures = [], 0, 0
    start = time.perf_counter()
    while len(kept) < job.demos.n_episodes:
        if failures > job.demos.max_attempts:
            raise NotEnoughDemos(
                f"demos: only {len(kept)} of {job.demos.n_episodes} {job.env.task} episodes succeeded "
                f"after {attempts} attempts (demos.max_attempts = {job.demos.max_attempts}); "
                "lower demos.noise or raise demos.max_attempts"
            )
        episode = rollout(env, expert, seed=job.demos.seed + attempts)
        attempts += 1
        if episode["success"]:
            kept.append(episode)
        else:
            failures += 1
        log(
            f"[demos {job.env.task}] episode {attempts}: {'success' if episode['success'] else 'failure'} "
            f"in {len(episode['actions'])} steps; kept {len(kept)}/{job.demos.n_episodes}"
        )
    env.close()
    summary = {
        "attempts": attempts,
        "successes": len(kept),
        "success_rate": len(kept) / attempts,
        "mean_length": sum(len(e["actions"]) for e in kept) / len(kept),
        "wall_s": time.perf_counter() - start,
    }
    return kept, summary


def env_args(job: DemoJob, summary: dict) -> dict:
    """robomimic's ``env_args`` (env_name, type 1 = robosuite, env_kwargs) plus our provenance.

    ``env_kwargs`` holds only what ``robosuite.make`` takes (the controller config
    included), so ``robosuite.make(env_name, **env_kwargs)`` rebuilds the
    environment; the action mode and everything else of ours is under ``steerbench``.
    """
    return {
        "env_name": TASKS[job.env.task].robosuite_name,
        "type": 1,
        "env_kwargs": robosuite_kwargs(job.env),
        "steerbench": {
            "env": to_jsonable(job.env),
            "demos": to_jsonable(job.demos),
            "summary": summary,
            **provenance(),
        },
    }


def make_demo_file(job: DemoJob, out: str | Path, log=print) -> dict:
    episodes, summary = collect_demos(job, log=log)
    write_demos(out, episodes, env_args(job, summary))
    log(
        f"[demos {job.env.task}] wrote {out}: {summary['successes']} episodes, scripted success rate "
        f"{summary['success_rate']:.1%} over {summary['attempts']} attempts, {summary['wall_s']:.1f} s"
    )
    return summary
