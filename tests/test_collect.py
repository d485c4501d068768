"""Live collection of interventions: the device supervisor's hold/release timing and actions,
the collector's table, robosuite's device drivers failing clearly, the CLI and the Snakemake rule."""

import shutil
import subprocess
import sys
import threading
import types
from pathlib import Path

import numpy as np
import pytest

from steerbench.data.interventions import read_interventions, takeover_segments, validate_interventions
from point_mass import PointMassEnv
from steerbench.humans.collect import collect_interventions
from steerbench.humans.devices import (
    DeviceSupervisor,
    DeviceUnavailableError,
    ScriptedDevice,
    device_error_message,
    open_device,
)

ROOT = Path(__file__).resolve().parents[1]
QUIET = {}  # a step without input


def move(*dpos):
    return {"dpos": list(dpos)}


def run(supervisor, steps, policy_action=None):
    """Decisions of ``supervisor`` over ``steps`` steps of one episode."""
    supervisor.reset(0)
    policy_action = np.zeros(4, np.float32) if policy_action is None else policy_action
    return [supervisor.decide(np.zeros(2, np.float32), policy_action) for _ in range(steps)]


def flags(decisions):
    return [t for t, decision in enumerate(decisions) if decision.intervening]


# -- hold to take over, release to hand back ---------------------------------------------


def test_holding_input_takes_over_and_a_pause_shorter_than_release_steps_does_not_end_it():
    script = [QUIET, QUIET, move(0.5, 0, 0), move(0.5, 0, 0), QUIET, QUIET, move(0, 0.5, 0)]
    decisions = run(DeviceSupervisor(ScriptedDevice(script), release_steps=3), 14)
    # input at 2, 3 and 6 (a two-step pause inside); last input at 6, quiet 7, 8, 9; the learner from 10
    assert flags(decisions) == [2, 3, 4, 5, 6, 7, 8, 9]


def test_release_steps_zero_hands_back_at_the_first_quiet_step():
    script = [QUIET, move(0.5, 0, 0), QUIET, move(0.5, 0, 0), move(0.5, 0, 0)]
    assert flags(run(DeviceSupervisor(ScriptedDevice(script), release_steps=0), 8)) == [1, 3, 4]


def test_a_pause_of_release_steps_plus_one_splits_the_takeover():
    script = [move(1, 0, 0), QUIET, QUIET, QUIET, move(1, 0, 0)]
    assert flags(run(DeviceSupervisor(ScriptedDevice(script), release_steps=2), 8)) == [0, 1, 2, 4, 5, 6]


def test_input_inside_the_dead_zone_is_no_input_and_drift_is_not_executed():
    script = [move(0.01, -0.02, 0.03), move(0.5, 0, 0), move(0.02, 0, 0)]
    decisions = run(DeviceSupervisor(ScriptedDevice(script), release_steps=5, dead_zone=0.05), 4)
    assert flags(decisions) == [1, 2, 3]
    np.testing.assert_array_equal(decisions[2].action[:3], [0, 0, 0])  # drift below the dead zone: no motion


def test_reset_hands_control_back_and_replays_the_script():
    supervisor = DeviceSupervisor(ScriptedDevice([move(1, 0, 0)]), release_steps=10)
    assert flags(run(supervisor, 3)) == [0, 1, 2]
    assert flags(run(supervisor, 3)) == [0, 1, 2]  # run() resets: a new episode starts with the learner
    assert supervisor.in_control


# -- the person's action ------------------------------------------------------------------


def test_grasp_toggles_take_over_and_map_to_plus_one_closed_minus_one_open():
    script = [QUIET, {"grasp": 1}, move(0.5, 0, 0), QUIET, QUIET, {"grasp": 0}, QUIET]
    decisions = run(DeviceSupervisor(ScriptedDevice(script), release_steps=1), 9)
    assert flags(decisions) == [1, 2, 3, 5, 6]  # closing at 1, opening at 5: each toggle is input
    assert [float(decisions[t].action[3]) for t in (1, 2, 3)] == [1.0, 1.0, 1.0]  # closed (envs.scripted CLOSE)
    assert [float(decisions[t].action[3]) for t in (5, 6)] == [-1.0, -1.0]  # open
    assert not decisions[4].intervening  # a closed grasp held without moving is not input


