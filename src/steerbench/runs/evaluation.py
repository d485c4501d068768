"""Evaluation of a policy acting alone on a fixed set of seeded episodes, with its critic's calibration.

Every learner is judged the same way: the deterministic policy (tanh of the
Gaussian's mean), no human, episode j reset with ``seed + j``.
"""

from __future__ import annotations

import numpy as np

def evaluate(agent, env, episodes: int, seed: int, discount: float | None = None) -> dict:
    """The deterministic policy alone on ``episodes`` seeded episodes, with the critic's calibration.

    Calibration compares Q(s_t, pi(s_t)) with the discounted return actually
    observed from s_t, sum_k gamma^k r_{t+k}, over every step of every
    episode: ``q_bias`` is the mean difference (positive: optimistic),
    ``q_abs_error`` its mean absolute value.  Q of a whole episode is computed
    in one call, padded to the horizon so that it compiles once.  A learner
    without a critic (behaviour cloning) gets NaN for the three Q columns.
    """
    has_critic = hasattr(agent, "q_values")
    if discount is None:
        discount = agent.config.discount if has_critic else 0.99
    successes, returns, lengths, q_first, errors = [], [], [], [], []
    for j in range(episodes):
        obs, _ = env.reset(seed=seed + j)
        observations, actions, rewards = [], [], []
        while True:
            action = np.asarray(agent.eval_actions(obs[None]))[0]
            observations.append(obs)
            actions.append(action)
            obs, reward, terminated, truncated, info = env.step(action)
            rewards.append(reward)
            if terminated or truncated:
                break
        observed = discounted_returns(np.asarray(rewards), discount)
        if has_critic:
            q = episode_q_values(agent, np.asarray(observations), np.asarray(actions), env.horizon)
        else:
            q = np.full(len(observed), np.nan)
        errors.append(q - observed)
        q_first.append(q[0])
        successes.append(bool(info["success"]))
        returns.append(float(np.sum(rewards)))
        lengths.append(len(rewards))
    errors = np.concatenate(errors)
    return {
        "success_rate": float(np.mean(successes)),
        "return": float(np.mean(returns)),
        "episode_length": float(np.mean(lengths)),
        "q_mean": float(np.mean(q_first)),
        "q_bias": float(np.mean(errors)),
        "q_abs_error": float(np.mean(np.abs(errors))),
    }


def discounted_returns(rewards: np.ndarray, discount: float) -> np.ndarray:
    """G_t = sum_k discount^k r_{t+k} for every t of one episode."""
    returns = np.zeros(len(rewards))
    running = 0.0
    for t in range(len(rewards) - 1, -1, -1):
        running = rewards[t] + discount * running
        returns[t] = running
    return returns


def episode_q_values(agent, observations: np.ndarray, actions: np.ndarray, pad_to: int) -> np.ndarray:
    """Ensemble-mean Q of one episode's (s_t, a_t), padded to ``pad_to`` rows so jit sees one shape."""
    n = len(observations)
    size = max(pad_to, n)
    obs = np.zeros((size, observations.shape[1]), np.float32)
    act = np.zeros((size, actions.shape[1]), np.float32)
    obs[:n], act[:n] = observations, actions
    return np.asarray(agent.q_values(obs, act)).mean(axis=0)[:n]
