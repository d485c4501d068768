import pandas as pd
import pytest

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
    pd.DataFrame({"step": [0, 10, 20], "success_rate": [0.0, 0.6, 1.0], "q_bias": [0.1, 0.2, -0.05],
                  "q_abs_error": [0.1, 0.3, 0.1]}).to_csv(folder / "eval.csv", index=False)
    selection = {"pi_star": {"step": 20, "test_success_rate": 0.97}, "pi_h": {"step": 10, "test_success_rate": 0.55}}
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
    assert labels == ["evaluation", "pi* (test 97%)", "pi_h (test 55%)"]
    assert [t.get_text() for t in bottom.get_legend().get_texts()] == ["bias", "mean |error|"]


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


def test_bootstrap_interval_is_seeded_and_brackets_the_mean():
    from steerbench.analysis.statistics import bootstrap_mean_ci

    mean, low, high = bootstrap_mean_ci([0.2, 0.4, 0.9])
    assert low <= mean <= high and mean == pytest.approx(0.5)
    assert bootstrap_mean_ci([0.2, 0.4, 0.9]) == (mean, low, high)
    assert bootstrap_mean_ci([0.3]) == (0.3, 0.3, 0.3)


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
    assert steer["end_success_sd"] == pytest.approx(0.05) and steer["intervention_steps"] == 80
    markdown = comparison_markdown(table, {"steer": "STEER"}, "caption")
    assert "| lift | STEER | 2 | 40% ± 0% (1000) | 85% ± 5% (2000) | 80 ± 0 |" in markdown
