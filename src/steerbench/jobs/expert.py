"""The expert job: an RLPD expert trained from a task's demos, or the shipped one installed and verified."""

from __future__ import annotations

from pathlib import Path
from typing import Callable


def train_expert(settings: dict, task: str, out_dir: str | Path, demos: str | None = None,
                 install_from: str | None = None, log: Callable[[str], None] = print) -> dict:
    """Train (resuming from ``out_dir``/state.pkl) or install, then choose pi* and pi_h; the selection.

    Training: when it has finished, pi* and pi_h are chosen on the evaluation seeds and measured again on
    the held-out test seeds; ``selected.json`` in ``out_dir`` has both and the run's record.  Installing
    (``install_from``, a shipped expert folder): the checkpoints are copied and their success verified.
    """
    from ..config import ConfigError, to_jsonable
    from ..data.demos import load_demos
    from ..envs.tasks import ACTION_DIMS, ManipulationEnv, obs_key_dims
    from ..experts.bundle import CheckpointLoader
    from ..experts.distill import distill_expert
    from ..experts.train import (ExpertTrainer, expert_job_from_settings, measure_selection, remeasure_pi_h,
                                 select_checkpoints, write_selection)
    from ..provenance import provenance
    from .common import demo_provenance

    job = expert_job_from_settings(settings)
    if job.env.task != task:
        raise ConfigError(f"--settings: env.task is {job.env.task!r} but --task is {task!r}")
    env = ManipulationEnv(job.env)
    if install_from:
        from ..experts.shipped import install_expert

        record = {"env": to_jsonable(job.env), "experts": to_jsonable(job.experts)}
        template = CheckpointLoader(out_dir, job.env, job.experts).template
        return install_expert(install_from, out_dir, record, env, job.experts, template, log=log)
    if not demos:
        raise ConfigError("train-expert: --demos is required unless --install-from names a shipped expert")
    transitions = load_demos(demos, obs_dims=obs_key_dims(task), action_dim=ACTION_DIMS[job.env.action_mode])
    log(f"[expert {task}] {transitions.num_episodes} demos ({len(transitions)} transitions) from {demos}")
    rows = ExpertTrainer(env, transitions, job.experts, out_dir, log=log).run()
    loader = CheckpointLoader(out_dir, job.env, job.experts)
    rows = distill_expert(out_dir, rows, loader, loader.fresh_agent(job.experts.seed), env, job.experts, log=log)
    record = {"task": task, "env": to_jsonable(job.env), "experts": to_jsonable(job.experts),
              "demos": demo_provenance(demos), **provenance()}
    selection = remeasure_pi_h(select_checkpoints(rows), rows, loader, env, job.experts, log=log)
    selection = measure_selection(selection, loader, env, job.experts, log=log)
    write_selection(out_dir, {**selection, "run": record})
    return selection
