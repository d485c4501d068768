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
