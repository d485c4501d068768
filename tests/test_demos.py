import h5py
import numpy as np
import pytest

from steerbench.data.demos import DemoFileError, import_demos, load_demos, read_env_args, write_demos
from steerbench.envs.tasks import OBS_KEYS

LIFT_DIMS = {"robot0_eef_pos": 3, "robot0_eef_quat": 4, "robot0_gripper_qpos": 2, "object": 10}


def fake_episode(steps: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    obs = [{k: rng.normal(size=d) for k, d in LIFT_DIMS.items()} for _ in range(steps + 1)]
    return {
        "obs": obs,
        "states": [rng.normal(size=32) for _ in range(steps + 1)],
        "actions": [rng.uniform(-1, 1, size=7) for _ in range(steps)],
        "rewards": [0.0] * (steps - 1) + [1.0],
        "dones": [False] * (steps - 1) + [True],
    }


@pytest.fixture
def demo_file(tmp_path):
    path = tmp_path / "lift.hdf5"
    episodes = [fake_episode(5, 0), fake_episode(3, 1)]
    write_demos(path, episodes, {"env_name": "Lift", "type": 1, "env_kwargs": {}})
    return path, episodes


def test_round_trip_keeps_every_value_and_the_robomimic_layout(demo_file):
    path, episodes = demo_file
    with h5py.File(path) as f:
        assert f["data"].attrs["total"] == 8
        assert f["data/demo_0"].attrs["num_samples"] == 5
        assert set(f["data/demo_1"].keys()) == {"obs", "next_obs", "actions", "rewards", "dones", "states"}
        assert f["data/demo_1/states"].shape == (3, 32)
    assert read_env_args(path)["env_name"] == "Lift"
    transitions = load_demos(path, obs_dims=LIFT_DIMS, action_dim=7)
    assert len(transitions) == 8 and transitions.num_episodes == 2
    np.testing.assert_array_equal(transitions.episode_starts, [0, 5])
    flat = [np.concatenate([o[k] for k in OBS_KEYS]) for o in episodes[1]["obs"]]
    np.testing.assert_allclose(transitions.observations[5:], np.stack(flat[:-1]), rtol=1e-6)
    np.testing.assert_allclose(transitions.next_observations[5:], np.stack(flat[1:]), rtol=1e-6)
    np.testing.assert_allclose(transitions.actions[:5], np.stack(episodes[0]["actions"]), rtol=1e-6)
    np.testing.assert_array_equal(transitions.terminals, [0, 0, 0, 0, 1, 0, 0, 1])
    np.testing.assert_array_equal(transitions.rewards, transitions.terminals)
    assert transitions.observations.dtype == np.float32


def test_no_temporary_file_is_left_behind(demo_file):
    path, _ = demo_file
    assert sorted(p.name for p in path.parent.iterdir()) == ["lift.hdf5"]


def test_missing_key_is_named(demo_file):
    path, _ = demo_file
    with h5py.File(path, "a") as f:
        del f["data/demo_1/obs/object"]
    with pytest.raises(DemoFileError, match=r"lift.hdf5: data/demo_1: missing key 'obs/object'"):
        load_demos(path)


def test_wrong_width_is_named(demo_file):
    path, _ = demo_file
    with pytest.raises(DemoFileError, match=r"data/demo_0/obs/object: expected width 14, got 10"):
        load_demos(path, obs_dims={**LIFT_DIMS, "object": 14})
    with pytest.raises(DemoFileError, match=r"data/demo_0/actions: expected 4 action dimensions, got 7"):
        load_demos(path, action_dim=4)


def test_wrong_length_is_named(demo_file):
    path, _ = demo_file
    with h5py.File(path, "a") as f:
        del f["data/demo_0/rewards"]
        f["data/demo_0/rewards"] = np.zeros(4)
    with pytest.raises(DemoFileError, match=r"data/demo_0/rewards: expected 5 entries to match 'actions', got 4"):
        load_demos(path)


def test_files_without_the_layout_are_refused(tmp_path):
    with pytest.raises(DemoFileError, match="no such demonstration file"):
        load_demos(tmp_path / "absent.hdf5")
    not_hdf5 = tmp_path / "notes.hdf5"
    not_hdf5.write_text("hello")
    with pytest.raises(DemoFileError, match="not a readable HDF5 file"):
        load_demos(not_hdf5)
    empty = tmp_path / "empty.hdf5"
    with h5py.File(empty, "w") as f:
        f.create_group("other")
    with pytest.raises(DemoFileError, match="missing group 'data'"):
        load_demos(empty)


def test_demos_are_read_in_numeric_order(tmp_path):
    path = tmp_path / "many.hdf5"
    episodes = [fake_episode(2, i) for i in range(11)]
    write_demos(path, episodes, {})
    transitions = load_demos(path)
    # demo_10 must come after demo_9, not after demo_1
    last = np.concatenate([episodes[10]["obs"][0][k] for k in OBS_KEYS])
    np.testing.assert_allclose(transitions.observations[20], last, rtol=1e-6)


def test_import_checks_then_copies(demo_file, tmp_path):
    path, _ = demo_file
    out = tmp_path / "results" / "lift.hdf5"
    transitions = import_demos(path, out, LIFT_DIMS, 7)
    assert out.is_file() and len(transitions) == 8
    with pytest.raises(DemoFileError, match="expected 4 action dimensions"):
        import_demos(path, tmp_path / "other.hdf5", LIFT_DIMS, 4)
    assert not (tmp_path / "other.hdf5").exists()
