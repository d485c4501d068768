"""Figs. 11, 12, 16, 18, 19 and Tables 3 and 4 from small made-up runs: panels, legend entries, lines, numbers."""

from __future__ import annotations

import copy
import json

import matplotlib.pyplot as plt
import pandas as pd
import pytest

from steerbench.errors import InputError
from steerbench.plots.registry import Sources, target

SETTINGS = {"env": {"task": "lift", "action_mode": "position", "horizon": 100},
            "runs": {"total_steps": 2000, "eval_episodes": 20, "replay_capacity": 1000000,
                     "sac": {"hidden_dims": [256, 256, 256], "actor_lr": 3e-4, "critic_lr": 3e-4, "discount": 0.99,
                             "tau": 0.005, "utd_ratio": 2, "batch_size": 256, "num_qs": 2},
                     "bc": {"hidden_dims": [256, 256, 256], "lr": 3e-4, "batch_size": 256}},
            "algorithm": {}}


def write_run(root, task, algorithm, human, seed, final, algorithm_settings=None, utd=2):
    """A run folder with metrics.csv (success 0 -> final) and a run.json with its resolved settings."""
    folder = root / "runs" / task / algorithm / human / f"seed{seed}"
    folder.mkdir(parents=True)
    pd.DataFrame({"env_step": [0, 1000, 2000], "success_rate": [0.0, final / 2, final], "interventions": [0, 4, 6],
                  "intervention_steps": [0, 40, 60], "intervention_rate": [0.0, 0.2, 0.1 + 0.1 * (human == "panel")]}
                 ).to_csv(folder / "metrics.csv", index=False)
    settings = copy.deepcopy(SETTINGS)
    settings["env"]["task"] = task
    settings["runs"]["sac"]["utd_ratio"] = utd
    settings["algorithm"] = algorithm_settings or {}
    (folder / "run.json").write_text(json.dumps({
        "settings": settings, "protocol": 2, "git_revision": "abc1234def", "seed": seed,
        "human_model": {"source": f"simulated human: {human}", "parameters": "fitted",
                        "gate": {"k": 17, "delta": 0.0, "alpha": 0.03, "beta": 0.01}},
        "experts": {"dir": "results/x", "pi_h_test_success": 0.59}}))
    return folder


@pytest.fixture
def drawn(monkeypatch):
    """The figures a render draws, kept open for inspection (plt.close is a no-op meanwhile)."""
    figures = []
    monkeypatch.setattr(plt, "close", lambda fig=None: figures.append(fig))
    return figures


def test_fig18_has_a_row_per_human_and_the_three_algorithms_in_the_legend(tmp_path, drawn):
    finals = {"hg_dagger": 0.6, "hg_dagger_no_offline": 0.2, "steer": 0.8}
    folders = [write_run(tmp_path, "lift", a, h, s, final) for a, final in finals.items()
               for h in ("panel", "stagnation") for s in (0, 1)]
    sources = Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift",),
                      missing=("lift/steer/panel/seed2", "lift/steer/stagnation/seed2"))
    written = target("fig18").render(sources, tmp_path / "fig18", "test")
    assert [p.suffix for p in written] == [".pdf", ".png", ".md"]
    fig = drawn[0]
    panels = [ax for ax in fig.axes if ax.get_lines()]
    # one task: a panel per human model, side by side
    assert [ax.get_title() for ax in panels] == ["Lift: reference (synthetic panel)", "Lift: stagnation"]
    assert [ax.get_ylabel() for ax in panels] == ["success", ""]
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["HG-DAgger", "HG-DAgger (no offline)", "STEER"]
    assert list(panels[0].get_lines()[2].get_ydata()) == pytest.approx([0.0, 0.4, 0.8])  # STEER's mean curve
    footnote = " ".join(t.get_text() for t in fig.texts).replace("\n", " ")  # the footnote wraps
    assert "Panels: who intervenes" in footnote and "STEER seed 2 under panel, stagnation." in footnote
    assert "Reference humans: the synthetic panel intervening live" in footnote
    page = (tmp_path / "fig18.md").read_text()
    assert "| reference (synthetic panel) | lift | HG-DAgger (no offline) | 0.20 | 2 |" in page


