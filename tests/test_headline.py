"""The headline numbers: STEER's success improvement and the effort ratio, with their bootstrap intervals."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from steerbench.analysis.headline import effort_ratios, final_success, headline_markdown, success_improvements


def curve(task, algorithm, seed, success, steps_per_point=100):
    """A run's metrics rows: evaluations at 0, 1000, 2000, ...; intervention steps growing by ``steps_per_point``."""
    return pd.DataFrame({"task": task, "algorithm": algorithm, "seed": seed, "env_step": np.arange(len(success)) * 1000,
                         "success_rate": success, "intervention_steps": np.arange(len(success)) * steps_per_point})


def table(*runs):
    return pd.concat(runs, ignore_index=True)


# Lift: 3 seeds each, Can: 2 seeds each (the grid's tasks have different seed counts)
METRICS = table(
    *[curve("lift", "steer", s, [0.0, 0.4, 0.8]) for s in range(3)],
    *[curve("lift", "hil", s, [0.0, 0.2, 0.4], steps_per_point=200) for s in range(3)],
    *[curve("lift", "rlif", s, [0.0, 0.0, 0.0]) for s in range(3)],
    *[curve("can", "steer", s, [0.0, 0.2, 0.6]) for s in range(2)],
    *[curve("can", "hil", s, [0.0, 0.1, 0.2], steps_per_point=200) for s in range(2)],
    *[curve("can", "rlif", s, [0.0, 0.0, 0.0]) for s in range(2)],
)


def test_final_success_is_each_runs_last_evaluation():
    finals = final_success(METRICS)
    assert len(finals) == 15 and set(finals["env_step"]) == {2000}
    assert finals.loc[(finals["task"] == "can") & (finals["algorithm"] == "steer"), "success_rate"].tolist() == [0.6, 0.6]


def test_the_improvement_is_relative_over_the_mean_over_tasks_and_absolute_where_the_baseline_is_zero():
    rows = success_improvements(METRICS, resamples=200).set_index("baseline")
    s, b = (0.8 + 0.6) / 2, (0.4 + 0.2) / 2
    assert rows.loc["hil", "improvement"] == pytest.approx((s - b) / b) and rows.loc["hil", "kind"] == "relative"
    assert rows.loc["rlif", "improvement"] == pytest.approx(s) and rows.loc["rlif", "kind"] == "absolute"
    # identical seeds: every resample gives the point, so the interval has no width
    assert rows.loc["hil", "low"] == pytest.approx(rows.loc["hil", "improvement"])
    assert rows.loc["hil", "high"] == pytest.approx(rows.loc["hil", "improvement"])
    best = rows.loc["best other per task"]
    assert best["baseline_success"] == pytest.approx(b)  # HIL is the best other on both tasks


def test_the_interval_widens_with_spread_over_seeds_and_holds_the_point():
    noisy = table(*[curve("lift", "steer", s, [0.0, 0.5, v]) for s, v in enumerate([0.2, 0.6, 1.0, 0.8])],
                  *[curve("lift", "hil", s, [0.0, 0.2, v]) for s, v in enumerate([0.1, 0.5, 0.3, 0.3])])
    row = success_improvements(noisy, resamples=500, seed=1).iloc[0]
    assert row["low"] < row["improvement"] < row["high"]
    again = success_improvements(noisy, resamples=500, seed=1).iloc[0]
    assert (again["low"], again["high"]) == (row["low"], row["high"])  # seeded
    # the same means with less spread between seeds: a narrower interval
    quiet = table(*[curve("lift", "steer", s, [0.0, 0.5, v]) for s, v in enumerate([0.6, 0.7, 0.7, 0.6])],
                  *[curve("lift", "hil", s, [0.0, 0.2, v]) for s, v in enumerate([0.3, 0.3, 0.3, 0.3])])
    narrow = success_improvements(quiet, resamples=500, seed=1).iloc[0]
    assert narrow["improvement"] == pytest.approx(row["improvement"])
    assert narrow["high"] - narrow["low"] < (row["high"] - row["low"]) / 2


def test_effort_is_the_intervention_steps_where_the_mean_curve_first_reaches_the_threshold():
    efforts = effort_ratios(METRICS, {"lift": 0.4, "can": 0.2}, resamples=100).set_index(["task", "algorithm"])
    assert efforts.loc[("lift", "steer"), "intervention_steps"] == 100  # reaches 0.4 at the second point
    assert efforts.loc[("lift", "hil"), "intervention_steps"] == 400  # reaches 0.4 at the third point
    assert efforts.loc[("lift", "hil"), "ratio_to_steer"] == pytest.approx(4.0)
    assert efforts.loc[("lift", "steer"), "ratio_to_steer"] == pytest.approx(1.0)
    never = efforts.loc[("lift", "rlif")]
    assert not never["reached"] and never["ratio_is_lower_bound"] and never["intervention_steps"] == 200
    assert efforts.loc[("can", "hil"), "ratio_to_steer"] == pytest.approx(4.0)


def test_the_page_says_not_reached_with_the_lower_bound_and_no_ratio_for_a_zero_baseline():
    page = headline_markdown(success_improvements(METRICS, resamples=50),
                             effort_ratios(METRICS, {"lift": 0.4}, resamples=50), {"hil": "HIL", "rlif": "RLIF"},
                             0.5, "scale: test")
    assert "| lift | RLIF | 0.40 | not reached (> 200) | > 2.00 |" in page
    assert "| RLIF | can, lift | 0.70 | 0.00 | +0.70 | no ratio (baseline at 0) |" in page
    assert page.rstrip().endswith("scale: test")


