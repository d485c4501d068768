"""Figs. 3, 14 and 15 from the runs' small tables: the right numbers in the right panels."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from steerbench.errors import InputError
from steerbench.plots.registry import Sources, target
from steerbench.plots.takeover_values import final_advantages, ratio_over_training, read_takeover_points


def write_run(root, task, algorithm, seed, ratio, advantage, with_critic=True, steps=1000):
    """A run folder with metrics.csv, run.json and takeover_points.csv (ten onsets spread over the budget)."""
    folder = root / "runs" / task / algorithm / "stagnation" / f"seed{seed}"
    folder.mkdir(parents=True)
    onsets = np.arange(10) * steps // 10
    star = np.full(10, 0.5)
    pd.DataFrame({"episode": np.arange(10), "t": 3, "env_step": onsets, "q_star_human": ratio * star,
                  "q_star_pi_star": star, "q_star_final": ratio * star + advantage,
                  "q_final_final": advantage if with_critic else np.nan, "q_final_human": 0.0 if with_critic else np.nan,
                  "final_action_0": 0.1}).to_csv(folder / "takeover_points.csv", index=False)
    pd.DataFrame({"env_step": [0, steps // 2, steps], "success_rate": [0.0, 0.3, 0.6], "interventions": [0, 5, 9],
                  "intervention_steps": [0, 40, 70]}).to_csv(folder / "metrics.csv", index=False)
    (folder / "run.json").write_text(json.dumps({"env_steps": steps, "settings": {"runs": {"eval_episodes": 20}},
                                                 "protocol": 2}))
    return folder


@pytest.fixture
def runs(tmp_path):
    folders = [write_run(tmp_path, "lift", "steer", s, ratio=0.8, advantage=0.1) for s in range(2)]
    folders += [write_run(tmp_path, "lift", "hg_dagger", s, ratio=0.6, advantage=-0.05, with_critic=False)
                for s in range(2)]
    return folders


def test_the_ratio_over_training_is_the_mean_per_tenth_of_the_budget(runs):
    points = read_takeover_points([f / "takeover_points.csv" for f in runs])
    summary = ratio_over_training(points, budget=1000)
    steer = summary[summary["algorithm"] == "steer"]
    assert list(steer["bin"]) == list(range(10)) and steer["mean"].tolist() == pytest.approx([0.8] * 10)
    assert steer["env_step"].tolist() == pytest.approx([50 + 100 * i for i in range(10)])
    assert set(steer["seeds"]) == {2}


def test_the_final_advantage_has_the_own_critic_only_for_learners_with_one(runs):
    points = read_takeover_points([f / "takeover_points.csv" for f in runs])
    advantages = final_advantages(points)
    own = advantages[advantages["critic"] == "run's final critic"]
    assert set(own["algorithm"]) == {"steer"} and own["advantage"].tolist() == pytest.approx([0.1] * 20)
    star = advantages[advantages["critic"] == "expert's critic Q*"].groupby("algorithm")["advantage"].mean()
    assert star["steer"] == pytest.approx(0.1) and star["hg_dagger"] == pytest.approx(-0.05)


@pytest.mark.parametrize("name", ["fig3", "fig15"])
def test_the_takeover_figures_render_with_a_page_of_their_numbers(name, runs, tmp_path):
    sources = Sources(runs=tuple(str(f / "takeover_points.csv") for f in runs), tasks=("lift", "can"),
                      missing=("can/steer/stagnation/seed0",))
    written = target(name).render(sources, tmp_path / name, "test")
    assert [p.suffix for p in written] == [".pdf", ".png", ".md"]
    page = (tmp_path / f"{name}.md").read_text()
    assert "scale: test" in page and "Runs not yet shipped (1): can: STEER seed 0." in page
    if name == "fig3":
        assert "| lift | run's final critic | STEER | 20 | +0.100 |" in page
        assert "HG-DAgger" in page and "| lift | run's final critic | HG-DAgger" not in page
    else:
        assert "| lift | STEER | 1 | 50 | 0.800 |" in page


def test_fig14_puts_success_against_the_mean_cumulative_intervention_steps(runs, tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    drawn = []
    monkeypatch.setattr(plt, "close", lambda fig=None: drawn.append(fig))  # keep the rendered figure open
    sources = Sources(runs=tuple(str(f / "metrics.csv") for f in runs), tasks=("lift",))
    target("fig14").render(sources, tmp_path / "fig14", "test")
    ax = drawn[-1].axes[0]
    assert ax.get_xlabel().startswith("cumulative intervention steps")
    line = next(line for line in ax.get_lines() if line.get_label() == "STEER")
    assert list(line.get_xdata()) == [0, 40, 70] and list(line.get_ydata()) == pytest.approx([0.0, 0.3, 0.6])


def test_a_file_outside_the_run_layout_is_refused(tmp_path):
    (tmp_path / "points.csv").write_text("env_step\n0\n")
    with pytest.raises(InputError, match="not a run's takeover_points.csv"):
        read_takeover_points([tmp_path / "points.csv"])


def test_drawing_any_registered_target_imports_no_jax():
    import subprocess
    import sys

    from steerbench.plots.registry import TARGETS

    modules = sorted({f"steerbench.{t.draw.partition(':')[0]}" for t in TARGETS.values() if t.draw != "fit-humans"})
    code = ("import sys, importlib\n" + "".join(f"importlib.import_module({m!r})\n" for m in modules)
            + "print(sorted(m for m in ('jax', 'flax', 'robosuite', 'mujoco') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert result.stdout.strip() == "[]", result.stdout


def test_rankings_and_their_spearman_correlation_with_the_reference_humans(tmp_path):
    from steerbench.plots.human_models import rankings, spearman

    rows = []
    finals = {"panel": {"steer": 0.9, "hil": 0.5, "iwr": 0.1}, "random": {"steer": 0.2, "hil": 0.6, "iwr": 0.4},
              "stagnation": {"steer": 0.8, "hil": 0.3, "iwr": 0.2, "pvp": 0.1}}
    for human, per_algorithm in finals.items():
        for algorithm, final in per_algorithm.items():
            for seed in (0, 1):
                rows += [{"task": "lift", "algorithm": algorithm, "human": human, "seed": seed, "env_step": step,
                          "success_rate": value} for step, value in ((0, 0.0), (1000, final))]
    table = rankings(pd.DataFrame(rows))
    panel = table[table["human"] == "panel"].set_index("algorithm")
    assert panel["rank_final"].to_dict() == {"hil": 2.0, "iwr": 3.0, "steer": 1.0}
    correlations = spearman(table).set_index("human")
    assert correlations.loc["stagnation", "spearman_final"] == pytest.approx(1.0)  # same order on the common three
    assert correlations.loc["stagnation", "algorithms"] == 3
    assert correlations.loc["random", "spearman_final"] == pytest.approx(-0.5)


def test_the_papers_table3_gives_the_spearman_correlations_of_its_fig12():
    from steerbench.plots.human_models import paper_rankings, spearman

    # by hand from the paper's Table 3: sum of squared rank differences 0, 6, 2, 6 over four algorithms,
    # rho = 1 - 6 * d2 / (4 * 15)
    correlations = spearman(paper_rankings()).set_index("human")["spearman_final"]
    assert correlations.to_dict() == pytest.approx({"stagnation": 1.0, "q_value": 0.4, "action_diff": 0.8,
                                                    "random": 0.4})


def test_our_ranks_are_also_given_among_the_papers_four_algorithms_beside_its_ranks():
    from steerbench.plots.human_models import rankings

    rows = []
    for algorithm, final in {"steer": 0.3, "steer_no_decay": 0.5, "hg_dagger": 0.7, "hil": 0.1, "iwr": 0.9}.items():
        rows += [{"task": "lift", "algorithm": algorithm, "human": "panel", "seed": 0, "env_step": step,
                  "success_rate": value} for step, value in ((0, 0.0), (1000, final))]
    table = rankings(pd.DataFrame(rows)).set_index("algorithm")
    assert table.loc["steer", "rank_final"] == 4 and table.loc["steer", "rank_final_of_paper_four"] == 3
    assert np.isnan(table.loc["iwr", "rank_final_of_paper_four"]) and np.isnan(table.loc["iwr", "paper_rank_final"])
    assert table["paper_rank_final"].dropna().to_dict() == {"steer": 1, "steer_no_decay": 2, "hg_dagger": 3, "hil": 4}


def test_the_rankings_average_only_over_tasks_every_algorithm_ran_under_every_human_model():
    from steerbench.plots.human_models import rankings

    def rows(task, algorithm, human, final):
        return [{"task": task, "algorithm": algorithm, "human": human, "seed": 0, "env_step": step,
                 "success_rate": value} for step, value in ((0, 0.0), (1000, final))]

    # HG-DAgger has a Can run too (0.0); averaged in, it would fall below STEER
    metrics = pd.DataFrame(rows("lift", "steer", "stagnation", 0.5) + rows("lift", "hg_dagger", "stagnation", 0.7)
                           + rows("can", "hg_dagger", "stagnation", 0.0) + rows("lift", "steer", "panel", 0.4)
                           + rows("lift", "hg_dagger", "panel", 0.6) + rows("can", "steer", "panel", 0.2))
    table = rankings(metrics).set_index(["human", "algorithm"])
    assert table.loc[("stagnation", "hg_dagger"), "final_success"] == pytest.approx(0.7)
    assert table.loc[("stagnation", "hg_dagger"), "rank_final"] == 1.0
    assert set(table["ranked_on"]) == {"lift"} and set(table["tasks"]) == {1}
    # no task with every cell: the task with the most cells, the others left out
    apart = pd.DataFrame(rows("lift", "steer", "stagnation", 0.5) + rows("can", "hg_dagger", "stagnation", 0.7)
                         + rows("can", "hil", "stagnation", 0.1))
    table = rankings(apart)
    assert set(table["ranked_on"]) == {"can"} and set(table["algorithm"]) == {"hg_dagger", "hil"}


def test_the_rankings_score_each_algorithm_on_the_seeds_it_has_under_every_human_model():
    from steerbench.plots.human_models import rankings

    def rows(algorithm, human, finals):
        return [{"task": "lift", "algorithm": algorithm, "human": human, "seed": seed, "env_step": step,
                 "success_rate": value} for seed, final in enumerate(finals) for step, value in ((0, 0.0), (1000, final))]

    # STEER's five stagnation seeds average 0.5, but over the two it has under the panel 0.9: above HIL's 0.6
    metrics = pd.DataFrame(rows("steer", "stagnation", [0.9, 0.9, 0.1, 0.3, 0.3]) + rows("steer", "panel", [0.2, 0.4])
                           + rows("hil", "stagnation", [0.6, 0.6]) + rows("hil", "panel", [0.1, 0.1]))
    table = rankings(metrics).set_index(["human", "algorithm"])
    assert table.loc[("stagnation", "steer"), "final_success"] == pytest.approx(0.9)
    assert table.loc[("stagnation", "steer"), "seeds"] == 2
    assert table.loc[("stagnation", "steer"), "rank_final"] == 1.0
    assert table.loc[("panel", "hil"), "seeds"] == 2
