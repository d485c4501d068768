"""benchmarks/critic_calibration.py: the discounted return observed from each step of a takeover log."""

import sys
from pathlib import Path

import pandas as pd
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from critic_calibration import observed_returns  # noqa: E402


def test_the_observed_return_is_the_discounted_success_reward_from_each_step_and_zero_after_a_failure():
    # episode 0 succeeds at its 4th step (t = 3), episode 1 ends at the horizon without success
    log = pd.DataFrame({"episode": [0, 0, 0, 0, 1, 1], "t": [0, 1, 2, 3, 0, 1],
                        "episode_success": [True] * 4 + [False] * 2})
    assert observed_returns(log, 0.5).tolist() == pytest.approx([0.125, 0.25, 0.5, 1.0, 0.0, 0.0])
    # rows in any order, and a log cut to the last third of training, give each row its own value
    shuffled = log.iloc[[3, 4, 0, 2]]
    assert observed_returns(shuffled, 0.5).tolist() == pytest.approx([1.0, 0.0, 0.125, 0.5])