def test_a_takeover_by_moving_keeps_the_learner_s_gripper_until_the_grasp_changes():
    holding = np.array([0.0, 0.0, 0.0, 0.8], np.float32)  # the learner is closing on an object
    script = [move(0.5, 0, 0), move(0.5, 0, 0), {"grasp": 1}, {"grasp": 0}]
    decisions = run(DeviceSupervisor(ScriptedDevice(script), release_steps=1), 4, policy_action=holding)
    # kept closed while moving, then the device's grasp state: closed (toggled on), open (toggled off)
    assert [float(d.action[3]) for d in decisions] == [1.0, 1.0, 1.0, -1.0]


def test_translation_is_scaled_by_the_gain_and_clipped():
    script = [move(2.0, -3.0, 0.5), move(0.004, -0.002, 0.02)]
    decisions = run(DeviceSupervisor(ScriptedDevice(script), pos_gain=1.0), 1)
    np.testing.assert_allclose(decisions[0].action, [1.0, -1.0, 0.5, -1.0])
    decisions = run(DeviceSupervisor(ScriptedDevice(script), pos_gain=50.0), 2)
    np.testing.assert_allclose(decisions[1].action, [0.2, -0.1, 1.0, -1.0], rtol=1e-6)
    assert decisions[1].action.dtype == np.float32


def test_robosuite_devices_get_robosuite_gains_and_other_devices_gain_one():
    class Keyboard(ScriptedDevice):  # named like robosuite's driver
        pass

    class SpaceMouse(ScriptedDevice):
        pass

    assert DeviceSupervisor(Keyboard([])).pos_gain == 75.0
    assert DeviceSupervisor(SpaceMouse([])).pos_gain == 125.0
    assert DeviceSupervisor(ScriptedDevice([])).pos_gain == 1.0
    decisions = run(DeviceSupervisor(Keyboard([move(0.05, 0, 0)])), 1)  # one key press: full speed
    np.testing.assert_allclose(decisions[0].action, [1.0, 0.0, 0.0, -1.0])


def test_osc_pose_pads_rotation_with_zeros():
    script = [{"dpos": [0.5, -0.25, 0.0], "raw_drotation": [0.3, 0.3, 0.3], "grasp": 1}]
    decisions = run(DeviceSupervisor(ScriptedDevice(script), action_mode="osc_pose"), 1, np.zeros(7, np.float32))
    np.testing.assert_allclose(decisions[0].action, [0.5, -0.25, 0.0, 0.0, 0.0, 0.0, 1.0])


def test_bad_arguments_are_refused():
    with pytest.raises(ValueError, match="action_mode"):
        DeviceSupervisor(ScriptedDevice([]), action_mode="joint")
    with pytest.raises(ValueError, match="release_steps"):
        DeviceSupervisor(ScriptedDevice([]), release_steps=-1)


# -- the collector --------------------------------------------------------------------------

HORIZON = 20
POLICY_ACTION = -0.3
# Device input at 3 and 5 (a one-step pause inside), the grasp toggled at 12; release_steps 2.
SCRIPT = [QUIET, QUIET, QUIET, move(-0.5, 0, 0), QUIET, move(-2.0, 0, 0), QUIET, QUIET, QUIET,
          QUIET, QUIET, QUIET, {"grasp": 1}]
EXPECTED_INTERVENING = [3, 4, 5, 6, 7, 12, 13, 14]
EXPECTED_DEVICE_ACTION = {3: -0.5, 4: 0.0, 5: -1.0, 6: 0.0, 7: 0.0, 12: 0.0, 13: 0.0, 14: 0.0}


def first_of_unsuccessful_seeds(count):
    """The first of ``count`` consecutive point-mass seeds whose start lies below the goal.

    Policy and person both move down, so those episodes can never succeed and always run to the horizon.
    """
    env, run_start, seed = PointMassEnv(HORIZON), 0, 0
    while seed - run_start < count:
        start, goal = env.reset(seed=seed)[0]
        seed += 1
        if start >= goal:
            run_start = seed
    return run_start


def point_mass_supervisor():
    # The point mass is 1-D: the person's x translation drives it.
    return DeviceSupervisor(ScriptedDevice(SCRIPT), release_steps=2, to_env_action=lambda action: action[:1])


def policy(observation):
    return np.array([POLICY_ACTION], np.float32)


@pytest.fixture(scope="module")
def collected():
    seed = first_of_unsuccessful_seeds(2)
    table = collect_interventions(PointMassEnv(HORIZON), policy, point_mass_supervisor(), episodes=2, seed=seed,
                                  task="point_mass", participant="P7", learner_step=1234)
    return seed, table


