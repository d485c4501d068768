"""A real person as a :class:`~steerbench.runs.mixture.Supervisor`: takeovers from a keyboard or SpaceMouse.

The person supervises the learner and corrects it by *holding input*:

- **take over**: any translation beyond a dead zone, or a change of the grasp
  state (a press of the keyboard's space bar, or of the SpaceMouse's left
  button), puts the person in control at that very step;
- **hand back**: control returns to the learner after ``release_steps``
  consecutive steps without input, so brief pauses inside one correction do
  not split it into several takeovers.  With input last at step ``k``, the
  person controls steps ``k .. k + release_steps`` and the learner acts again
  from step ``k + release_steps + 1`` (the quiet steps are the person's:
  translation zero, gripper held);
- while in control, the action is the 4-D action of the paper's human study,
  ``[dx, dy, dz, gripper]``: the device's ``dpos`` times ``pos_gain``, clipped
  to [-1, 1] (robosuite's own teleoperation gains by default), and the gripper
  from the device's grasp state, +1 closed and -1 open (the convention of the
  environments and the scripted experts, ``envs.scripted.CLOSE = +1``).

A takeover begun by moving keeps the learner's gripper as it was (closed on an
object stays closed) until the person changes the device's grasp state; from
then on the device's grasp state rules (the keyboard toggles it on each space
bar press and starts every episode open; the SpaceMouse closes while its left
button is held).

For the ``osc_pose`` action mode (7-D) the rotation is padded with zeros: the
study used 4-D position actions, and rotating with a keyboard or a SpaceMouse
while correcting adds little but noise.  The device's rotation and its reset
button are ignored (on robosuite's SpaceMouse the reset button also disables the
device until the next episode, when :meth:`DeviceSupervisor.reset` re-enables
it).

:func:`open_device` builds robosuite's device drivers (they need ``pynput``, a
display, and for the SpaceMouse ``hidapi``); :class:`ScriptedDevice` replays
controller states for tests and demos.
"""

from __future__ import annotations

import contextlib
import importlib
import io
import os
import time
from typing import Any, Callable, Sequence

import numpy as np

from ..envs.tasks import ACTION_DIMS
from ..errors import InputError, SteerbenchError
from ..runs.mixture import Decision

STUDY_ACTION_DIM = 4  # [dx, dy, dz, gripper]: the paper's human study
GRIPPER_CLOSED, GRIPPER_OPEN = 1.0, -1.0  # envs.scripted's CLOSE / OPEN
RELEASE_STEPS = 20  # 1 s at 20 Hz: longer than X's default key-repeat delay (660 ms), so a held key is one takeover
DEAD_ZONE = 0.05  # translation (in action units, after the gain) below which the device counts as untouched
# robosuite's own scaling of dpos into [-1, 1] (its devices' _postprocess_device_outputs).
ROBOSUITE_POS_GAINS = {"Keyboard": 75.0, "SpaceMouse": 125.0}
LISTENER_START_TIMEOUT_S = 10.0  # pynput opens two X connections before it listens: well under a second on a desktop


