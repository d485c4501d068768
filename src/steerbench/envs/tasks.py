"""The three robosuite manipulation tasks behind the Gymnasium API.

One :class:`ManipulationEnv` wraps one robosuite environment that is built once
and reset cheaply (``hard_reset=False``): a hard reset rebuilds the MuJoCo model
and swaps ``env.sim`` for a new object, which costs ~0.2 s and invalidates every
cached handle, while a soft reset costs a few milliseconds and still re-samples
object placement.

Observations are robomimic's low-dim keys, flattened in :data:`OBS_KEYS` order::

    robot0_eef_pos (3) | robot0_eef_quat (4, xyzw) | robot0_gripper_qpos (2) | object (task)

where ``object`` is robosuite's ``object-state`` (10-D for Lift, 14-D for Can and
Square), giving 19-, 23- and 23-D vectors, the same as robomimic's low-dim
datasets.  :meth:`ManipulationEnv.obs_dict` returns the keyed form.

Seeding: robosuite's task classes do not forward ``seed=`` to their base class,
but every source of reset randomness (the object placement samplers and the
robot's initial joint noise) draws from one ``numpy.random.Generator``,
``env.rng``, that the samplers keep a reference to.  ``reset(seed=s)`` therefore
re-seeds that generator *in place* (replacing the object would leave the
samplers on the old one), which makes the episode a function of ``s`` and the
actions alone.
"""

from __future__ import annotations

import contextlib
import dataclasses
import logging
import os
import sys
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np

# Headless: robosuite must not try to open a window or an EGL context.
os.environ.setdefault("MUJOCO_GL", "disable")

OBS_KEYS: tuple[str, ...] = ("robot0_eef_pos", "robot0_eef_quat", "robot0_gripper_qpos", "object")
ACTION_MODES: tuple[str, ...] = ("osc_pose", "position", "osc_yaw")
ACTION_DIMS: dict[str, int] = {"osc_pose": 7, "position": 4, "osc_yaw": 5}
# osc_yaw's 5 inputs [dx, dy, dz, dyaw, grip] go to robosuite's 7-D OSC_POSE input at these places;
# the roll and pitch deltas stay 0 (the controller then holds the hand's current tilt).
OSC_YAW_TO_POSE: tuple[int, ...] = (0, 1, 2, 5, 6)


def osc_yaw_to_pose(action: np.ndarray) -> np.ndarray:
    """A 5-D ``osc_yaw`` action (or a batch) as the 7-D ``osc_pose`` one, with zero roll and pitch deltas."""
    action = np.asarray(action)
    pose = np.zeros(action.shape[:-1] + (7,), dtype=action.dtype)
    pose[..., list(OSC_YAW_TO_POSE)] = action
    return pose


@dataclass(frozen=True)
class TaskSpec:
    """What differs between the tasks: robosuite's class and keyword arguments."""

    robosuite_name: str
    object_dim: int
    default_horizon: int
    placement_sampler: str  # robosuite's placement sampler of the manipulated object (env.placement narrows it)
    robosuite_kwargs: tuple[tuple[str, Any], ...] = ()


TASKS: dict[str, TaskSpec] = {
    "lift": TaskSpec("Lift", object_dim=10, default_horizon=100, placement_sampler="ObjectSampler"),
    "can": TaskSpec("PickPlaceCan", object_dim=14, default_horizon=300, placement_sampler="CollisionObjectSampler"),
    "square": TaskSpec("NutAssemblySquare", object_dim=14, default_horizon=400, placement_sampler="SquareNutSampler"),
}


@dataclass(frozen=True)
class Placement:
    """``env.placement.<task>``: narrower initial placement of the task's object than robosuite's.

    ``x_range``/``y_range`` are [low, high] metres relative to robosuite's reference
    point for that sampler (the table centre for Square's nut), ``yaw_range`` [low,
    high] radians about the vertical, as robosuite's sampler ``rotation`` (for Square:
    the direction of the nut's handle from the world x axis); a null field keeps robosuite's own range (the
    nut's yaw is uniform over the full turn by default).  The sampler draws the same
    numbers from the episode's generator either way, only over other ranges.
    """

    x_range: tuple[float, ...] | None = None
    y_range: tuple[float, ...] | None = None
    yaw_range: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        for name in ("x_range", "y_range", "yaw_range"):
            value = getattr(self, name)
            if value is not None and (len(value) != 2 or not value[0] <= value[1]):
                raise ValueError(f"placement.{name}: expected [low, high] with low <= high, or null; got {list(value)}")