def test_the_table_validates_with_source_collected_and_one_row_per_step(collected):
    _, table = collected
    assert validate_interventions(table).equals(table)
    assert set(table["source"]) == {"collected"}
    assert set(table["participant"]) == {"P7"} and set(table["task"]) == {"point_mass"}
    assert sorted(table["episode"].unique()) == [0, 1]
    assert table.groupby("episode").size().tolist() == [HORIZON, HORIZON]
    assert set(table["learner_step"]) == {1234} and not table["episode_success"].any()


def test_takeovers_are_where_the_device_input_was_and_onsets_where_it_began(collected):
    _, table = collected
    for _, episode in table.groupby("episode"):  # the script replays in each episode
        assert episode.loc[episode["intervening"], "t"].tolist() == EXPECTED_INTERVENING
    segments = takeover_segments(table)
    assert segments["onset"].tolist() == [3, 12, 3, 12] and segments["length"].tolist() == [5, 3, 5, 3]


def test_executed_is_the_device_action_in_takeovers_else_the_policy_action_which_is_always_logged(collected):
    _, table = collected
    for row in table.itertuples():
        np.testing.assert_array_equal(row.policy_action, np.float32([POLICY_ACTION]))
        expected = EXPECTED_DEVICE_ACTION[row.t] if row.intervening else POLICY_ACTION
        np.testing.assert_allclose(row.executed_action, [expected], err_msg=f"t={row.t}")


def test_observations_are_the_states_before_each_action_and_episodes_use_seed_plus_i(collected):
    seed, table = collected
    for episode in (0, 1):
        env = PointMassEnv(HORIZON)
        obs, _ = env.reset(seed=seed + episode)
        rows = table[table["episode"] == episode]
        for row in rows.itertuples():
            np.testing.assert_allclose(row.observation, obs, err_msg=f"episode {episode} t={row.t}")
            obs, *_ = env.step(row.executed_action)


def test_max_steps_ends_episodes_and_on_step_sees_every_step(capsys):
    seen = []
    table = collect_interventions(
        PointMassEnv(HORIZON), policy, point_mass_supervisor(), episodes=2, seed=first_of_unsuccessful_seeds(2),
        task="point_mass", participant="P7", max_steps=6, on_step=lambda episode, t, step: seen.append(
            (episode, t, step.intervening)),
    )
    assert table.groupby("episode").size().tolist() == [6, 6]
    assert seen == [(e, t, t in EXPECTED_INTERVENING) for e in (0, 1) for t in range(6)]
    out = capsys.readouterr().out
    assert "episode 1/2" in out and "episode 2/2" in out and "6 steps, 1 takeovers" in out and "failure" in out


# -- robosuite's device drivers --------------------------------------------------------------


@pytest.fixture
def fresh_device_imports():
    """Forget robosuite.devices, pynput and hid for one test (so a test can make them fail), then restore them."""
    from steerbench.envs.tasks import import_robosuite

    robosuite = import_robosuite()

    def ours():
        return [n for n in sys.modules if n in ("pynput", "hid") or n.startswith(("pynput.", "robosuite.devices"))]

    saved = {name: sys.modules.pop(name) for name in ours()}
    had_devices, devices = hasattr(robosuite, "devices"), getattr(robosuite, "devices", None)
    yield
    for name in ours():
        del sys.modules[name]
    sys.modules.update(saved)
    if had_devices:
        robosuite.devices = devices
    elif hasattr(robosuite, "devices"):
        del robosuite.devices


def test_open_device_without_pynput_says_what_to_install(fresh_device_imports, monkeypatch):
    monkeypatch.setitem(sys.modules, "pynput", None)  # import pynput -> ModuleNotFoundError
    with pytest.raises(DeviceUnavailableError, match="pip install pynput") as raised:
        open_device("keyboard", env=object())
    assert "display" in str(raised.value)


def test_open_spacemouse_without_hidapi_says_what_to_install(fresh_device_imports, monkeypatch):
    keyboard = types.ModuleType("pynput.keyboard")
    keyboard.Controller = keyboard.Key = keyboard.Listener = object
    pynput = types.ModuleType("pynput")
    pynput.keyboard = keyboard
    monkeypatch.setitem(sys.modules, "pynput", pynput)
    monkeypatch.setitem(sys.modules, "pynput.keyboard", keyboard)
    monkeypatch.setitem(sys.modules, "hid", None)
    with pytest.raises(DeviceUnavailableError, match="pip install hidapi"):
        open_device("spacemouse", env=object())