def test_fig11_shows_the_gating_models_only_and_its_footnote_does_not_speak_of_the_reference(tmp_path, drawn):
    folders = [write_run(tmp_path, "lift", "steer", h, 0, 0.5) for h in ("panel", "stagnation", "random")]
    sources = Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift",), missing=())
    target("fig11").render(sources, tmp_path / "fig11", "test")
    assert [ax.get_title() for ax in drawn[0].axes if ax.get_lines()] == ["Lift: stagnation", "Lift: random"]
    footnote = " ".join(t.get_text() for t in drawn[0].texts).replace("\n", " ")
    assert "Panels: the human model intervening" in footnote and "reference humans" not in footnote.lower()


def test_fig11_on_one_task_wraps_the_human_models_into_rows_of_four_panels(tmp_path, drawn):
    gates = ("stagnation", "q_value", "action_diff", "random", "boltzmann")
    folders = [write_run(tmp_path, "lift", "steer", h, 0, 0.5) for h in gates]
    target("fig11").render(Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift",)),
                           tmp_path / "fig11", "test")
    axes = drawn[0].axes
    assert [ax.get_title() for ax in axes if ax.get_visible()] == [f"Lift: {h}" for h in gates]
    assert [ax.get_visible() for ax in axes] == [True] * 5 + [False] * 3  # 2 rows of 4, the last 3 slots unused
    # the step axis is labelled under each column's lowest panel: boltzmann's, and the three above unused slots
    assert [ax.get_xlabel() for ax in axes[:5]] == ["", "environment steps", "environment steps", "environment steps",
                                                    "environment steps"]
    assert [ax.get_ylabel() for ax in axes[:5]] == ["success", "", "", "", "success"]


def test_figures_comparing_human_models_draw_only_what_the_grid_runs_under_two_of_them():
    grid = [{"task": t, "algorithm": a, "human": h, "seed": 0} for t in ("lift", "can") for a in ("steer", "hil")
            for h in ("stagnation", "random") if t == "lift" or h == "stagnation"]
    assert {r["task"] for r in target("fig11").drawn_runs(grid)} == {"lift"}  # Can: the default human only
    assert {r["task"] for r in target("fig5").drawn_runs(grid)} == {"lift", "can"}  # one human model: every task
    can_only = [r for r in grid if r["task"] == "can"]
    assert target("fig11").drawn_runs(can_only) == can_only  # nothing compares two: every run it has
    assert not target("fig11").drawn_runs([{**grid[0], "algorithm": "pvp"}])  # not one of Fig. 11's algorithms
    # per task and algorithm: Can's STEER also under random is drawn, Can's HIL (stagnation only) is not ...
    with_can_steer = grid + [{"task": "can", "algorithm": "steer", "human": "random", "seed": 0}]
    cells = {(r["task"], r["algorithm"]) for r in target("fig11").drawn_runs(with_can_steer)}
    assert cells == {("lift", "steer"), ("lift", "hil"), ("can", "steer")}
    # ... unless a real person's run there makes two (the person's run counts, and is not returned)
    person = {"task": "can", "algorithm": "hil", "human": "person", "seed": 0}
    drawn_with_person = target("fig16").drawn_runs(grid, [person])
    assert ("can", "hil", "stagnation") in {(r["task"], r["algorithm"], r["human"]) for r in drawn_with_person}
    assert person not in drawn_with_person


def test_the_footnote_says_what_was_kept_only_where_something_is_compared(tmp_path, drawn):
    folders = [write_run(tmp_path, "lift", a, "stagnation", 0, 0.5) for a in ("steer", "hil")]
    one_model = Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift",))
    target("fig16").render(one_model, tmp_path / "fig16", "test")
    folders.append(write_run(tmp_path, "lift", "steer", "random", 0, 0.5))
    two_models = Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift",))
    target("fig16").render(two_models, tmp_path / "fig16b", "test")
    target("fig11").render(two_models, tmp_path / "fig11", "test")
    footnotes = [" ".join(t.get_text() for t in fig.texts).replace("\n", " ") for fig in drawn]
    assert ["Shown: each task's algorithms that the grid runs there under two" in f for f in footnotes] == [
        False, True, True]


