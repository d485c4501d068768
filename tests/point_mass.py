"""A 1-D point mass that must reach a goal: a seconds-long sanity check for learners (tests only).

Same contract as the robosuite tasks (Gymnasium API, sparse reward 1 on
success, ``terminated`` on success, ``truncated`` at the horizon, seeded
resets), so the expert trainer and the tests run on it unchanged.

State ``[position, goal]``; action in [-1, 1] moves the mass by ``0.1 * a``;
success when ``|position - goal| < 0.1`` (wider than one step, so a
deterministic policy cannot jump over the goal).  The start lies in [-1, 1] and the
goal in [0.5, 1].
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np


class PointMassEnv(gym.Env):
    metadata = {"render_modes": []}
    task = "point_mass"

    def __init__(self, horizon: int = 30):
        self.horizon = horizon
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, shape=(2,), dtype=np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, shape=(1,), dtype=np.float32)
        self._rng = np.random.default_rng(0)
        self._state = np.zeros(2)
        self._t = 0

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is not None:
            self._rng = np.random.default_rng(seed)
        self._state = np.array([self._rng.uniform(-1, 1), self._rng.uniform(0.5, 1.0)])
        self._t = 0
        return self._state.astype(np.float32), {"success": False}

    def step(self, action):
        move = float(np.clip(np.asarray(action).reshape(-1)[0], -1, 1))
        self._state[0] = np.clip(self._state[0] + 0.1 * move, -1.5, 1.5)
        self._t += 1
        success = bool(abs(self._state[0] - self._state[1]) < 0.1)
        truncated = (not success) and self._t >= self.horizon
        return self._state.astype(np.float32), float(success), success, truncated, {"success": success}

    def close(self) -> None:
        pass


def point_mass_demos(n_episodes: int = 5, seed: int = 0, horizon: int = 30):
    """Demonstrations of the obvious controller (move toward the goal), as TransitionDataset."""
    from steerbench.data.demos import TransitionDataset

    env = PointMassEnv(horizon)
    obs_list, act_list, rew_list, next_list, term_list, starts = [], [], [], [], [], []
    for episode in range(n_episodes):
        obs, _ = env.reset(seed=seed + episode)
        starts.append(len(obs_list))
        while True:
            action = np.clip([(obs[1] - obs[0]) / 0.1], -1, 1).astype(np.float32)
            next_obs, reward, terminated, truncated, _ = env.step(action)
            obs_list.append(obs), act_list.append(action), rew_list.append(reward)
            next_list.append(next_obs), term_list.append(float(terminated))
            obs = next_obs
            if terminated or truncated:
                break
    return TransitionDataset(
        observations=np.stack(obs_list), actions=np.stack(act_list), rewards=np.asarray(rew_list, np.float32),
        next_observations=np.stack(next_list), terminals=np.asarray(term_list, np.float32),
        episode_starts=np.asarray(starts),
    )