def obs_key_dims(task: str) -> dict[str, int]:
    """Width of each :data:`OBS_KEYS` entry for ``task``, in flattening order."""
    return dict(zip(OBS_KEYS, (3, 4, 2, TASKS[task].object_dim)))


@dataclass(frozen=True)
class EnvConfig:
    """Everything that defines an environment instance; ``config.yaml``'s ``env`` block."""

    task: str = "lift"
    action_mode: str = "osc_pose"
    horizon: int | None = None  # None: the task's default_horizon
    randomize_init: bool = True
    fixed_init_seed: int = 0  # the initial state used when randomize_init is false
    control_freq: int = 20
    placement: Placement | None = None  # None: robosuite's placement ranges

    def __post_init__(self) -> None:
        if self.task not in TASKS:
            raise ValueError(f"env.task: expected one of {sorted(TASKS)}, got {self.task!r}")
        if self.action_mode not in ACTION_MODES:
            raise ValueError(f"env.action_mode: expected one of {list(ACTION_MODES)}, got {self.action_mode!r}")
        if self.horizon is not None and self.horizon < 1:
            raise ValueError(f"env.horizon: expected a positive integer, got {self.horizon!r}")

    @property
    def resolved_horizon(self) -> int:
        return self.horizon if self.horizon is not None else TASKS[self.task].default_horizon

    def replace(self, **changes: Any) -> "EnvConfig":
        return dataclasses.replace(self, **changes)


def controller_config(action_mode: str) -> dict:
    """robosuite's composite controller config for the Panda, in the given action mode.

    ``osc_pose`` is robosuite's default Panda OSC (delta position 5 cm and delta
    axis-angle 0.5 rad per unit input), and so is ``osc_yaw`` (the wrapper fills in
    zero roll and pitch deltas, :func:`osc_yaw_to_pose`); ``position`` swaps the arm to OSC_POSITION,
    which holds the initial orientation, so a 3-D input moves the gripper without
    tilting it (the paper's SpaceMouse-style human experiments).
    """
    import_robosuite()
    from robosuite.controllers import load_composite_controller_config

    config = load_composite_controller_config(controller="BASIC", robot="Panda")
    # The BASIC composite lists parts the Panda does not have (left arm, torso,
    # base...); robosuite warns about each on every reset, so keep only the arm.
    config["body_parts"] = {"right": config["body_parts"]["right"]}
    if action_mode == "position":
        arm = config["body_parts"]["right"]
        arm["type"] = "OSC_POSITION"
        arm["output_max"] = arm["output_max"][:3]
        arm["output_min"] = arm["output_min"][:3]
        arm.pop("orientation_limits", None)
        arm.pop("uncouple_pos_ori", None)
    return config


# What robosuite logs as warnings on import that does not concern this project: the
# private macro file (robosuite's defaults are what we run), robosuite_models (other
# robots) and mink (whole-body IK for humanoids).  Every other warning still shows.
ROBOSUITE_NOISE: tuple[str, ...] = (
    "No private macro file found!",
    "It is recommended to use a private macro file",
    "To setup, run: python",  # ... robosuite/scripts/setup_macros.py
    "Could not import robosuite_models.",
    "Could not load the mink-based whole-body IK.",
)


class _DropRobosuiteNoise(logging.Filter):
    """Drops the records of :data:`ROBOSUITE_NOISE` from robosuite's logger, and nothing else."""

    def filter(self, record: logging.LogRecord) -> bool:
        return not record.getMessage().startswith(ROBOSUITE_NOISE)


def quiet_robosuite() -> None:
    """Silence robosuite's import-time notices and its INFO lines; keep its real warnings.

    Must run before robosuite is first imported (the notices are logged while it
    imports), so every import of robosuite here goes through :func:`import_robosuite`.
    Idempotent.
    """
    logger = logging.getLogger("robosuite_logs")
    if not any(isinstance(f, _DropRobosuiteNoise) for f in logger.filters):
        logger.addFilter(_DropRobosuiteNoise())
    if "robosuite" in sys.modules:
        # robosuite's logger is set to INFO when it is imported: controller files, etc.
        logger.setLevel(logging.WARNING)


def import_robosuite():
    """``import robosuite``, without its import-time notices (:func:`quiet_robosuite`)."""
    quiet_robosuite()
    import robosuite

    quiet_robosuite()
    return robosuite


MODEL_SEED = 0  # seeds what robosuite draws once, while it builds the model (Lift's cube size)