def test_a_grid_cell_without_runs_says_so(tmp_path, drawn):
    # the panel block runs on Lift only, the default human's on Lift and Can: Fig. 18's Can cell under the panel
    folders = [write_run(tmp_path, "lift", "steer", h, 0, 0.5) for h in ("panel", "stagnation")]
    folders.append(write_run(tmp_path, "can", "steer", "stagnation", 0, 0.3))
    folders.append(write_run(tmp_path, "lift", "hil", "stagnation", 0, 0.1))  # not in Fig. 18; Lift only
    sources = Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift", "can"), missing=())
    target("fig18").render(sources, tmp_path / "fig18", "test")
    cells = drawn[0].axes
    assert [ax.get_title() for ax in cells[:2]] == ["Lift", "Can"]
    assert [t.get_text() for t in cells[1].texts] == ["no can runs under\nreference (synthetic panel)"]
    assert not cells[1].get_lines() and all(not ax.texts for ax in (cells[0], cells[2], cells[3]))
    target("fig16").render(sources, tmp_path / "fig16", "test")  # per task, the algorithms it has runs of
    assert [ax.get_title() for ax in drawn[1].axes if ax.get_visible()] == ["Lift: STEER", "Lift: HIL", "Can: STEER"]


def test_fig19_draws_only_its_tasks_and_the_perfect_expert_runs(tmp_path, drawn):
    fig19 = target("fig19")
    assert fig19.draws_run({"task": "can", "algorithm": "rlif_task_reward", "human": "perfect_expert", "seed": 0})
    assert not fig19.draws_run({"task": "square", "algorithm": "rlif", "human": "perfect_expert", "seed": 0})
    assert not fig19.draws_run({"task": "lift", "algorithm": "rlif", "human": "stagnation", "seed": 0})
    folders = [write_run(tmp_path, t, a, "perfect_expert", 0, 0.5) for t in ("lift", "can")
               for a in ("rlif", "rlif_task_reward", "steer")]
    fig19.render(Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift", "can")),
                 tmp_path / "fig19", "test")
    fig = drawn[0]
    assert [ax.get_title() for ax in fig.axes if ax.get_title()] == ["Lift", "Can"]
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["RLIF", "RLIF + task reward", "STEER"]


def test_table3_fig12_and_fig16_compare_each_model_with_the_reference(tmp_path, drawn):
    finals = {"panel": {"steer": 0.9, "hil": 0.5, "hg_dagger": 0.1},
              "random": {"steer": 0.2, "hil": 0.6, "hg_dagger": 0.4}}
    folders = [write_run(tmp_path, "lift", a, h, s, final) for h, per in finals.items() for a, final in per.items()
               for s in (0, 1)]
    sources = Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift",))
    target("table3").render(sources, tmp_path / "table3", "test")
    table = pd.read_csv(tmp_path / "table3.csv").set_index(["human", "algorithm"])
    assert table.loc[("panel", "steer"), "rank_final"] == 1 and table.loc[("random", "steer"), "rank_final"] == 3
    page = (tmp_path / "table3.md").read_text()
    assert "| STEER | 1 (0.90, 2 seeds; AUC rank 1) | 3 (0.20, 2 seeds; AUC rank 3) |" in page
    # the footnote names the RL core and the budget the runs recorded
    assert "the scale's RL core (UTD 2, 2 critics, 256x256x256 MLPs; the paper's Table 4: UTD 5;" in page
    assert "Budget: lift 2000 env steps; the paper's Table 4: 40k (simulation)." in page
    # beside the paper: ours among its four (STEER w/o decay has no runs here) / the paper's
    assert "| STEER | 1 / 1 | - / 1 | - / 3 | - / 1 | 3 / 1 |" in page
    assert "| STEER w/o decay | - / 2 | - / 2 | - / 1 | - / 3 | - / 3 |" in page
    target("fig12").render(sources, tmp_path / "fig12", "test")
    assert "| random | 3 | -0.50 | -0.50 | +0.40 |" in (tmp_path / "fig12.md").read_text().replace("−", "-")
    paper_markers = drawn[-1].axes[0].collections[-1]
    assert paper_markers.get_label().startswith("the paper") and paper_markers.get_offsets()[0][1] == pytest.approx(0.4)
    target("fig16").render(sources, tmp_path / "fig16", "test")
    labels = {line.get_label() for ax in drawn[-1].axes for line in ax.get_lines()}
    assert {"reference (synthetic panel)", "random"} <= labels


