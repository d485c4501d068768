"""Conformance with the ecosystem: demo files robosuite/robomimic can replay, Gymnasium
registration on the package import, quiet robosuite logs, JAX's compilation cache."""

import json
import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from steerbench.data.scripted_demos import DemoConfig, DemoJob
from steerbench.data.demos import import_demos, load_demos, read_env_args
from steerbench.data.scripted_demos import make_demo_file
from steerbench.envs.tasks import ROBOSUITE_NOISE, EnvConfig

ROOT = Path(__file__).resolve().parents[1]


def run_python(code: str, **env_changes) -> subprocess.CompletedProcess:
    env = {**os.environ, "MUJOCO_GL": "disable", **env_changes}
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)


# -- 1. demos replay in plain robosuite, from env_args alone ------------------------------------


def replay_with_robosuite_alone(path) -> list[dict]:
    """Rebuild the env from ``env_args`` and replay every demo from its first state (no project code).

    robomimic's ``reset_to({"model": ..., "states": ...})``, then the controllers'
    cached state and nullspace target refreshed from the restored state (the
    replay recipe in docs/tasks.md); returns per demo whether it ended in success and how far
    the replayed states strayed from the recorded ones.
    """
    import robosuite

    results = []
    with h5py.File(path, "r") as f:
        env_args = json.loads(f["data"].attrs["env_args"])
        env = robosuite.make(env_args["env_name"], **env_args["env_kwargs"])
        for name in sorted(f["data"].keys(), key=lambda n: int(n.split("_")[1])):
            demo = f["data"][name]
            states, actions = np.asarray(demo["states"]), np.asarray(demo["actions"])
            env.reset()
            env.reset_from_xml_string(env.edit_model_xml(demo.attrs["model_file"]))
            env.sim.reset()
            env.sim.set_state_from_flattened(states[0])
            env.sim.forward()
            for robot in env.robots:
                for part_name, part in robot.composite_controller.part_controllers.items():
                    part.update(force=True)
                    if part_name in robot.arms:
                        part.update_initial_joints(part.joint_pos)
            deviation = 0.0
            for t, action in enumerate(actions):
                env.step(action)
                if t + 1 < len(states):
                    deviation = max(deviation, float(np.abs(env.sim.get_state().flatten() - states[t + 1]).max()))
            results.append({"demo": name, "success": bool(env._check_success()), "deviation": deviation})
        env.close()
    return results


@pytest.mark.slow
@pytest.mark.parametrize(
    "task, action_mode, episodes",
    [("lift", "osc_pose", 2), ("lift", "position", 1), ("can", "osc_pose", 1), ("square", "osc_pose", 1)],
)
def test_fresh_demos_replay_to_success_in_plain_robosuite(tmp_path, task, action_mode, episodes):
    path = tmp_path / f"{task}.hdf5"
    job = DemoJob(env=EnvConfig(task=task, action_mode=action_mode), demos=DemoConfig(n_episodes=episodes))
    make_demo_file(job, path, log=lambda *_: None)

    env_args = read_env_args(path)
    assert "action_mode" not in env_args["env_kwargs"]
    assert "body_parts" in env_args["env_kwargs"]["controller_configs"]  # robosuite 1.5's composite form
    assert env_args["steerbench"]["env"]["action_mode"] == action_mode
    with h5py.File(path, "r") as f:
        assert all("<mujoco" in f["data"][name].attrs["model_file"] for name in f["data"])

    results = replay_with_robosuite_alone(path)
    assert len(results) == episodes
    assert all(r["success"] for r in results), results
    assert all(r["deviation"] < 1e-6 for r in results), results  # the recorded states, reproduced


def robomimic_like_file(path):
    """A file shaped like robomimic's own low_dim datasets: robomimic's env_kwargs, no key of ours."""
    rng = np.random.default_rng(0)
    dims = {"robot0_eef_pos": 3, "robot0_eef_quat": 4, "robot0_gripper_qpos": 2, "object": 10}
    env_args = {
        "env_name": "Lift",
        "type": 1,
        "env_kwargs": {
            "has_renderer": False, "has_offscreen_renderer": False, "ignore_done": True, "use_object_obs": True,
            "use_camera_obs": False, "control_freq": 20, "robots": ["Panda"], "camera_depths": False,
            "camera_heights": 84, "camera_widths": 84, "reward_shaping": False,
            "controller_configs": {"type": "OSC_POSE", "input_max": 1, "input_min": -1,
                                   "output_max": [0.05, 0.05, 0.05, 0.5, 0.5, 0.5],
                                   "output_min": [-0.05, -0.05, -0.05, -0.5, -0.5, -0.5],
                                   "kp": 150, "damping": 1, "impedance_mode": "fixed", "control_delta": True},
        },
    }
    with h5py.File(path, "w") as f:
        data = f.create_group("data")
        for i, steps in enumerate((4, 3)):
            demo = data.create_group(f"demo_{i}")
            demo.attrs["num_samples"] = steps
            demo.attrs["model_file"] = "<mujoco model='base'></mujoco>"
            for key, d in dims.items():
                demo[f"obs/{key}"] = rng.normal(size=(steps, d))
                demo[f"next_obs/{key}"] = rng.normal(size=(steps, d))
            demo["actions"] = rng.uniform(-1, 1, size=(steps, 7))
            demo["rewards"] = np.r_[np.zeros(steps - 1), 1.0]
            demo["dones"] = np.r_[np.zeros(steps - 1), 1].astype(np.int64)
            demo["states"] = rng.normal(size=(steps, 32))
        data.attrs["total"] = 7
        data.attrs["env_args"] = json.dumps(env_args)
        f.create_group("mask")  # robomimic's train/valid splits
    return dims