@contextlib.contextmanager
def seeded_model_randomness(seed: int = MODEL_SEED):
    """Make robosuite's build-time draws reproducible across processes.

    The task classes create ``env.rng`` with ``np.random.default_rng(None)``
    (OS entropy) and draw model properties from it while building the MuJoCo
    model: Lift's cube edge comes from [2.0, 2.2] cm.  Two processes would then
    simulate slightly different cubes, however the episodes are seeded.  While
    the model is built, unseeded ``default_rng()`` calls get generators from a
    fixed seed sequence instead; seeded calls are untouched.
    """
    original = np.random.default_rng
    sequence = np.random.SeedSequence(seed)

    def default_rng(seed=None):
        return original(sequence.spawn(1)[0] if seed is None else seed)

    np.random.default_rng = default_rng
    try:
        yield
    finally:
        np.random.default_rng = original


def make_robosuite(config: EnvConfig, has_renderer: bool = False):
    """The bare robosuite environment that :class:`ManipulationEnv` wraps.

    ``has_renderer`` opens robosuite's on-screen viewer (needs a display), for a
    person supervising live; it changes nothing else and is not part of
    :func:`robosuite_kwargs`, which describes the simulated environment alone.
    """
    robosuite = import_robosuite()
    spec = TASKS[config.task]
    with seeded_model_randomness():
        env = _build(robosuite, spec, config, has_renderer)
    if config.placement is not None:
        apply_placement(env, spec, config.placement)
    return env


def apply_placement(sim_env, spec: TaskSpec, placement: Placement) -> None:
    """Narrow the object's placement sampler in place (it survives soft resets: the model is built once)."""
    initializer = sim_env.placement_initializer
    sampler = initializer if initializer.name == spec.placement_sampler else initializer.samplers[spec.placement_sampler]
    if placement.x_range is not None:
        sampler.x_range = list(placement.x_range)
    if placement.y_range is not None:
        sampler.y_range = list(placement.y_range)
    if placement.yaw_range is not None:
        if sampler.rotation_axis != "z":
            raise ValueError(f"env.placement.yaw_range: {spec.robosuite_name}'s sampler rotates about "
                             f"{sampler.rotation_axis!r}, not the vertical")
        sampler.rotation = list(placement.yaw_range)


def robosuite_kwargs(config: EnvConfig) -> dict[str, Any]:
    """The keyword arguments of ``robosuite.make`` that build ``config``'s environment (JSON-able).

    The demo files store them as robomimic's ``env_args["env_kwargs"]``, so that
    ``robosuite.make(env_args["env_name"], **env_args["env_kwargs"])`` rebuilds this
    very environment (controller included); nothing else may go in here.
    """
    return {
        "robots": "Panda",
        "controller_configs": controller_config(config.action_mode),
        "has_renderer": False,
        "has_offscreen_renderer": False,
        "use_camera_obs": False,
        "use_object_obs": True,
        "reward_shaping": False,
        "control_freq": config.control_freq,
        # The wrapper owns the horizon (it reports truncation); robosuite must not
        # stop stepping on its own.
        "horizon": 10**9,
        "ignore_done": True,
        "hard_reset": False,
        **dict(TASKS[config.task].robosuite_kwargs),
    }


def _build(robosuite, spec: TaskSpec, config: EnvConfig, has_renderer: bool = False):
    return robosuite.make(spec.robosuite_name, **{**robosuite_kwargs(config), "has_renderer": has_renderer})


def sync_controllers(sim_env) -> None:
    """Refresh the robot controllers' cached state (pose, Jacobians, mass matrix) from the sim now.

    robosuite fills that cache while it resets, before it has finished (the gripper
    is still where the previous episode left it), and the first control step of an
    episode uses it as is.  Refreshing it after ``reset()`` makes the first step a
    function of the start state alone, so an episode can be replayed exactly from
    its first ``states`` entry (the replay recipe in docs/tasks.md does the same).
    """
    for robot in sim_env.robots:
        robot.composite_controller.update_state()
        for part in robot.composite_controller.part_controllers.values():
            part.update(force=True)


