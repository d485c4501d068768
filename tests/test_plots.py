import numpy as np
import pandas as pd
import pytest

from steerbench.errors import InputError
from steerbench.plots.expert_curves import plot_expert_curves, read_eval_tables


def test_curves_read_tidy_tables_and_write_pdf_and_png(tmp_path):
    for task in ("lift", "can"):
        pd.DataFrame({"step": [0, 10], "success_rate": [0.0, 0.5]}).to_csv(tmp_path / f"{task}.csv", index=False)
    table = read_eval_tables({t: tmp_path / f"{t}.csv" for t in ("lift", "can")})
    assert list(table["task"]) == ["lift", "lift", "can", "can"]
    written = plot_expert_curves(table, tmp_path / "out" / "curves", scale="smoke")
    assert [p.suffix for p in written] == [".pdf", ".png"] and all(p.stat().st_size > 1000 for p in written)
    first = written[0].read_bytes()
    plot_expert_curves(table, tmp_path / "out" / "curves", scale="smoke")
    assert written[0].read_bytes() == first  # no creation date: reruns are byte-stable


def test_a_table_without_the_columns_is_refused(tmp_path):
    pd.DataFrame({"steps": [0]}).to_csv(tmp_path / "bad.csv", index=False)
    with pytest.raises(ValueError, match=r"bad.csv: missing column\(s\) \['step', 'success_rate'\]"):
        read_eval_tables({"lift": tmp_path / "bad.csv"})


def test_curves_mark_the_selected_checkpoints_and_show_calibration(tmp_path):
    import json

    from steerbench.plots.expert_curves import read_selections

    folder = tmp_path / "lift"
    folder.mkdir()
    pd.DataFrame({"step": [0, 10, 20, 45], "success_rate": [0.0, 0.6, 0.8, 1.0], "q_bias": [0.1, 0.2, -0.05, 0.0],
                  "q_abs_error": [0.1, 0.3, 0.1, 0.1], "kind": ["rl", "rl", "rl", "distilled"]}).to_csv(
        folder / "eval.csv", index=False)
    selection = {"pi_star": {"step": 45, "test_success_rate": 0.97}, "pi_h": {"step": 10, "test_success_rate": 0.55}}
    (folder / "selected.json").write_text(json.dumps(selection))
    paths = {"lift": folder / "eval.csv"}
    import matplotlib.pyplot as plt

    captured = {}
    original = plt.close
    plt.close = lambda fig: captured.setdefault("fig", fig)
    try:
        plot_expert_curves(read_eval_tables(paths), tmp_path / "curves", "lite", read_selections(paths))
    finally:
        plt.close = original
    top, bottom = captured["fig"].axes[:2]
    labels = [t.get_text() for t in top.get_legend().get_texts()]
    assert labels == ["evaluation", "distilled student (45 env steps)", "pi* (test 97%)", "pi_h (test 55%)"]
    assert list(top.get_lines()[0].get_xdata()) == [0, 10, 20]  # the student is no point of the learning curve
    # drawn just right of the curve's end (20 + 8 % of its span), not at its own step; pi*, the student, with it
    assert list(top.get_lines()[1].get_xdata()) == [pytest.approx(21.6)] == list(top.get_lines()[2].get_xdata())
    assert [t.get_text() for t in bottom.get_legend().get_texts()] == ["bias", "mean |error|", "student's bias"]


def made_up_runs(tmp_path):
    """Two tasks, three algorithms, two seeds, three evaluations each, as runs' metrics.csv files."""
    paths = []
    for task in ("lift", "can"):
        for algorithm, slope in (("steer", 0.4), ("hil", 0.1), ("hg_dagger", 0.2)):
            for seed in (0, 1):
                folder = tmp_path / "runs" / task / algorithm / "stagnation" / f"seed{seed}"
                folder.mkdir(parents=True)
                pd.DataFrame({"env_step": [0, 1000, 2000], "success_rate": [0.0, slope, min(1.0, 2 * slope + 0.1 * seed)],
                              "interventions": [0, 5, 8], "intervention_steps": [0, 50, 80]}).to_csv(
                    folder / "metrics.csv", index=False)
                paths.append(folder / "metrics.csv")
    return paths