def test_robomimics_own_files_are_still_imported(tmp_path):
    source = tmp_path / "low_dim.hdf5"
    dims = robomimic_like_file(source)
    transitions = import_demos(source, tmp_path / "out" / "lift.hdf5", dims, 7)
    assert transitions.num_episodes == 2 and len(transitions) == 7
    assert len(load_demos(tmp_path / "out" / "lift.hdf5", obs_dims=dims, action_dim=7)) == 7
    assert "steerbench" not in read_env_args(tmp_path / "out" / "lift.hdf5")


# -- 2. registration on the package import ---------------------------------------------------------


def test_package_import_registers_the_ids_without_robosuite_or_jax():
    result = run_python(
        "import json, sys, gymnasium as gym, steerbench\n"
        "registered = all(i in gym.registry for i in steerbench.GYM_IDS.values())\n"
        "heavy = [m for m in ('robosuite', 'mujoco', 'jax', 'jaxlib', 'flax', 'optax') if m in sys.modules]\n"
        "print(json.dumps({'registered': registered, 'heavy': heavy}))\n"
    )
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout.splitlines()[-1]) == {"registered": True, "heavy": []}


def test_gym_make_with_the_module_prefix_needs_no_import():
    result = run_python(
        "import gymnasium as gym\n"
        "env = gym.make('steerbench:steerbench/Lift-v0', horizon=3)\n"
        "obs, _ = env.reset(seed=0)\n"
        "print(obs.shape, gym.spec('steerbench/Square-v0').kwargs)\n"
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[-1] == "(19,) {'task': 'square'}"


# -- 3. quiet robosuite, real warnings kept ------------------------------------------------------


def test_building_an_env_drops_robosuites_notices_but_keeps_real_warnings():
    result = run_python(
        "import logging, warnings\n"
        "from steerbench.envs import make_env\n"
        "print('project line', flush=True)\n"
        "env = make_env('lift')\n"
        "env.reset(seed=0)\n"
        "from robosuite.utils.log_utils import ROBOSUITE_DEFAULT_LOGGER\n"
        "ROBOSUITE_DEFAULT_LOGGER.warning('a real robosuite warning')\n"
        "warnings.warn('a real python warning')\n"
    )
    assert result.returncode == 0, result.stderr
    for notice in ROBOSUITE_NOISE:
        assert notice not in result.stderr and notice not in result.stdout
    assert "a real robosuite warning" in result.stderr
    assert "a real python warning" in result.stderr
    assert result.stdout.startswith("project line")  # nothing of robosuite's before the project's output


# -- 4. JAX's persistent compilation cache -------------------------------------------------------


@pytest.mark.parametrize("jax_imported_first", [False, True])
def test_compilation_cache_folder_gets_entries(tmp_path, jax_imported_first):
    cache = tmp_path / "jax-cache"
    result = run_python(
        ("import jax\n" if jax_imported_first else "")
        + "from steerbench.jax_cache import enable_compilation_cache\n"
        "print(enable_compilation_cache())\n"
        "import jax, jax.numpy as jnp\n"
        "jax.jit(lambda x: x * 2.0 + 1.0)(jnp.arange(3.0)).block_until_ready()\n",
        STEERBENCH_JAX_CACHE=str(cache),
        JAX_PLATFORMS="cpu",
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == str(cache)
    assert any(p.name.startswith("jit__lambda") for p in cache.iterdir()), sorted(p.name for p in cache.iterdir())


def test_compilation_cache_folder_default_and_switch(monkeypatch):
    from steerbench.jax_cache import cache_dir, enable_compilation_cache

    monkeypatch.delenv("STEERBENCH_JAX_CACHE", raising=False)
    assert cache_dir() == ROOT / ".cache" / "jax"
    ignored = subprocess.run(["git", "check-ignore", "-q", ".cache/jax/entry"], cwd=ROOT)
    assert ignored.returncode == 0, ".cache/jax must be git-ignored"
    monkeypatch.setenv("STEERBENCH_JAX_CACHE", "off")
    assert cache_dir() is None and enable_compilation_cache() is None