def test_no_display_is_explained_and_unknown_devices_are_refused():
    error = ImportError("this platform is not supported: ('failed to acquire X connection: Bad display name \"\"', "
                        "DisplayNameError(''))")
    message = device_error_message("keyboard", error)
    assert "display" in message and "DISPLAY" in message
    with pytest.raises(ValueError, match="keyboard"):
        open_device("joystick", env=object())


# -- the CLI on a real task, and the Snakemake rule ---------------------------------------------


def test_cli_collects_from_a_shipped_expert_and_writes_the_table(tmp_path, monkeypatch):
    import steerbench.humans.collect as collect
    import steerbench.humans.devices as devices
    from steerbench.cli import main

    script = [QUIET] * 4 + [move(0, 0, 0.5)] * 3 + [{"grasp": 1}]
    monkeypatch.setattr(devices, "open_device", lambda kind, env: ScriptedDevice(script))
    monkeypatch.setattr(collect, "real_time", lambda hz: None)  # no pacing in a test
    out = tmp_path / "P1.parquet"
    code = main(["collect-interventions", "--task", "lift", "--expert-dir", str(ROOT / "experts/lite/lift"),
                 "--participant", "P1", "--episodes", "1", "--fixed-init", "--release-steps", "2",
                 "--out", str(out)])
    assert code == 0
    table = read_interventions(out)
    assert set(table["source"]) == {"collected"} and set(table["learner_step"]) == {2069}  # lite lift's pi_h
    assert table.loc[table["intervening"], "t"].tolist() == [4, 5, 6, 7, 8, 9]
    person = table[table["intervening"]]
    np.testing.assert_allclose(np.stack(person["executed_action"])[:3], [[0, 0, 0.5, -1]] * 3)
    np.testing.assert_allclose(np.stack(person["executed_action"])[3:], [[0, 0, 0, 1]] * 3)
    assert len(table["observation"].iloc[0]) == 19 and len(table["policy_action"].iloc[0]) == 4


def test_the_rule_plans_the_cli_call_with_default_settings(tmp_path):
    for item in ("Snakefile", "config.yaml"):
        shutil.copy(ROOT / item, tmp_path / item)
    shutil.copytree(ROOT / "workflow", tmp_path / "workflow")
    env = {"PATH": f"{Path(sys.executable).parent}:/usr/bin:/bin", "HOME": str(tmp_path), "MUJOCO_GL": "disable"}
    target = "results/smoke/humans/collected/lift/P1.parquet"
    result = subprocess.run([sys.executable, "-m", "snakemake", "-n", "-p", target], cwd=tmp_path,
                            capture_output=True, text=True, env=env, timeout=120)
    assert result.returncode == 0, result.stderr
    out = result.stdout + result.stderr
    assert "collect_interventions" in out
    assert ("steerbench collect-interventions --task lift --expert-dir results/smoke/experts/lift "
            "--device keyboard --participant P1 --episodes 5 --fixed-init --render") in out
    lint = subprocess.run([sys.executable, "-m", "snakemake", "--lint"], cwd=tmp_path, capture_output=True,
                          text=True, env=env, timeout=120)
    assert lint.returncode == 0, lint.stdout + lint.stderr


def test_ctrl_c_keeps_the_finished_episodes():
    def interrupt_in_episode(number):
        def hook(episode, t, step):
            if episode == number:
                raise KeyboardInterrupt
        return hook

    def session(episodes, hook):
        supervisor = DeviceSupervisor(ScriptedDevice([]), to_env_action=lambda action: action[:1])
        return collect_interventions(PointMassEnv(5), lambda obs: np.zeros(1, np.float32), supervisor,
                                     episodes=episodes, seed=0, task="lift", participant="P1", on_step=hook)

    assert sorted(session(4, interrupt_in_episode(2))["episode"].unique()) == [0, 1]
    with pytest.raises(KeyboardInterrupt):  # nothing finished: nothing to keep
        session(2, interrupt_in_episode(0))


# -- a driver whose reader thread dies -----------------------------------------------------------