def test_fig5_has_a_panel_per_task_a_legend_entry_per_algorithm_and_a_footnote(tmp_path):
    from steerbench.plots.run_curves import draw_run_curves, read_run_metrics, runs_caption

    metrics = read_run_metrics(made_up_runs(tmp_path))
    assert set(metrics["seed"]) == {0, 1} and set(metrics["algorithm"]) == {"steer", "hil", "hg_dagger"}
    caption = runs_caption(metrics, "lite")
    assert "scale: lite" in caption and "2 seed(s)" in caption and "simulated human: stagnation" in caption
    fig = draw_run_curves(metrics, ["steer", "steer_no_decay", "hil", "hg_dagger"], "Fig. 5", caption)
    panels = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.get_title() for ax in panels] == ["Lift", "Can"]
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["STEER", "HIL", "HG-DAgger"]  # absent ones left out
    assert any("scale: lite" in t.get_text() for t in fig.texts)
    steer = panels[0].get_lines()[0]
    assert list(steer.get_xdata()) == [0, 1000, 2000]
    assert list(steer.get_ydata()) == pytest.approx([0.0, 0.4, 0.85])  # the mean over the two seeds


def test_the_footnote_counts_seeds_per_curve_of_each_human_model():
    from steerbench.plots.run_curves import runs_caption

    five = pd.DataFrame({"task": "lift", "algorithm": "steer", "human": "stagnation", "seed": range(5),
                         "env_step": 0, "success_rate": 0.0})
    two = five.head(2).assign(human="panel")  # Table 3: five seeds under one human, two under the panel
    caption = runs_caption(pd.concat([five, two]), "lite")
    assert "2-5 seed(s) per curve" in caption and "human models: synthetic panel (live), stagnation" in caption
    assert "on seeded evaluation episodes" in caption  # no episode count in these tables


def test_the_footnote_states_the_band_coverage_at_every_seed_count_and_that_one_seed_has_no_band():
    from steerbench.analysis.statistics import band_coverage
    from steerbench.plots.run_curves import band_coverage_text

    text = band_coverage_text([1, 3], 20)
    assert text == band_coverage(3, 20).text() + "; a curve of 1 seed has no band"
    assert "3 seeds x 20 episodes" in text and "unknown" not in text
    assert band_coverage_text([2, 3], 20).count("simulated coverage at") == 2
    assert band_coverage_text([3], None) == "coverage not simulated (evaluation episodes unknown)"


def test_a_task_without_runs_gets_a_panel_that_says_so_and_the_footnote_names_what_is_missing(tmp_path):
    from steerbench.plots.registry import runs_text
    from steerbench.plots.run_curves import draw_run_curves, missing_runs_text, parse_run_name, read_run_metrics

    metrics = read_run_metrics(made_up_runs(tmp_path))
    missing = [parse_run_name(name) for name in
               ("square/steer/stagnation/seed0", "square/steer/stagnation/seed1", "square/hil/stagnation/seed0")]
    assert missing_runs_text(missing) == "Runs not yet shipped (3): square: STEER seed 0,1; HIL seed 0."
    assert missing_runs_text([]) == ""
    # a block: algorithms missing the same seeds share an entry, human models missing the same entries too
    block = [parse_run_name(f"lift/{algorithm}/{human}/seed{seed}") for human in ("q_value", "random")
             for algorithm in ("steer", "hil") for seed in range(3)]
    block += [parse_run_name(name) for name in ("lift/pvp/panel/seed1", "lift/hil/panel/seed0")]
    assert missing_runs_text(block) == ("Runs not yet shipped (14): lift: STEER, HIL seed 0,1,2 under q_value, "
                                        "random; (PVP seed 1; HIL seed 0) under panel.")
    # the same naming in the DAG's error messages, by registered name, tasks in the figures' order
    assert runs_text(block[::-1] + [{**block[0], "task": "can"}]) == (
        "lift: (hil seed 0; pvp seed 1) under panel; hil, steer seed 0,1,2 under random, q_value | "
        "can: steer seed 0 under q_value")
    assert "under" not in missing_runs_text(block, no_expert=("lift",))  # no entries: the task waits for an expert
    fig = draw_run_curves(metrics, ["steer", "hil"], "Fig. 5", "caption", tasks=["square"], missing=missing)
    panels = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.get_title() for ax in panels] == ["Lift", "Can", "Square"]
    assert [t.get_text() for t in panels[2].texts] == ["no square runs yet\n(3 of the grid's runs missing)"]
    with pytest.raises(InputError, match="not a run name"):
        parse_run_name("square/steer/seed0")


