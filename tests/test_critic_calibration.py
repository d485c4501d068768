"""benchmarks/critic_calibration.py: the rewards and discounted returns observed from each step of a takeover log."""

import sys
from pathlib import Path

import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from critic_calibration import learner_rewards, observed_returns, step_rewards  # noqa: E402


def test_the_observed_return_is_the_discounted_success_reward_from_each_step_and_zero_after_a_failure():
    # episode 0 succeeds at its 4th step (t = 3), episode 1 ends at the horizon without success
    log = pd.DataFrame({"episode": [0, 0, 0, 0, 1, 1], "t": [0, 1, 2, 3, 0, 1],
                        "episode_success": [True] * 4 + [False] * 2})
    assert step_rewards(log).tolist() == [0, 0, 0, 1, 0, 0]
    assert observed_returns(log, step_rewards(log), 0.5).tolist() == pytest.approx([0.125, 0.25, 0.5, 1.0, 0, 0])
    # rows in any order give each row its own value
    shuffled = log.iloc[[3, 4, 0, 2, 1, 5]]
    returns = observed_returns(shuffled, step_rewards(shuffled), 0.5)
    assert returns.tolist() == pytest.approx([1.0, 0.0, 0.125, 0.5, 0.25, 0.0])


def test_rlif_penalises_the_step_before_each_takeover_within_an_episode_and_keeps_the_task_reward_if_asked():
    # episode 0: the human takes over at t = 2 and t = 4, and the episode succeeds at t = 5;
    # episode 1 starts with a takeover (t = 0: no previous action, nothing penalised) and fails
    log = pd.DataFrame({"episode": [0] * 6 + [1] * 3, "t": [0, 1, 2, 3, 4, 5, 0, 1, 2],
                        "intervening": [False, False, True, False, True, True, True, False, False],
                        "episode_success": [True] * 6 + [False] * 3})
    assert learner_rewards(log, "rlif", {"task_reward": False, "penalty": -1.0}).tolist() == \
        [0, -1, 0, -1, 0, 0, 0, 0, 0]
    with_task = learner_rewards(log, "rlif_task_reward", {"task_reward": True, "penalty": -2.0})
    assert with_task.tolist() == [0, -2, 0, -2, 0, 1, 0, 0, 0]
    # the penalties discount like any reward: from t = 0, 0.5 * -2 + 0.5^3 * -2 + 0.5^5 * 1
    assert observed_returns(log, with_task, 0.5)[0] == pytest.approx(-1.0 - 0.25 + 1 / 32)
    # the task-reward learners' critics see the success alone
    assert learner_rewards(log, "steer", {}).tolist() == [0, 0, 0, 0, 0, 1, 0, 0, 0]
