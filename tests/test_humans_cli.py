"""The humans commands end to end on the shipped lite Lift expert: panel -> signals -> fit -> figures."""

import json

import pandas as pd
import pytest

from steerbench.cli import main
from steerbench.data.interventions import read_interventions

EXPERT = "experts/lite/lift"
TINY_PANEL = {"participants": 2, "stages": 2, "episodes_per_stage": 1, "max_steps": 80}


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    out = tmp_path_factory.mktemp("humans")
    panel, signals = out / "panel.parquet", out / "signals.parquet"
    assert main(["panel", "--task", "lift", "--expert-dir", EXPERT, "--settings", json.dumps(TINY_PANEL),
                 "--out", str(panel)]) == 0
    assert main(["human-signals", "--data", str(panel), "--task", "lift", "--expert-dir", EXPERT,
                 "--out", str(signals)]) == 0
    return out, panel, signals


def test_the_panel_log_is_labelled_synthetic_and_follows_the_protocol(chain):
    _, panel, _ = chain
    table = read_interventions(panel)
    assert set(table["source"]) == {"synthetic panel"}
    assert set(table["participant"]) == {"P1", "P2"}
    assert set(table["learner_step"]) == {0, 15011}  # the first and last shipped stages
    assert table.groupby(["participant", "episode"]).size().max() <= 80
    first = table[table["t"] == 0]["observation"].map(tuple)
    assert first.nunique() == 1  # fixed initial pose


def test_the_panel_is_deterministic(chain, tmp_path):
    _, panel, _ = chain
    again = tmp_path / "again.parquet"
    assert main(["panel", "--task", "lift", "--expert-dir", EXPERT, "--settings", json.dumps(TINY_PANEL),
                 "--out", str(again)]) == 0
    a, b = read_interventions(panel), read_interventions(again)
    assert a["intervening"].tolist() == b["intervening"].tolist()
    assert all((x == y).all() for x, y in zip(a["executed_action"], b["executed_action"]))


def test_signals_carry_v_star_and_the_expert_used(chain):
    _, _, signals = chain
    table = pd.read_parquet(signals)
    for column in ("v_star", "q_expert", "q_policy", "q_human", "action_diff", "discount", "expert"):
        assert column in table
    assert table["discount"].iloc[0] == 0.99 and "pi* step 15011" in table["expert"].iloc[0]
    assert table["v_star"].between(-0.5, 1.5).all()


def test_fit_and_figures_from_the_signals(chain, capsys):
    out, _, signals = chain
    table, fit = out / "table1.csv", out / "fitted.json"
    settings = json.dumps({"gates": ["stagnation", "random"], "grids": {"stagnation": {"k": [3, 9], "delta": [-0.1, 0.0]}}})
    assert main(["fit-humans", "--signals", f"lift={signals}", "--settings", settings, "--out-table", str(table),
                 "--out-fit", str(fit), "--scale", "test"]) == 0
    rows = pd.read_csv(table)
    assert rows["model"].tolist() == ["stagnation", "random"]
    assert rows["evaluation"].tolist() == ["in-sample (one task)"] * 2
    fitted = json.loads(fit.read_text())
    from steerbench.humans.fitting import FitConfig, Prepared, fit_gate

    direct = fit_gate("stagnation", Prepared.from_table(pd.read_parquet(signals), 5),
                      FitConfig(grids={"stagnation": {"k": [3, 9], "delta": [-0.1, 0.0]}}))
    assert fitted["gates"]["stagnation"]["params"] == pytest.approx(direct.simulated.params(), abs=1e-6)
    assert fitted["segment_lengths"]["quantile"] == 0.75 and fitted["segment_lengths"]["lengths"]
    assert fitted["data_source"] == "synthetic panel"  # what a run's run.json records its gate was fitted to
    markdown = (out / "table1.md").read_text()
    assert "synthetic panel" in markdown and "| Ours (stagnation) |" in markdown and "0.141" in markdown
    for name in ("fig2", "fig4"):
        assert main(["figure", name, "--signals", f"lift={signals}", "--out", str(out / f"{name}.pdf"), "--scale", "test"]) == 0
        assert (out / f"{name}.pdf").stat().st_size > 1000 and (out / f"{name}.png").is_file()


def test_bad_arguments_are_refused_by_name(chain, capsys):
    out, panel, signals = chain
    assert main(["figure", "fig2", "--signals", f"lift:{signals}", "--out", str(out / "x.pdf"), "--scale", "t"]) == 2
    assert "--signals: expected TASK=path" in capsys.readouterr().err
    assert main(["human-signals", "--data", str(panel), "--task", "can", "--expert-dir", EXPERT, "--out", str(out / "s.parquet")]) == 2
    assert "column 'task': no rows for 'can' (found ['lift'])" in capsys.readouterr().err
    assert main(["panel", "--task", "lift", "--expert-dir", EXPERT, "--settings", '{"participants": 0}', "--out", str(out / "p.parquet")]) == 2
    assert "humans.panel.participants" in capsys.readouterr().err
    assert main(["fit-humans", "--signals", f"lift={panel}", "--out-table", str(out / "t.csv"), "--scale", "t"]) == 2
    assert "expected a signals table" in capsys.readouterr().err