def test_run_names_with_digits_are_runs_as_the_config_schema_allows_them(tmp_path):
    from steerbench.plots.run_curves import RUN_PATH, parse_run_name, read_run_metrics

    assert parse_run_name("lift/steer2/gate3/seed0") == {"task": "lift", "algorithm": "steer2", "human": "gate3",
                                                         "seed": 0}
    assert RUN_PATH.search("results/lite/runs/lift/steer2/gate3/seed4/metrics.csv")["algorithm"] == "steer2"
    folder = tmp_path / "runs/lift/steer2/gate3/seed0"
    folder.mkdir(parents=True)
    pd.DataFrame({"env_step": [0, 100], "success_rate": [0.0, 0.5], "interventions": [0, 1],
                  "intervention_steps": [0, 4]}).to_csv(folder / "metrics.csv", index=False)
    assert set(read_run_metrics([folder / "metrics.csv"])["algorithm"]) == {"steer2"}
    with pytest.raises(InputError, match="not a run name"):
        parse_run_name("lift/2steer/gate3/seed0")  # a name starts with a letter


def test_the_curve_band_is_a_student_t_interval_with_a_binomial_floor():
    from scipy import stats

    from steerbench.analysis.statistics import mean_interval

    values = [0.2, 0.4, 0.9]
    mean, low, high = mean_interval(values, bounds=None)
    half = stats.t.ppf(0.975, 2) * np.std(values, ddof=1) / np.sqrt(3)  # 4.303 * 0.3606 / 1.732
    assert mean == pytest.approx(0.5) and (low, high) == pytest.approx((0.5 - half, 0.5 + half))
    assert half == pytest.approx(0.8957, abs=1e-4)
    assert mean_interval(values) == pytest.approx((0.5, 0.0, 1.0))  # clipped to the success range
    # every seed at 0 %: the t interval would be a point; the floor is the binomial SE of 60 pooled episodes
    shrunk = 1 / 62
    floor = stats.t.ppf(0.975, 2) * np.sqrt(shrunk * (1 - shrunk) / 60)
    assert mean_interval([0.0, 0.0, 0.0], episodes=20) == pytest.approx((0.0, 0.0, floor))
    assert mean_interval([0.3]) == (0.3, 0.3, 0.3)


def test_the_band_covers_the_true_mean_as_its_caption_says_and_the_old_bootstrap_did_not():
    from steerbench.analysis.statistics import _t_intervals, band_coverage, interval_coverage, \
        percentile_bootstrap_intervals

    coverage = band_coverage(seeds=3, episodes=20)
    assert 0.85 <= coverage.low <= coverage.high <= 1.0
    assert "3 seeds x 20 episodes" in coverage.text()
    old = interval_coverage(lambda s: percentile_bootstrap_intervals(s, resamples=400), seeds=3, episodes=20,
                            true_mean=0.5, concentration=20, trials=800)
    new = interval_coverage(lambda s: _t_intervals(s, 20, 0.95), seeds=3, episodes=20, true_mean=0.5,
                            concentration=20, trials=800)
    assert old < 0.88 < 0.93 < new  # the min-max-like bootstrap undercovers at 3 seeds


def test_rliable_summaries_match_hand_computed_values():
    from steerbench.analysis.statistics import final_performance

    scores = {"steer": np.array([[0.6], [0.8], [0.9]]), "hil": np.array([[0.1], [0.7], [0.2]])}
    summary = final_performance(scores, reference="steer", reps=500)
    assert summary["steer"]["iqm"] == pytest.approx(np.mean([0.6, 0.8, 0.9]))  # 3 runs: nothing trimmed
    assert summary["steer"]["iqm_low"] <= summary["steer"]["iqm"] <= summary["steer"]["iqm_high"]
    # P(steer > hil): pairs (x, y) with x > y count 1, ties 1/2: 8 of the 9 pairs (0.6 < 0.7 is the exception)
    assert summary["hil"]["p_improvement"] == pytest.approx(8 / 9)
    assert "p_improvement" not in summary["steer"]
    five = final_performance({"a": np.array([[0.0], [0.1], [0.5], [0.9], [1.0]])}, reps=200)["a"]
    assert five["iqm"] == pytest.approx(np.mean([0.1, 0.5, 0.9]))  # the interquartile runs of five
    assert final_performance(scores, reps=500) == final_performance(scores, reps=500)  # seeded


def test_a_metrics_file_outside_the_run_layout_is_refused(tmp_path):
    from steerbench.plots.run_curves import read_run_metrics

    pd.DataFrame({"env_step": [0], "success_rate": [0.0]}).to_csv(tmp_path / "metrics.csv", index=False)
    with pytest.raises(ValueError, match="not a run's metrics.csv"):
        read_run_metrics([tmp_path / "metrics.csv"])