def test_fig12_without_the_reference_runs_says_which_are_missing_and_how_to_make_them(tmp_path):
    folders = [write_run(tmp_path, "lift", a, "random", 0, 0.5) for a in ("steer", "hil")]
    sources = Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift",),
                      missing=("lift/steer/panel/seed0", "lift/hil/panel/seed0", "lift/steer/random/seed1"))
    with pytest.raises(InputError, match=r"'panel'.*2 not shipped yet, e.g. lift/steer/panel/seed0.*recompute them "
                                         r"with: snakemake --cores 2 .*fig12.pdf --config scale=lite"):
        target("fig12").render(sources, tmp_path / "fig12", "lite")


def test_table4_reads_the_runs_settings_beside_the_papers_values(tmp_path):
    folders = [write_run(tmp_path, "lift", "steer", "stagnation", s, 0.5, {"lambda_0": 1.0, "decay": 5e-4})
               for s in (0, 1)]
    folders += [write_run(tmp_path, "lift", "hil", "stagnation", 0, 0.5, {"interventions_to_offline": True}, utd=5)]
    folders += [write_run(tmp_path, "can", "steer", "stagnation", 0, 0.5, {"lambda_0": 1.0, "decay": 1e-4})]
    folders += [write_run(tmp_path, "can", "steer", "panel", 1, 0.5, {"lambda_0": 9.0})]  # not table4's human
    sources = Sources(runs=tuple(str(f / "run.json") for f in folders), tasks=("lift", "can"))
    target("table4").render(sources, tmp_path / "table4", "test")
    table = pd.read_csv(tmp_path / "table4.csv", keep_default_na=False).set_index(["parameter", "task"])
    assert table.loc[("UTD ratio", "lift"), "value"] == "2 (2 runs) / 5 (1 runs)"  # runs that disagree say so
    assert table.loc[("UTD ratio", "lift"), "paper"] == "5"
    assert table.loc[("BC decay rate (epsilon)", "can"), "value"] == "0.0001"
    assert table.loc[("BC weight (initial lambda_0)", "can"), "value"] == "1"  # the panel run is not read
    assert table.loc[("hidden layers", "lift"), "value"] == "3 x 256"
    assert table.loc[("stagnation window (k)", "lift"), "value"] == "17"
    assert table.loc[("seeds per algorithm", "lift"), "value"] == "1-2"
    assert table.loc[("interventions_to_offline", "lift"), "section"] == "HIL"
    assert ("interventions_to_offline", "can") not in table.index  # no HIL run on Can
    page = (tmp_path / "table4.md").read_text()
    assert "| core RL | discount | 0.99 | 0.99 | 0.99 |" in page and "git revision(s) abc1234" in page


def test_the_papers_table4_is_read_by_key_and_a_missing_key_is_named():
    from steerbench.plots.paper_table4 import paper_value

    assert paper_value("settings.runs.sac.utd_ratio") == "5"
    with pytest.raises(KeyError, match="no row for 'settings.runs.sac.nope'"):
        paper_value("settings.runs.sac.nope")


def test_table4_refuses_files_that_are_not_a_runs_record(tmp_path):
    from steerbench.plots.hyperparameters import read_run_records

    with pytest.raises(InputError, match="not a run's run.json"):
        read_run_records([tmp_path / "settings.json"])
    folder = tmp_path / "runs" / "lift" / "steer" / "stagnation" / "seed0"
    folder.mkdir(parents=True)
    (folder / "run.json").write_text(json.dumps({"seed": 0}))
    with pytest.raises(InputError, match=r"run.json: no 'settings'"):
        read_run_records([folder / "run.json"])


def test_fig16_wraps_the_algorithms_into_rows_of_four_panels_per_task(tmp_path, drawn):
    algorithms = ("steer", "steer_no_decay", "hil", "hg_dagger", "rlif")
    folders = [write_run(tmp_path, t, a, h, 0, 0.5) for t in ("lift", "can") for a in algorithms
               for h in ("panel", "stagnation")]
    target("fig16").render(Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift", "can")),
                           tmp_path / "fig16", "test")
    axes = drawn[0].axes
    assert len(axes) == 16  # two tasks x two rows x four columns, three of each task's last row unused
    shown = [ax for ax in axes if ax.get_visible()]
    assert [ax.get_title() for ax in shown] == [f"{t}: {a}" for t in ("Lift", "Can") for a in
                                                 ("STEER", "STEER w/o decay", "HIL", "HG-DAgger", "RLIF")]
    assert all(len(ax.get_lines()) == 2 for ax in shown)  # the reference and the stagnation human in each
    assert [ax.get_ylabel() for ax in shown].count("intervention rate") == 4  # each row's first panel


