import gymnasium as gym
import numpy as np
import pytest

import steerbench.envs  # noqa: F401  (registers the Gymnasium ids)
from steerbench import GYM_IDS
from steerbench.envs.scripted import make_expert, rollout
from steerbench.envs.tasks import ACTION_DIMS, OBS_KEYS, EnvConfig, flatten_obs

TASK_NAMES = ("lift", "can", "square")

OBS_DIMS = {"lift": 19, "can": 23, "square": 23}
OBJECT_DIMS = {"lift": 10, "can": 14, "square": 14}


def random_actions(n: int, dim: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1, 1, size=(n, dim)).astype(np.float32)


@pytest.mark.parametrize("task", TASK_NAMES)
@pytest.mark.parametrize("action_mode", ["osc_pose", "position", "osc_yaw"])
def test_spaces_match_what_the_env_returns(env_cache, task, action_mode):
    env = env_cache(task, action_mode=action_mode)
    assert env.observation_space.shape == (OBS_DIMS[task],)
    assert env.observation_space.dtype == np.float32
    assert env.action_space.shape == (ACTION_DIMS[action_mode],)
    assert np.all(env.action_space.low == -1) and np.all(env.action_space.high == 1)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    assert info == {"success": False}
    obs, reward, terminated, truncated, info = env.step(env.action_space.sample())
    assert env.observation_space.contains(obs)
    assert reward in (0.0, 1.0) and isinstance(terminated, bool) and isinstance(truncated, bool)


@pytest.mark.parametrize("task", TASK_NAMES)
def test_observation_layout_is_the_documented_key_order(env_cache, task):
    env = env_cache(task)
    obs, _ = env.reset(seed=3)
    keyed = env.obs_dict()
    assert tuple(keyed) == OBS_KEYS
    widths = [keyed[k].shape[0] for k in OBS_KEYS]
    assert widths == [3, 4, 2, OBJECT_DIMS[task]]
    np.testing.assert_array_equal(obs, flatten_obs(keyed))
    # the end-effector position is where the simulator says the grip site is
    robot = env.sim_env.robots[0]
    site = env.sim_env.sim.data.site_xpos[robot.eef_site_id["right"]]
    np.testing.assert_allclose(obs[:3], site, atol=1e-6)
    # robosuite leaves the object-to-gripper terms at zero on reset; the wrapper fills them
    assert np.count_nonzero(keyed["object"]) > OBJECT_DIMS[task] // 2


@pytest.mark.parametrize("task", TASK_NAMES)
def test_same_seed_and_actions_give_the_same_episode(env_cache, task):
    env = env_cache(task)
    actions = random_actions(15, env.action_space.shape[0])

    def run(seed):
        first, _ = env.reset(seed=seed)
        return np.stack([first] + [env.step(a)[0] for a in actions])

    a, b = run(11), run(11)
    np.testing.assert_array_equal(a, b)
    c = run(12)
    assert not np.allclose(a[0], c[0]), "different seeds should place the object differently"


@pytest.mark.parametrize("task", ["lift", "can"])
def test_fixed_initial_pose_ignores_the_seed(env_cache, task):
    env = env_cache(task, randomize_init=False)
    first, _ = env.reset(seed=1)
    second, _ = env.reset(seed=2)
    np.testing.assert_array_equal(first, second)


def test_reset_without_seed_continues_the_stream(env_cache):
    env = env_cache("lift")
    seeded = env.reset(seed=5)[0]
    after_seed = env.reset()[0]
    assert not np.array_equal(seeded, after_seed)  # a new draw from the stream, not seed 5 again
    env.reset(seed=5)
    np.testing.assert_array_equal(after_seed, env.reset()[0])


def test_soft_reset_keeps_the_simulator(env_cache):
    env = env_cache("lift")
    sim = env.sim_env.sim
    env.reset(seed=0)
    env.reset(seed=1)
    assert env.sim_env.sim is sim


@pytest.mark.parametrize("action_mode", ["osc_pose", "position"])
def test_position_mode_moves_without_rotating(env_cache, action_mode):
    env = env_cache("lift", action_mode=action_mode)
    env.reset(seed=0)
    quat0 = env.obs_dict()["robot0_eef_quat"].copy()
    up = np.zeros(ACTION_DIMS[action_mode], dtype=np.float32)
    up[2] = 1.0
    z0 = env.obs_dict()["robot0_eef_pos"][2]
    for _ in range(5):
        env.step(up)
    assert env.obs_dict()["robot0_eef_pos"][2] > z0 + 0.02
    assert abs(abs(np.dot(quat0, env.obs_dict()["robot0_eef_quat"])) - 1.0) < 1e-3


def test_truncation_at_the_configured_horizon():
    from steerbench.envs.tasks import ManipulationEnv

    env = ManipulationEnv(EnvConfig(task="lift", horizon=3))
    env.reset(seed=0)
    flags = [env.step(np.zeros(7, dtype=np.float32))[2:4] for _ in range(3)]
    assert flags == [(False, False), (False, False), (False, True)]
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(np.zeros(7, dtype=np.float32))
    env.close()


def test_success_terminates_with_reward_one(env_cache):
    env = env_cache("lift")
    expert = make_expert(env)
    episode = rollout(env, expert, seed=0)
    assert episode["success"]
    assert episode["rewards"][-1] == 1.0 and sum(episode["rewards"]) == 1.0
    assert episode["dones"][-1] and not any(episode["dones"][:-1])
    assert len(episode["obs"]) == len(episode["actions"]) + 1


