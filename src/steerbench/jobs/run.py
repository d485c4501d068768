"""One learning run: an algorithm against a human model on a task with a seed, composed from its settings."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..config import ConfigError
from ..envs.tasks import ACTION_DIMS, obs_key_dims
from ..errors import InputError
from ..runs.mixture import PERSON
from .common import demo_provenance, load_bundle


@dataclass(frozen=True)
class PersonAtDevice:
    """A real person supervising a run live (human ``person``): who, the device they hold, the viewer.

    The training episodes are shown in robosuite's viewer and paced to the task's control rate (a
    learner slower than that, as on a CPU, is not slowed further); the evaluation episodes, the policy
    alone, run unseen between them.  The takeover rules are the collector's (``humans/devices.py``).
    """

    participant: str
    device: str = "keyboard"  # or spacemouse
    release_steps: int | None = None  # quiet steps before control returns; None: the devices' default
    render: bool = True  # open the on-screen viewer (needs a display)

    def check_display(self) -> None:
        """Refuse, before anything is built, a viewer that cannot open (robosuite's own error says little)."""
        import os
        import sys

        from ..humans.devices import DeviceUnavailableError

        if self.render and sys.platform.startswith("linux") and not (
                os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
            raise DeviceUnavailableError("the viewer needs a display, and DISPLAY is not set: run it in a desktop "
                                         "session (or over ssh -X), or pass --no-render")


def learning_run(task: str, algorithm: str, human: str, seed: int, settings: dict, demos: str, expert_dir: str,
                 fitted: str | None, out_dir: str, scale_label: str = "", log: Callable = print,
                 person: PersonAtDevice | None = None) -> list[dict]:
    """Build the environment, expert bundle, human, algorithm and loop from ``settings``, and run it.

    ``settings`` has the keys of :func:`steerbench.config.run_settings_for` (env, runs, algorithm,
    humans).  ``human`` is a simulated human model, or ``person`` with ``person`` saying who is at
    which device.  Resumes from ``out_dir``/state.pkl when present; writes metrics.csv, run.json,
    takeovers.parquet, takeover_points.csv and final.msgpack there when complete.  Returns the
    metrics rows.
    """
    from ..algorithms import ALGORITHMS, LearnerSpec, make_algorithm
    from ..analysis.takeover_points import takeover_points
    from ..config import to_jsonable
    from ..data.demos import load_demos
    from ..envs.tasks import ManipulationEnv
    from ..humans.models import human_for_run, load_fit
    from ..provenance import RUN_PROTOCOL, provenance
    from ..runs.loop import InteractiveLoop
    from ..settings_check import run_job

    if (human == PERSON) != (person is not None):
        raise InputError(f"human {human!r}: a person at a device is given exactly when the human is {PERSON!r}")
    job = run_job(settings, task, algorithm, human)  # every setting checked before anything is built
    if person is not None:
        person.check_display()
    env_config, run_config, human_config, panel_config = job.env, job.run, job.human, job.panel
    bundle = load_bundle(expert_dir, task)
    if bundle.env.action_mode != env_config.action_mode:
        raise ConfigError(f"env.action_mode: the run uses {env_config.action_mode!r} but the expert in "
                          f"{expert_dir} acts in {bundle.env.action_mode!r}; they must match")
    action_dim = ACTION_DIMS[env_config.action_mode]
    demo_data = load_demos(demos, obs_dims=obs_key_dims(task), action_dim=action_dim)
    env = ManipulationEnv(env_config, has_renderer=bool(person and person.render))
    eval_env = ManipulationEnv(env_config)
    if person is None:
        fit = load_fit(fitted)
        supervisor = human_for_run(human, bundle, fit, human_config, seed=seed, env=env,
                                   panel=panel_config, participant=seed % panel_config.participants)
        on_step, participant = None, (supervisor.p.name if human == "panel" else human)
    else:  # no fit (the person decides); the takeover log's participant column: who it was
        fit, supervisor, on_step = {}, _person_supervisor(person, env, env_config), person_pacer(env_config)
        participant = person.participant
    gate = getattr(supervisor, "gate", None)
    spec = LearnerSpec.of(job.learner, obs_dim=demo_data.observations.shape[1], action_dim=action_dim,
                          demos=demo_data, seed=seed)
    learner = make_algorithm(algorithm, spec, settings["algorithm"])
    source = {"panel": "synthetic panel", PERSON: "collected"}.get(human, f"simulated human: {human}")
    star, human_policy = bundle.selection["pi_star"], bundle.selection["pi_h"]
    record = {
        "task": task, "algorithm": algorithm, "human": human, "scale": scale_label,
        "algorithm_style": {"label": ALGORITHMS[algorithm].label, "colour": ALGORITHMS[algorithm].colour},
        "settings": {**settings, "algorithm_config": to_jsonable(learner.config), "seed": seed},
        "human_model": {"source": source, "parameters": None if person else human_config.parameters, "fitted": fitted,
                        "gate": to_jsonable(gate),
                        # what the gate was fitted to (synthetic panel, collected, released)
                        "fit_data": fit.get("data_source") if gate is not None else None,
                        **({"participant": person.participant, "device": person.device} if person else {})},
        "experts": {"dir": expert_dir, "pi_star_step": star["step"],
                    "pi_star_test_success": star.get("test_success_rate"), "pi_h_step": human_policy["step"],
                    "pi_h_test_success": human_policy.get("test_success_rate")},
        "demos": demo_provenance(demos),
        "protocol": RUN_PROTOCOL,
        **provenance(),
    }
    log(f"[run] {task} / {algorithm} / {source} / seed {seed}: {run_config.total_steps} env steps, "
        f"{demo_data.num_episodes} demos -> {out_dir}")

    def end_tables(takeover_log, policy):
        return {"takeover_points.csv": takeover_points(takeover_log, bundle, policy)}

    loop = InteractiveLoop(env, eval_env, learner, supervisor, run_config, out_dir, seed=seed, record=record,
                           source=source, participant=participant, log=log, end_tables=end_tables, on_step=on_step)
    rows = loop.run()
    last = rows[-1]
    log(f"[run] done: success {last['success_rate']:.0%} at step {last['env_step']}, {last['interventions']} "
        f"takeovers ({last['intervention_steps']} steps), {last['wall_s']:.0f} s")
    return rows


def _person_supervisor(person: PersonAtDevice, env, env_config):
    """The person's device, opened on the run's environment, as the run's supervisor."""
    from ..humans.devices import RELEASE_STEPS, DeviceSupervisor, open_device

    release = RELEASE_STEPS if person.release_steps is None else person.release_steps
    return DeviceSupervisor(open_device(person.device, env), env_config.action_mode, release_steps=release)


def person_pacer(env_config) -> Callable[[], None]:
    """The training loop held to the task's control rate, so that a person can follow and steer."""
    from ..humans.collect import pacer

    return pacer(env_config.control_freq)