class ThreadedDevice(ScriptedDevice):
    """A scripted device read by threads, like robosuite's: the Keyboard's ``listener`` (pynput's), and with
    ``usb`` the SpaceMouse's ``thread`` (its USB reader) beside its ``listener``."""

    def __init__(self, states, fail_at_start=False, usb=False):
        super().__init__(states)
        self.stop, self.unplug = threading.Event(), threading.Event()
        self.listener = threading.Thread(target=lambda: None if fail_at_start else self.stop.wait(), daemon=True)
        self.listener.start()
        if usb:
            self.thread = threading.Thread(target=self.unplug.wait, daemon=True)
            self.thread.start()


def test_a_driver_whose_listener_dies_at_start_is_refused_with_the_display_named(monkeypatch):
    from steerbench.humans.devices import wait_until_listening

    monkeypatch.setenv("DISPLAY", ":97")
    device = ThreadedDevice([], fail_at_start=True)
    device.listener.join()
    with pytest.raises(DeviceUnavailableError, match=r"stopped reading the device.*\(listener\).*DISPLAY=':97'"):
        wait_until_listening("keyboard", device)
    alive = ThreadedDevice([])
    wait_until_listening("keyboard", alive)  # a plain thread (without pynput's ready flag) listens while alive
    alive.stop.set()


def test_a_spacemouse_whose_usb_reader_dies_is_caught_although_its_key_listener_lives():
    from steerbench.humans.devices import stopped_reader, wait_until_listening

    device = ThreadedDevice([], usb=True)
    wait_until_listening("spacemouse", device)
    supervisor = DeviceSupervisor(device, to_env_action=lambda action: action[:1])
    supervisor.reset(0)
    supervisor.decide(np.zeros(2, np.float32), np.zeros(1, np.float32))
    device.unplug.set()
    device.thread.join()
    assert stopped_reader(device) == "thread" and device.listener.is_alive()
    with pytest.raises(DeviceUnavailableError, match=r"reader thread \(thread\) ended.*over USB"):
        supervisor.decide(np.zeros(2, np.float32), np.zeros(1, np.float32))
    device.stop.set()


def test_a_listener_that_never_gets_ready_times_out():
    from steerbench.humans.devices import wait_until_listening

    device = ThreadedDevice([])
    device.listener._ready = False  # pynput's flag: its X connections are not open yet
    with pytest.raises(DeviceUnavailableError, match="did not start listening within 0.05 s .DISPLAY="):
        wait_until_listening("keyboard", device, timeout_s=0.05)
    device.stop.set()


def test_a_device_lost_mid_session_stops_the_session_and_keeps_the_finished_episodes():
    from steerbench.humans.collect import SessionStopped

    device = ThreadedDevice([])
    supervisor = DeviceSupervisor(device, to_env_action=lambda action: action[:1])

    def unplug_in_episode(number):
        def hook(episode, t, step):
            if episode == number and t == 2:
                device.stop.set()
                device.listener.join()
        return hook

    def session(hook):
        return collect_interventions(PointMassEnv(5), lambda obs: np.zeros(1, np.float32), supervisor,
                                     episodes=4, seed=0, task="lift", participant="P1", on_step=hook)

    with pytest.raises(SessionStopped, match="episode 3 was cut short, the 2 finished episode") as stopped:
        session(unplug_in_episode(2))
    assert sorted(stopped.value.table["episode"].unique()) == [0, 1]
    assert set(stopped.value.table["source"]) == {"collected"}
    with pytest.raises(DeviceUnavailableError, match="stopped reading the device") as lost:  # nothing to keep
        session(None)
    assert not isinstance(lost.value, SessionStopped)


def test_the_cli_writes_the_finished_episodes_when_the_device_stops(tmp_path, monkeypatch, capsys):
    import steerbench.humans.collect as collect
    import steerbench.humans.devices as devices
    from steerbench.cli import main

    device = ThreadedDevice([])
    monkeypatch.setattr(devices, "open_device", lambda kind, env: device)

    def pace(hz):
        def hook(episode, t, step):
            if episode == 1 and t == 3:
                device.stop.set()
                device.listener.join()
        return hook

    monkeypatch.setattr(collect, "real_time", pace)
    out = tmp_path / "P1.parquet"
    code = main(["collect-interventions", "--task", "lift", "--expert-dir", str(ROOT / "experts/lite/lift"),
                 "--participant", "P1", "--episodes", "3", "--fixed-init", "--out", str(out)])
    assert code == 2
    kept = tmp_path / "P1.partial.parquet"  # beside --out: Snakemake removes a failed job's outputs
    assert "episode 2 was cut short" in (err := capsys.readouterr().err) and str(kept) in err
    assert not out.exists() and sorted(read_interventions(kept)["episode"].unique()) == [0]