def test_the_comparison_gives_success_at_the_midpoint_and_end_with_the_spread(tmp_path):
    from steerbench.analysis.runs import comparison, comparison_markdown
    from steerbench.plots.run_curves import read_run_metrics

    metrics = read_run_metrics(made_up_runs(tmp_path))
    table = comparison(metrics)
    steer = table[(table["task"] == "lift") & (table["algorithm"] == "steer")].iloc[0]
    assert (steer["mid_step"], steer["end_step"], steer["seeds"]) == (1000, 2000, 2)
    assert steer["mid_success"] == pytest.approx(0.4) and steer["end_success"] == pytest.approx(0.85)
    assert steer["end_success_sd"] == pytest.approx(np.std([0.8, 0.9], ddof=1))  # sample sd, not ddof 0
    assert steer["intervention_steps"] == 80
    assert steer["end_iqm"] == pytest.approx(0.85) and np.isnan(steer["p_reference_better"])
    hil = table[(table["task"] == "lift") & (table["algorithm"] == "hil")].iloc[0]
    assert hil["p_reference_better"] == pytest.approx(1.0)  # STEER's 0.8 and 0.9 beat HIL's every run
    markdown = comparison_markdown(table, {"steer": "STEER"}, "caption")
    assert "| lift | STEER | 2 | 40% ± 0% (1000) | 85% ± 7% [" in markdown and "P(STEER better)" in markdown
    # one run: its value, and no interval or spread dressed up as one
    one = comparison(metrics[metrics["seed"] == 0])
    lone = comparison_markdown(one, {"steer": "STEER"}, "caption")
    assert one[["end_success_low", "end_success_high", "end_iqm_low", "end_iqm_high"]].isna().all().all()
    assert "| lift | STEER | 1 | 40% ± n/a (1000) | 80% ± n/a [n/a, n/a] (2000) | 80% [n/a, n/a] |" in lone
    assert "± nan" not in lone and "80 ± n/a" in lone


def test_intervention_rate_thirds_compare_the_start_and_the_end_of_training():
    from steerbench.analysis.runs import intervention_rate_thirds

    # 9 steps: episodes of 3 starting at env steps 0, 3, 6; intervening on 2 of the first 3 steps, 1 of the last 3
    log = pd.DataFrame({"learner_step": [0, 0, 0, 3, 3, 3, 6, 6, 6], "t": [0, 1, 2] * 3,
                        "intervening": [True, True, False, False, False, False, False, True, False]})
    thirds = intervention_rate_thirds(log, total_steps=9)
    assert thirds == pytest.approx({"first_third": 2 / 3, "last_third": 1 / 3, "ratio": 2.0})


def test_a_task_without_an_expert_says_so_in_its_panel_and_the_footnote(tmp_path):
    from steerbench.plots.run_curves import draw_run_curves, missing_runs_text, parse_run_name, read_run_metrics

    missing = [parse_run_name(f"square/steer/stagnation/seed{s}") for s in range(3)]
    assert missing_runs_text(missing, ("square",)) == (
        "Runs not yet shipped (3): square: all 3, which wait for a square expert (none yet).")
    fig = draw_run_curves(read_run_metrics(made_up_runs(tmp_path)), ["steer"], "t", "c", tasks=["square"],
                          missing=missing, no_expert=("square",))
    square = [ax for ax in fig.axes if ax.get_title() == "Square"][0]
    assert square.texts[0].get_text().startswith("no square expert yet")


def test_fig4_shows_can_and_square_and_names_a_stand_in():
    from steerbench.plots.human_analyses import fig4_panels

    def signals(*tasks):
        return pd.DataFrame({"task": list(tasks)})

    assert fig4_panels(signals("lift", "can", "square")) == (["can", "square"], "")
    assert fig4_panels(signals("lift", "can")) == (
        ["can", "lift"], "the paper shows can and square; square has no signals here, so lift stands in")
    assert fig4_panels(signals("lift")) == (
        ["lift"], "the paper shows can and square; can and square have no signals here, so lift stands in")
    assert fig4_panels(signals("can")) == (["can"], "the paper shows can and square; square has no signals here")