def test_bad_action_shape_and_bad_config_are_refused(env_cache):
    env = env_cache("lift")
    env.reset(seed=0)
    with pytest.raises(ValueError, match=r"action: expected shape \(7,\)"):
        env.step(np.zeros(4))
    with pytest.raises(ValueError, match="env.task"):
        EnvConfig(task="stack")
    with pytest.raises(ValueError, match="env.action_mode"):
        EnvConfig(action_mode="joint")


def test_gymnasium_registry_builds_the_tasks():
    assert set(GYM_IDS) == set(TASK_NAMES)
    env = gym.make(GYM_IDS["lift"], action_mode="position", horizon=5)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (19,) and env.action_space.shape == (4,)
    env.close()


def test_two_fresh_environments_simulate_the_same_episode():
    """Build-time randomness (Lift's cube size) is seeded too, so processes agree."""
    from steerbench.envs.tasks import ManipulationEnv

    actions = random_actions(10, 7, seed=4)
    runs = []
    for _ in range(2):
        env = ManipulationEnv(EnvConfig(task="lift"))
        first, _ = env.reset(seed=9)
        runs.append(np.stack([first] + [env.step(a)[0] for a in actions]))
        env.close()
    np.testing.assert_array_equal(runs[0], runs[1])


@pytest.mark.parametrize("task", ["lift", "can"])
def test_success_flag_agrees_with_robosuites_own_check_every_step(env_cache, task):
    env = env_cache(task)
    expert = make_expert(env)
    env.reset(seed=2)
    expert.reset()
    flags = []
    while True:
        _, reward, terminated, truncated, info = env.step(expert.act())
        assert info["success"] == bool(env.sim_env._check_success()) == (reward == 1.0)
        flags.append(info["success"])
        if terminated or truncated:
            break
    assert flags[-1] and not any(flags[:-1])


def nut_pose(env):
    """The Square nut's centre (x, y) and yaw (its handle's direction) right after reset."""
    from steerbench.envs.scripted import SquareExpert

    centre, handle = SquareExpert(env)._nut_state()
    return centre[:2], float(np.arctan2(*(handle - centre)[[1, 0]]))


def test_placement_narrows_the_nuts_yaw_and_position_and_defaults_to_robosuites(env_cache):
    from steerbench.envs.tasks import Placement

    narrow = env_cache("square", placement=Placement(x_range=(-0.113, -0.112), yaw_range=(0.2, 0.3)))
    moved = env_cache("square", placement=Placement(x_range=(-0.063, -0.062), yaw_range=(0.2, 0.3)))
    full = env_cache("square")
    table_x = narrow.sim_env.table_offset[0]
    full_yaws = []
    for seed in range(12):
        narrow.reset(seed=seed)
        (x, y), yaw = nut_pose(narrow)
        assert 0.2 - 0.01 <= yaw <= 0.3 + 0.01  # to within the few mrad the nut settles by
        assert -0.113 - 3e-3 <= x - table_x <= -0.112 + 3e-3
        # the same draws over a range 5 cm further: the nut lies 5 cm further along x, y unchanged
        moved.reset(seed=seed)
        (x_moved, y_moved), _ = nut_pose(moved)
        assert abs(x_moved - x - 0.05) < 3e-3 and abs(y_moved - y) < 3e-3
        full.reset(seed=seed)
        full_yaws.append(nut_pose(full)[1])
    # robosuite's own sampler turns the nut over the whole circle
    assert np.ptp(full_yaws) > np.pi


def test_placement_ranges_are_checked():
    from steerbench.envs.tasks import Placement

    with pytest.raises(ValueError, match=r"placement.yaw_range: expected \[low, high\]"):
        Placement(yaw_range=(0.5, -0.5))
    with pytest.raises(ValueError, match=r"placement.x_range"):
        Placement(x_range=(0.1,))


def test_osc_yaw_is_osc_pose_with_zero_roll_and_pitch(env_cache):
    from steerbench.envs.tasks import osc_yaw_to_pose

    yaw_env, pose_env = env_cache("square", action_mode="osc_yaw"), env_cache("square")
    assert yaw_env.action_space.shape == (5,)
    actions = random_actions(15, 5, seed=3)
    yaw_env.reset(seed=4)
    pose_env.reset(seed=4)
    for action in actions:
        pose = osc_yaw_to_pose(action)
        assert pose[3] == 0 and pose[4] == 0 and pose[5] == action[3] and pose[6] == action[4]
        np.testing.assert_array_equal(yaw_env.step(action)[0], pose_env.step(pose)[0])
    # a yaw command turns the hand about the vertical only: the gripper axis keeps its tilt from the vertical
    yaw_env.reset(seed=0)
    start = yaw_env.obs_dict()["robot0_eef_quat"]
    turn = np.array([0.0, 0.0, 0.0, 1.0, -1.0], dtype=np.float32)
    for _ in range(5):
        yaw_env.step(turn)
    from steerbench.envs.scripted import quat_to_mat

    before, after = quat_to_mat(start), quat_to_mat(yaw_env.obs_dict()["robot0_eef_quat"])
    assert abs(np.degrees(np.arccos(-before[2, 2]) - np.arccos(-after[2, 2]))) < 0.5
    assert abs(np.degrees(np.arccos(np.clip(before[:, 0] @ after[:, 0], -1, 1)))) > 10.0  # it turned