def no_input_state(grasp: bool = False) -> dict[str, Any]:
    """A controller state with nothing pressed: robosuite's keys, zero motion, ``grasp`` kept."""
    return {
        "dpos": np.zeros(3),
        "rotation": np.array([[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]),
        "raw_drotation": np.zeros(3),
        "grasp": int(bool(grasp)),
        "reset": 0,
        "base_mode": 0,
    }


class ScriptedDevice:
    """A fake device that replays controller states (robosuite's keys), then gives no input.

    Each :meth:`get_controller_state` returns the next state of ``states``; a state
    may give only some keys (the rest are "no input", the grasp the previous
    one).  Once the list is used up the device reports no input and keeps the
    last grasp.  :meth:`start_control` (called by :meth:`DeviceSupervisor.reset`
    at every episode) rewinds it, so each episode replays the same script.
    """

    def __init__(self, states: Sequence[dict[str, Any]]):
        self.states = [dict(state) for state in states]
        self._next = 0
        self._grasp = False

    def start_control(self) -> None:
        self._next = 0
        self._grasp = False

    def get_controller_state(self) -> dict[str, Any]:
        state = no_input_state(self._grasp)
        if self._next < len(self.states):
            state.update(self.states[self._next])
            self._next += 1
        state["dpos"] = np.asarray(state["dpos"], dtype=np.float64)
        self._grasp = bool(state["grasp"])
        return state


class DeviceSupervisor:
    """A person at a device: takes over while holding input, hands back ``release_steps`` steps after letting go.

    ``action_mode`` is the environment's (``position``: the 4-D action as is;
    ``osc_pose``: rotation padded with zeros).  ``to_env_action`` replaces that
    mapping for another environment (the tests map the 4-D action onto the 1-D
    point mass).  ``pos_gain`` scales the device's ``dpos`` into action units:
    robosuite's gain for its Keyboard and SpaceMouse by default, 1 for any other
    device (a :class:`ScriptedDevice` gives ``dpos`` in action units).
    """

    def __init__(
        self,
        device,
        action_mode: str = "position",
        release_steps: int = RELEASE_STEPS,
        pos_gain: float | None = None,
        dead_zone: float = DEAD_ZONE,
        to_env_action: Callable[[np.ndarray], np.ndarray] | None = None,
    ):
        if action_mode not in ACTION_DIMS:
            raise ValueError(f"action_mode: expected one of {sorted(ACTION_DIMS)}, got {action_mode!r}")
        if release_steps < 0:
            raise InputError(f"release_steps: expected >= 0, got {release_steps}")
        self.device = device
        self.action_mode = action_mode
        self.release_steps = release_steps
        self.pos_gain = ROBOSUITE_POS_GAINS.get(type(device).__name__, 1.0) if pos_gain is None else pos_gain
        self.dead_zone = dead_zone
        self.to_env_action = to_env_action or (lambda action: pad_for_action_mode(action, action_mode))
        self._in_control = False
        self._quiet_steps = 0
        self._grasp = False
        self._kept_gripper: float | None = None  # the learner's gripper, kept until the grasp state changes

    def reset(self, seed: int) -> None:
        """A new episode: the learner starts in control, the device restarts (its grasp open, like the robot's)."""
        self.device.start_control()
        self._in_control = False
        self._quiet_steps = 0
        self._grasp = False
        self._kept_gripper = None

    @property
    def in_control(self) -> bool:
        return self._in_control

    def decide(self, observation: np.ndarray, policy_action: np.ndarray) -> Decision:
        # A driver whose reader thread has died reports no input (the keyboard) or its last input (the
        # SpaceMouse) for ever: the data would misrecord the person from then on, so stop instead.
        reader = stopped_reader(self.device)
        if reader is not None:
            raise DeviceUnavailableError(reader_stopped_message(type(self.device).__name__, reader))
        state = self.device.get_controller_state()
        translation = np.clip(np.asarray(state["dpos"], dtype=np.float64)[:3] * self.pos_gain, -1.0, 1.0)
        grasp = bool(state["grasp"])
        moved = bool(np.max(np.abs(translation)) > self.dead_zone)
        toggled = grasp != self._grasp
        self._grasp = grasp
        if (moved or toggled) and not self._in_control:
            learner_gripper = float(np.asarray(policy_action).reshape(-1)[-1])
            self._kept_gripper = None if toggled else (GRIPPER_CLOSED if learner_gripper > 0 else GRIPPER_OPEN)
        if toggled:
            self._kept_gripper = None
        if moved or toggled:
            self._in_control, self._quiet_steps = True, 0
        elif self._in_control:
            self._quiet_steps += 1
            if self._quiet_steps > self.release_steps:
                self._in_control = False
        if not self._in_control:
            return Decision(False)
        if not moved:
            translation = np.zeros(3)  # below the dead zone: drift, not a command
        gripper = GRIPPER_CLOSED if grasp else GRIPPER_OPEN
        if self._kept_gripper is not None:
            gripper = self._kept_gripper
        study_action = np.concatenate([translation, [gripper]]).astype(np.float32)
        return Decision(True, np.asarray(self.to_env_action(study_action), dtype=np.float32))


def pad_for_action_mode(study_action: np.ndarray, action_mode: str) -> np.ndarray:
    """The 4-D study action in ``action_mode``: as is for ``position``, zero rotation inserted for ``osc_pose``
    (three deltas) and ``osc_yaw`` (the yaw delta)."""
    study_action = np.asarray(study_action, dtype=np.float32)
    if action_mode == "position":
        return study_action
    if action_mode == "osc_pose":
        return np.concatenate([study_action[:3], np.zeros(3, np.float32), study_action[3:]])
    if action_mode == "osc_yaw":
        return np.concatenate([study_action[:3], np.zeros(1, np.float32), study_action[3:]])
    raise ValueError(f"action_mode: expected one of {sorted(ACTION_DIMS)}, got {action_mode!r}")


# -- robosuite's devices ---------------------------------------------------------

DEVICE_MODULES = {"keyboard": ("robosuite.devices.keyboard", "Keyboard"),
                  "spacemouse": ("robosuite.devices.spacemouse", "SpaceMouse")}


class DeviceUnavailableError(SteerbenchError, RuntimeError):
    """robosuite's device driver cannot start here; the message says what to install or set up."""


def device_error_message(kind: str, error: BaseException) -> str:
    """What to do about ``error``, raised while importing or opening robosuite's ``kind`` driver."""
    text = str(error)
    missing = getattr(error, "name", None) or getattr(error.__cause__, "name", None) or ""
    display = "a display: on Linux an X session with DISPLAY set (pynput listens to the keyboard through X)"
    if missing.split(".")[0] == "pynput":
        return (f"the {kind} needs the Python package pynput, which is not installed: "
                f"pip install pynput (it also needs {display})")
    if missing == "hid" or "module hid" in text:  # robosuite re-raises hid's ModuleNotFoundError as ImportError
        return ("the SpaceMouse needs the Python package hidapi (module hid), which is not installed: "
                "pip install hidapi (uninstall the unrelated 'hid' package first if present)")
    if "X connection" in text or "DISPLAY" in text or "platform is not supported" in text:
        return f"the {kind} needs {display}; pynput could not connect to one ({text.splitlines()[0]})"
    if isinstance(error, OSError) and kind == "spacemouse":
        return (f"no SpaceMouse could be opened ({text}): is it plugged in, and may this user read it "
                "(on Linux a udev rule for /dev/hidraw*)?")
    return f"robosuite's {kind} driver failed to start: {type(error).__name__}: {text}"


def reader_threads(device) -> dict[str, Any]:
    """The threads in which robosuite's driver reads ``device``, by attribute: the Keyboard's ``listener``
    (pynput's); the SpaceMouse's ``thread`` (its USB reader) and ``listener`` (pynput's, for its extra keys);
    none for a device without them (:class:`ScriptedDevice`)."""
    return {name: getattr(device, name) for name in ("thread", "listener") if getattr(device, name, None) is not None}


def stopped_reader(device) -> str | None:
    """The attribute of a reader thread of ``device`` that has ended (lost X connection, unplugged SpaceMouse)."""
    return next((name for name, thread in reader_threads(device).items() if not thread.is_alive()), None)


def reader_stopped_message(kind: str, reader: str) -> str:
    """Why ``reader`` of the ``kind`` driver (``keyboard``/``Keyboard``, ``spacemouse``/``SpaceMouse``) ended."""
    cause = (f"pynput lost its connection to the X display DISPLAY={os.environ.get('DISPLAY', '')!r}"
             if reader == "listener" else "the SpaceMouse could no longer be read over USB (unplugged?)")
    return (f"robosuite's {kind.lower()} driver stopped reading the device: its reader thread ({reader}) ended "
            f"({cause}; the traceback above says more)")


def wait_until_listening(kind: str, device, timeout_s: float = LISTENER_START_TIMEOUT_S) -> None:
    """Return once the driver reads the device; raise :class:`DeviceUnavailableError` if a reader thread died.

    robosuite starts its reader threads and returns at once; if pynput then
    cannot open its X connections its thread prints a traceback and ends, and
    the driver would report "no input" for the whole session.
    """
    deadline = time.monotonic() + timeout_s
    # pynput sets _ready (what its own Listener.wait() waits on, which would wait for ever on a dead thread)
    # once its X connections are open; the SpaceMouse's USB reader is a plain thread, reading from its start.
    while any(thread.is_alive() and not getattr(thread, "_ready", True) for thread in reader_threads(device).values()):
        if time.monotonic() > deadline:
            raise DeviceUnavailableError(f"robosuite's {kind} driver did not start listening within {timeout_s:g} s "
                                         f"(DISPLAY={os.environ.get('DISPLAY', '')!r})")
        time.sleep(0.01)
    reader = stopped_reader(device)
    if reader is not None:
        raise DeviceUnavailableError(reader_stopped_message(kind, reader))


def open_device(kind: str, env, pos_sensitivity: float = 1.0, rot_sensitivity: float = 1.0):
    """robosuite's ``Keyboard`` or ``SpaceMouse`` for ``env``, started (``start_control()``) and listening.

    ``env`` is a :class:`~steerbench.envs.tasks.ManipulationEnv` or the bare
    robosuite environment.  Raises :class:`DeviceUnavailableError` naming the
    missing package (``pip install pynput`` / ``pip install hidapi``) or the
    missing display when the driver cannot start, and when its reader thread
    dies right after starting.
    """
    if kind not in DEVICE_MODULES:
        raise InputError(f"device: expected one of {sorted(DEVICE_MODULES)}, got {kind!r}")
    module_name, class_name = DEVICE_MODULES[kind]
    try:
        # robosuite.devices prints a notice when the SpaceMouse driver cannot load; ours says more.
        with contextlib.redirect_stdout(io.StringIO()):
            device_class = getattr(importlib.import_module(module_name), class_name)
        device = device_class(env=getattr(env, "sim_env", env), pos_sensitivity=pos_sensitivity,
                              rot_sensitivity=rot_sensitivity)
        device.start_control()
    except (ImportError, OSError) as error:
        raise DeviceUnavailableError(device_error_message(kind, error)) from error
    wait_until_listening(kind, device)
    return device