def test_study_actions_are_padded_for_each_action_mode():
    from steerbench.envs.tasks import ACTION_DIMS
    from steerbench.humans.devices import pad_for_action_mode

    study = np.array([0.1, -0.2, 0.3, 1.0], np.float32)  # xyz and gripper
    expected = {"position": study, "osc_pose": [0.1, -0.2, 0.3, 0, 0, 0, 1.0], "osc_yaw": [0.1, -0.2, 0.3, 0, 1.0]}
    assert set(expected) == set(ACTION_DIMS)
    for mode, action in expected.items():
        padded = pad_for_action_mode(study, mode)
        assert padded.shape == (ACTION_DIMS[mode],)
        np.testing.assert_allclose(padded, action)
    with pytest.raises(ValueError, match="action_mode"):
        pad_for_action_mode(study, "joint")


@pytest.mark.slow
def test_a_person_at_a_device_supervises_a_learning_run_live(tmp_path, monkeypatch):
    import json

    import pandas as pd

    import steerbench.humans.devices as devices
    import steerbench.jobs.run as run_job
    from steerbench.config import load_config_file, resolve_scale, run_settings_for
    from steerbench.data.scripted_demos import demo_job_from_settings, make_demo_file
    from steerbench.errors import InputError

    script = [QUIET] * 3 + [move(0, 0, 0.5)] * 4  # each training episode: the person pushes up at t = 3..6
    monkeypatch.setattr(devices, "open_device", lambda kind, env: ScriptedDevice(script))
    paced = []
    monkeypatch.setattr(run_job, "person_pacer", lambda env_config: lambda: paced.append(env_config.control_freq))
    settings = run_settings_for(resolve_scale(load_config_file(ROOT / "config.yaml"), "lite"), "lift", "hg_dagger")
    settings["runs"].update(total_steps=60, eval_every=30, eval_episodes=1, log_every=30)
    settings["env"]["horizon"] = 30  # two training episodes
    demos = tmp_path / "demos.hdf5"
    make_demo_file(demo_job_from_settings({"env": settings["env"], "demos": {"n_episodes": 1}}), demos, log=lambda *_: None)
    out = tmp_path / "runs/lift/hg_dagger/person/seed0"
    from steerbench.cli import main

    code = main(["run", "--task", "lift", "--algorithm", "hg_dagger", "--human", "person", "--participant", "P1",
                 "--release-steps", "0", "--no-render", "--settings", json.dumps(settings), "--demos", str(demos),
                 "--expert-dir", str(ROOT / "experts/lite/lift"), "--out-dir", str(out)])  # no fit: no gate
    assert code == 0
    rows = pd.read_csv(out / "metrics.csv").to_dict("records")
    assert [row["env_step"] for row in rows] == [0, 30, 60]
    assert rows[-1]["interventions"] == 2 and rows[-1]["intervention_steps"] == 8  # 4 steps in each episode
    assert len(paced) == 60  # every training step held to the control rate
    record = json.loads((out / "run.json").read_text())
    assert record["human"] == "person"
    assert {k: record["human_model"][k] for k in ("source", "participant", "device")} == {
        "source": "collected", "participant": "P1", "device": "keyboard"}
    assert record["human_model"]["parameters"] is None and record["human_model"]["fit_data"] is None  # no gate
    log = pd.read_parquet(out / "takeovers.parquet")
    assert set(log["source"]) == {"collected"} and set(log["participant"]) == {"P1"}
    assert log.loc[log["intervening"], "t"].tolist() == [3, 4, 5, 6] * 2
    person = run_job.PersonAtDevice("P1", "keyboard", release_steps=0, render=False)
    with pytest.raises(InputError, match="a person at a device is given exactly when the human is 'person'"):
        run_job.learning_run("lift", "hg_dagger", "stagnation", 0, settings, str(demos), str(ROOT / "experts/lite/lift"),
                             str(tmp_path / "no_fit.json"), str(tmp_path / "x"), person=person)


def test_a_person_run_with_the_viewer_but_no_display_is_refused_before_anything_is_built(monkeypatch):
    from steerbench.jobs.run import PersonAtDevice

    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    with pytest.raises(DeviceUnavailableError, match="DISPLAY is not set.*or pass --no-render"):
        PersonAtDevice("P1").check_display()
    PersonAtDevice("P1", render=False).check_display()  # no viewer: the device alone decides