def test_fig16_says_which_cell_has_no_runs_and_draws_no_step_axis_there(tmp_path, drawn):
    folders = [write_run(tmp_path, t, a, "stagnation", 0, 0.5) for t, a in (("lift", "steer"), ("lift", "hil"),
                                                                             ("can", "steer"))]
    target("fig16").render(Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift", "can"),
                                   missing=("can/hil/stagnation/seed0",)), tmp_path / "fig16", "test")
    cells = {ax.get_title(): ax for ax in drawn[0].axes if ax.get_visible() and ax.get_title()}
    assert [t.get_text() for t in cells["Can: HIL"].texts] == ["no can runs of\nHIL"]  # awaited: its panel is drawn
    assert len(cells["Can: HIL"].get_xticks()) == 0 and not cells["Can: HIL"].get_lines()
    assert len(cells["Can: STEER"].get_xticks()) > 0 and len(cells["Lift: HIL"].get_xticks()) > 0


def test_real_peoples_runs_are_the_reference_on_a_task_where_every_algorithm_has_one(tmp_path, drawn):
    # Lift: people's runs for both algorithms (they replace the panel); Can: HIL's is missing (the panel stays)
    finals = {("lift", "panel"): {"steer": 0.9, "hil": 0.5}, ("lift", "person"): {"steer": 0.2, "hil": 0.7},
              ("can", "panel"): {"steer": 0.6, "hil": 0.1}, ("can", "person"): {"steer": 0.3},
              ("lift", "random"): {"steer": 0.3, "hil": 0.6}, ("can", "random"): {"steer": 0.5, "hil": 0.2}}
    folders = [write_run(tmp_path, task, a, h, 0, final) for (task, h), per in finals.items()
               for a, final in per.items()]
    sources = Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift", "can"))
    target("table3").render(sources, tmp_path / "table3", "test")
    table = pd.read_csv(tmp_path / "table3.csv").set_index(["human", "algorithm"])
    # the reference's mean final over the tasks: Lift the people's, Can the panel's
    assert table.loc[("panel", "steer"), "final_success"] == pytest.approx((0.2 + 0.6) / 2)
    assert table.loc[("panel", "hil"), "final_success"] == pytest.approx((0.7 + 0.1) / 2)
    assert "person" not in table.index.get_level_values("human")
    assert table.loc[("panel", "steer"), "reference_humans"] == "real people on lift, the synthetic panel on can"
    assert pd.isna(table.loc[("random", "steer"), "reference_humans"])
    page = (tmp_path / "table3.md").read_text()
    assert "| algorithm | reference (real people: lift; synthetic panel: can) | random |" in page
    assert ("real people intervening live (collected runs) on lift; the synthetic panel intervening live in the "
            "loop (not people) on can.") in page
    assert "Real people's runs left out until every algorithm has one (missing: can: hil)." in page
    assert "ours real people on lift, the synthetic panel on can" in page

    target("fig6").render(sources, tmp_path / "fig6", "test")
    lift_steer = [line for line in drawn[-1].axes[0].get_lines() if line.get_label() == "STEER"][0]
    assert list(lift_steer.get_ydata()) == pytest.approx([0.0, 0.1, 0.2])  # the person's run, not the panel's 0.9
    footnote = " ".join(t.get_text() for t in drawn[-1].texts).replace("\n", " ")
    assert "real people (collected runs, live) on lift, the synthetic panel (live) on can" in footnote