class ManipulationEnv(gym.Env):
    """A robosuite task with sparse reward 1 on success, ending on success or at the horizon."""

    metadata = {"render_modes": []}

    def __init__(self, config: EnvConfig | None = None, *, has_renderer: bool = False, **overrides: Any):
        """``has_renderer``: open robosuite's on-screen viewer (live supervision; needs a display)."""
        config = (config or EnvConfig()).replace(**overrides)
        self.config = config
        self.task = config.task
        self.horizon = config.resolved_horizon
        self.sim_env = make_robosuite(config, has_renderer=has_renderer)
        self._model_xml: str | None = None
        self._enable_only_needed_observables()
        obs_dim = sum(obs_key_dims(config.task).values())
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(obs_dim,), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(ACTION_DIMS[config.action_mode],), dtype=np.float32)
        self._raw_obs: dict[str, np.ndarray] = {}
        self._t = 0
        self._needs_reset = True

    # -- robosuite plumbing -------------------------------------------------

    def _enable_only_needed_observables(self) -> None:
        """Turn off robosuite observables nothing here reads (joint sin/cos, velocities...).

        robosuite computes every enabled observable at every step; the low-dim keys
        need only the end-effector pose, the gripper and the object state.
        """
        env = self.sim_env
        needed = {"robot0_eef_pos", "robot0_eef_quat", "robot0_gripper_qpos", "object-state"}
        for name, observable in env._observables.items():
            modality = observable.modality
            keep = name in needed or (modality == "object")  # object-state is built from these
            if not keep:
                env.modify_observable(name, "enabled", False)
                env.modify_observable(name, "active", False)

    def _seed_sim(self, seed: int | None) -> None:
        if not self.config.randomize_init:
            seed = self.config.fixed_init_seed
        elif seed is None:
            return  # keep drawing from the current stream
        fresh = np.random.default_rng(seed)
        # In place: the placement samplers hold a reference to this very Generator.
        self.sim_env.rng.bit_generator.state = fresh.bit_generator.state

    # -- Gymnasium API --------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        self._seed_sim(seed)
        self.sim_env.reset()
        sync_controllers(self.sim_env)
        # robosuite's reset observation has the object-relative terms (object to
        # end-effector) zeroed, because the gripper-pose sensor they read from the
        # observation cache has not run yet; a second read fills them in.
        self._raw_obs = self.sim_env._get_observations(force_update=True)
        self._t = 0
        self._needs_reset = False
        return self._flat_obs(), {"success": False}

    def step(self, action):
        if self._needs_reset:
            raise RuntimeError("step() called before reset() or after the episode ended; call reset() first")
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self.action_space.shape:
            raise ValueError(f"action: expected shape {self.action_space.shape}, got {action.shape}")
        action = np.clip(action, -1.0, 1.0)
        if self.config.action_mode == "osc_yaw":
            action = osc_yaw_to_pose(action)
        self._raw_obs, reward, _, _ = self.sim_env.step(action)
        self._t += 1
        # With reward_shaping off and one object, robosuite's reward is exactly
        # 1.0 on success and 0.0 otherwise (it has just run _check_success).
        success = bool(reward > 0.5)
        terminated = success
        truncated = (not success) and self._t >= self.horizon
        self._needs_reset = terminated or truncated
        return self._flat_obs(), float(success), terminated, truncated, {"success": success}

    # -- observations and privileged state -------------------------------------

    def obs_dict(self) -> dict[str, np.ndarray]:
        """The current observation as robomimic's low-dim keys (float64, copies)."""
        raw = self._raw_obs
        return {
            "robot0_eef_pos": np.array(raw["robot0_eef_pos"], dtype=np.float64),
            "robot0_eef_quat": np.array(raw["robot0_eef_quat"], dtype=np.float64),
            "robot0_gripper_qpos": np.array(raw["robot0_gripper_qpos"], dtype=np.float64),
            "object": np.array(raw["object-state"], dtype=np.float64),
        }

    def _flat_obs(self) -> np.ndarray:
        return flatten_obs(self.obs_dict())

    def sim_state(self) -> np.ndarray:
        """MuJoCo's flattened state (robomimic's ``states`` dataset)."""
        return np.array(self.sim_env.sim.get_state().flatten())

    def model_xml(self) -> str:
        """The MJCF XML the simulator was built from (robomimic's per-demo ``model_file``).

        robosuite's own model, not ``sim.model.get_xml()``: MuJoCo saves the XML it
        loaded *last*, which is another environment's once a process has built two.
        The model never changes after the build (``hard_reset=False``).
        """
        if self._model_xml is None:
            self._model_xml = self.sim_env.model.get_xml()
        return self._model_xml

    @property
    def elapsed_steps(self) -> int:
        return self._t

    def close(self) -> None:
        self.sim_env.close()


def flatten_obs(obs: dict[str, np.ndarray]) -> np.ndarray:
    """Flatten a keyed low-dim observation (or a batch of them) in :data:`OBS_KEYS` order."""
    return np.concatenate([np.asarray(obs[k]) for k in OBS_KEYS], axis=-1).astype(np.float32)


def make_env(task: str, **kwargs: Any) -> ManipulationEnv:
    """Build one task's environment: ``make_env("lift", action_mode="position")``."""
    return ManipulationEnv(EnvConfig(task=task, **kwargs))
