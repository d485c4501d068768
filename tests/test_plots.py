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