def test_where_real_people_are_the_reference_the_panels_runs_still_missing_there_are_not_awaited(tmp_path, drawn):
    # Lift: people's runs for both algorithms replace the panel, so the panel's runs not shipped on Lift are not
    # waited for; Can's reference is the panel, and its missing run is
    finals = {("lift", "person"): {"steer": 0.2, "hil": 0.7}, ("can", "panel"): {"steer": 0.6, "hil": 0.1},
              ("lift", "panel"): {"steer": 0.9}}
    folders = [write_run(tmp_path, task, a, h, 0, final) for (task, h), per in finals.items()
               for a, final in per.items()]
    sources = Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift", "can"),
                      missing=("lift/hil/panel/seed0", "can/steer/panel/seed1"))
    for name in ("table3", "fig6"):
        target(name).render(sources, tmp_path / name, "test")
    table3 = (tmp_path / "table3.md").read_text()
    assert "Not ranked until all their runs have shipped: reference (real people: lift; synthetic panel: can) on can" \
        in table3 and " on lift (" not in table3  # the people's Lift cell is ranked
    assert "Runs not yet shipped (1): can: STEER seed 1." in table3
    footnote = " ".join(t.get_text() for t in drawn[-1].texts).replace("\n", " ")
    assert "Runs not yet shipped (1): can: STEER seed 1." in footnote


def test_without_real_peoples_runs_the_reference_is_the_panel_and_the_caption_says_how_to_add_them():
    from steerbench.plots.reference import ReferenceHumans, resolve_reference

    runs = pd.DataFrame({"task": ["lift"] * 3, "algorithm": ["steer", "hil", "steer"],
                         "human": ["panel", "panel", "random"], "success_rate": [0.5, 0.4, 0.3]})
    table, reference = resolve_reference(runs)
    assert table.equals(runs) and reference == ReferenceHumans(people=(), panel=("lift",))
    assert reference.label == "reference (synthetic panel)" and "`steerbench run --human person`" in reference.text
    only_people = runs.assign(human=["person", "person", "random"])
    table, reference = resolve_reference(only_people)
    assert list(table["human"]) == ["panel", "panel", "random"] and reference.people == ("lift",)
    assert reference.label == "reference (real people)" and reference.who == "real people"
    mixed = ReferenceHumans(people=("lift",), panel=("can",), incomplete={"can": ("hil",)})
    assert mixed.on_tasks({"lift"}) == ReferenceHumans(people=("lift",))  # a ranking made on Lift alone


def test_table4_says_what_the_runs_gate_was_fitted_to_as_their_run_json_recorded_it(tmp_path):
    old = write_run(tmp_path, "lift", "steer", "stagnation", 0, 0.5)  # recorded before run.json named the fit's data
    new = write_run(tmp_path, "lift", "steer", "stagnation", 1, 0.5)
    record = json.loads((new / "run.json").read_text())
    record["human_model"]["fit_data"] = "collected"
    (new / "run.json").write_text(json.dumps(record))
    target("table4").render(Sources(runs=(str(new / "run.json"),), tasks=("lift",)), tmp_path / "new", "test")
    assert "the gate the runs used (fitted to: collected)." in (tmp_path / "new.md").read_text()
    target("table4").render(Sources(runs=(str(old / "run.json"), str(new / "run.json")), tasks=("lift",)),
                            tmp_path / "both", "test")
    assert ("(fitted to: collected; runs recorded before run.json named it: fitted to the scale's humans.data, the "
            "synthetic panel unless humans.data.source is file).") in (tmp_path / "both.md").read_text()


def test_a_gates_column_waits_until_all_its_runs_have_shipped(tmp_path):
    # the panel and stagnation columns complete (2 seeds); random's first run shipped, its others not yet
    finals = {"panel": {"steer": 0.9, "hil": 0.5}, "stagnation": {"steer": 0.6, "hil": 0.2}}
    folders = [write_run(tmp_path, "lift", a, h, s, final) for h, per in finals.items() for a, final in per.items()
               for s in (0, 1)]
    folders.append(write_run(tmp_path, "lift", "steer", "random", 0, 0.1))
    missing = ("lift/steer/random/seed1", "lift/hil/random/seed0", "lift/hil/random/seed1")
    sources = Sources(runs=tuple(str(f / "metrics.csv") for f in folders), tasks=("lift",), missing=missing)
    target("table3").render(sources, tmp_path / "table3", "test")
    table = pd.read_csv(tmp_path / "table3.csv")
    assert set(table["human"]) == {"panel", "stagnation"}  # no random column yet
    assert set(table["seeds"]) == {2}  # STEER keeps both seeds: random's one run does not cut them to seed 0
    page = (tmp_path / "table3.md").read_text()
    assert "Not ranked until all their runs have shipped: random on lift (1 of 4 runs)." in page
    target("fig12").render(sources, tmp_path / "fig12", "test")
    assert "| random |" not in (tmp_path / "fig12.md").read_text()
