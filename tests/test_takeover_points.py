"""The per-run takeover points (Figs. 3 and 15): one row per onset, the right states, actions and critics."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from steerbench.analysis.takeover_points import onset_rows, takeover_points
from steerbench.data.interventions import takeover_segments

from point_mass_runs import point_mass_loop


class LinearCritic:
    """A stand-in expert bundle with a critic we can compute by hand: Q*(s, a) = s_0 - (a_0 - s_1)^2."""

    action_dim = 1

    def q_star(self, observations, actions):
        observations, actions = np.asarray(observations), np.asarray(actions)
        return observations[:, 0] - (actions[:, 0] - observations[:, 1]) ** 2

    def pi_star(self, observations):
        return np.asarray(observations)[:, 1:2]


def finished_run(name, tmp_path):
    bundle = LinearCritic()
    loop = point_mass_loop(name, tmp_path)
    loop.end_tables = lambda log, policy: {"takeover_points.csv": takeover_points(log, bundle, policy)}
    loop.run()
    return loop, pd.read_parquet(tmp_path / "takeovers.parquet"), pd.read_csv(tmp_path / "takeover_points.csv")


def test_onset_rows_are_the_first_steps_of_each_takeover():
    log = pd.DataFrame({"episode": [0, 0, 0, 0, 1, 1, 1], "t": [0, 1, 2, 3, 0, 1, 2],
                        "intervening": [True, True, False, True, True, False, True]})
    onsets = onset_rows(log)
    assert list(zip(onsets["episode"], onsets["t"])) == [(0, 0), (0, 3), (1, 0), (1, 2)]


@pytest.mark.parametrize("name", ["hil", "hg_dagger"])
def test_a_run_writes_one_point_per_takeover_with_the_expert_and_final_values(name, tmp_path):
    loop, log, points = finished_run(name, tmp_path)
    segments = takeover_segments(log)
    assert len(points) == len(segments) > 0
    assert list(zip(points["episode"], points["t"])) == list(zip(segments["episode"], segments["onset"]))
    onsets = onset_rows(log)
    states = np.stack(onsets["observation"].to_numpy())
    human = np.stack(onsets["executed_action"].to_numpy())
    np.testing.assert_array_equal(points["env_step"], onsets["learner_step"] + onsets["t"])
    np.testing.assert_allclose(points["q_star_human"], LinearCritic().q_star(states, human), rtol=1e-5)
    np.testing.assert_allclose(points["q_star_pi_star"], states[:, 0], rtol=1e-5)  # pi* is the critic's argmax
    final = np.asarray(loop.algorithm.policy.eval_actions(states.astype(np.float32)))
    np.testing.assert_allclose(points["final_action_0"], final[:, 0], rtol=1e-5)
    np.testing.assert_allclose(points["q_star_final"], LinearCritic().q_star(states, final), rtol=1e-4, atol=1e-6)
    if name == "hil":  # a SAC learner: its own final critic at the same states
        own = loop.algorithm.policy.q_values(states.astype(np.float32), human.astype(np.float32)).mean(axis=0)
        np.testing.assert_allclose(points["q_final_human"], np.asarray(own), rtol=1e-5)
        assert np.isfinite(points["q_final_final"]).all()
    else:  # behaviour cloning has no critic
        assert points["q_final_final"].isna().all() and points["q_final_human"].isna().all()


def test_ship_runs_copies_the_takeover_points(tmp_path):
    from steerbench.cli import main

    run = tmp_path / "runs" / "lift" / "hil" / "stagnation" / "seed0"
    finished_run("hil", run)
    assert main(["ship-runs", str(tmp_path / "runs"), "--to", str(tmp_path / "shipped")]) == 0
    shipped = tmp_path / "shipped" / "lift" / "hil" / "stagnation" / "seed0"
    assert sorted(p.name for p in shipped.iterdir()) == ["metrics.csv", "run.json", "takeover_points.csv"]


def test_ship_runs_is_a_function_a_test_can_call(tmp_path):
    from steerbench.errors import SteerbenchError
    from steerbench.jobs.ship import ship_runs

    finished_run("hg_dagger", tmp_path / "runs" / "lift" / "hg_dagger" / "stagnation" / "seed1")
    assert ship_runs(tmp_path / "runs", tmp_path / "shipped") == 1
    with pytest.raises(SteerbenchError, match="no complete runs"):
        ship_runs(tmp_path / "nothing", tmp_path / "shipped")
