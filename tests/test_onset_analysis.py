"""Onset precision/recall with a tolerance window, and the progress score of takeover segments."""

import numpy as np
import pandas as pd
import pytest

from steerbench.analysis.onsets import OnsetIndex, expected_counts, rule_counts
from steerbench.analysis.progress import progress_score, segment_progress


def index_of(flags, episodes=None, tolerance=1):
    flags = np.array(flags, dtype=bool)
    episodes = np.zeros(len(flags), int) if episodes is None else np.array(episodes)
    return OnsetIndex.build(episodes, flags, tolerance)


def test_onsets_and_decision_steps():
    index = index_of([0, 1, 1, 0, 1], episodes=[0, 0, 0, 0, 0])
    assert index.onsets.tolist() == [False, True, False, False, True]
    assert index.candidates.tolist() == [True, True, False, True, True]  # inside a takeover nobody decides


def test_a_takeover_continuing_into_a_new_episode_has_its_own_onset():
    index = index_of([0, 1, 1, 1], episodes=[0, 0, 1, 1])
    assert index.onsets.tolist() == [False, True, True, False]


def test_rule_counts_match_within_the_tolerance_window_only():
    #        t: 0  1  2  3  4  5  6  7
    flags = [0, 0, 0, 1, 1, 0, 0, 0]
    index = index_of(flags, tolerance=1)
    predicted = np.array([1, 0, 1, 0, 0, 0, 0, 1], bool)  # t=2 is 1 step early (hit); t=0 and t=7 miss
    counts = rule_counts(index, predicted)
    assert (counts.true_positive, counts.predicted, counts.recalled, counts.onsets) == (1, 3, 1, 1)
    assert counts.precision == pytest.approx(1 / 3) and counts.recall == 1.0
    assert counts.f1 == pytest.approx(0.5)


def test_predictions_inside_a_takeover_are_not_counted():
    index = index_of([0, 1, 1, 1, 0], tolerance=0)
    counts = rule_counts(index, np.array([0, 0, 1, 1, 0], bool))
    assert counts.predicted == 0 and counts.recalled == 0


def test_windows_do_not_cross_episodes():
    index = index_of([0, 0, 1, 0], episodes=[0, 0, 1, 1], tolerance=3)
    counts = rule_counts(index, np.array([1, 0, 0, 0], bool))  # episode 0's prediction, episode 1's onset
    assert counts.true_positive == 0 and counts.recalled == 0


def test_expected_counts_equal_rule_counts_for_zero_one_probabilities():
    rng = np.random.default_rng(0)
    flags = rng.random(200) < 0.2
    episodes = np.repeat(np.arange(10), 20)
    index = OnsetIndex.build(episodes, flags, 2)
    predicted = rng.random(200) < 0.3
    a, b = rule_counts(index, predicted), expected_counts(index, predicted.astype(float))
    assert a.astuple() == pytest.approx(b.astuple())


def test_expected_recall_is_the_chance_of_at_least_one_fire_in_the_window():
    index = index_of([0, 0, 1, 0], tolerance=1)
    counts = expected_counts(index, np.array([0.0, 0.5, 0.5, 0.0]))
    assert counts.recall == pytest.approx(1 - 0.5 * 0.5)
    assert counts.precision == pytest.approx(1.0)


def test_progress_score_is_one_for_an_optimal_segment():
    discount = 0.99
    v_end = 0.8
    v_start = discount**5 * v_end
    assert progress_score(v_start, v_end, 5, discount) == pytest.approx(1.0)
    assert progress_score(0.5, 0.5, 5, discount) == pytest.approx(0.0)
    assert progress_score(0.5, 0.4, 5, discount) < 0


def test_segment_progress_uses_the_state_after_each_takeover():
    v = [0.5, 0.5, 0.6, 0.7, 0.8, 0.8]
    table = pd.DataFrame({"task": "can", "participant": "P1", "episode": 0, "t": range(6),
                          "intervening": [False, True, True, False, False, True], "v_star": v, "discount": 0.99})
    segments = segment_progress(table)
    assert segments[["onset", "length", "k"]].values.tolist() == [[1, 2, 2]]  # the last one ends the episode at k=0
    assert segments["v_end"].iloc[0] == 0.7
    assert segments["progress"].iloc[0] == pytest.approx(progress_score(0.5, 0.7, 2, 0.99))