NOISY = table(*[curve("lift", "steer", s, [0.0, v / 2, v]) for s, v in enumerate([0.2, 0.6, 1.0, 0.8])],
              *[curve("lift", "hil", s, [0.0, v / 2, v], steps_per_point=150 + 50 * s)
                for s, v in enumerate([0.1, 0.5, 0.6, 0.3])],
              *[curve("can", "steer", s, [0.0, v, v]) for s, v in enumerate([0.2, 0.6, 0.4])],
              *[curve("can", "hil", s, [0.0, v, v]) for s, v in enumerate([0.1, 0.3, 0.5])])


def test_an_interval_moves_only_where_its_own_runs_changed():
    # a new algorithm leaves every other comparison's interval as it was (each cell has its own random stream)
    more = table(NOISY, *[curve(task, "rlif", s, [0.0, 0.1 * s, 0.2 * s]) for task in ("lift", "can") for s in range(3)])
    before = success_improvements(NOISY, resamples=300).set_index("baseline")
    after = success_improvements(more, resamples=300).set_index("baseline")
    assert (after.loc["hil", "low"], after.loc["hil", "high"]) == (before.loc["hil", "low"], before.loc["hil", "high"])
    # a new algorithm leaves the others' effort intervals as they were, on the same task too
    effort = lambda m: effort_ratios(m, {"lift": 0.3}, resamples=300).set_index("algorithm")  # noqa: E731
    assert effort(more).loc["hil", ["low", "high"]].tolist() == effort(NOISY).loc["hil", ["low", "high"]].tolist()
    # a new Can seed leaves Lift's effort intervals as they were
    can_seed = table(NOISY, curve("can", "hil", 3, [0.0, 0.2, 0.2]))
    lift = lambda m: effort_ratios(m, {"lift": 0.3, "can": 0.3}, resamples=300).query("task == 'lift'")  # noqa: E731
    pd.testing.assert_frame_equal(lift(NOISY), lift(can_seed))
    assert not lift(NOISY)[["low", "high"]].isna().any().any()


def test_the_effort_interval_holds_the_point_and_counts_the_resamples_that_never_reach():
    efforts = effort_ratios(NOISY, {"lift": 0.3}, resamples=400).set_index(["task", "algorithm"])
    hil = efforts.loc[("lift", "hil")]
    assert hil["low"] <= hil["ratio_to_steer"] <= hil["high"] and hil["low"] < hil["high"]
    # HIL's resampled mean curve misses 0.3 when the draw holds mostly its seeds 0 and 3 (0.1 and 0.3 at the end)
    assert 0 < hil["resamples_not_reaching"] < 400


def test_a_seed_without_an_evaluation_the_others_have_keeps_its_columns_aligned():
    # seed 2 of HIL lacks the 1000-step evaluation: its steps must not shift onto another evaluation's success
    gappy = table(*[curve("lift", "steer", s, [0.0, 0.5, 0.5]) for s in range(3)],
                  *[curve("lift", "hil", s, [0.0, 0.0, 0.6], steps_per_point=100 * (s + 1)) for s in range(3)])
    gappy = gappy.drop(gappy[(gappy["algorithm"] == "hil") & (gappy["seed"] == 2) & (gappy["env_step"] == 1000)].index)
    hil = effort_ratios(gappy, {"lift": 0.5}, resamples=500).set_index("algorithm").loc["hil"]
    # every resample reaches 0.6 at the last evaluation, where the seeds have 200, 400, 600 intervention steps
    assert hil["intervention_steps"] == 400 and hil["ratio_to_steer"] == pytest.approx(4.0)
    assert hil["resamples_not_reaching"] == 0
    assert 200 / 100 <= hil["low"] <= 4.0 <= hil["high"] <= 600 / 100


def test_a_baseline_without_runs_on_every_task_is_compared_on_the_tasks_both_ran():
    lift_only = METRICS[~((METRICS["task"] == "can") & (METRICS["algorithm"] == "hil"))]
    rows = success_improvements(lift_only, resamples=100).set_index("baseline")
    assert rows.loc["hil", "tasks"] == "lift" and rows.loc["rlif", "tasks"] == "can, lift"
    assert rows.loc["hil", ["steer_success", "baseline_success"]].tolist() == pytest.approx([0.8, 0.4])
    assert rows.loc["best other per task", "tasks"] == "can, lift"  # RLIF is the best other on Can
    assert rows.loc["best other per task", "baseline_success"] == pytest.approx((0.4 + 0.0) / 2)


def test_a_task_where_only_steer_has_shipped_has_no_best_other_and_is_left_out_of_its_row():
    # the three-task grid ships STEER's Square runs before any baseline's
    square = table(*[curve("square", "steer", s, [0.0, 0.0, 0.1]) for s in range(2)])
    rows = success_improvements(table(METRICS, square), resamples=100).set_index("baseline")
    assert rows.loc["best other per task", "tasks"] == "can, lift"
    assert rows.loc["best other per task", "steer_success"] == pytest.approx((0.8 + 0.6) / 2)
    assert rows.loc["hil", "tasks"] == "can, lift"
    only_steer = success_improvements(square, resamples=10)
    assert only_steer.empty  # nothing to compare with: no row rather than an error
    ratios = effort_ratios(table(METRICS, square), {"lift": 0.4, "can": 0.2, "square": 0.05}, resamples=50)
    square_rows = ratios[ratios["task"] == "square"]  # STEER's own effort, with no baseline beside it
    assert square_rows["algorithm"].tolist() == ["steer"] and square_rows["ratio_to_steer"].tolist() == [1.0]