def footnote_clears_every_axis(fig) -> bool:
    """The footnote (the figure's last text) lies wholly below every visible axis, its tick and axis labels included."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    note = fig.texts[-1].get_window_extent(renderer)
    return all(note.y1 <= ax.get_tightbbox(renderer).y0 + 0.5 for ax in fig.axes if ax.axison)


def test_the_footnote_of_figs_2_and_4_and_the_expert_curves_never_overlaps_an_axis_label(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    from steerbench.plots.human_analyses import plot_fig2, plot_fig4

    drawn = []
    monkeypatch.setattr(plt, "close", lambda fig=None: drawn.append(fig))
    rows = []
    for task in ("lift", "can"):
        for episode in range(3):
            for t in range(40):
                rows.append({"task": task, "participant": "P1", "episode": episode, "t": t, "v_star": 0.1 + t / 50,
                             "discount": 0.99,
                             "intervening": 10 <= t < 15, "episode_success": episode != 2, "learner_step": 100 * episode,
                             "source": "synthetic panel"})
    long_experts = "; ".join(f"{task}: results/lite/experts/{task} (pi* step 15011, 100% on test seeds)"
                             for task in ("lift", "can"))  # a footnote of three lines, as the shipped Fig. 4's
    plot_fig4(pd.DataFrame(rows), tmp_path / "fig4", "test", long_experts)
    plot_fig2(pd.DataFrame(rows), tmp_path / "fig2", "test", long_experts)
    table = pd.DataFrame({"task": ["lift"] * 2, "step": [0, 10], "success_rate": [0.0, 0.5]})
    plot_expert_curves(table, tmp_path / "curves", scale="test")
    assert len(drawn) == 3 and all(footnote_clears_every_axis(fig) for fig in drawn)
    assert "square has no signals here, so lift stands in" in drawn[0].texts[-1].get_text().replace("\n", " ")


def test_a_long_title_is_wrapped_inside_a_one_panel_figure(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    from steerbench.plots.common import finish_figure

    fig, ax = plt.subplots(figsize=(4.5, 3.0))  # Fig. 6 with one task: one panel
    ax.plot([0, 1], [0, 1])
    title = "Success rate against environment steps, reference humans in the loop (Fig. 6)"
    finish_figure(fig, title, "scale: test")
    fig.canvas.draw()
    box = fig._suptitle.get_window_extent(fig.canvas.get_renderer())
    assert box.x0 >= 0 and box.x1 <= fig.bbox.width  # every character on the page
    assert fig._suptitle.get_text().replace("\n", " ") == title
    assert footnote_clears_every_axis(fig)
    plt.close(fig)


def test_a_shared_legend_beside_one_panel_stays_clear_of_the_axes():
    import matplotlib.pyplot as plt

    from steerbench.plots.common import finish_figure, shared_legend

    fig, ax = plt.subplots(figsize=(4.5, 3.0))  # Fig. 6 with one task, its four algorithms beside it
    for name in ("STEER", "STEER w/o decay", "HIL", "HG-DAgger"):
        ax.plot([0, 1], [0, 1], label=name)
    shared_legend(fig, [ax])
    finish_figure(fig, "Fig. 6", "scale: test", right=0.84)  # 0.84 of 4.5 inches leaves 0.7 inches: too little
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    assert ax.get_tightbbox(renderer).x1 <= fig.legends[0].get_window_extent(renderer).x0
    plt.close(fig)


def test_the_title_of_a_tall_figure_stays_clear_of_its_panels_titles():
    import matplotlib.pyplot as plt

    from steerbench.plots.common import finish_figure

    fig, axes = plt.subplots(8, 2, figsize=(10.0, 20.0), squeeze=False)  # Fig. 16: an algorithm per row
    for ax, name in zip(axes[0], ("Lift", "Can")):
        ax.set_title(name)
    finish_figure(fig, "Intervention rate against environment steps (Fig. 16)", "scale: test", right=0.8)
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    title = fig._suptitle.get_window_extent(renderer)
    assert title.y1 <= fig.bbox.height + 0.5
    assert all(title.y0 >= ax.get_tightbbox(renderer).y1 - 0.5 for ax in fig.axes)
    plt.close(fig)


def test_the_expert_curves_footnote_names_the_demonstrations_each_expert_recorded():
    from steerbench.plots.expert_curves import demos_origin

    scripted = {"run": {"demos": {"file": "d.hdf5", "steerbench": {"demos": {"source": "scripted", "file": None}}}}}
    imported = {"run": {"demos": {"file": "results/lite/demos/can.hdf5", "steerbench": None}}}
    assert demos_origin({"lift": scripted, "can": scripted}, ["lift", "can"]) == "scripted demonstrations"
    assert demos_origin({"lift": scripted, "can": imported}, ["lift", "can"]) == (
        "lift: scripted demonstrations; can: imported demonstrations (results/lite/demos/can.hdf5)")
    assert demos_origin({}, ["square"]) == "demonstrations (origin not recorded)"
